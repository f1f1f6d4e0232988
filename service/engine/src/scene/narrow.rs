//! Narrow phase: signed distance, witness points and normal between a link capsule and an
//! obstacle, including penetration depth and a push-out normal when they overlap.

use glam::DVec3;
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query::ClosestPoints;
use parry3d_f64::query::details::closest_points_support_map_support_map;
use parry3d_f64::shape::{Segment, SupportMap};

use super::hull::ConvexHull;
use super::obstacle::ObstacleShape;
use super::proximity_capsule_box::capsule_box;
use super::proximity_capsule_cylinder::capsule_cylinder;
use super::segment::{closest_between_segments, closest_on_segment};
use crate::robot::Pose;

/// Proximity of a capsule to an obstacle, in the base frame.
///
/// `distance_m = normal . (link_point - obstacle_point) - radius_sum_m`: exact at the
/// configuration it was computed at, and a lower bound on the distance for any motion of the
/// link point while the plane through `obstacle_point` supports the obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Signed distance (m): negative when overlapping, then the penetration depth.
    pub distance_m: f64,
    /// Unit normal pointing from the obstacle towards the link.
    pub normal: DVec3,
    /// Witness point on the capsule's core segment.
    pub link_point: DVec3,
    /// Witness point on the obstacle's core (centre of a sphere, axis of a capsule, surface of
    /// a box or hull).
    pub obstacle_point: DVec3,
    /// Capsule radius plus the obstacle core's rounding (sphere or capsule radius) (m).
    pub radius_sum_m: f64,
}

/// A unit vector perpendicular to `axis` (any, if `axis` is zero).
pub(super) fn perpendicular(axis: DVec3) -> DVec3 {
    let a = axis.normalize_or_zero();
    if a == DVec3::ZERO {
        return DVec3::Z;
    }
    a.any_orthonormal_vector()
}

pub(super) fn from_points(
    link_point: DVec3,
    obstacle_point: DVec3,
    fallback: DVec3,
    radius_sum_m: f64,
) -> Proximity {
    let v = link_point - obstacle_point;
    let len = v.length();
    let normal = if len > 1e-12 { v / len } else { fallback };
    Proximity {
        distance_m: len - radius_sum_m,
        normal,
        link_point,
        obstacle_point,
        radius_sum_m,
    }
}

/// The proximity of a core segment `[la, lb]` (obstacle frame) that must travel `depth_m`
/// along the unit `n` (obstacle frame) to leave the obstacle: the end deepest along `n`
/// carries the witness, the obstacle's witness lies `depth_m` ahead of it.
pub(super) fn pushed_out(
    la: DVec3,
    lb: DVec3,
    n: DVec3,
    depth_m: f64,
    radius_m: f64,
    pose: &Pose,
) -> Proximity {
    let end = pose.transform_point(if n.dot(la) <= n.dot(lb) { la } else { lb });
    let normal = pose.rotation * n;
    Proximity {
        distance_m: -depth_m - radius_m,
        normal,
        link_point: end,
        obstacle_point: end + normal * depth_m,
        radius_sum_m: radius_m,
    }
}

/// Proximity of the capsule `[a, b]` (base frame) of radius `radius_m` to an obstacle, or
/// `None` if it is farther than `max_distance_m`.
pub fn capsule_obstacle(
    a: DVec3,
    b: DVec3,
    radius_m: f64,
    shape: &ObstacleShape,
    pose: &Pose,
    ppose: &PPose,
    max_distance_m: f64,
) -> Option<Proximity> {
    match shape {
        ObstacleShape::Sphere { radius_m: r } => {
            let c = pose.translation;
            let (_, p) = closest_on_segment(a, b, c);
            let prox = from_points(p, c, perpendicular(b - a), radius_m + r);
            (prox.distance_m <= max_distance_m).then_some(prox)
        }
        ObstacleShape::Capsule {
            half_length_m,
            radius_m: r,
        } => {
            let axis = pose.rotation.z_axis * *half_length_m;
            let (c0, c1) = (pose.translation - axis, pose.translation + axis);
            let (p, q) = closest_between_segments(a, b, c0, c1);
            let prox = from_points(p, q, perpendicular((b - a).cross(c1 - c0)), radius_m + r);
            (prox.distance_m <= max_distance_m).then_some(prox)
        }
        ObstacleShape::Cylinder {
            half_height_m,
            radius_m: r,
        } => capsule_cylinder(a, b, radius_m, *half_height_m, *r, pose, max_distance_m),
        ObstacleShape::Box { half_extents_m: h } => {
            capsule_box(a, b, radius_m, *h, pose, max_distance_m)
        }
        ObstacleShape::Convex(parts) => parts
            .iter()
            .filter_map(|part: &ConvexHull| {
                polytope(
                    a,
                    b,
                    radius_m,
                    part.support(),
                    part.planes(),
                    pose,
                    ppose,
                    max_distance_m,
                )
            })
            .min_by(|x, y| x.distance_m.total_cmp(&y.distance_m)),
    }
}

/// A cheap lower bound on the distance (m) from the capsule `[a, b]` of radius `radius_m` to
/// an obstacle held by a ball of `bounding_radius_m` around its origin: exact for spheres and
/// capsules; for a cylinder the distance to the capsule around its axis, for boxes and hulls
/// to the bounding ball, while the core segment stays outside those. When it may reach
/// inside, the distance is minus a push-out depth, which along any direction is at most the
/// obstacle's reach there plus the farther end's: so at least `-(end + bound) - radius`.
pub(crate) fn capsule_obstacle_lower_bound_m(
    a: DVec3,
    b: DVec3,
    radius_m: f64,
    shape: &ObstacleShape,
    pose: &Pose,
    bounding_radius_m: f64,
) -> f64 {
    let c = pose.translation;
    // Beyond a shape's stand-in (a cylinder's capsule, a box's or a hull's ball) the distance
    // to that stand-in; where the capsule's core may reach inside it, the push-out bound.
    let outside_or_deepest = |core_m: f64| {
        if core_m >= 0.0 {
            core_m - radius_m
        } else {
            -(a.distance(c).max(b.distance(c)) + bounding_radius_m) - radius_m
        }
    };
    match shape {
        ObstacleShape::Sphere { radius_m: r } => {
            closest_on_segment(a, b, c).1.distance(c) - radius_m - r
        }
        ObstacleShape::Capsule {
            half_length_m: half,
            radius_m: r,
        } => {
            let axis = pose.rotation.z_axis * *half;
            let (p, q) = closest_between_segments(a, b, c - axis, c + axis);
            p.distance(q) - radius_m - r
        }
        ObstacleShape::Cylinder {
            half_height_m: half,
            radius_m: r,
        } => {
            let axis = pose.rotation.z_axis * *half;
            let (p, q) = closest_between_segments(a, b, c - axis, c + axis);
            outside_or_deepest(p.distance(q) - r)
        }
        ObstacleShape::Box { .. } | ObstacleShape::Convex(_) => {
            outside_or_deepest(closest_on_segment(a, b, c).1.distance(c) - bounding_radius_m)
        }
    }
}

/// Segment against a convex polytope: GJK closest points when apart; when the core segment
/// overlaps the polytope, separating-axis depth over its face planes.
#[allow(clippy::too_many_arguments)]
fn polytope(
    a: DVec3,
    b: DVec3,
    radius_m: f64,
    shape: &dyn SupportMap,
    planes: &[(DVec3, f64)],
    pose: &Pose,
    ppose: &PPose,
    max_distance_m: f64,
) -> Option<Proximity> {
    let segment = Segment::new(a, b);
    // GJK with the segment in the base frame; the obstacle's witness comes back in its own.
    match closest_points_support_map_support_map(ppose, &segment, shape, max_distance_m + radius_m)
    {
        ClosestPoints::WithinMargin(p, q_local) if p.distance(*ppose * q_local) > 1e-9 => {
            let q = *ppose * q_local;
            Some(from_points(p, q, perpendicular(b - a), radius_m))
        }
        ClosestPoints::Disjoint => None,
        // Overlapping (or touching): the face whose plane the segment is least far behind.
        _ => {
            let inv = pose.inverse();
            let (la, lb) = (inv.transform_point(a), inv.transform_point(b));
            let mut best: Option<(f64, DVec3, DVec3)> = None;
            for (n, o) in planes {
                let (sa, sb) = (n.dot(la) - o, n.dot(lb) - o);
                let (sep, end) = if sa <= sb { (sa, a) } else { (sb, b) };
                if best.is_none_or(|(s, _, _)| sep > s) {
                    best = Some((sep, *n, end));
                }
            }
            let (sep, n_local, end) = best?;
            let normal = pose.rotation * n_local;
            Some(Proximity {
                distance_m: sep - radius_m,
                normal,
                link_point: end,
                obstacle_point: end - normal * sep,
                radius_sum_m: radius_m,
            })
        }
    }
}
