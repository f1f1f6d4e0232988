//! Obstacles: a stable id, a shape (primitive or convex parts) and a rigid pose.

use std::sync::Arc;

use glam::DVec3;

use super::hull::ConvexHull;
use crate::robot::{LinkId, Pose};

/// Links that may touch an obstacle (the object to grasp): a set of link ids below
/// [`TouchLinks::CAPACITY`], bit `i` for link `i`. Such a link has no clearance from the
/// obstacle at all: the environment term, the minimum distance and the near-collision flag
/// leave the pair out, as MoveIt's allowed-collision matrix does, because both models are
/// conservative (the link's capsule and the obstacle's hull are each larger than the real
/// part) and a gripper's capsule holds the space between its fingers where the object goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TouchLinks(pub u64);

impl TouchLinks {
    /// No link may touch.
    pub const NONE: Self = Self(0);

    /// Link ids that can be in a set: `0..CAPACITY`.
    pub const CAPACITY: usize = 64;

    /// The set of these links; `None` if one is at or beyond [`TouchLinks::CAPACITY`].
    #[must_use]
    pub fn of(links: &[LinkId]) -> Option<Self> {
        links.iter().try_fold(Self::NONE, |set, &l| {
            (l < Self::CAPACITY).then(|| Self(set.0 | (1 << l)))
        })
    }

    /// Whether `link` may touch.
    #[inline]
    #[must_use]
    pub fn contains(self, link: LinkId) -> bool {
        link < Self::CAPACITY && (self.0 >> link) & 1 == 1
    }

    /// Whether no link may touch.
    #[must_use]
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// Largest accepted size of a primitive (radius, half extent, half length), m: anything
/// bigger is a unit mistake or garbage, and would overflow distance arithmetic.
pub const MAX_OBSTACLE_EXTENT_M: f64 = 1.0e4;

/// Stable identifier of an obstacle, chosen by the client.
pub type ObstacleId = u32;

/// Shape of an obstacle in its own frame.
#[derive(Debug, Clone)]
pub enum ObstacleShape {
    /// Sphere at the origin.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
    /// Box centred on the origin.
    Box {
        /// Half extents (m).
        half_extents_m: DVec3,
    },
    /// Capsule along local z, centred on the origin.
    Capsule {
        /// Half length of the core segment (m).
        half_length_m: f64,
        /// Radius (m).
        radius_m: f64,
    },
    /// Cylinder along local z, centred on the origin.
    Cylinder {
        /// Half height (m).
        half_height_m: f64,
        /// Radius (m).
        radius_m: f64,
    },
    /// One or more convex parts (a hull, or a convex decomposition).
    Convex(Arc<[ConvexHull]>),
}

impl ObstacleShape {
    /// A single convex hull.
    #[must_use]
    pub fn hull(hull: ConvexHull) -> Self {
        Self::Convex(Arc::from(vec![hull]))
    }

    /// Radius of a ball around the obstacle's origin that holds the whole shape (m).
    #[must_use]
    pub fn bounding_radius_m(&self) -> f64 {
        match self {
            Self::Sphere { radius_m } => *radius_m,
            Self::Box { half_extents_m } => half_extents_m.length(),
            Self::Capsule {
                half_length_m,
                radius_m,
            } => half_length_m + radius_m,
            Self::Cylinder {
                half_height_m,
                radius_m,
            } => half_height_m.hypot(*radius_m),
            Self::Convex(parts) => parts
                .iter()
                .flat_map(|p| p.vertices().iter())
                .map(|v| v.length())
                .fold(0.0, f64::max),
        }
    }

    /// How far its hulls reach beyond the exact hulls of their points (m, the largest over
    /// convex parts): the simplification's achieved error; 0 for primitives.
    #[must_use]
    pub fn hull_excess_m(&self) -> f64 {
        match self {
            Self::Convex(parts) => parts.iter().map(|p| p.excess_m).fold(0.0, f64::max),
            _ => 0.0,
        }
    }

    /// Whether every size is finite, positive and at most [`MAX_OBSTACLE_EXTENT_M`].
    #[must_use]
    pub fn is_valid(&self) -> bool {
        let ok = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_OBSTACLE_EXTENT_M;
        match self {
            Self::Sphere { radius_m } => ok(*radius_m),
            Self::Box { half_extents_m: h } => ok(h.x) && ok(h.y) && ok(h.z),
            Self::Capsule {
                half_length_m,
                radius_m,
            } => {
                half_length_m.is_finite()
                    && (0.0..=MAX_OBSTACLE_EXTENT_M).contains(half_length_m)
                    && ok(*radius_m)
            }
            Self::Cylinder {
                half_height_m,
                radius_m,
            } => ok(*half_height_m) && ok(*radius_m),
            Self::Convex(parts) => !parts.is_empty(),
        }
    }
}

/// An obstacle of the scene.
#[derive(Debug, Clone)]
pub struct Obstacle {
    /// Its id.
    pub id: ObstacleId,
    /// Its shape.
    pub shape: ObstacleShape,
    /// Its pose in the robot's base frame.
    pub pose: Pose,
    /// Clearance kept beyond its surface (m): distances to it are measured to its surface
    /// grown by this much, by the environment term and in the scene's minimum distance.
    pub padding_m: f64,
    /// Links that may touch it (clearance 0, pairs left out), e.g. the gripper's for the
    /// object it grasps; the others keep the full clearance.
    pub touch_links: TouchLinks,
}

impl Obstacle {
    /// Whether the shape is valid and the padding finite, `>= 0` and at most
    /// [`MAX_OBSTACLE_EXTENT_M`].
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.shape.is_valid()
            && self.padding_m.is_finite()
            && (0.0..=MAX_OBSTACLE_EXTENT_M).contains(&self.padding_m)
    }
}
