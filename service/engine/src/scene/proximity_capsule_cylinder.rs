//! Capsule-cylinder proximity: the exact closest points (the point-cylinder distance in
//! closed form, minimised along the capsule's core segment) when the core is apart from the
//! cylinder, and the exact penetration depth (the smallest translation that separates the core
//! from the cylinder) with its push-out normal when they overlap.

use std::f64::consts::TAU;

use glam::DVec3;

use super::narrow::{Proximity, from_points, perpendicular, pushed_out};
use crate::robot::Pose;

/// Samples of the great circle of directions perpendicular to the core segment, before the
/// golden-section refinement of each sampled local minimum.
const CIRCLE_SAMPLES: usize = 24;
/// Golden-section steps: the bracket (two samples wide) shrinks by 0.618 per step, to about
/// 3e-7 rad, where the depth is flat to well under a micrometre.
const REFINE_STEPS: usize = 30;

/// Most steps of the root search along the core; it stops well before, once the bracket is
/// [`SEGMENT_TOLERANCE`] wide.
const SEGMENT_STEPS: usize = 60;
/// Width of the bracket (in the core's parameter) at which the root search stops.
const SEGMENT_TOLERANCE: f64 = 1e-10;

/// The parameter `t` in `[0, 1]` of the point of the core `a + t d` nearest to the cylinder
/// (local frame). The squared distance to a convex set is convex and continuously
/// differentiable along the core, its derivative `2 (p - closest(p)) . d` nondecreasing: its
/// root (or the end where it does not change sign) is the minimum, found by regula falsi
/// with the Illinois modification, which keeps a bracket and converges superlinearly.
fn closest_parameter(a: DVec3, d: DVec3, h: f64, r: f64) -> f64 {
    let slope = |t: f64| {
        let p = a + d * t;
        (p - closest_point(p, h, r)).dot(d)
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let (mut f_lo, mut f_hi) = (slope(lo), slope(hi));
    if f_lo >= 0.0 {
        return 0.0;
    }
    if f_hi <= 0.0 {
        return 1.0;
    }
    // Which end was kept last (-1 low, 1 high): a second time in a row halves its value.
    let mut kept = 0;
    let mut t = 0.5;
    for _ in 0..SEGMENT_STEPS {
        t = (lo - f_lo * (hi - lo) / (f_hi - f_lo)).clamp(lo, hi);
        let f = slope(t);
        if f == 0.0 {
            break;
        }
        if f < 0.0 {
            (lo, f_lo) = (t, f);
            if kept == 1 {
                f_hi *= 0.5;
            }
            kept = 1;
        } else {
            (hi, f_hi) = (t, f);
            if kept == -1 {
                f_lo *= 0.5;
            }
            kept = -1;
        }
        if hi - lo <= SEGMENT_TOLERANCE {
            break;
        }
    }
    t
}

/// Proximity of the capsule `[a, b]` (base frame) of radius `radius_m` to a cylinder along the
/// local z axis of `pose`, or `None` beyond `max_distance_m`.
pub fn capsule_cylinder(
    a: DVec3,
    b: DVec3,
    radius_m: f64,
    half_height_m: f64,
    cylinder_radius_m: f64,
    pose: &Pose,
    max_distance_m: f64,
) -> Option<Proximity> {
    let (h, r) = (half_height_m, cylinder_radius_m);
    let inv = pose.inverse();
    let (la, lb) = (inv.transform_point(a), inv.transform_point(b));
    let d = lb - la;
    let t = closest_parameter(la, d, h, r);
    let gap = (la + d * t - closest_point(la + d * t, h, r)).length();
    if gap - radius_m > max_distance_m {
        return None;
    }
    if gap <= 1e-9 {
        return Some(overlap(la, lb, radius_m, h, r, pose));
    }
    let p = la + d * t;
    Some(from_points(
        pose.transform_point(p),
        pose.transform_point(closest_point(p, h, r)),
        perpendicular(b - a),
        radius_m,
    ))
}

/// Golden-section search for the minimum of a unimodal `f` on `[lo, hi]`: the argument and
/// value of the better of the last two probes after `steps` steps.
fn golden_min(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, steps: usize) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..steps {
        if f1 < f2 {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        } else {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        }
    }
    if f1 < f2 { (x1, f1) } else { (x2, f2) }
}

/// The point of the solid cylinder (local frame) nearest to `p`: `p` itself inside.
fn closest_point(p: DVec3, h: f64, r: f64) -> DVec3 {
    let rho = p.truncate().length();
    let s = if rho > r { r / rho } else { 1.0 };
    DVec3::new(p.x * s, p.y * s, p.z.clamp(-h, h))
}

/// Support function of the cylinder (local frame) in the unit direction `n`.
fn support(n: DVec3, half_height_m: f64, radius_m: f64) -> f64 {
    half_height_m * n.z.abs() + radius_m * (n.x * n.x + n.y * n.y).sqrt()
}

/// The distance the segment `[a, b]` (local frame) must travel along the unit `n` to leave
/// the cylinder: the cylinder's support in `n` minus the segment's least extent along `n`.
fn push_out(n: DVec3, a: DVec3, b: DVec3, h: f64, r: f64) -> f64 {
    support(n, h, r) - n.dot(a).min(n.dot(b))
}

/// Outward radial direction through `p` (local frame; any, on the axis).
fn radial(p: DVec3) -> DVec3 {
    let rho = p.truncate().length();
    if rho > 1e-12 {
        DVec3::new(p.x / rho, p.y / rho, 0.0)
    } else {
        DVec3::X
    }
}

/// Outward direction at the point of the rim nearest to `p` (local frame), for a point
/// outside beyond the rim; the side's radial direction otherwise.
fn towards_rim(p: DVec3, h: f64, r: f64) -> DVec3 {
    let axial = if p.z >= 0.0 { DVec3::Z } else { DVec3::NEG_Z };
    let (dz, dr) = (p.z.abs() - h, p.truncate().length() - r);
    if dz > 0.0 && dr > 0.0 {
        (radial(p) * dr + axial * dz).normalize()
    } else {
        radial(p)
    }
}

/// Core segment overlapping the cylinder: the penetration depth is the least `push_out` over
/// all directions. It is `max(f_a, f_b)` with `f_p(n) = support(n) - n . p`, so its minimum
/// lies at a minimum of `f_a` or `f_b` alone (inside: a cap's normal or the radial direction
/// through that end; outside: the direction to its nearest point of the cylinder) or where both
/// ends are equally deep, on the great circle of directions perpendicular to the segment,
/// searched by samples and a golden-section refinement.
fn overlap(la: DVec3, lb: DVec3, radius_m: f64, h: f64, r: f64, pose: &Pose) -> Proximity {
    let mut best_n = DVec3::Z;
    let mut best = push_out(best_n, la, lb, h, r);
    for n in [
        DVec3::NEG_Z,
        radial(la),
        radial(lb),
        towards_rim(la, h, r),
        towards_rim(lb, h, r),
    ] {
        let v = push_out(n, la, lb, h, r);
        if v < best {
            (best, best_n) = (v, n);
        }
    }
    let d = lb - la;
    if d.length_squared() > 1e-24 {
        let e1 = perpendicular(d);
        let e2 = d.normalize().cross(e1);
        let dir = |t: f64| e1 * t.cos() + e2 * t.sin();
        let f = |t: f64| push_out(dir(t), la, lb, h, r);
        // Where the circle crosses the plane of the side's normals, `push_out` has a kink
        // (the support switches between the caps), often the minimum: try both exactly.
        let across = d.cross(DVec3::Z);
        if across.length_squared() > 1e-24 {
            let n = across.normalize();
            for n in [n, -n] {
                let v = push_out(n, la, lb, h, r);
                if v < best {
                    (best, best_n) = (v, n);
                }
            }
        }
        // Elsewhere: samples, and a golden-section refinement of every sampled local minimum.
        let step = TAU / CIRCLE_SAMPLES as f64;
        let mut samples = [0.0; CIRCLE_SAMPLES];
        for (i, v) in samples.iter_mut().enumerate() {
            *v = f(step * i as f64);
        }
        for i in 0..CIRCLE_SAMPLES {
            let before = samples[(i + CIRCLE_SAMPLES - 1) % CIRCLE_SAMPLES];
            let after = samples[(i + 1) % CIRCLE_SAMPLES];
            if samples[i] > before || samples[i] > after {
                continue;
            }
            let t_best = step * i as f64;
            let refined = golden_min(&f, t_best - step, t_best + step, REFINE_STEPS);
            for (t, v) in [(t_best, samples[i]), refined] {
                if v < best {
                    (best, best_n) = (v, dir(t));
                }
            }
        }
    }
    pushed_out(la, lb, best_n, best, radius_m, pose)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat3;

    #[test]
    fn a_core_along_the_axis_leaves_through_the_side() {
        // Cylinder of half height 0.5 and radius 0.1; a core along its axis, longer than it.
        let pose = Pose::new(DMat3::IDENTITY, DVec3::ZERO);
        let p = overlap(
            DVec3::new(0.0, 0.0, -1.0),
            DVec3::new(0.0, 0.0, 1.0),
            0.02,
            0.5,
            0.1,
            &pose,
        );
        assert!((p.distance_m - (-0.1 - 0.02)).abs() < 1e-9, "{p:?}");
        assert!(p.normal.z.abs() < 1e-9);
    }

    #[test]
    fn a_point_core_near_the_cap_leaves_through_the_cap() {
        let pose = Pose::new(DMat3::IDENTITY, DVec3::new(1.0, 0.0, 0.0));
        let c = DVec3::new(0.0, 0.0, 0.45);
        let p = overlap(c, c, 0.0, 0.5, 0.2, &pose);
        assert!((p.distance_m + 0.05).abs() < 1e-12, "{p:?}");
        assert!((p.normal - DVec3::Z).length() < 1e-12);
    }
}
