//! `Planner`: a way out of a dead end. Collision-free IK of the goal, then RRT-Connect from
//! the current configuration to it, shortcut and smoothed; allocates freely (it runs off the
//! solver thread).

use std::time::{Duration, Instant};

use glam::{DMat3, DVec3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::ik::local_ik;
use super::rrt_connect::dist;
use super::shortcut_and_smooth;
use super::{EscapeSettings, PlanningWorld, RrtSettings, collision_free_ik, rrt_connect};

/// Why no way out was found. A status of the planner, `Copy`, no text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum EscapePlanError {
    /// The start or the goal list does not match the robot (dofs, chains, finiteness).
    #[error("the start or the goals do not match the robot")]
    BadRequest,
    /// The arm already overlaps an obstacle or itself: no free path can leave from there.
    #[error("the start configuration is in collision")]
    StartInCollision,
    /// No configuration reaching the goal is free of collision (within the IK's attempts).
    #[error("no collision-free configuration reaches the goal")]
    NoGoalConfiguration,
    /// RRT-Connect ran out of nodes or time.
    #[error("no collision-free path found within the planner's bounds")]
    NoPath,
    /// The path found has more waypoints than a follower takes.
    #[error("the path has more waypoints than a follower takes")]
    TooManyWaypoints,
}

/// A joint path: waypoints of `dof` values each, stored flat, the first the start.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPath {
    dof: usize,
    points: Vec<f64>,
    /// The margin (m) the planner kept at the start, where it was relaxed.
    start_margin_m: f64,
}

impl JointPath {
    /// A path of the given waypoints (each of `dof` values).
    #[must_use]
    pub fn new(dof: usize, waypoints: &[Vec<f64>]) -> Self {
        Self {
            dof,
            points: waypoints.iter().flatten().copied().collect(),
            start_margin_m: 0.0,
        }
    }

    /// Joints per waypoint.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of waypoints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len().checked_div(self.dof).unwrap_or(0)
    }

    /// Whether the path has no waypoint.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Waypoint `i`.
    ///
    /// # Panics
    /// If `i >= len()`.
    #[must_use]
    pub fn waypoint(&self, i: usize) -> &[f64] {
        &self.points[i * self.dof..(i + 1) * self.dof]
    }

    /// Joint-space length (rad, Euclidean) of the path from waypoint `from` to its end.
    #[must_use]
    pub fn length_rad(&self, from: usize) -> f64 {
        (from..self.len().saturating_sub(1))
            .map(|i| dist(self.waypoint(i), self.waypoint(i + 1)))
            .sum()
    }

    /// Every waypoint's values, one after the other.
    #[must_use]
    pub fn as_flat(&self) -> &[f64] {
        &self.points
    }
}

/// What [`Planner::check`] found of a followed path.
#[derive(Debug, Clone, PartialEq)]
pub enum PathCheck {
    /// The rest of the path is free: follow on.
    Clear,
    /// An obstacle moved onto the rest of the path: plan again.
    Blocked,
    /// The goal is reachable the direct way, shorter than the path's rest: follow this
    /// path (from the arm's configuration) instead.
    Shortcut(JointPath),
}

/// Plans ways out against a [`PlanningWorld`]; seeded, bounded by the settings.
#[derive(Debug, Clone)]
pub struct Planner {
    world: PlanningWorld,
    settings: EscapeSettings,
    rng: ChaCha8Rng,
    /// The last path returned and the goals it was planned for, to be repaired when only the
    /// goal moved.
    last: Option<(JointPath, Vec<(DVec3, DMat3)>)>,
}

/// A start farther than this (rad) from every waypoint of the last path is not on it: the
/// path is planned anew rather than repaired.
const ON_PATH_RAD: f64 = 0.3;

/// A followed path is left for the direct way to the goal when that is shorter than this
/// share of the path's rest (joint-space lengths): a shortcut a little shorter is not worth
/// a change of course.
const SHORTCUT_FRACTION: f64 = 0.8;

impl Planner {
    /// A planner over `world` (whose margin is replaced by `settings.margin_m`), its random
    /// source seeded with `seed`.
    #[must_use]
    pub fn new(mut world: PlanningWorld, settings: EscapeSettings, seed: u64) -> Self {
        world.set_margin_m(settings.margin_m);
        Self {
            world,
            settings,
            rng: ChaCha8Rng::seed_from_u64(seed),
            last: None,
        }
    }

    /// The world planned in (to replace its obstacles with a snapshot of the live scene).
    pub fn world_mut(&mut self) -> &mut PlanningWorld {
        &mut self.world
    }

    fn rrt_settings(&self, deadline: Instant) -> RrtSettings {
        RrtSettings {
            step_rad: self.settings.rrt_step_rad,
            edge_step_rad: self.settings.edge_step_rad,
            max_nodes: self.settings.max_nodes,
            max_time: deadline.saturating_duration_since(Instant::now()),
            shortcuts: 100,
        }
    }

    /// A collision-free path from `start` to a configuration whose tips are at `goals`
    /// (base frame, one per chain).
    ///
    /// An arm held against an obstacle may sit inside the margin: the margin is then relaxed
    /// near the start (to half the start's clearance there, growing back with the distance
    /// from it, see [`PlanningWorld::relax_near`]), so that the path can leave it.
    ///
    /// # Errors
    /// [`EscapePlanError`] saying which step found nothing.
    pub fn plan(
        &mut self,
        start: &[f64],
        goals: &[(DVec3, DMat3)],
    ) -> Result<JointPath, EscapePlanError> {
        let started = Instant::now();
        let deadline = started + Duration::from_secs_f64(self.settings.max_plan_time_s);
        let model = self.world.model();
        if start.len() != model.dof()
            || goals.len() != model.chains().len()
            || start.iter().any(|v| !v.is_finite())
            || goals.iter().any(|(p, r)| !(p.is_finite() && r.is_finite()))
        {
            return Err(EscapePlanError::BadRequest);
        }
        let base = self.relax_at_start(start);
        let result = match self.repair(start, goals) {
            Some(path) => Ok(path),
            None => self.plan_with_margin(start, goals, deadline),
        };
        self.world.relax_near(&[], 0.0);
        let path = result.map(|mut p| {
            p.start_margin_m = base;
            p
        });
        self.last = path.as_ref().ok().map(|p| (p.clone(), goals.to_vec()));
        path
    }

    /// Relaxes the world's margin near `start` to half its clearance there (at most the
    /// margin; see [`PlanningWorld::relax_near`]), so that a way can leave an arm held inside
    /// the margin; returns the relaxed margin (m). End with `relax_near(&[], 0.0)`.
    fn relax_at_start(&mut self, start: &[f64]) -> f64 {
        let clearance = self.world.obstacle_clearance_m(start);
        let base = self.settings.margin_m.min(0.5 * clearance).max(0.0);
        self.world.relax_near(start, base);
        base
    }

    /// The last path, repaired for goals that moved while it was followed: from `start` on
    /// to the rest of it (from the waypoint nearest `start` on), then on to a configuration
    /// for the new goals found from the old end. `None` unless only the goals changed
    /// (`start` on the old path, the goals not the old ones) and every new segment is free.
    /// A repaired path keeps the arm's way: a path planned anew from the middle of the old
    /// one would set off on a way of its own.
    fn repair(&mut self, start: &[f64], goals: &[(DVec3, DMat3)]) -> Option<JointPath> {
        let (old, old_goals) = self.last.as_ref()?;
        if old_goals.as_slice() == goals || old.len() < 2 {
            return None;
        }
        let (near, d) = (0..old.len())
            .map(|i| (i, dist(old.waypoint(i), start)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d > ON_PATH_RAD {
            return None;
        }
        let end = old.waypoint(old.len() - 1).to_vec();
        let mut rest: Vec<Vec<f64>> = vec![start.to_vec()];
        rest.extend(((near + 1).min(old.len() - 1)..old.len()).map(|i| old.waypoint(i).to_vec()));
        let settings = EscapeSettings {
            ik_attempts: 1,
            ..self.settings
        };
        let q_goal = collision_free_ik(&mut self.world, &end, goals, &settings, &mut self.rng)?;
        rest.push(q_goal);
        let step = self.settings.edge_step_rad;
        let free = rest
            .windows(2)
            .all(|w| self.world.segment_free(&w[0], &w[1], step));
        (free && rest.len() <= self.settings.max_waypoints)
            .then(|| JointPath::new(start.len(), &rest))
    }

    fn plan_with_margin(
        &mut self,
        start: &[f64],
        goals: &[(DVec3, DMat3)],
        deadline: Instant,
    ) -> Result<JointPath, EscapePlanError> {
        if !self.world.is_free(start) {
            return Err(EscapePlanError::StartInCollision);
        }
        let settings = self.settings;
        // RRT-Connect either joins its trees quickly or wanders for long (a goal
        // configuration in a pocket); so each try gets a slice of the time, and the next try
        // a new goal configuration.
        let slice = Duration::from_secs_f64(settings.max_plan_time_s / 8.0);
        let mut found_goal = false;
        let path = loop {
            let Some(q_goal) =
                collision_free_ik(&mut self.world, start, goals, &settings, &mut self.rng)
            else {
                if Instant::now() >= deadline || !found_goal {
                    return Err(EscapePlanError::NoGoalConfiguration);
                }
                continue;
            };
            found_goal = true;
            let mut rrt = self.rrt_settings(deadline);
            rrt.max_time = rrt.max_time.min(slice);
            if let Some(path) = rrt_connect(&mut self.world, start, &q_goal, &rrt, &mut self.rng) {
                break path;
            }
            if Instant::now() >= deadline {
                return Err(EscapePlanError::NoPath);
            }
        };
        let rrt = self.rrt_settings(deadline);
        let path = shortcut_and_smooth(&mut self.world, path, &rrt, &mut self.rng);
        if path.len() > self.settings.max_waypoints {
            return Err(EscapePlanError::TooManyWaypoints);
        }
        Ok(JointPath::new(start.len(), &path))
    }

    /// A followed `path`, checked against the world as it is now with the arm at `start`
    /// (near waypoint `next`): [`PathCheck::Shortcut`] if the direct way to the `goals` is
    /// open and shorter, else whether the rest of the path is still free.
    ///
    /// The direct way is the configuration one pose descent from `start` reaches (within both
    /// IK tolerances, no restart) joined to `start` by a free straight segment, the margin
    /// relaxed near `start` as a plan relaxes it. It is taken when its length is below
    /// `SHORTCUT_FRACTION` of the path's rest: the obstacle that made the dead end moved off
    /// (or was removed), and the path, planned around it, may lead the long way round, to
    /// another branch of the arm's IK.
    pub fn check(
        &mut self,
        path: &JointPath,
        next: usize,
        start: &[f64],
        goals: &[(DVec3, DMat3)],
    ) -> PathCheck {
        if let Some(direct) = self.direct_way(path, next, start, goals) {
            return PathCheck::Shortcut(direct);
        }
        if self.path_still_free(path, next) {
            PathCheck::Clear
        } else {
            PathCheck::Blocked
        }
    }

    fn direct_way(
        &mut self,
        path: &JointPath,
        next: usize,
        start: &[f64],
        goals: &[(DVec3, DMat3)],
    ) -> Option<JointPath> {
        if path.len() < 2 || start.len() != path.dof() {
            return None;
        }
        let next = next.clamp(1, path.len() - 1);
        let rest = dist(start, path.waypoint(next)) + path.length_rad(next);
        self.direct_to(start, start, goals, SHORTCUT_FRACTION * rest)
    }

    /// The goals' configuration on the arm's branch, for an arm arrived at a path's end
    /// whose goal moved on a little: one pose descent from the end of the last path returned
    /// (the configuration the arm is drawn to; from `start` without one), so that the new
    /// configuration is the least change of it, and a free segment from `start` to it. A
    /// path of two waypoints, or `None` if the descent does not reach the goals free of
    /// collision or the segment is not free.
    pub fn retarget(&mut self, start: &[f64], goals: &[(DVec3, DMat3)]) -> Option<JointPath> {
        let seed = match &self.last {
            Some((path, _)) if !path.is_empty() && path.dof() == start.len() => {
                path.waypoint(path.len() - 1).to_vec()
            }
            _ => start.to_vec(),
        };
        self.direct_to(start, &seed, goals, f64::INFINITY)
    }

    /// The direct way from `start` to the goals' configuration one descent from `seed`
    /// reaches, if shorter than `shorter_than_rad`.
    fn direct_to(
        &mut self,
        start: &[f64],
        seed: &[f64],
        goals: &[(DVec3, DMat3)],
        shorter_than_rad: f64,
    ) -> Option<JointPath> {
        let model = self.world.model();
        if start.len() != model.dof()
            || seed.len() != model.dof()
            || goals.len() != model.chains().len()
            || start.iter().chain(seed).any(|v| !v.is_finite())
            || goals.iter().any(|(p, r)| !(p.is_finite() && r.is_finite()))
        {
            return None;
        }
        let base = self.relax_at_start(start);
        let direct = local_ik(&mut self.world, seed, goals, &self.settings)
            .filter(|q| dist(start, q) < shorter_than_rad)
            .filter(|q| {
                self.world
                    .segment_free(start, q, self.settings.edge_step_rad)
            });
        self.world.relax_near(&[], 0.0);
        let mut way = JointPath::new(start.len(), &[start.to_vec(), direct?]);
        way.start_margin_m = base;
        self.last = Some((way.clone(), goals.to_vec()));
        Some(way)
    }

    /// Whether the rest of `path` is still free in the world as it is now: every segment
    /// from waypoint `next - 1` on, with the margin relaxed near the path's start as when it
    /// was planned. The arm's way back onto the path is the per-instant solver's, not checked.
    pub fn path_still_free(&mut self, path: &JointPath, next: usize) -> bool {
        if path.len() < 2 {
            return true;
        }
        let step = self.settings.edge_step_rad;
        let from = next.clamp(1, path.len() - 1) - 1;
        self.world.relax_near(path.waypoint(0), path.start_margin_m);
        let free = (from..path.len() - 1).all(|i| {
            self.world
                .segment_free(path.waypoint(i), path.waypoint(i + 1), step)
        });
        self.world.relax_near(&[], 0.0);
        free
    }
}
