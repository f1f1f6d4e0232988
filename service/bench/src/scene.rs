//! `cik-bench scene`: cost of the broad phase as the obstacle count grows while the number of
//! obstacles near the arm stays fixed.

use std::time::Instant;

use cik_engine::glam::{DMat3, DVec3};
use cik_engine::{Kinematics, Obstacle, ObstacleShape, Pose, Robot, Solver, SolverSettings};
use serde_json::json;

use crate::path::PathKind;
use crate::stats::{Summary, cpu_model};

/// Arguments of `cik-bench scene`.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Robot name or folder.
    #[arg(long, default_value = "ur5")]
    robot: String,
    /// Obstacle counts to measure.
    #[arg(long, value_delimiter = ',', default_value = "10,100,1000")]
    counts: Vec<usize>,
    /// Obstacles placed near the arm (within the margin), the rest far beyond it.
    #[arg(long, default_value_t = 3)]
    near: usize,
    /// Solves per count.
    #[arg(long, default_value_t = 2000)]
    instants: usize,
    /// Move every obstacle a little before each solve (exercises the tree refit).
    #[arg(long, default_value_t = true)]
    moving: bool,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

pub fn run(args: &SceneArgs) -> anyhow::Result<()> {
    let robot = Robot::load(&args.robot, &crate::robot_search_path())?;
    let mut rows = Vec::new();
    for &count in &args.counts {
        let mut settings = SolverSettings {
            dt_s: 0.01,
            ..SolverSettings::default()
        };
        settings.scene.capacity = count.max(1);
        let mut solver = Solver::for_robot(&robot, settings)?;
        let tip = solver.start_pose(0).translation;
        let mut homes = Vec::with_capacity(count);
        for i in 0..count {
            let home = if i < args.near {
                // Around the arm, 25-40 cm from the tip.
                let a = i as f64 * 2.1;
                tip + DVec3::new(0.25 * a.cos(), 0.25 * a.sin(), 0.15 + 0.05 * i as f64)
            } else {
                // Far: a spiral from 3 m to 30 m.
                let t = (i - args.near) as f64;
                let r = 3.0 + 27.0 * t / count as f64;
                DVec3::new(
                    r * (t * 0.61).cos(),
                    r * (t * 0.61).sin(),
                    0.5 + (t * 0.37).sin(),
                )
            };
            homes.push(home);
            let pose = Pose::new(DMat3::IDENTITY, home);
            solver.scene_mut().add(Obstacle {
                padding_m: 0.0,
                touch_links: cik_engine::TouchLinks::NONE,
                id: i as u32,
                shape: ObstacleShape::Sphere { radius_m: 0.05 },
                pose,
            })?;
        }
        let start = *solver.start_pose(0);
        let mut q = vec![0.0; solver.model().dof()];
        let mut solve_us = Vec::with_capacity(args.instants);
        let mut move_us = Vec::with_capacity(args.instants);
        let mut active = 0usize;
        for k in 0..args.instants {
            let t0 = Instant::now();
            if args.moving {
                let wobble = 0.01 * (k as f64 * 0.05).sin();
                for (i, home) in homes.iter().enumerate() {
                    let pose = Pose::new(DMat3::IDENTITY, *home + DVec3::new(wobble, 0.0, 0.0));
                    solver.scene_mut().set_pose(i as u32, pose)?;
                }
            }
            move_us.push(t0.elapsed().as_secs_f64() * 1e6);
            let goal = PathKind::Lissajous.goal(&start, k + 1, 4000.0);
            let t1 = Instant::now();
            solver.solve(&[goal], &mut q)?;
            solve_us.push(t1.elapsed().as_secs_f64() * 1e6);
            active = active.max(solver.scene().pairs().len());
        }
        // The scene update alone (broad + narrow phase + active set), at a fixed configuration.
        let mut kin = Kinematics::new(solver.model());
        kin.update(solver.model(), &q)?;
        let mut update_us = Vec::with_capacity(args.instants);
        for _ in 0..args.instants {
            let t = Instant::now();
            solver.scene_mut().update(&kin);
            update_us.push(t.elapsed().as_secs_f64() * 1e6);
        }
        rows.push(json!({
            "obstacles": count,
            "near": args.near.min(count),
            "solve_us": Summary::of(&mut solve_us),
            "scene_update_us": Summary::of(&mut update_us),
            "set_pose_all_us": Summary::of(&mut move_us),
            "max_active_pairs": active,
        }));
    }
    let out = json!({ "robot": robot.config.name, "moving": args.moving, "rows": rows, "cpu": cpu_model() });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
