//! The collision scene: obstacles in a bounding-volume tree, the broad phase that drops far
//! ones, the narrow phase, and the active set that the environment term sees.

use std::collections::HashMap;

use glam::DVec3;
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::partitioning::Bvh;

use super::capsule::LinkCapsule;
use super::hull::MAX_COORDINATE_M;
use super::id_hash::BuildIdHasher;
use super::narrow::{Proximity, capsule_obstacle, capsule_obstacle_lower_bound_m};
use super::obstacle::{Obstacle, ObstacleId, ObstacleShape, TouchLinks};
use crate::robot::{Kinematics, LinkId, Pose};

/// Broad phase and active-set settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneSettings {
    /// Obstacles farther than this from every link are dropped (m). The paper's U.
    pub margin_m: f64,
    /// Obstacles kept, those of highest cost: the paper's N. The cut to the next ones is
    /// faded (see [`EnvPair::share`]): up to twice as many keep a part.
    pub max_active: usize,
    /// Most obstacles the scene holds (storage is sized for it at creation).
    pub capacity: usize,
}

impl Default for SceneSettings {
    fn default() -> Self {
        Self {
            margin_m: 1.0,
            max_active: 3,
            capacity: 256,
        }
    }
}

/// Why an obstacle could not be added or replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ObstacleAddError {
    /// An obstacle with this id exists (use replace).
    #[error("obstacle {0} already exists")]
    DuplicateId(ObstacleId),
    /// The scene is full.
    #[error("the scene holds its capacity of {0} obstacles")]
    Capacity(usize),
    /// A size or pose value is not finite or not positive.
    #[error("obstacle {0} has an invalid shape or pose")]
    Invalid(ObstacleId),
}

/// Why an obstacle could not be moved or removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ObstacleUpdateError {
    /// No obstacle has this id.
    #[error("no obstacle with id {0}")]
    UnknownId(ObstacleId),
    /// The pose is not finite, or farther than 1e6 m.
    #[error("pose of obstacle {0} is not finite or beyond 1e6 m")]
    NotFinite(ObstacleId),
}

/// One (link capsule, obstacle) pair of the active set, as the environment term models it
/// during a solve: the witness point fixed on the link, the plane through the obstacle's
/// witness point fixed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvPair {
    /// Link carrying the capsule.
    pub link: LinkId,
    /// Witness point on the capsule core, link frame.
    pub local_point: DVec3,
    /// Witness point on the obstacle core, base frame.
    pub obstacle_point: DVec3,
    /// Unit normal from obstacle to link, base frame.
    pub normal: DVec3,
    /// Radii to subtract (m).
    pub radius_sum_m: f64,
    /// Distance when the pair was computed (m).
    pub distance_m: f64,
    /// The share of its obstacle in the active set, in (0, 1]: 1 for the costliest, fading
    /// to 0 across the cut between the `max_active`-th and the next (see
    /// [`CollisionScene::update`]); the environment term weighs the pair's cost by it.
    pub share: f64,
}

/// Half-width of the fade across the active set's cut, relative to the cost at the cut: an
/// obstacle whose cost is within this share of it is kept at a part weight (`cik-bench
/// solve`, mean jerk in rad/s^3 against a hard cut: 0.5 gave Sawyer's spheres4 379 against
/// 1883, 0.25 686, 0.1 1418; UR5's tabletop 46 against 220, spheres4 547 against 1018).
const CUT_BAND: f64 = 0.5;

/// The share of an obstacle of cost `cost` in an active set cut at `cut` (see
/// [`CollisionScene::update`]); 1 with no cut (`cut` 0: no more than `max_active` near).
fn share_at(cost: f64, cut: f64) -> f64 {
    let h = CUT_BAND * cut;
    if h <= 0.0 {
        return 1.0;
    }
    let x = ((cost - cut) / h * 0.5 + 0.5).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A candidate obstacle's bounds from the cheap lower bounds of its pairs' distances.
#[derive(Debug, Clone, Copy)]
struct Bound {
    /// Most its cost can be (the pair costs at the lower bounds).
    cost_ub: f64,
    /// Least its padded distance can be (m).
    distance_lb_m: f64,
    slot: usize,
}

/// What an obstacle is, apart from where: read by the narrow phase for the broad phase's few
/// hits only, never by a move.
#[derive(Debug, Clone)]
struct Entry {
    id: ObstacleId,
    shape: ObstacleShape,
    padding_m: f64,
    touch_links: TouchLinks,
    /// Radius of a ball around the obstacle's origin holding its shape (m).
    shape_bound_m: f64,
}

/// Where an obstacle is: all that a move reads and writes (two cache lines), kept in an
/// array apart from the shapes so that moving every obstacle of a large scene streams through
/// little memory and leaves the solver's data in the caches.
#[derive(Debug, Clone, Copy)]
#[repr(align(64))]
struct Placement {
    pose: Pose,
    /// Centre of the obstacle's leaf box in the tree, which is its box enlarged by
    /// [`LEAF_SLACK_M`]: a move within that slack of it leaves the tree alone.
    leaf_centre: DVec3,
    /// Radius of a ball around the obstacle's origin holding its padded shape (m).
    bound_m: f64,
}

impl Placement {
    /// The obstacle's box: its bounding ball's.
    fn aabb(&self) -> Aabb {
        let c = self.pose.translation;
        let r = DVec3::splat(self.bound_m);
        Aabb::new(c - r, c + r)
    }

    /// The box of its leaf in the tree.
    fn leaf_aabb(&self) -> Aabb {
        let r = DVec3::splat(self.bound_m + LEAF_SLACK_M);
        Aabb::new(self.leaf_centre - r, self.leaf_centre + r)
    }
}

/// How far an obstacle may move from where its tree leaf was last placed before the leaf
/// moves (m): small motions then change nothing in the tree and need no refit.
const LEAF_SLACK_M: f64 = 0.02;

/// How much larger than the capsules' reach the broad phase queries the tree (m): the hits
/// are kept, and while the reach stays inside that larger box and no leaf moved they still
/// hold every obstacle the reach meets, so the next updates filter them instead of walking
/// the tree (twice a solve, whose arm moves millimetres).
const REACH_SLACK_M: f64 = 0.1;

/// Above this share of moved leaves the whole tree is refitted at once (O(nodes)) rather
/// than each moved leaf's path to the root (O(moved * height)).
const FULL_REFIT_SHARE: usize = 8;

/// Link capsules and obstacles, with the per-update scratch allocated at creation.
#[derive(Debug, Clone)]
pub struct CollisionScene {
    settings: SceneSettings,
    capsules: Vec<LinkCapsule>,
    /// Shapes by slot (cold).
    slots: Vec<Option<Entry>>,
    /// Poses and leaf boxes by slot (hot; meaningful where `slots` holds an entry).
    placements: Vec<Placement>,
    ids: HashMap<ObstacleId, u32, BuildIdHasher>,
    bvh: Bvh,
    /// Leaves whose box moved since the last refit (a subset of the slots).
    moved_leaves: Vec<u32>,
    /// The tree needs a whole refit (more leaves moved than `moved_leaves` holds).
    refit_all: bool,
    /// Bumped on every change of a leaf of the tree (insert, remove, move).
    tree_version: u64,
    /// The last tree query's box and the tree version it saw, with its hits in `reached`.
    reach_cache: Option<(Aabb, u64)>,
    reached: Vec<u32>,
    version: u64,
    world: Vec<(DVec3, DVec3)>,
    queries: Vec<Aabb>,
    candidates: Vec<usize>,
    bounds: Vec<Bound>,
    lower_m: Vec<f64>,
    top_costs: Vec<f64>,
    exact_pairs: usize,
    proximities: Vec<Option<Proximity>>,
    scored: Vec<(f64, usize)>,
    pairs: Vec<EnvPair>,
    min_distance_m: f64,
}

/// The paper's pair cost `(5 eps)^2 / d^2`, `eps = 0.02 m`, continued below `eps` by its
/// tangent so that it keeps rising through contact and penetration (the plain inverse square
/// falls again inside an obstacle, pushing deeper). Returns the cost and its derivative.
#[inline]
#[must_use]
pub fn pair_cost(distance_m: f64) -> (f64, f64) {
    const EPS: f64 = 0.02;
    const K: f64 = 25.0 * EPS * EPS;
    if distance_m >= EPS {
        let inv = 1.0 / distance_m;
        (K * inv * inv, -2.0 * K * inv * inv * inv)
    } else {
        let c0 = K / (EPS * EPS);
        let slope = -2.0 * K / (EPS * EPS * EPS);
        (c0 + slope * (distance_m - EPS), slope)
    }
}

impl CollisionScene {
    /// A scene around the given link capsules.
    #[must_use]
    pub fn new(capsules: Vec<LinkCapsule>, settings: SceneSettings) -> Self {
        let caps = capsules.len();
        let capacity = settings.capacity;
        Self {
            settings,
            world: vec![(DVec3::ZERO, DVec3::ZERO); caps],
            capsules,
            slots: Vec::with_capacity(capacity),
            placements: Vec::with_capacity(capacity),
            ids: HashMap::with_capacity_and_hasher(capacity, BuildIdHasher::default()),
            bvh: Bvh::new(),
            moved_leaves: Vec::with_capacity(capacity),
            refit_all: false,
            tree_version: 0,
            reach_cache: None,
            reached: Vec::with_capacity(capacity),
            version: 0,
            queries: vec![Aabb::new_invalid(); caps],
            candidates: Vec::with_capacity(capacity),
            bounds: Vec::with_capacity(capacity),
            lower_m: Vec::with_capacity(capacity * caps),
            top_costs: Vec::with_capacity(settings.max_active + 2),
            exact_pairs: 0,
            proximities: Vec::with_capacity(capacity * caps),
            scored: Vec::with_capacity(capacity),
            pairs: Vec::with_capacity(2 * settings.max_active * caps),
            min_distance_m: f64::INFINITY,
        }
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &SceneSettings {
        &self.settings
    }

    /// The link capsules.
    #[must_use]
    pub fn capsules(&self) -> &[LinkCapsule] {
        &self.capsules
    }

    /// Number of obstacles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether the scene has no obstacle.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Bumped on every change of an obstacle, its shape or pose.
    #[must_use]
    pub fn version(&self) -> u64 {
        self.version
    }

    fn obstacle_at(&self, slot: usize) -> Option<Obstacle> {
        self.slots[slot].as_ref().map(|e| Obstacle {
            id: e.id,
            shape: e.shape.clone(),
            pose: self.placements[slot].pose,
            padding_m: e.padding_m,
            touch_links: e.touch_links,
        })
    }

    /// The obstacle with this id (a copy; its shape's parts are shared, not copied).
    #[must_use]
    pub fn obstacle(&self, id: ObstacleId) -> Option<Obstacle> {
        self.ids
            .get(&id)
            .and_then(|&s| self.obstacle_at(s as usize))
    }

    /// Iterates over the obstacles (copies, as [`CollisionScene::obstacle`]).
    pub fn obstacles(&self) -> impl Iterator<Item = Obstacle> + '_ {
        (0..self.slots.len()).filter_map(|s| self.obstacle_at(s))
    }

    /// Adds an obstacle. Allocates: call it off the real-time path.
    ///
    /// # Errors
    /// [`ObstacleAddError`] for a taken id, a full scene or an invalid shape or pose.
    pub fn add(&mut self, obstacle: Obstacle) -> Result<(), ObstacleAddError> {
        let id = obstacle.id;
        if self.ids.contains_key(&id) {
            return Err(ObstacleAddError::DuplicateId(id));
        }
        if self.ids.len() >= self.settings.capacity {
            return Err(ObstacleAddError::Capacity(self.settings.capacity));
        }
        if !obstacle.is_valid() || !pose_is_finite(&obstacle.pose) {
            return Err(ObstacleAddError::Invalid(id));
        }
        let slot = self
            .slots
            .iter()
            .position(Option::is_none)
            .unwrap_or_else(|| {
                self.slots.push(None);
                self.slots.len() - 1
            });
        let shape_bound_m = obstacle.shape.bounding_radius_m();
        let placement = Placement {
            pose: obstacle.pose,
            leaf_centre: obstacle.pose.translation,
            bound_m: shape_bound_m + obstacle.padding_m,
        };
        self.bvh.insert(placement.leaf_aabb(), slot as u32);
        self.tree_version += 1;
        if slot == self.placements.len() {
            self.placements.push(placement);
        } else {
            self.placements[slot] = placement;
        }
        self.slots[slot] = Some(Entry {
            id,
            shape: obstacle.shape,
            padding_m: obstacle.padding_m,
            touch_links: obstacle.touch_links,
            shape_bound_m,
        });
        self.ids.insert(id, slot as u32);
        self.proximities
            .resize(self.slots.len() * self.capsules.len(), None);
        self.lower_m
            .resize(self.slots.len() * self.capsules.len(), f64::INFINITY);
        self.version += 1;
        Ok(())
    }

    /// Replaces the shape (and pose) of an obstacle, or adds it if new.
    ///
    /// # Errors
    /// As [`CollisionScene::add`].
    pub fn replace(&mut self, obstacle: Obstacle) -> Result<(), ObstacleAddError> {
        if self.ids.contains_key(&obstacle.id) {
            if !obstacle.is_valid() || !pose_is_finite(&obstacle.pose) {
                return Err(ObstacleAddError::Invalid(obstacle.id));
            }
            let _ = self.remove(obstacle.id);
        }
        self.add(obstacle)
    }

    /// Removes an obstacle and returns it.
    ///
    /// # Errors
    /// [`ObstacleUpdateError::UnknownId`].
    pub fn remove(&mut self, id: ObstacleId) -> Result<Obstacle, ObstacleUpdateError> {
        let slot = self
            .ids
            .remove(&id)
            .ok_or(ObstacleUpdateError::UnknownId(id))? as usize;
        self.bvh.remove(slot as u32);
        self.tree_version += 1;
        // A moved leaf that is gone has no path to refit: refit the whole tree.
        self.refit_all |= !self.moved_leaves.is_empty();
        self.version += 1;
        let obstacle = self
            .obstacle_at(slot)
            .ok_or(ObstacleUpdateError::UnknownId(id))?;
        self.slots[slot] = None;
        Ok(obstacle)
    }

    /// Moves an obstacle. Allocation-free: fit for the real-time path. It touches the
    /// obstacle's pose and, when it left its leaf's slack, that leaf: neither its shape nor
    /// the rest of the tree.
    ///
    /// # Errors
    /// [`ObstacleUpdateError`] for an unknown id or a pose that is not finite.
    pub fn set_pose(&mut self, id: ObstacleId, pose: Pose) -> Result<(), ObstacleUpdateError> {
        if !pose_is_finite(&pose) {
            return Err(ObstacleUpdateError::NotFinite(id));
        }
        let slot = *self
            .ids
            .get(&id)
            .ok_or(ObstacleUpdateError::UnknownId(id))?;
        let placement = &mut self.placements[slot as usize];
        placement.pose = pose;
        let offset = (pose.translation - placement.leaf_centre)
            .abs()
            .max_element();
        if offset > LEAF_SLACK_M {
            placement.leaf_centre = pose.translation;
            let leaf = placement.leaf_aabb();
            // No margin: the box given is already the enlarged one.
            let _ = self.bvh.insert_or_update_partially(leaf, slot, 0.0);
            self.tree_version += 1;
            if self.moved_leaves.len() < self.moved_leaves.capacity() {
                self.moved_leaves.push(slot);
            } else {
                self.refit_all = true;
            }
        }
        self.version += 1;
        Ok(())
    }

    /// Smallest obstacle distance (m) found by the last [`CollisionScene::update`], to each
    /// obstacle's padded surface (its distance minus its padding); `+inf` when no obstacle
    /// is within the margin.
    #[must_use]
    pub fn min_distance_m(&self) -> f64 {
        self.min_distance_m
    }

    /// How many (capsule, obstacle) pairs the last [`CollisionScene::update`] computed exact
    /// distances of (those its bounds could not rule out).
    #[must_use]
    pub fn exact_pairs(&self) -> usize {
        self.exact_pairs
    }

    /// The active pairs of the last update.
    #[must_use]
    pub fn pairs(&self) -> &[EnvPair] {
        &self.pairs
    }

    /// Brings the tree's inner boxes up to its moved leaves: each moved leaf's path to the
    /// root when few moved, the whole tree otherwise.
    fn refit(&mut self) {
        if self.refit_all || self.moved_leaves.len() * FULL_REFIT_SHARE > self.len() {
            self.bvh.refit_without_opt();
        } else if !self.moved_leaves.is_empty() {
            self.bvh.refit_partial(&[], &self.moved_leaves);
        }
        self.moved_leaves.clear();
        self.refit_all = false;
    }

    /// Fills `reached` with the slots whose leaf meets a box holding `reach`, querying the
    /// tree only when the last query's box does not hold it or a leaf moved since.
    fn reach_leaves(&mut self, reach: &Aabb) {
        if let Some((cached, tree_version)) = self.reach_cache
            && tree_version == self.tree_version
            && cached.contains(reach)
        {
            return;
        }
        let wide = reach.loosened(REACH_SLACK_M);
        self.reached.clear();
        self.reached.extend(self.bvh.intersect_aabb(&wide));
        self.reach_cache = Some((wide, self.tree_version));
    }

    /// Broad phase, narrow phase and active set at the configuration `kin` holds.
    /// Allocation-free.
    pub fn update(&mut self, kin: &Kinematics) {
        self.refit();
        let caps = self.capsules.len();
        let margin = self.settings.margin_m;
        for (w, c) in self.world.iter_mut().zip(&self.capsules) {
            *w = c.world_segment(kin.link_pose(c.link));
        }
        // Broad phase: obstacles whose box meets a capsule's box grown by the margin. The
        // tree is walked with the union of those boxes, grown a little (far obstacles fall
        // at the first nodes once, not once per capsule), and its hits are kept while they
        // still hold the answer; then each hit against each box.
        let mut reach: Option<Aabb> = None;
        for (((a, b), c), query) in self.world.iter().zip(&self.capsules).zip(&mut self.queries) {
            let grow = DVec3::splat(c.radius_m + margin);
            *query = Aabb::new(a.min(*b) - grow, a.max(*b) + grow);
            reach = Some(reach.map_or(*query, |r| r.merged(query)));
        }
        self.candidates.clear();
        if let Some(reach) = reach {
            self.reach_leaves(&reach);
            for &slot in &self.reached {
                let slot = slot as usize;
                if self.slots[slot].is_none() {
                    continue;
                }
                let aabb = self.placements[slot].aabb();
                if self.queries.iter().any(|q| q.intersects(&aabb)) {
                    self.candidates.push(slot);
                }
            }
        }
        // Bounds: a cheap lower bound on every pair's distance, so an upper bound on each
        // candidate's cost and a lower bound on its distance.
        self.bounds.clear();
        for &slot in &self.candidates {
            let Some(entry) = self.slots[slot].as_ref() else {
                continue;
            };
            let padding = entry.padding_m;
            let pose = &self.placements[slot].pose;
            let mut bound = Bound {
                cost_ub: 0.0,
                distance_lb_m: f64::INFINITY,
                slot,
            };
            for (k, ((a, b), c)) in self.world.iter().zip(&self.capsules).enumerate() {
                let lower = if entry.touch_links.contains(c.link) {
                    f64::INFINITY
                } else {
                    capsule_obstacle_lower_bound_m(
                        *a,
                        *b,
                        c.radius_m,
                        &entry.shape,
                        pose,
                        entry.shape_bound_m,
                    ) - padding
                };
                self.lower_m[slot * caps + k] = lower;
                if lower <= margin {
                    bound.cost_ub += pair_cost(lower).0;
                    bound.distance_lb_m = bound.distance_lb_m.min(lower);
                }
            }
            if bound.distance_lb_m <= margin {
                self.bounds.push(bound);
            }
        }
        // Narrow phase, costliest bound first: exact distances for every candidate that could
        // be among the max_active costliest or hold the least distance; the others cannot
        // change the active set or the minimum, so they are skipped.
        self.bounds
            .sort_unstable_by(|x, y| y.cost_ub.total_cmp(&x.cost_ub));
        self.min_distance_m = f64::INFINITY;
        self.scored.clear();
        self.top_costs.clear();
        self.exact_pairs = 0;
        let max_active = self.settings.max_active;
        for bound in &self.bounds {
            // The cut can only rise as candidates come in: one that cannot reach the fade
            // below the cut as it stands now cannot be kept.
            let full = self.top_costs.len() > max_active;
            if full
                && bound.cost_ub
                    < (1.0 - CUT_BAND)
                        * 0.5
                        * (self.top_costs[max_active - 1] + self.top_costs[max_active])
                && bound.distance_lb_m > self.min_distance_m
            {
                continue;
            }
            let slot = bound.slot;
            let Some(entry) = self.slots[slot].as_ref() else {
                continue;
            };
            let pose = &self.placements[slot].pose;
            // Only hulls' GJK wants the rotation as a quaternion.
            let ppose = if matches!(entry.shape, ObstacleShape::Convex(_)) {
                to_parry(pose)
            } else {
                PPose::IDENTITY
            };
            let mut cost = 0.0;
            let mut near = false;
            for (k, ((a, b), c)) in self.world.iter().zip(&self.capsules).enumerate() {
                let lower = self.lower_m[slot * caps + k];
                if lower > margin {
                    // Beyond the margin (or allowed to touch: no clearance, no cost, no
                    // minimum distance).
                    self.proximities[slot * caps + k] = None;
                    continue;
                }
                self.exact_pairs += 1;
                // The padding grows the obstacle: it joins the radii the distance subtracts.
                let padding = entry.padding_m;
                let prox = capsule_obstacle(
                    *a,
                    *b,
                    c.radius_m,
                    &entry.shape,
                    pose,
                    &ppose,
                    margin + padding,
                )
                .map(|p| Proximity {
                    distance_m: p.distance_m - padding,
                    radius_sum_m: p.radius_sum_m + padding,
                    ..p
                });
                if let Some(p) = prox {
                    cost += pair_cost(p.distance_m).0;
                    self.min_distance_m = self.min_distance_m.min(p.distance_m);
                    near = true;
                }
                self.proximities[slot * caps + k] = prox;
            }
            if near {
                self.scored.push((cost, slot));
                // The max_active + 1 costliest so far, in descending order.
                let at = self.top_costs.partition_point(|&c| c >= cost);
                if at <= max_active {
                    if self.top_costs.len() > max_active {
                        self.top_costs.pop();
                    }
                    self.top_costs.insert(at, cost);
                }
            }
        }
        // Active set: the max_active candidates of highest cost, the cut faded. A hard cut
        // makes the environment term jump whenever the max_active-th and the next obstacle
        // trade places, and an arm held between more than max_active near obstacles (a
        // cage's bars) was pushed by each solve toward the one the last solve left out: a
        // cycle of two or three solves at the velocity limit. Across the cut (the mean cost
        // of those two) each obstacle's share fades over `CUT_BAND` of it, so the term moves
        // continuously with the arm; at most 2 max_active obstacles keep a share.
        self.scored.sort_unstable_by(|x, y| y.0.total_cmp(&x.0));
        let cut = if self.scored.len() > max_active {
            0.5 * (self.scored[max_active - 1].0 + self.scored[max_active].0)
        } else {
            0.0
        };
        self.pairs.clear();
        for &(cost, slot) in self.scored.iter().take(2 * max_active) {
            let share = share_at(cost, cut);
            if share <= 0.0 {
                break;
            }
            for (k, c) in self.capsules.iter().enumerate() {
                if let Some(p) = self.proximities[slot * caps + k] {
                    let pose = kin.link_pose(c.link);
                    self.pairs.push(EnvPair {
                        link: c.link,
                        local_point: pose.inverse().transform_point(p.link_point),
                        obstacle_point: p.obstacle_point,
                        normal: p.normal,
                        radius_sum_m: p.radius_sum_m,
                        distance_m: p.distance_m,
                        share,
                    });
                }
            }
        }
    }
}

/// Whether every value of the pose is finite and its translation within
/// [`MAX_COORDINATE_M`]: `x - x` is 0 for a finite `x` and NaN otherwise, so the sum of
/// those differences is 0 exactly when all twelve are finite (a dozen vector operations
/// where twelve `is_finite` calls took three times as many instructions per move).
#[allow(clippy::eq_op)] // `x - x` is the test, not a slip.
fn pose_is_finite(p: &Pose) -> bool {
    let (t, r) = (p.translation, p.rotation);
    let zero = (t - t) + (r.x_axis - r.x_axis) + (r.y_axis - r.y_axis) + (r.z_axis - r.z_axis);
    zero == DVec3::ZERO && t.abs().max_element() <= MAX_COORDINATE_M
}

fn to_parry(p: &Pose) -> PPose {
    PPose::from_parts(
        p.translation,
        glam::DQuat::from_mat3(&p.rotation).normalize(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat3;

    #[test]
    fn moves_with_any_value_not_finite_or_too_far_are_refused_and_change_nothing() {
        let mut scene = CollisionScene::new(Vec::new(), SceneSettings::default());
        let home = Pose::new(DMat3::from_rotation_z(0.3), DVec3::new(0.1, 0.2, 0.3));
        scene
            .add(Obstacle {
                id: 7,
                shape: ObstacleShape::Sphere { radius_m: 0.1 },
                pose: home,
                padding_m: 0.0,
                touch_links: TouchLinks::NONE,
            })
            .unwrap();
        let values = |p: &Pose| {
            let mut v = p.rotation.to_cols_array().to_vec();
            v.extend(p.translation.to_array());
            v
        };
        for i in 0..12 {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut v = values(&home);
                v[i] = bad;
                let pose = Pose::new(DMat3::from_cols_slice(&v[..9]), DVec3::from_slice(&v[9..]));
                assert_eq!(
                    scene.set_pose(7, pose),
                    Err(ObstacleUpdateError::NotFinite(7)),
                    "value {i} = {bad}"
                );
            }
        }
        let far = Pose::new(home.rotation, DVec3::new(0.0, -1.5e6, 0.0));
        assert_eq!(
            scene.set_pose(7, far),
            Err(ObstacleUpdateError::NotFinite(7))
        );
        assert_eq!(values(&scene.obstacle(7).unwrap().pose), values(&home));
        // Large but within range, and tiny values, are accepted.
        let edge = Pose::new(
            DMat3::from_diagonal(DVec3::splat(1e-300)),
            DVec3::splat(1e6),
        );
        assert_eq!(scene.set_pose(7, edge), Ok(()));
        assert_eq!(
            scene.set_pose(9, home),
            Err(ObstacleUpdateError::UnknownId(9))
        );
    }
}
