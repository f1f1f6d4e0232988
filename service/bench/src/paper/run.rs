//! One run: a robot, a task instance and a condition driven instant by instant, and the
//! paper's measures of the motion it produced.

use std::time::Instant;

use anyhow::Context;
use cik_engine::glam::DQuat;
use cik_engine::{
    EeGoal, EscapeSettings, InlineEscape, Kinematics, Mode, Obstacle, PlanningWorld, Robot, Solver,
    SolverSettings,
};
use serde::Serialize;

use super::check::{Checker, obstacle_shapes};
use super::mcc::{Mcc, MccStats};
use super::task::{Anchor, DT_S, Task, TaskKind};
use crate::stats::derivatives;

/// A condition of the experiments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Condition {
    #[serde(rename = "CIK")]
    Cik,
    #[serde(rename = "RIK")]
    Rik,
    #[serde(rename = "CIK-3")]
    Cik3,
    #[serde(rename = "CIK-A")]
    CikA,
    #[serde(rename = "MCC")]
    Mcc,
    /// CIK with the escape from dead ends (planned inline, in no simulated time).
    #[serde(rename = "CIK+E")]
    CikEscape,
}

impl Condition {
    pub const ALL: [Self; 6] = [
        Self::Cik,
        Self::CikEscape,
        Self::Rik,
        Self::Cik3,
        Self::CikA,
        Self::Mcc,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::Cik => "CIK",
            Self::Rik => "RIK",
            Self::Cik3 => "CIK-3",
            Self::CikA => "CIK-A",
            Self::Mcc => "MCC",
            Self::CikEscape => "CIK+E",
        }
    }

    fn mode(self) -> Option<Mode> {
        match self {
            Self::Cik | Self::CikEscape => Some(Mode::Cik),
            Self::Rik => Some(Mode::Rik),
            Self::Cik3 => Some(Mode::Cik3),
            Self::CikA => Some(Mode::CikA),
            Self::Mcc => None,
        }
    }
}

/// An instant counts as singular when the manipulability falls below this fraction of its
/// value at the starting configuration.
pub const SINGULAR_RATIO: f64 = 0.01;

/// The measures of one run (means over instants).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Measures {
    pub pos_err_m: f64,
    /// Position error at the last instant (m).
    pub final_pos_err_m: f64,
    pub rot_err_rad: f64,
    pub joint_vel_rad_s: f64,
    pub joint_acc_rad_s2: f64,
    pub joint_jerk_rad_s3: f64,
    pub singularities: usize,
    pub self_collisions: usize,
    pub env_collisions: usize,
    pub min_clearance_m: f64,
    pub min_self_clearance_m: f64,
    pub min_manipulability_ratio: f64,
    pub solve_us_mean: f64,
    pub solve_us_max: f64,
}

/// What the escape did in a run (CIK+E).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct EscapeStats {
    pub dead_ends: u64,
    pub plans: u64,
    pub completed: u64,
    pub failures: u64,
    pub replans: u64,
}

/// One run's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    pub robot: String,
    pub task: String,
    pub condition: Condition,
    pub seed: u64,
    pub instants: usize,
    pub measures: Measures,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mcc: Option<MccStats>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub escape: Option<EscapeStats>,
    /// Position and rotation error per instant (kept for Experiment 2's plots).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pos_err_series_m: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rot_err_series_rad: Vec<f64>,
}

/// The robot's start pose and the link capsules along its chain, where tasks are placed.
pub fn anchor(robot: &Robot) -> anyhow::Result<Anchor> {
    let solver = Solver::for_robot(robot, SolverSettings::default()).context("solver")?;
    let model = &robot.model;
    let mut kin = Kinematics::new(model);
    kin.update(model, &robot.config.start)?;
    let chain = &model.chains()[0];
    let mut arm = Vec::new();
    for &link in &chain.links {
        for c in solver
            .objective()
            .capsules()
            .iter()
            .filter(|c| c.link == link)
        {
            let (a, b) = c.world_segment(kin.link_pose(link));
            arm.push(((a + b) * 0.5, c.radius_m));
        }
    }
    Ok(Anchor {
        start: *kin.link_pose(chain.tip),
        arm,
    })
}

fn angle(a: DQuat, b: DQuat) -> f64 {
    let d = a.dot(b).abs().min(1.0);
    2.0 * d.acos()
}

/// Drives `condition` through `task` on `robot`.
pub fn run(
    robot: &Robot,
    task: &Task,
    condition: Condition,
    keep_series: bool,
) -> anyhow::Result<RunResult> {
    let model = &robot.model;
    let settings = SolverSettings {
        dt_s: DT_S,
        mode: condition.mode().unwrap_or(Mode::Cik),
        // No wall-clock cap: a run gives the same motion on any machine.
        max_time_s: None,
        ..SolverSettings::default()
    };
    let mut solver = Solver::for_robot(robot, settings).context("solver")?;
    for o in &task.obstacles {
        solver.scene_mut().add(Obstacle {
            padding_m: 0.0,
            touch_links: cik_engine::TouchLinks::NONE,
            id: o.id,
            shape: o.shape.clone(),
            pose: o.pose_at(0),
        })?;
    }
    let mut checker = Checker::new(model, solver.objective());
    checker.set(model, &robot.config.start);
    let w0 = checker.manipulability(model).max(1e-12);
    let mut mcc = (condition == Condition::Mcc).then(|| {
        Mcc::new(
            PlanningWorld::from_solver(&solver, 0.0),
            &robot.config.start,
            DT_S,
            task.seed,
        )
    });
    let mut escape = (condition == Condition::CikEscape)
        .then(|| InlineEscape::new(&solver, EscapeSettings::default(), task.seed))
        .transpose()?;
    let exact: Vec<_> = task
        .obstacles
        .iter()
        .map(|o| obstacle_shapes(&o.shape))
        .collect();
    let n = model.dof();
    let mut q = vec![0.0; n];
    let mut history: Vec<Vec<f64>> = vec![robot.config.start.clone()];
    let mut m = Measures {
        min_clearance_m: f64::INFINITY,
        min_self_clearance_m: f64::INFINITY,
        min_manipulability_ratio: f64::INFINITY,
        ..Measures::default()
    };
    let (mut pos_series, mut rot_series) = (Vec::new(), Vec::new());
    let mut goals = [EeGoal::HOLD_START];
    let mut solve_us = Vec::with_capacity(task.goals.len());
    for (k, &(p, r)) in task.goals.iter().enumerate() {
        let poses: Vec<_> = task.obstacles.iter().map(|o| o.pose_at(k)).collect();
        let t0 = Instant::now();
        if let Some(mcc) = mcc.as_mut() {
            let obstacles: Vec<_> = task
                .obstacles
                .iter()
                .zip(&poses)
                .map(|(o, pose)| (o.shape.clone(), *pose))
                .collect();
            q.copy_from_slice(mcc.step((p, r), &obstacles));
        } else {
            for (o, pose) in task.obstacles.iter().zip(&poses) {
                if !o.is_static() {
                    solver.scene_mut().set_pose(o.id, *pose)?;
                }
            }
            goals[0] = EeGoal::absolute(p, r);
            match escape.as_mut() {
                Some(e) => e.solve(&mut solver, &goals, &mut q)?,
                None => solver.solve(&goals, &mut q)?,
            };
        }
        solve_us.push(t0.elapsed().as_secs_f64() * 1e6);

        checker.set(model, &q);
        let tip = checker.tip_pose();
        let pe = (tip.translation - p).length();
        let re = angle(DQuat::from_mat3(&tip.rotation).normalize(), r);
        m.pos_err_m += pe;
        m.final_pos_err_m = pe;
        m.rot_err_rad += re;
        if keep_series {
            pos_series.push(pe);
            rot_series.push(re);
        }
        let obstacles: Vec<_> = exact.iter().cloned().zip(poses.iter().copied()).collect();
        let (clear, hit) = checker.env(&obstacles);
        m.min_clearance_m = m.min_clearance_m.min(clear);
        m.env_collisions += usize::from(hit);
        let (self_clear, self_hit) = checker.self_collision();
        m.min_self_clearance_m = m.min_self_clearance_m.min(self_clear);
        m.self_collisions += usize::from(self_hit);
        let ratio = checker.manipulability(model) / w0;
        m.min_manipulability_ratio = m.min_manipulability_ratio.min(ratio);
        m.singularities += usize::from(ratio < SINGULAR_RATIO);
        history.push(q.clone());
    }
    let count = task.goals.len().max(1) as f64;
    m.pos_err_m /= count;
    m.rot_err_rad /= count;
    let (v, a, j) = derivatives(&history, DT_S);
    m.joint_vel_rad_s = v;
    m.joint_acc_rad_s2 = a;
    m.joint_jerk_rad_s3 = j;
    m.solve_us_mean = solve_us.iter().sum::<f64>() / count;
    m.solve_us_max = solve_us.iter().copied().fold(0.0, f64::max);
    for v in [&mut m.min_clearance_m, &mut m.min_self_clearance_m] {
        if !v.is_finite() {
            *v = f64::NAN;
        }
    }
    Ok(RunResult {
        robot: robot.config.name.clone(),
        task: task.kind.name(),
        condition,
        seed: task.seed,
        instants: task.goals.len(),
        measures: m,
        mcc: mcc.map(|m| m.stats),
        escape: escape.map(|e| {
            let c = e.counts();
            EscapeStats {
                dead_ends: c.dead_ends,
                plans: c.plans,
                completed: c.completed,
                failures: c.failures,
                replans: c.replans,
            }
        }),
        pos_err_series_m: pos_series,
        rot_err_series_rad: rot_series,
    })
}

/// Clearance (m) of the starting configuration from the task's obstacles at their first
/// poses (a task that starts in collision says nothing about avoidance).
pub fn start_clearance_m(robot: &Robot, task: &Task) -> anyhow::Result<f64> {
    let solver = Solver::for_robot(robot, SolverSettings::default())?;
    let mut checker = Checker::new(&robot.model, solver.objective());
    checker.set(&robot.model, &robot.config.start);
    let obstacles: Vec<_> = task
        .obstacles
        .iter()
        .map(|o| (obstacle_shapes(&o.shape), o.pose_at(0)))
        .collect();
    Ok(checker.env(&obstacles).0)
}

/// Kinds that take part in Experiment 1.
pub const EXPERIMENT_1: [TaskKind; 3] = [
    TaskKind::AroundTable,
    TaskKind::SquareTracing,
    TaskKind::IsolatedRotations,
];

/// Conditions that take part in Experiment 2 (on [`TaskKind::TableCentre`]). RIK, with no
/// environment term, passes through the table: its final error is the goal's reach without
/// the table, the floor under every other condition's.
pub const EXPERIMENT_2: [Condition; 4] = [
    Condition::Cik,
    Condition::CikEscape,
    Condition::Rik,
    Condition::Mcc,
];

#[cfg(test)]
mod tests {
    use super::*;
    use cik_engine::glam::DVec3;

    #[test]
    fn rotation_error_is_the_angle_between() {
        let a = DQuat::IDENTITY;
        let b = DQuat::from_axis_angle(DVec3::Z, 0.5);
        assert!((angle(a, b) - 0.5).abs() < 1e-12);
        assert!(
            (angle(b, -b)).abs() < 1e-7,
            "q and -q are the same rotation"
        );
    }
}
