//! `cik-bench solve`: solve time and motion quality along a BENCH.md path, as one JSON object.

use std::time::Instant;

use anyhow::{Context, bail};
use cik_client::ModeMsg;
use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    BoxOptimizer, ConvexHull, EeGoal, HullSettings, Kinematics, Mode, Obstacle, ObstacleShape,
    Pose, Robot, Solver, SolverSettings, Term, Termination,
};
use serde_json::json;

use crate::cell::{Cell, CellKind};
use crate::panoc::Panoc;
use crate::path::{GoalSequence, PathKind};
use crate::stats::derivatives;
use crate::stats::{Summary, cpu_model};

/// Obstacle scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SceneKind {
    /// No obstacle.
    Free,
    /// BENCH.md's four static spheres (ur5 and sawyer).
    Spheres4,
    /// 100 hulls of the `--cloud` point cloud (2x), on rings around the robot.
    Bunnies100,
    /// A bookcase of boards; its own goal path reaches between two of them (`--path` unused).
    Shelf,
    /// A table with ten boxes and cylinders; its own goal path loops among them.
    Tabletop,
    /// Bars and rails around the tool; its own goal path runs along them.
    Cage,
}

impl SceneKind {
    /// The cluttered cell of this scene, if it is one.
    fn cell(self) -> Option<CellKind> {
        match self {
            Self::Shelf => Some(CellKind::Shelf),
            Self::Tabletop => Some(CellKind::Tabletop),
            Self::Cage => Some(CellKind::Cage),
            Self::Free | Self::Spheres4 | Self::Bunnies100 => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Free => "free",
            Self::Spheres4 => "spheres4",
            Self::Bunnies100 => "bunnies100",
            Self::Shelf => "shelf",
            Self::Tabletop => "tabletop",
            Self::Cage => "cage",
        }
    }
}

/// Arguments of `cik-bench solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// Robot name or folder.
    #[arg(long, default_value = "ur5")]
    pub(crate) robot: String,
    /// Obstacle scene.
    #[arg(long, value_enum, default_value_t = SceneKind::Free)]
    pub(crate) scene: SceneKind,
    /// Goal path.
    #[arg(long, value_enum, default_value_t = PathKind::Lissajous)]
    pub(crate) path: PathKind,
    /// Solves per period of the path.
    #[arg(long, default_value_t = 400.0)]
    pub(crate) period: f64,
    /// Number of solves.
    #[arg(long, default_value_t = 2000)]
    pub(crate) instants: usize,
    /// Objective mode: cik, cik3, cika, rik.
    #[arg(long, default_value = "cik")]
    pub(crate) mode: String,
    /// Time between solves (s); bounds each joint step to v_max * dt.
    #[arg(long, default_value_t = 0.01)]
    pub(crate) dt: f64,
    /// Optimizer: lbfgs (ours, the default) or panoc (optimization_engine, the paper's).
    #[arg(long, default_value = "lbfgs")]
    pub(crate) optimizer: String,
    /// Iteration cap per solve.
    #[arg(long)]
    pub(crate) max_iterations: Option<usize>,
    /// Optimizer tolerance on the projected gradient.
    #[arg(long)]
    pub(crate) gradient_tolerance: Option<f64>,
    /// Time cap per solve (us); 0 for none. Default: the solver's. A solve the machine
    /// pre-empts past the cap returns early, so motion figures of runs on a loaded machine
    /// differ; 0 makes them reproducible.
    #[arg(long)]
    pub(crate) max_time_us: Option<f64>,
    /// Weight of the tip's acceleration relative to its pose error (the solver's
    /// `tip_smoothing`; 0 for none). Default: the solver's.
    #[arg(long)]
    pub(crate) tip_smoothing: Option<f64>,
    /// Warm start: 2 the last solutions extrapolated at constant acceleration, 1 at constant
    /// velocity, 0 the last solution. Default: the solver's.
    #[arg(long)]
    pub(crate) warm_start_order: Option<usize>,
    /// Start each solve's L-BFGS from the Gauss-Newton Hessian estimate (`true`) or from a
    /// scaled identity (`false`). Default: the solver's.
    #[arg(long)]
    pub(crate) hessian_start: Option<bool>,
    /// Seed of the noise of `--path lissajous-noisy`.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Write the goal sequence to this file, one CSV line per solve k = 1, 2, ...: k, the
    /// goal given (x, y, z in m, quaternion qx, qy, qz, qw; base frame) and the noise-free
    /// goal (same); a first line k = 0 holds the tip pose at the starting configuration.
    #[arg(long)]
    pub(crate) goals_out: Option<std::path::PathBuf>,
    /// Override a term weight, e.g. `--weight singularity=0` (repeatable).
    #[arg(long = "weight", value_name = "TERM=W")]
    pub(crate) weights: Vec<String>,
    /// Point cloud for --scene bunnies100 (one x,y,z per line).
    #[arg(long)]
    pub(crate) cloud: Option<std::path::PathBuf>,
    /// Scale of the cloud.
    #[arg(long, default_value_t = 2.0)]
    pub(crate) cloud_scale: f64,
    /// Write one CSV line per solve (k, errors, iterations, q) to this file.
    #[arg(long)]
    pub(crate) trace: Option<std::path::PathBuf>,
    /// Print JSON (the only format).
    #[arg(long)]
    pub(crate) json: bool,
}

pub fn run(args: &SolveArgs) -> anyhow::Result<()> {
    let out = measure(args)?;
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// Runs the benchmark and returns its JSON record.
pub fn measure(args: &SolveArgs) -> anyhow::Result<serde_json::Value> {
    let robot = Robot::load(&args.robot, &crate::robot_search_path())?;
    let mode = match args.mode.parse::<ModeMsg>()? {
        ModeMsg::Keep => Mode::default(),
        m => Mode::ALL[m as usize - 1],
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
    if let Some(t) = args.gradient_tolerance {
        settings.gradient_tolerance = t;
    }
    if let Some(o) = args.warm_start_order {
        settings.warm_start_order = o;
    }
    if let Some(h) = args.hessian_start {
        settings.hessian_start = h;
    }
    if let Some(r) = args.tip_smoothing {
        settings.tip_smoothing = r;
    }
    match args.max_time_us {
        Some(t) if t <= 0.0 => settings.max_time_s = None,
        Some(t) => settings.max_time_s = Some(t * 1e-6),
        None => {}
    }
    settings.scene.capacity = settings.scene.capacity.max(128);
    match args.optimizer.as_str() {
        "lbfgs" => drive(
            args,
            &robot,
            Solver::for_robot(&robot, settings).context("building the solver")?,
        ),
        "panoc" => {
            let panoc = Panoc::new(
                robot.model.dof(),
                settings.gradient_tolerance,
                settings.lbfgs_memory,
            );
            drive(
                args,
                &robot,
                Solver::for_robot_with_optimizer(&robot, settings, panoc)
                    .context("building the solver")?,
            )
        }
        other => bail!("unknown optimizer `{other}` (lbfgs, panoc)"),
    }
}

fn drive<O: BoxOptimizer>(
    args: &SolveArgs,
    robot: &Robot,
    mut solver: Solver<O>,
) -> anyhow::Result<serde_json::Value> {
    let mut weights = solver.settings().weights;
    for spec in &args.weights {
        let (name, value) = spec.split_once('=').context("--weight takes TERM=W")?;
        let term = Term::ALL
            .into_iter()
            .find(|t| t.name() == name)
            .with_context(|| format!("unknown term `{name}`"))?;
        weights.set(
            term,
            value
                .parse()
                .with_context(|| format!("bad weight `{value}`"))?,
        );
    }
    if !solver.set_weights(weights) {
        bail!("weights must be finite and non-negative");
    }
    if args.scene == SceneKind::Spheres4 {
        let scene = robot
            .config
            .scene
            .iter()
            .find(|s| s.name == "spheres4")
            .context("no spheres4 scene")?;
        for (i, sphere) in scene.sphere.iter().enumerate() {
            let pose = Pose::new(DMat3::IDENTITY, DVec3::from_array(sphere.center_m));
            let obstacle = Obstacle {
                padding_m: 0.0,
                touch_links: cik_engine::TouchLinks::NONE,
                id: i as u32,
                shape: ObstacleShape::Sphere {
                    radius_m: sphere.radius_m,
                },
                pose,
            };
            solver.scene_mut().add(obstacle)?;
        }
    }
    let mut hull_build_ms = Vec::new();
    if args.scene == SceneKind::Bunnies100 {
        let path = args
            .cloud
            .as_ref()
            .context("--scene bunnies100 needs --cloud FILE")?;
        let cloud = crate::cloud::read_cloud(path, args.cloud_scale)?;
        // Centre the cloud on its own centroid so a pose places the bunny's middle.
        let c = cloud.iter().copied().sum::<DVec3>() / cloud.len() as f64;
        let cloud: Vec<DVec3> = cloud.into_iter().map(|p| p - c).collect();
        for (i, pose) in bunny_ring_poses().into_iter().enumerate() {
            let hull = ConvexHull::build(&cloud, &HullSettings::default())?;
            hull_build_ms.push(hull.build_time_s * 1e3);
            solver.scene_mut().add(Obstacle {
                padding_m: 0.0,
                touch_links: cik_engine::TouchLinks::NONE,
                id: i as u32,
                shape: ObstacleShape::hull(hull),
                pose,
            })?;
        }
    }
    let n = solver.model().dof();
    let start = *solver.start_pose(0);
    let cell = args.scene.cell().map(|kind| {
        let mut at_start = Kinematics::new(solver.model());
        let _ = at_start.update(solver.model(), &robot.config.start);
        let origins: Vec<DVec3> = (0..solver.model().links().len())
            .map(|l| at_start.link_pose(l).translation)
            .collect();
        Cell::new(kind, start, args.period, &origins)
    });
    if let Some(cell) = &cell {
        for obstacle in cell.obstacles() {
            solver.scene_mut().add(obstacle)?;
        }
    }
    let mut env_collisions = 0usize;
    let mut self_collisions = 0usize;
    let mut min_clearance = f64::INFINITY;
    let mut min_self = f64::INFINITY;
    let mut q = vec![0.0; n];
    let mut prev = robot.config.start.clone();
    let mut times_us = Vec::with_capacity(args.instants);
    let mut pos_err = Vec::with_capacity(args.instants);
    let mut rot_err = Vec::with_capacity(args.instants);
    let mut iterations = Vec::with_capacity(args.instants);
    let mut evaluations = Vec::with_capacity(args.instants);
    let mut max_step = 0.0f64;
    let mut max_step_ratio = 0.0f64;
    let mut capped = 0usize;
    let mut sequence = GoalSequence::new(args.path, start, args.period, args.seed);
    let mut goals = [args.path.goal(&start, 0, args.period)];
    let create = |p: &std::path::PathBuf| -> anyhow::Result<_> {
        Ok(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?,
        ))
    };
    let mut trace = args.trace.as_ref().map(create).transpose()?;
    let mut goals_out = args.goals_out.as_ref().map(create).transpose()?;
    if let Some(w) = goals_out.as_mut() {
        // Line k = 0: the tip pose at the starting configuration, before the first solve.
        use std::io::Write;
        let at_start = EeGoal::absolute(start.translation, DQuat::from_mat3(&start.rotation));
        writeln!(w, "0,{},{}", goal_csv(&at_start), goal_csv(&at_start))?;
    }
    let tip = solver.model().chains()[0].tip;
    let mut kin = Kinematics::new(solver.model());
    let mut clean_pos_err = Vec::with_capacity(args.instants);
    let mut clean_rot_err = Vec::with_capacity(args.instants);
    let mut history = Vec::with_capacity(args.instants + 1);
    history.push(robot.config.start.clone());
    for k in 0..args.instants {
        let (given, clean) = match &cell {
            Some(cell) => (cell.goal(k + 1), cell.goal(k + 1)),
            None => sequence.next(k + 1),
        };
        goals[0] = given;
        if let Some(w) = goals_out.as_mut() {
            use std::io::Write;
            writeln!(w, "{},{},{}", k + 1, goal_csv(&given), goal_csv(&clean))?;
        }
        let t0 = Instant::now();
        let status = solver.solve(&goals, &mut q)?;
        times_us.push(t0.elapsed().as_secs_f64() * 1e6);
        pos_err.push(status.position_error_m);
        rot_err.push(status.rotation_error_rad);
        kin.update(solver.model(), &q)?;
        let reached = kin.link_pose(tip);
        clean_pos_err.push((reached.translation - clean.position_m).length());
        clean_rot_err.push(
            DQuat::from_mat3(&reached.rotation)
                .normalize()
                .angle_between(clean.rotation.normalize()),
        );
        history.push(q.clone());
        iterations.push(status.iterations as f64);
        evaluations.push(status.evaluations as f64);
        if status.min_distance_m < 0.0 {
            env_collisions += 1;
        }
        if status.self_distance_m < 0.0 {
            self_collisions += 1;
        }
        min_clearance = min_clearance.min(status.min_distance_m);
        min_self = min_self.min(status.self_distance_m);
        if status.termination != Termination::Converged {
            capped += 1;
        }
        for (i, joint) in solver.model().joints().iter().enumerate() {
            let step = (q[i] - prev[i]).abs();
            max_step = max_step.max(step);
            max_step_ratio = max_step_ratio.max(step / (joint.velocity_limit * args.dt));
        }
        prev.copy_from_slice(&q);
        if let Some(w) = trace.as_mut() {
            use std::io::Write;
            let qs: Vec<String> = q.iter().map(|v| format!("{v:.12}")).collect();
            writeln!(
                w,
                "{k},{:.6e},{:.6e},{},{:?},{}",
                status.position_error_m,
                status.rotation_error_rad,
                status.iterations,
                status.termination,
                qs.join(",")
            )?;
        }
    }
    let (joint_vel, joint_acc, joint_jerk) = derivatives(&history, args.dt);
    let solve_us = Summary::of(&mut times_us);
    let clean_pos = Summary::of(&mut clean_pos_err);
    let clean_rot = Summary::of(&mut clean_rot_err);
    let pos = Summary::of(&mut pos_err);
    let rot = Summary::of(&mut rot_err);
    let iters = Summary::of(&mut iterations);
    let evals = Summary::of(&mut evaluations);
    let out = json!({
        "robot": robot.config.name,
        "scene": args.scene.name(),
        "path": cell.as_ref().map_or(args.path.name(), Cell::name),
        "period": args.period,
        "instants": args.instants,
        "mode": args.mode,
        "optimizer": args.optimizer,
        "dt_s": args.dt,
        "solve_us": solve_us,
        "iterations": iters,
        "evaluations": evals,
        "not_converged_instants": capped,
        "pos_err_m": {"mean": pos.mean, "median": pos.median, "max": pos.max},
        "rot_err_rad": {"mean": rot.mean, "median": rot.median, "max": rot.max},
        "noise_free_pos_err_m": {"mean": clean_pos.mean, "median": clean_pos.median, "max": clean_pos.max},
        "noise_free_rot_err_rad": {"mean": clean_rot.mean, "median": clean_rot.median, "max": clean_rot.max},
        "joint_vel_rad_s": joint_vel,
        "joint_acc_rad_s2": joint_acc,
        "joint_jerk_rad_s3": joint_jerk,
        "seed": args.seed,
        "max_time_us": solver.settings().max_time_s.map(|t| t * 1e6),
        "gradient_tolerance": solver.settings().gradient_tolerance,
        "tip_smoothing": solver.settings().tip_smoothing,
        "hessian_start": solver.settings().hessian_start,
        "max_joint_step_rad": max_step,
        "max_joint_step_over_limit": max_step_ratio,
        "env_collision_instants": env_collisions,
        "self_collision_instants": self_collisions,
        "min_clearance_m": if min_clearance.is_finite() { json!(min_clearance) } else { serde_json::Value::Null },
        "min_self_clearance_m": if min_self.is_finite() { json!(min_self) } else { serde_json::Value::Null },
        "obstacles": solver.scene().len(),
        "hull_build_ms": if hull_build_ms.is_empty() { serde_json::Value::Null } else { json!(Summary::of(&mut hull_build_ms)) },
        "cpu": cpu_model(),
    });
    Ok(out)
}

impl SolveArgs {
    /// The CIK solve benchmark of `robot` in `scene` along the fast lissajous path.
    pub fn scalability(
        robot: &str,
        scene: SceneKind,
        cloud: Option<std::path::PathBuf>,
        instants: usize,
    ) -> Self {
        Self {
            robot: robot.into(),
            scene,
            path: PathKind::Lissajous,
            period: 400.0,
            instants,
            mode: "cik".into(),
            dt: 0.01,
            optimizer: "lbfgs".into(),
            max_iterations: None,
            gradient_tolerance: None,
            max_time_us: None,
            tip_smoothing: None,
            warm_start_order: None,
            hessian_start: None,
            seed: 1,
            goals_out: None,
            weights: Vec::new(),
            cloud,
            cloud_scale: 2.0,
            trace: None,
            json: true,
        }
    }
}

/// `x,y,z,qx,qy,qz,qw` of an absolute goal.
fn goal_csv(g: &EeGoal) -> String {
    let (p, r) = (g.position_m, g.rotation.normalize());
    format!(
        "{:.12},{:.12},{:.12},{:.12},{:.12},{:.12},{:.12}",
        p.x, p.y, p.z, r.x, r.y, r.z, r.w
    )
}

/// 100 poses on three rings around the base: 10 at 1.25 m (some within the 1 m margin of the
/// arm as it moves), 30 at 2.5 m and 60 at 4 m, at varied heights and yaws.
pub fn bunny_ring_poses() -> Vec<Pose> {
    let mut poses = Vec::with_capacity(100);
    for (count, radius) in [(10usize, 1.25f64), (30, 2.5), (60, 4.0)] {
        for k in 0..count {
            let a = 2.0 * std::f64::consts::PI * k as f64 / count as f64 + radius;
            let z = 0.2 + 0.3 * ((k % 3) as f64);
            let rot =
                DMat3::from_rotation_z(a) * DMat3::from_rotation_x(std::f64::consts::FRAC_PI_2);
            poses.push(Pose::new(
                rot,
                DVec3::new(radius * a.cos(), radius * a.sin(), z),
            ));
        }
    }
    poses
}
