//! `cik-bench fk`: forward kinematics and Jacobian time per call, or poses for given configurations.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use cik_engine::{ChainSpec, Kinematics, Robot, RobotModel};
use serde_json::json;

use crate::stats::{Summary, cpu_model};

/// Arguments of `cik-bench fk`.
#[derive(Debug, clap::Args)]
pub struct FkArgs {
    /// Robot name or folder (`robots/NAME` with `cik.toml`).
    #[arg(long, conflicts_with = "urdf")]
    robot: Option<String>,
    /// Any URDF file; needs --base and --tip. Joints are taken base to tip.
    #[arg(long, requires_all = ["base", "tip"])]
    urdf: Option<PathBuf>,
    /// Base link of the chain (with --urdf).
    #[arg(long)]
    base: Option<String>,
    /// Tip link of the chain (with --urdf).
    #[arg(long)]
    tip: Option<String>,
    /// One configuration, comma separated: print its tip pose instead of timing.
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    q: Option<Vec<f64>>,
    /// A JSON file holding an array of configurations: print the pose of each.
    #[arg(long, conflicts_with = "q")]
    q_file: Option<PathBuf>,
    /// With --q or --q-file: also print the pose of every link frame of the chain.
    #[arg(long)]
    frames: bool,
    /// Calls to time.
    #[arg(long, default_value_t = 100_000)]
    calls: usize,
    /// Print JSON (the only output format; accepted for symmetry with other commands).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &FkArgs) -> anyhow::Result<()> {
    let (model, label) = match (&args.robot, &args.urdf) {
        (Some(name), None) => {
            let robot = Robot::load(name, &crate::robot_search_path())?;
            (robot.model, name.clone())
        }
        (None, Some(path)) => {
            let chain = ChainSpec::new(
                args.base.clone().unwrap_or_default(),
                args.tip.clone().unwrap_or_default(),
            );
            let model = RobotModel::from_urdf_file(path, &[chain], None)
                .with_context(|| format!("loading {}", path.display()))?;
            (model, path.display().to_string())
        }
        _ => bail!("give --robot NAME, or --urdf PATH --base LINK --tip LINK"),
    };
    if let Some(q) = &args.q {
        let out = pose_json(&model, q, args.frames)?;
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else if let Some(file) = &args.q_file {
        let text =
            std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
        let configs: Vec<Vec<f64>> = serde_json::from_str(&text)
            .with_context(|| format!("{} must hold an array of arrays", file.display()))?;
        let out = configs
            .iter()
            .map(|q| pose_json(&model, q, args.frames))
            .collect::<anyhow::Result<Vec<_>>>()?;
        println!("{}", serde_json::to_string(&out)?);
    } else {
        let out = timing_json(&model, &label, args.calls);
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(())
}

fn pose_to_json(pose: &cik_engine::Pose) -> (serde_json::Value, serde_json::Value) {
    let q = pose.quaternion();
    (
        json!(pose.translation.to_array()),
        json!([q.x, q.y, q.z, q.w]),
    )
}

fn pose_json(model: &RobotModel, q: &[f64], frames: bool) -> anyhow::Result<serde_json::Value> {
    let mut kin = Kinematics::new(model);
    kin.update(model, q)?;
    let chain = &model.chains()[0];
    let (position, quaternion) = pose_to_json(kin.link_pose(chain.tip));
    let mut out = json!({
        "joint_names": model.joints().iter().map(|j| j.name.as_str()).collect::<Vec<_>>(),
        "position": position,
        "quaternion": quaternion,
    });
    if frames {
        out["frames"] = chain
            .links
            .iter()
            .map(|&l| {
                let (p, r) = pose_to_json(kin.link_pose(l));
                json!({"link": model.links()[l].name, "position": p, "quaternion": r})
            })
            .collect();
    }
    Ok(out)
}

/// Times FK, the tip Jacobian, and both, per call in nanoseconds.
fn timing_json(model: &RobotModel, label: &str, calls: usize) -> serde_json::Value {
    const BATCH: usize = 10;
    let n = model.dof();
    let tip = model.chains()[0].tip;
    let mut kin = Kinematics::new(model);
    let mut jac = vec![[0.0; 6]; n];
    // Configurations drawn once, inside the limits, so timing sees varied inputs.
    let configs: Vec<Vec<f64>> = (0..64)
        .map(|k| {
            model
                .joints()
                .iter()
                .enumerate()
                .map(|(i, j)| {
                    let t = ((k * 7 + i * 13) % 64) as f64 / 64.0;
                    let (lo, hi) = (j.lower.max(-3.0), j.upper.min(3.0));
                    lo + t * (hi - lo)
                })
                .collect()
        })
        .collect();
    let batches = calls.div_ceil(BATCH).max(1);
    let mut measure = |mode: u8| {
        let mut per_call_ns = Vec::with_capacity(batches);
        for b in 0..batches {
            let start = Instant::now();
            for c in 0..BATCH {
                let q = &configs[(b * BATCH + c) % configs.len()];
                if mode != 1 {
                    let _ = kin.update(model, black_box(q));
                }
                if mode != 0 {
                    let p = kin.link_pose(tip).translation;
                    kin.jacobian(model, tip, p, &mut jac);
                    black_box(&jac);
                }
            }
            per_call_ns.push(start.elapsed().as_nanos() as f64 / BATCH as f64);
        }
        Summary::of(&mut per_call_ns)
    };
    let _ = measure(2); // warm-up
    let fk = measure(0);
    let jacobian = measure(1);
    let both = measure(2);
    json!({
        "robot": label,
        "dof": n,
        "links": model.links().len(),
        "calls": batches * BATCH,
        "batch": BATCH,
        "fk_ns": fk,
        "jacobian_ns": jacobian,
        "fk_plus_jacobian_ns": both,
        "cpu": cpu_model(),
    })
}
