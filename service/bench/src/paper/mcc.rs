//! The MCC baseline: a MoveIt-style Cartesian controller. For a new goal it solves IK
//! (damped least squares with random restarts, like TRAC-IK's KDL half), plans a
//! collision-free joint path to that solution with RRT-Connect, and follows the path at the
//! joint velocity limits; it replans when the path ends with the goal moved, or when the next
//! step would hit an obstacle that moved. Planning takes no simulated time (the clock pauses).

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{Kinematics, LinkCapsule, ObstacleShape, Pose, RobotModel, capsule_obstacle};
use nalgebra::{DMatrix, DVector};
use parry3d_f64::math::Pose as PPose;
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

/// Collision model for planning: the solver's link capsules (conservative: they contain the
/// URDF cylinders) against the obstacles, and the checked self pairs.
struct World {
    capsules: Vec<LinkCapsule>,
    self_pairs: Vec<(usize, usize)>,
    obstacles: Vec<(ObstacleShape, Pose, PPose)>,
}

impl World {
    fn free(&self, model: &RobotModel, kin: &mut Kinematics, q: &[f64]) -> bool {
        let _ = kin.update(model, q);
        for c in &self.capsules {
            let (a, b) = c.world_segment(kin.link_pose(c.link));
            for (shape, pose, ppose) in &self.obstacles {
                if capsule_obstacle(a, b, c.radius_m, shape, pose, ppose, 0.0).is_some() {
                    return false;
                }
            }
        }
        self.self_pairs
            .iter()
            .all(|&(i, j)| self.capsules[i].distance_to_m(&self.capsules[j], kin) > 0.0)
    }

    /// Whether the straight joint-space segment `a -> b` is free, checked every `step_rad`.
    fn edge_free(&self, model: &RobotModel, kin: &mut Kinematics, a: &[f64], b: &[f64]) -> bool {
        let len = dist(a, b);
        let steps = (len / 0.02).ceil().max(1.0) as usize;
        let mut q = a.to_vec();
        (1..=steps).all(|s| {
            let f = s as f64 / steps as f64;
            for i in 0..q.len() {
                q[i] = a[i] + (b[i] - a[i]) * f;
            }
            self.free(model, kin, &q)
        })
    }
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The MCC controller.
pub struct Mcc {
    model: RobotModel,
    kin: Kinematics,
    world: World,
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
    pub fn new(
        model: RobotModel,
        capsules: Vec<LinkCapsule>,
        self_pairs: Vec<(usize, usize)>,
        start: &[f64],
        dt_s: f64,
        seed: u64,
    ) -> Self {
        let kin = Kinematics::new(&model);
        let tip = model.chains()[0].tip;
        Self {
            model,
            kin,
            world: World {
                capsules,
                self_pairs,
                obstacles: Vec::new(),
            },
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
        self.world.obstacles = obstacles
            .iter()
            .map(|(s, p)| {
                (
                    s.clone(),
                    *p,
                    PPose::from_parts(p.translation, DQuat::from_mat3(&p.rotation).normalize()),
                )
            })
            .collect();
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
        if !self.world.free(&self.model, &mut self.kin, &q) {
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
            if ep < IK_POS_M && er < IK_ROT_RAD && self.world.free(&self.model, &mut self.kin, &q) {
                return Some(q);
            }
        }
        None
    }

    fn sample(&mut self) -> Vec<f64> {
        self.model
            .joints()
            .iter()
            .map(|j| {
                let (lo, hi) = (
                    j.lower.max(-2.0 * std::f64::consts::PI),
                    j.upper.min(2.0 * std::f64::consts::PI),
                );
                self.rng.random_range(lo..=hi)
            })
            .collect()
    }

    /// RRT-Connect from the current configuration to `goal`, then shortcut smoothing.
    fn rrt_connect(&mut self, goal: &[f64]) -> Option<Vec<Vec<f64>>> {
        let start = self.q.clone();
        if !self.world.free(&self.model, &mut self.kin, &start) {
            // Already touching (an obstacle moved onto the arm): plan from here anyway.
        }
        if self
            .world
            .edge_free(&self.model, &mut self.kin, &start, goal)
        {
            return Some(vec![start, goal.to_vec()]);
        }
        const STEP: f64 = 0.15;
        let mut a: Vec<(Vec<f64>, usize)> = vec![(start, 0)];
        let mut b: Vec<(Vec<f64>, usize)> = vec![(goal.to_vec(), 0)];
        let mut a_is_start = true;
        for _ in 0..4000 {
            let sample = self.sample();
            if let Some(new_a) = self.extend(&mut a, &sample, STEP) {
                let target = a[new_a].0.clone();
                // Connect: grow b toward the new node until blocked or joined.
                loop {
                    match self.extend(&mut b, &target, STEP) {
                        Some(nb) if dist(&b[nb].0, &target) < 1e-9 => {
                            let (sa, sb) = if a_is_start { (&a, &b) } else { (&b, &a) };
                            let (ia, ib) = if a_is_start { (new_a, nb) } else { (nb, new_a) };
                            let mut path = trace(sa, ia);
                            path.reverse();
                            let mut tail = trace(sb, ib);
                            tail.remove(0);
                            path.extend(tail);
                            return Some(self.shortcut(path));
                        }
                        Some(_) => {}
                        None => break,
                    }
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        None
    }

    /// Adds a node one step from the nearest node toward `to`; its index, or `None` if blocked.
    fn extend(
        &mut self,
        tree: &mut Vec<(Vec<f64>, usize)>,
        to: &[f64],
        step: f64,
    ) -> Option<usize> {
        let (near, d) = tree
            .iter()
            .enumerate()
            .map(|(i, (q, _))| (i, dist(q, to)))
            .min_by(|x, y| x.1.total_cmp(&y.1))?;
        let from = tree[near].0.clone();
        let new: Vec<f64> = if d <= step {
            to.to_vec()
        } else {
            from.iter()
                .zip(to)
                .map(|(a, b)| a + (b - a) * step / d)
                .collect()
        };
        if self
            .world
            .edge_free(&self.model, &mut self.kin, &from, &new)
        {
            tree.push((new, near));
            Some(tree.len() - 1)
        } else {
            None
        }
    }

    fn shortcut(&mut self, mut path: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
        for _ in 0..60 {
            if path.len() < 3 {
                break;
            }
            let i = self.rng.random_range(0..path.len() - 2);
            let j = self.rng.random_range(i + 2..path.len());
            if self
                .world
                .edge_free(&self.model, &mut self.kin, &path[i], &path[j])
            {
                path.drain(i + 1..j);
            }
        }
        path
    }
}

/// Path from the root of `tree` to node `i`, node first.
fn trace(tree: &[(Vec<f64>, usize)], mut i: usize) -> Vec<Vec<f64>> {
    let mut out = vec![tree[i].0.clone()];
    while i != 0 {
        i = tree[i].1;
        out.push(tree[i].0.clone());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use cik_engine::glam::DMat3;
    use cik_engine::{Robot, Solver, SolverSettings};

    fn ur5() -> Robot {
        Robot::from_dir(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5"))
            .unwrap()
    }

    fn mcc(robot: &Robot) -> Mcc {
        let solver = Solver::for_robot(robot, SolverSettings::default()).unwrap();
        Mcc::new(
            robot.model.clone(),
            solver.objective().capsules().to_vec(),
            solver.objective().self_pairs().to_vec(),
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
        let mut q = Vec::new();
        for _ in 0..800 {
            q = m.step(goal, &obstacles).to_vec();
            assert!(m.world.free(&robot.model, &mut kin, &q), "MCC collided");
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
