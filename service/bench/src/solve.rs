//! `cik-bench solve`: solve time and motion quality along a BENCH.md path, as one JSON object.

use std::time::Instant;

use anyhow::{Context, bail};
use cik_engine::{Mode, Robot, Solver, SolverSettings, Termination};
use serde_json::json;

use crate::path::PathKind;
use crate::stats::{Summary, cpu_model};

/// Obstacle scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SceneKind {
    /// No obstacle.
    Free,
    /// BENCH.md's four static spheres (ur5 and sawyer).
    Spheres4,
}

/// Arguments of `cik-bench solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// Robot name or folder.
    #[arg(long, default_value = "ur5")]
    robot: String,
    /// Obstacle scene.
    #[arg(long, value_enum, default_value_t = SceneKind::Free)]
    scene: SceneKind,
    /// Goal path.
    #[arg(long, value_enum, default_value_t = PathKind::Lissajous)]
    path: PathKind,
    /// Solves per period of the path.
    #[arg(long, default_value_t = 400.0)]
    period: f64,
    /// Number of solves.
    #[arg(long, default_value_t = 2000)]
    instants: usize,
    /// Objective mode: cik, cik3, cika, rik.
    #[arg(long, default_value = "cik")]
    mode: String,
    /// Time between solves (s); bounds each joint step to v_max * dt.
    #[arg(long, default_value_t = 0.01)]
    dt: f64,
    /// Iteration cap per solve.
    #[arg(long)]
    max_iterations: Option<usize>,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &SolveArgs) -> anyhow::Result<()> {
    let robot = Robot::load(&args.robot)?;
    let Some(mode) = Mode::parse(&args.mode) else {
        bail!("unknown mode `{}` (cik, cik3, cika, rik)", args.mode);
    };
    if args.scene == SceneKind::Spheres4 && !robot.config.scene.iter().any(|s| s.name == "spheres4")
    {
        bail!(
            "robot `{}` has no spheres4 scene in its cik.toml",
            args.robot
        );
    }
    let mut settings = SolverSettings {
        dt_s: args.dt,
        mode,
        ..SolverSettings::default()
    };
    if let Some(m) = args.max_iterations {
        settings.max_iterations = m;
    }
    let mut solver = Solver::for_robot(&robot, settings).context("building the solver")?;
    let n = solver.model().dof();
    let start = *solver.start_pose(0);
    let mut q = vec![0.0; n];
    let mut prev = robot.config.start.clone();
    let mut times_us = Vec::with_capacity(args.instants);
    let mut pos_err = Vec::with_capacity(args.instants);
    let mut rot_err = Vec::with_capacity(args.instants);
    let mut iterations = Vec::with_capacity(args.instants);
    let mut max_step = 0.0f64;
    let mut max_step_ratio = 0.0f64;
    let mut capped = 0usize;
    let mut goals = [args.path.goal(&start, 0, args.period)];
    for k in 0..args.instants {
        goals[0] = args.path.goal(&start, k + 1, args.period);
        let t0 = Instant::now();
        let status = solver.solve(&goals, &mut q)?;
        times_us.push(t0.elapsed().as_secs_f64() * 1e6);
        pos_err.push(status.position_error_m);
        rot_err.push(status.rotation_error_rad);
        iterations.push(status.iterations as f64);
        if status.termination != Termination::Converged {
            capped += 1;
        }
        for (i, joint) in solver.model().joints().iter().enumerate() {
            let step = (q[i] - prev[i]).abs();
            max_step = max_step.max(step);
            max_step_ratio = max_step_ratio.max(step / (joint.velocity_limit * args.dt));
        }
        prev.copy_from_slice(&q);
    }
    let solve_us = Summary::of(&mut times_us);
    let pos = Summary::of(&mut pos_err);
    let rot = Summary::of(&mut rot_err);
    let iters = Summary::of(&mut iterations);
    let out = json!({
        "robot": robot.config.name,
        "scene": match args.scene { SceneKind::Free => "free", SceneKind::Spheres4 => "spheres4" },
        "path": args.path.name(),
        "period": args.period,
        "instants": args.instants,
        "mode": args.mode,
        "dt_s": args.dt,
        "solve_us": solve_us,
        "iterations": iters,
        "not_converged_instants": capped,
        "pos_err_m": {"mean": pos.mean, "median": pos.median, "max": pos.max},
        "rot_err_rad": {"mean": rot.mean, "median": rot.median, "max": rot.max},
        "max_joint_step_rad": max_step,
        "max_joint_step_over_limit": max_step_ratio,
        "env_collision_instants": serde_json::Value::Null,
        "self_collision_instants": serde_json::Value::Null,
        "min_clearance_m": serde_json::Value::Null,
        "cpu": cpu_model(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
