//! `PlanningWorld`: the solver's collision model (link capsules, checked self pairs and their
//! floors, obstacles with their padding and the links allowed to touch them; meshes and scene
//! clouds as the convex parts the solver holds) as a yes/no test of configurations and of
//! straight joint-space segments, with a clearance margin.

use glam::DVec3;
use parry3d_f64::math::Pose as PPose;

use crate::optimizer::BoxOptimizer;
use crate::robot::{Kinematics, Pose, RobotModel};
use crate::scene::{
    LinkCapsule, Obstacle, ObstacleShape, TouchLinks, capsule_obstacle,
    capsule_obstacle_lower_bound_m,
};
use crate::solver::Solver;

/// The collision model a planner checks against: the same capsules, self pairs and
/// obstacles as the solver's, each obstacle grown by its padding and by `margin_m`.
#[derive(Debug, Clone)]
pub struct PlanningWorld {
    model: RobotModel,
    kin: Kinematics,
    capsules: Vec<LinkCapsule>,
    self_pairs: Vec<(usize, usize)>,
    /// Per self pair: the distance it may not go below (m). 0 for an ordinary pair; a pair
    /// that overlapped at the solver's rebase may stay as deep as it was.
    self_floors_m: Vec<f64>,
    obstacles: Vec<PlanningObstacle>,
    margin_m: f64,
    /// Near this configuration the margin is relaxed (see [`PlanningWorld::relax_near`]).
    relax_at: Vec<f64>,
    relax_base_m: f64,
    /// Each capsule's segment in the base frame at the configuration last checked.
    segments: Vec<(DVec3, DVec3)>,
}

/// An obstacle as the planner checks it.
#[derive(Debug, Clone)]
struct PlanningObstacle {
    shape: ObstacleShape,
    pose: Pose,
    ppose: PPose,
    /// Radius of a ball about the pose's origin that holds the shape (m): for the cheap
    /// lower bound that skips the exact test of a far pair.
    bound_m: f64,
    padding_m: f64,
    /// Links with no clearance from it (pairs left out, as the solver's scene does).
    touch_links: TouchLinks,
}

/// How fast the relaxed margin grows back with the joint-space distance from where it is
/// relaxed (m per rad).
const RELAX_SLOPE_M_PER_RAD: f64 = 0.1;

impl PlanningWorld {
    /// The world of `solver`'s robot, its obstacles as they are now, and `margin_m`.
    #[must_use]
    pub fn from_solver<O: BoxOptimizer>(solver: &Solver<O>, margin_m: f64) -> Self {
        let objective = solver.objective();
        let mut world = Self {
            model: solver.model().clone(),
            kin: Kinematics::new(solver.model()),
            capsules: objective.capsules().to_vec(),
            self_pairs: objective.self_pairs().to_vec(),
            self_floors_m: objective
                .self_floors_m()
                .iter()
                .map(|f| if f.is_finite() { f.min(0.0) } else { 0.0 })
                .collect(),
            obstacles: Vec::new(),
            margin_m,
            relax_at: Vec::new(),
            relax_base_m: 0.0,
            segments: vec![(DVec3::ZERO, DVec3::ZERO); objective.capsules().len()],
        };
        world.set_obstacles(solver.scene().obstacles());
        world
    }

    /// Replaces the obstacles (a snapshot of the live scene: its copies, or references).
    pub fn set_obstacles(
        &mut self,
        obstacles: impl IntoIterator<Item = impl std::borrow::Borrow<Obstacle>>,
    ) {
        self.obstacles.clear();
        for o in obstacles {
            let o: &Obstacle = o.borrow();
            let ppose = PPose::from_parts(
                o.pose.translation,
                glam::DQuat::from_mat3(&o.pose.rotation).normalize(),
            );
            self.obstacles.push(PlanningObstacle {
                shape: o.shape.clone(),
                pose: o.pose,
                ppose,
                bound_m: o.shape.bounding_radius_m(),
                padding_m: o.padding_m,
                touch_links: o.touch_links,
            });
        }
    }

    /// The robot model.
    #[must_use]
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The clearance kept from obstacles (m).
    #[must_use]
    pub fn margin_m(&self) -> f64 {
        self.margin_m
    }

    /// Sets the clearance kept from obstacles (m; negative values read as 0).
    pub fn set_margin_m(&mut self, margin_m: f64) {
        self.margin_m = margin_m.max(0.0);
    }

    /// Relaxes the margin near `q` (an arm held against an obstacle sits inside the margin):
    /// at joint-space distance `r` (rad) from `q` the margin is
    /// `min(margin_m, base_m + 0.1 m/rad * r)`, so a path may leave `q` and keeps the whole
    /// margin from a little way off. An empty `q` ends the relaxation.
    pub fn relax_near(&mut self, q: &[f64], base_m: f64) {
        self.relax_at.clear();
        self.relax_at.extend_from_slice(q);
        self.relax_base_m = base_m.max(0.0);
    }

    /// The margin in force at `q` (m).
    #[must_use]
    pub fn margin_at_m(&self, q: &[f64]) -> f64 {
        if self.relax_at.len() != q.len() {
            return self.margin_m;
        }
        let r = q
            .iter()
            .zip(&self.relax_at)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        self.margin_m
            .min(self.relax_base_m + RELAX_SLOPE_M_PER_RAD * r)
    }

    /// Smallest clearance (m) of `q` from the obstacles (surface to padded surface), `+inf`
    /// with none.
    pub fn obstacle_clearance_m(&mut self, q: &[f64]) -> f64 {
        let _ = self.kin.update(&self.model, q);
        let mut best = f64::INFINITY;
        for c in &self.capsules {
            let (a, b) = c.world_segment(self.kin.link_pose(c.link));
            for o in &self.obstacles {
                if o.touch_links.contains(c.link) {
                    continue;
                }
                if let Some(p) =
                    capsule_obstacle(a, b, c.radius_m, &o.shape, &o.pose, &o.ppose, 10.0)
                {
                    best = best.min(p.distance_m - o.padding_m);
                }
            }
        }
        best
    }

    /// Whether `q` keeps the margin (relaxed near [`PlanningWorld::relax_near`]'s
    /// configuration) from every obstacle (beyond its padding) and every
    /// checked self pair apart (or no deeper than its floor).
    pub fn is_free(&mut self, q: &[f64]) -> bool {
        if self.kin.update(&self.model, q).is_err() {
            return false;
        }
        let margin_m = self.margin_at_m(q);
        for (c, segment) in self.capsules.iter().zip(&mut self.segments) {
            *segment = c.world_segment(self.kin.link_pose(c.link));
        }
        // Far pairs are skipped by balls about the capsules and the obstacles, then by the
        // shape's cheap lower bound; the rest get the exact test.
        for (c, &(a, b)) in self.capsules.iter().zip(&self.segments) {
            let (mid, half_m) = ((a + b) * 0.5, 0.5 * a.distance(b) + c.radius_m);
            for o in &self.obstacles {
                if o.touch_links.contains(c.link) {
                    continue;
                }
                let reach_m = o.padding_m + margin_m;
                let apart_m = half_m + o.bound_m + reach_m;
                if mid.distance_squared(o.pose.translation) > apart_m * apart_m {
                    continue;
                }
                if capsule_obstacle_lower_bound_m(a, b, c.radius_m, &o.shape, &o.pose, o.bound_m)
                    > reach_m
                {
                    continue;
                }
                if capsule_obstacle(a, b, c.radius_m, &o.shape, &o.pose, &o.ppose, reach_m)
                    .is_some()
                {
                    return false;
                }
            }
        }
        let (capsules, segments) = (&self.capsules, &self.segments);
        self.self_pairs
            .iter()
            .zip(&self.self_floors_m)
            .all(|(&(i, j), floor)| {
                let ((a0, a1), (b0, b1)) = (segments[i], segments[j]);
                let floor_m = *floor - 1e-9;
                // The balls about the two capsules bound their distance from below.
                let balls_m = ((a0 + a1) - (b0 + b1)).length() * 0.5
                    - 0.5 * (a0.distance(a1) + b0.distance(b1))
                    - capsules[i].radius_m
                    - capsules[j].radius_m;
                balls_m > floor_m
                    || capsules[i].distance_at_m(segments[i], &capsules[j], segments[j]) > floor_m
            })
    }

    /// Whether the straight segment `a -> b` in joint space is free, checked at every
    /// `step_rad` (largest joint change between two checks) and at `b`.
    pub fn segment_free(&mut self, a: &[f64], b: &[f64], step_rad: f64) -> bool {
        let largest = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let steps = (largest / step_rad.max(1e-6)).ceil().max(1.0) as usize;
        let mut q = a.to_vec();
        (1..=steps).all(|s| {
            let f = s as f64 / steps as f64;
            for ((v, x), y) in q.iter_mut().zip(a).zip(b) {
                *v = x + (y - x) * f;
            }
            self.is_free(&q)
        })
    }
}
