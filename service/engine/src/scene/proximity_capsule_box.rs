//! Capsule-box proximity in closed form: the exact closest points between the capsule's core
//! segment and the box when apart, and the exact penetration depth with its push-out normal
//! when they overlap.

use glam::DVec3;

use super::narrow::{Proximity, from_points, perpendicular, pushed_out};
use crate::robot::Pose;

/// Proximity of the capsule `[a, b]` (base frame) of radius `radius_m` to the box of half
/// extents `h` centred on `pose`, or `None` beyond `max_distance_m`.
pub fn capsule_box(
    a: DVec3,
    b: DVec3,
    radius_m: f64,
    h: DVec3,
    pose: &Pose,
    max_distance_m: f64,
) -> Option<Proximity> {
    let inv = pose.inverse();
    let (la, lb) = (inv.transform_point(a), inv.transform_point(b));
    let (t, gap2) = closest_parameter(la, lb - la, h);
    if gap2.sqrt() - radius_m > max_distance_m {
        return None;
    }
    if gap2 <= 1e-18 {
        return Some(overlap(la, lb, radius_m, h, pose));
    }
    let p = la + (lb - la) * t;
    Some(from_points(
        pose.transform_point(p),
        pose.transform_point(p.clamp(-h, h)),
        perpendicular(b - a),
        radius_m,
    ))
}

/// The parameter `t` in `[0, 1]` of the point of `a + t d` nearest to the box `[-h, h]`, and
/// its squared distance.
///
/// The squared distance is, per axis, the square of how far the coordinate lies outside the
/// slab `[-h_i, h_i]`: a quadratic in `t` between the (at most six) parameters where the
/// segment crosses a slab's planes. Their sum is convex; the least of the clamped minimisers
/// of the pieces is its minimum.
fn closest_parameter(a: DVec3, d: DVec3, h: DVec3) -> (f64, f64) {
    let (a, d, h) = (a.to_array(), d.to_array(), h.to_array());
    let mut cuts = [0.0f64; 8];
    let mut n = 1;
    for i in 0..3 {
        if d[i] != 0.0 {
            for plane in [-h[i], h[i]] {
                let t = (plane - a[i]) / d[i];
                if t > 0.0 && t < 1.0 {
                    cuts[n] = t;
                    n += 1;
                }
            }
        }
    }
    cuts[n] = 1.0;
    n += 1;
    // Insertion sort of the inner cuts (at most six).
    for i in 2..n - 1 {
        let mut j = i;
        while j > 1 && cuts[j - 1] > cuts[j] {
            cuts.swap(j - 1, j);
            j -= 1;
        }
    }
    let (mut best_t, mut best) = (0.0, f64::INFINITY);
    for w in cuts[..n].windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let mid = 0.5 * (lo + hi);
        // The piece's quadratic A t^2 + B t + C.
        let (mut qa, mut qb, mut qc) = (0.0, 0.0, 0.0);
        for i in 0..3 {
            let x = a[i] + d[i] * mid;
            let plane = if x > h[i] {
                h[i]
            } else if x < -h[i] {
                -h[i]
            } else {
                continue;
            };
            let o = a[i] - plane;
            qa += d[i] * d[i];
            qb += 2.0 * d[i] * o;
            qc += o * o;
        }
        let t = if qa > 0.0 {
            (-qb / (2.0 * qa)).clamp(lo, hi)
        } else {
            lo
        };
        let v = ((qa * t + qb) * t + qc).max(0.0);
        if v < best {
            (best_t, best) = (t, v);
        }
    }
    (best_t, best)
}

/// Core segment overlapping the box: the penetration depth is the least push-out over the
/// facet normals of the box swept along the segment, which are among the box's face normals
/// and the cross products of its edges with the segment (both signs of each): along a unit
/// `n` the segment must travel `support_box(n) - min(n . a, n . b)`.
fn overlap(la: DVec3, lb: DVec3, radius_m: f64, h: DVec3, pose: &Pose) -> Proximity {
    let push_out = |n: DVec3| h.dot(n.abs()) - n.dot(la).min(n.dot(lb));
    let mut best_n = DVec3::X;
    let mut best = f64::INFINITY;
    let mut consider = |n: DVec3| {
        for n in [n, -n] {
            let v = push_out(n);
            if v < best {
                (best, best_n) = (v, n);
            }
        }
    };
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        consider(axis);
    }
    let d = lb - la;
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        let c = axis.cross(d);
        if c.length_squared() > 1e-24 * d.length_squared().max(1e-300) {
            consider(c.normalize());
        }
    }
    pushed_out(la, lb, best_n, best, radius_m, pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_core_through_the_box_leaves_along_the_shortest_face() {
        let pose = Pose::IDENTITY;
        let h = DVec3::new(0.5, 0.2, 0.1);
        let p = capsule_box(DVec3::new(-1.0, 0.0, 0.0), DVec3::X, 0.02, h, &pose, 1.0).unwrap();
        assert!((p.distance_m + 0.12).abs() < 1e-12, "{p:?}");
        assert!(p.normal.z.abs() > 1.0 - 1e-12);
    }

    #[test]
    fn a_core_past_an_edge_is_nearest_to_it() {
        let pose = Pose::IDENTITY;
        let h = DVec3::splat(0.1);
        // Parallel to z, beside the edge x = y = 0.1.
        let (a, b) = (DVec3::new(0.2, 0.2, -1.0), DVec3::new(0.2, 0.2, 1.0));
        let p = capsule_box(a, b, 0.0, h, &pose, 1.0).unwrap();
        assert!((p.distance_m - 0.1 * 2f64.sqrt()).abs() < 1e-12, "{p:?}");
    }
}
