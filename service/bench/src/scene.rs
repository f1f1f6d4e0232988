//! `cik-bench scene`: cost of the broad phase as the obstacle count grows while the number of
//! obstacles near the arm stays fixed (the counts take turns in blocks of solves).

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
    /// Solves of one count before the next count takes its turn.
    #[arg(long, default_value_t = 50)]
    block: usize,
    /// Move every obstacle a little before each solve (exercises the tree refit).
    #[arg(long, default_value_t = true)]
    moving: bool,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

/// One measured count: its solver, the obstacles' resting places and the samples so far.
struct Setup {
    count: usize,
    solver: Solver,
    homes: Vec<DVec3>,
    start: Pose,
    q: Vec<f64>,
    /// Solves done (the instant along the goal path).
    k: usize,
    solve_us: Vec<f64>,
    move_us: Vec<f64>,
    active: usize,
}

fn setup(robot: &Robot, count: usize, near: usize, instants: usize) -> anyhow::Result<Setup> {
    let mut settings = SolverSettings {
        dt_s: 0.01,
        ..SolverSettings::default()
    };
    settings.scene.capacity = count.max(1);
    let mut solver = Solver::for_robot(robot, settings)?;
    let tip = solver.start_pose(0).translation;
    let mut homes = Vec::with_capacity(count);
    for i in 0..count {
        let home = if i < near {
            // Around the arm, 25-40 cm from the tip.
            let a = i as f64 * 2.1;
            tip + DVec3::new(0.25 * a.cos(), 0.25 * a.sin(), 0.15 + 0.05 * i as f64)
        } else {
            // Far: a spiral from 3 m to 30 m.
            let t = (i - near) as f64;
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
    let q = vec![0.0; solver.model().dof()];
    Ok(Setup {
        count,
        solver,
        homes,
        start,
        q,
        k: 0,
        solve_us: Vec::with_capacity(instants),
        move_us: Vec::with_capacity(instants),
        active: 0,
    })
}

impl Setup {
    /// One instant: every obstacle moved (if asked), then a solve, each timed.
    fn step(&mut self, moving: bool) -> anyhow::Result<()> {
        let t0 = Instant::now();
        if moving {
            let wobble = 0.01 * (self.k as f64 * 0.05).sin();
            for (i, home) in self.homes.iter().enumerate() {
                let pose = Pose::new(DMat3::IDENTITY, *home + DVec3::new(wobble, 0.0, 0.0));
                self.solver.scene_mut().set_pose(i as u32, pose)?;
            }
        }
        self.move_us.push(t0.elapsed().as_secs_f64() * 1e6);
        let goal = PathKind::Lissajous.goal(&self.start, self.k + 1, 4000.0);
        let t1 = Instant::now();
        self.solver.solve(&[goal], &mut self.q)?;
        self.solve_us.push(t1.elapsed().as_secs_f64() * 1e6);
        self.active = self.active.max(self.solver.scene().pairs().len());
        self.k += 1;
        Ok(())
    }
}

pub fn run(args: &SceneArgs) -> anyhow::Result<()> {
    let robot = Robot::load(&args.robot, &crate::robot_search_path())?;
    let mut setups = args
        .counts
        .iter()
        .map(|&count| setup(&robot, count, args.near, args.instants))
        .collect::<anyhow::Result<Vec<_>>>()?;
    // The counts take turns in blocks, so that a stall or a slow minute of the host falls on
    // all of them alike rather than on whichever count ran then.
    let block = args.block.max(1);
    let mut done = 0;
    while done < args.instants {
        let n = block.min(args.instants - done);
        for s in &mut setups {
            for _ in 0..n {
                s.step(args.moving)?;
            }
        }
        done += n;
    }
    let mut rows = Vec::new();
    let mut first_median_us = None;
    for s in &mut setups {
        // The scene update alone (broad + narrow phase + active set), at a fixed
        // configuration.
        let mut kin = Kinematics::new(s.solver.model());
        kin.update(s.solver.model(), &s.q)?;
        let mut update_us = Vec::with_capacity(args.instants);
        for _ in 0..args.instants {
            let t = Instant::now();
            s.solver.scene_mut().update(&kin);
            update_us.push(t.elapsed().as_secs_f64() * 1e6);
        }
        let solve = Summary::of(&mut s.solve_us);
        let median_us = solve.median;
        let first = *first_median_us.get_or_insert(median_us);
        rows.push(json!({
            "obstacles": s.count,
            "near": args.near.min(s.count),
            "solve_us": solve,
            "solve_median_vs_first": median_us / first - 1.0,
            "scene_update_us": Summary::of(&mut update_us),
            "set_pose_all_us": Summary::of(&mut s.move_us),
            "max_active_pairs": s.active,
        }));
    }
    let out = json!({
        "robot": robot.config.name,
        "moving": args.moving,
        "instants": args.instants,
        "block": block,
        "rows": rows,
        "cpu": cpu_model(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
