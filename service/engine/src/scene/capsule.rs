//! Link capsules: fitted per link from the URDF's collision geometry, or from the segment
//! between consecutive joint frames with the radius from `cik.toml`.

use glam::DVec3;

use super::segment::closest_between_segments;
use crate::robot::{Kinematics, LinkGeometry, LinkId, Pose, RobotModel};

/// A capsule rigidly attached to a link: the segment `[a, b]` (link frame, m) grown by `radius_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// The link carrying it.
    pub link: LinkId,
    /// One end of the core segment, link frame (m).
    pub a: DVec3,
    /// The other end, link frame (m).
    pub b: DVec3,
    /// Radius (m).
    pub radius_m: f64,
}

impl LinkCapsule {
    /// The core segment in the base frame, given the link's pose.
    #[inline]
    #[must_use]
    pub fn world_segment(&self, link_pose: &Pose) -> (DVec3, DVec3) {
        (
            link_pose.transform_point(self.a),
            link_pose.transform_point(self.b),
        )
    }

    /// Distance (m) between the surfaces of this capsule and `other` with their links where
    /// `kin` puts them; negative when they overlap.
    #[inline]
    #[must_use]
    pub fn distance_to_m(&self, other: &Self, kin: &Kinematics) -> f64 {
        let (a0, a1) = self.world_segment(kin.link_pose(self.link));
        let (b0, b1) = other.world_segment(kin.link_pose(other.link));
        let (p, r) = closest_between_segments(a0, a1, b0, b1);
        p.distance(r) - self.radius_m - other.radius_m
    }
}

/// Segments shorter than this with no URDF geometry get no capsule (m).
const MIN_SEGMENT_M: f64 = 0.01;

/// Capsules for every link of `model`.
///
/// A link with URDF collision elements gets one capsule per element, containing it: a
/// cylinder or capsule keeps its axis and radius (the caps make it a little larger), a box
/// becomes a capsule along its longest axis with the half-diagonal of the other two as radius,
/// a sphere a zero-length capsule. A link without geometry gets the segment from its frame to
/// each child joint, if longer than 1 cm. `radius_of(link_name)` gives the radius for those,
/// and overrides the URDF's where it returns `Some`.
pub fn fit_link_capsules(
    model: &RobotModel,
    default_radius_of: impl Fn(&str) -> f64,
    override_radius_of: impl Fn(&str) -> Option<f64>,
) -> Vec<LinkCapsule> {
    let mut out = Vec::new();
    for (id, link) in model.links().iter().enumerate() {
        let over = override_radius_of(&link.name);
        if !link.collision.is_empty() {
            for c in &link.collision {
                let (half, radius) = match c.geometry {
                    LinkGeometry::Sphere { radius_m } => (DVec3::ZERO, radius_m),
                    LinkGeometry::Cylinder { radius_m, length_m }
                    | LinkGeometry::Capsule { radius_m, length_m } => {
                        (DVec3::Z * (length_m * 0.5), radius_m)
                    }
                    LinkGeometry::Box { half_extents_m: h } => {
                        if h.x >= h.y && h.x >= h.z {
                            (DVec3::X * h.x, h.y.hypot(h.z))
                        } else if h.y >= h.z {
                            (DVec3::Y * h.y, h.x.hypot(h.z))
                        } else {
                            (DVec3::Z * h.z, h.x.hypot(h.y))
                        }
                    }
                };
                out.push(LinkCapsule {
                    link: id,
                    a: c.origin.transform_point(-half),
                    b: c.origin.transform_point(half),
                    radius_m: over.unwrap_or(radius),
                });
            }
            continue;
        }
        for child in model.links().iter().filter(|l| l.parent == Some(id)) {
            let end = child.origin.translation;
            if end.length() >= MIN_SEGMENT_M {
                out.push(LinkCapsule {
                    link: id,
                    a: DVec3::ZERO,
                    b: end,
                    radius_m: over.unwrap_or_else(|| default_radius_of(&link.name)),
                });
            }
        }
    }
    out
}
