//! Closest points between segments and from a segment to a point: the cheap exact queries
//! behind capsule-capsule and capsule-sphere distances.

use glam::DVec3;

/// Closest point to `p` on segment `[a, b]`, as the parameter `t` in `[0, 1]` and the point.
#[inline]
#[must_use]
pub fn closest_on_segment(a: DVec3, b: DVec3, p: DVec3) -> (f64, DVec3) {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (t, a + ab * t)
}

/// Closest points between segments `[p1, q1]` and `[p2, q2]` (Ericson, *Real-Time Collision
/// Detection*, 5.1.9): returns the points on the first and on the second segment.
#[inline]
#[must_use]
pub fn closest_between_segments(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> (DVec3, DVec3) {
    const EPS: f64 = 1e-18;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return (p1, p2);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p1 + d1 * s, p2 + d2 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over a fine grid of both parameters.
    fn brute(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..=200 {
            for j in 0..=200 {
                let a = p1.lerp(q1, f64::from(i) / 200.0);
                let b = p2.lerp(q2, f64::from(j) / 200.0);
                best = best.min(a.distance(b));
            }
        }
        best
    }

    #[test]
    fn matches_brute_force_on_assorted_segments() {
        let cases = [
            (
                DVec3::ZERO,
                DVec3::X,
                DVec3::new(0.5, 1.0, 0.0),
                DVec3::new(0.5, 2.0, 0.0),
            ),
            (
                DVec3::ZERO,
                DVec3::X,
                DVec3::new(0.0, 1.0, 0.0),
                DVec3::new(1.0, 1.0, 0.0),
            ),
            (
                DVec3::ZERO,
                DVec3::new(1.0, 1.0, 1.0),
                DVec3::new(1.0, 0.0, 0.0),
                DVec3::new(0.0, 1.0, 0.3),
            ),
            (
                DVec3::ZERO,
                DVec3::ZERO,
                DVec3::new(-1.0, 0.5, 0.0),
                DVec3::new(1.0, 0.5, 0.0),
            ),
            (
                DVec3::new(2.0, 0.0, 0.0),
                DVec3::new(3.0, 0.1, 0.0),
                DVec3::ZERO,
                DVec3::Y,
            ),
        ];
        for (p1, q1, p2, q2) in cases {
            let (a, b) = closest_between_segments(p1, q1, p2, q2);
            let d = a.distance(b);
            assert!(
                (d - brute(p1, q1, p2, q2)).abs() < 1e-2 * 0.05 + 1e-9,
                "{p1} {q1} {p2} {q2}: {d}"
            );
            assert!(d <= brute(p1, q1, p2, q2) + 1e-12);
        }
    }
}
