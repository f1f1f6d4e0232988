//! Obstacles: a stable id, a shape (primitive or convex parts) and a rigid pose.

use std::sync::Arc;

use glam::DVec3;

use super::hull::ConvexHull;
use crate::robot::Pose;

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
