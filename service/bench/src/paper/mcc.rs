//! The MCC baseline: a MoveIt-style Cartesian controller. For a new goal it solves IK
//! (damped least squares with random restarts, like TRAC-IK's KDL half), plans a
//! collision-free joint path to that solution with RRT-Connect, and follows the path at the
//! joint velocity limits; it replans when the path ends with the goal moved, or when the next
//! step would hit an obstacle that moved. Planning takes no simulated time (the clock pauses).
//! The collision model and the RRT-Connect (with its shortcutting and smoothing) are the
//! engine's escape planner's, with no clearance margin.

use std::time::Duration;

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{
    Kinematics, Obstacle, ObstacleShape, PlanningWorld, Pose, RobotModel, RrtSettings, TouchLinks,
    rrt_connect, shortcut_and_smooth,
};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Counters of one run.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct MccStats {
    pub plans: usize,
    pub ik_failures: usize,
    pub plan_failures: usize,
    pub replans_for_obstacles: usize,
}

/// The MCC controller.
pub struct Mcc {
    model: RobotModel,
    kin: Kinematics,
    world: PlanningWorld,
    tip: usize,
    q: Vec<f64>,
    path: Vec<Vec<f64>>,
    next: usize,
    planned_for: Option<(DVec3, DQuat)>,
    rng: ChaCha8Rng,
    dt_s: f64,
    pub stats: MccStats,
}

impl std::fmt::Debug for Mcc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Mcc({:?})", self.stats)
    }
}

/// Position tolerance of the IK (m) and orientation tolerance (rad).
const IK_POS_M: f64 = 1e-3;
const IK_ROT_RAD: f64 = 1e-2;

impl Mcc {
    /// The controller over `world` (the solver's collision model; its margin is set to 0),
    /// starting at `start`.
    pub fn new(mut world: PlanningWorld, start: &[f64], dt_s: f64, seed: u64) -> Self {
        world.set_margin_m(0.0);
        let model = world.model().clone();
        let kin = Kinematics::new(&model);
        let tip = model.chains()[0].tip;
        Self {
            model,
            kin,
            world,
            tip,
            q: start.to_vec(),
            path: Vec::new(),
            next: 0,
            planned_for: None,
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x004D_4343),
            dt_s,
            stats: MccStats::default(),
        }
    }

    /// One instant: obstacles where they are now, the goal of now; returns the configuration.
    pub fn step(&mut self, goal: (DVec3, DQuat), obstacles: &[(ObstacleShape, Pose)]) -> &[f64] {
        let obstacles: Vec<Obstacle> = obstacles
            .iter()
            .enumerate()
            .map(|(i, (shape, pose))| Obstacle {
                id: i as u32,
                shape: shape.clone(),
                pose: *pose,
                padding_m: 0.0,
                touch_links: TouchLinks::NONE,
            })
            .collect();
        self.world.set_obstacles(&obstacles);
        let done = self.next >= self.path.len();
        let moved = self.planned_for.is_none_or(|(p, r)| {
            (p - goal.0).length() > IK_POS_M || r.angle_between(goal.1) > IK_ROT_RAD
        });
        if done && moved {
            self.plan(goal);
        }
        if !self.advance() && self.next < self.path.len() {
            // An obstacle moved into the path: replan from here, then take the step.
            self.stats.replans_for_obstacles += 1;
            self.plan(goal);
            self.advance();
        }
        &self.q
    }

    /// Takes the next velocity-limited step along the path if it is free; `false` if it is
    /// blocked (nothing to do counts as done).
    fn advance(&mut self) -> bool {
        let Some(target) = self.path.get(self.next).cloned() else {
            return true;
        };
        let (q, reached) = self.toward(&target);
        if !self.world.is_free(&q) {
            return false;
        }
        self.q = q;
        if reached {
            self.next += 1;
        }
        true
    }

    /// One velocity-limited step toward `target` (all joints arrive together).
    fn toward(&self, target: &[f64]) -> (Vec<f64>, bool) {
        let mut scale: f64 = 1.0;
        for (i, j) in self.model.joints().iter().enumerate() {
            let d = (target[i] - self.q[i]).abs();
            let max = j.velocity_limit.min(1e3) * self.dt_s;
            if d > max {
                scale = scale.min(max / d);
            }
        }
        let q = self
            .q
            .iter()
            .zip(target)
            .map(|(a, b)| a + (b - a) * scale)
            .collect();
        (q, scale >= 1.0)
    }

    fn plan(&mut self, goal: (DVec3, DQuat)) {
        self.stats.plans += 1;
        self.planned_for = Some(goal);
        self.path.clear();
        self.next = 0;
        let Some(q_goal) = self.ik(goal) else {
            self.stats.ik_failures += 1;
            return;
        };
        match self.rrt_connect(&q_goal) {
            Some(path) => {
                self.path = path;
                self.next = 1.min(self.path.len());
            }
            None => self.stats.plan_failures += 1,
        }
    }

    fn pose_error(&mut self, q: &[f64], goal: (DVec3, DQuat)) -> ([f64; 6], f64, f64) {
        let _ = self.kin.update(&self.model, q);
        let pose = *self.kin.link_pose(self.tip);
        let dp = goal.0 - pose.translation;
        let r = DQuat::from_mat3(&pose.rotation).normalize();
        let mut dr = goal.1 * r.conjugate();
        if dr.w < 0.0 {
            dr = -dr;
        }
        let (axis, angle) = dr.to_axis_angle();
        let w = axis * angle;
        ([dp.x, dp.y, dp.z, w.x, w.y, w.z], dp.length(), angle.abs())
    }

    /// Damped least squares from the current configuration, then from random ones; the first
    /// collision-free solution within tolerance.
    fn ik(&mut self, goal: (DVec3, DQuat)) -> Option<Vec<f64>> {
        let n = self.model.dof();
        let mut jac = vec![[0.0; 6]; n];
        for attempt in 0..40 {
            let mut q: Vec<f64> = if attempt == 0 {
                self.q.clone()
            } else {
                self.model
                    .joints()
                    .iter()
                    .map(|j| {
                        let (lo, hi) = (
                            j.lower.max(-std::f64::consts::PI),
                            j.upper.min(std::f64::consts::PI),
                        );
                        self.rng.random_range(lo..=hi)
                    })
                    .collect()
            };
            let mut lambda = 0.05;
            let (mut e, mut ep, mut er) = self.pose_error(&q, goal);
            for _ in 0..150 {
                if ep < IK_POS_M && er < IK_ROT_RAD {
                    break;
                }
                let tip = self.kin.link_pose(self.tip).translation;
                self.kin.jacobian(&self.model, self.tip, tip, &mut jac);
                let j = DMatrix::from_fn(6, n, |r, c| jac[c][r]);
                let ev = DVector::from_row_slice(&e);
                let a = &j * j.transpose() + DMatrix::identity(6, 6) * (lambda * lambda);
                let Some(y) = a.lu().solve(&ev) else { break };
                let dq = j.transpose() * y;
                let trial: Vec<f64> = q
                    .iter()
                    .zip(self.model.joints())
                    .zip(dq.iter())
                    .map(|((v, jt), d)| (v + d).clamp(jt.lower, jt.upper))
                    .collect();
                let (e2, ep2, er2) = self.pose_error(&trial, goal);
                if ep2 + 0.2 * er2 < ep + 0.2 * er {
                    q = trial;
                    (e, ep, er) = (e2, ep2, er2);
                    lambda = (lambda * 0.5).max(1e-4);
                } else {
                    lambda *= 4.0;
                    if lambda > 10.0 {
                        break;
                    }
                }
            }
            if ep < IK_POS_M && er < IK_ROT_RAD && self.world.is_free(&q) {
                return Some(q);
            }
        }
        None
    }

    /// RRT-Connect from the current configuration to `goal` (the engine's: samples inside the
    /// joint limits, bounded by its node count only so that a run is the same on any machine),
    /// then its shortcutting and smoothing.
    fn rrt_connect(&mut self, goal: &[f64]) -> Option<Vec<Vec<f64>>> {
        let settings = RrtSettings {
            max_time: Duration::from_secs(3600),
            shortcuts: 60,
            ..RrtSettings::default()
        };
        let start = self.q.clone();
        let path = rrt_connect(&mut self.world, &start, goal, &settings, &mut self.rng)?;
        Some(shortcut_and_smooth(
            &mut self.world,
            path,
            &settings,
            &mut self.rng,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cik_engine::glam::DMat3;
    use cik_engine::{Robot, Solver, SolverSettings};

    use crate::paper::check::{Checker, obstacle_shapes};

    fn ur5() -> Robot {
        Robot::from_dir(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5"))
            .unwrap()
    }

    fn mcc(robot: &Robot) -> Mcc {
        let solver = Solver::for_robot(robot, SolverSettings::default()).unwrap();
        Mcc::new(
            PlanningWorld::from_solver(&solver, 0.0),
            &robot.config.start,
            0.01,
            1,
        )
    }

    #[test]
    fn reaches_a_goal_and_plans_around_a_sphere_in_the_way() {
        let robot = ur5();
        let mut m = mcc(&robot);
        let mut kin = Kinematics::new(&robot.model);
        let _ = kin.update(&robot.model, &robot.config.start);
        let tip = robot.model.chains()[0].tip;
        let start = *kin.link_pose(tip);
        let goal = (
            start.translation + DVec3::new(0.0, 0.25, -0.1),
            DQuat::from_mat3(&start.rotation),
        );
        // A sphere halfway along the straight line.
        let sphere = (
            ObstacleShape::Sphere { radius_m: 0.05 },
            Pose::new(
                DMat3::IDENTITY,
                start.translation + DVec3::new(0.0, 0.125, -0.05),
            ),
        );
        let obstacles = [sphere];
        // Checked against the URDF's own geometry, not the capsules MCC plans with.
        let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
        let mut checker = Checker::new(&robot.model, solver.objective());
        let exact = [(obstacle_shapes(&obstacles[0].0), obstacles[0].1)];
        let mut q = Vec::new();
        for _ in 0..800 {
            q = m.step(goal, &obstacles).to_vec();
            checker.set(&robot.model, &q);
            assert!(!checker.env(&exact).1, "MCC collided");
        }
        let _ = kin.update(&robot.model, &q);
        let err = (kin.link_pose(tip).translation - goal.0).length();
        assert!(
            err < 2e-3,
            "MCC ended {err} m from its goal ({:?})",
            m.stats
        );
        assert!(m.stats.plans >= 1);
    }
}
