//! Capsule fitting: a small capsule containing every given ball (a point is a ball of radius
//! zero), conservative by construction.

use glam::{DMat3, DVec2, DVec3};
use nalgebra::{Matrix3, SymmetricEigen};

use super::segment::closest_on_segment;

/// A ball to enclose: a point when `radius_m` is zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// Centre (m).
    pub center: DVec3,
    /// Radius (m), zero or more.
    pub radius_m: f64,
}

/// A capsule: the segment `[a, b]` grown by `radius_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedCapsule {
    /// One end of the core segment (m).
    pub a: DVec3,
    /// The other end (m).
    pub b: DVec3,
    /// Radius (m).
    pub radius_m: f64,
}

impl FittedCapsule {
    /// Volume (m^3): cylinder plus the two half-sphere caps.
    #[must_use]
    pub fn volume_m3(&self) -> f64 {
        capsule_volume_m3(self.a.distance(self.b), self.radius_m)
    }

    /// How far `ball` reaches outside the capsule (m); zero or negative when inside.
    #[must_use]
    pub fn excess_m(&self, ball: &Ball) -> f64 {
        let (_, c) = closest_on_segment(self.a, self.b, ball.center);
        c.distance(ball.center) + ball.radius_m - self.radius_m
    }
}

/// Volume (m^3) of a capsule with a core segment of `length_m` and radius `radius_m`.
#[must_use]
pub fn capsule_volume_m3(length_m: f64, radius_m: f64) -> f64 {
    std::f64::consts::PI * radius_m * radius_m * (length_m + 4.0 / 3.0 * radius_m)
}

/// The smallest capsule found containing every ball, or `None` for no ball or a non-finite one.
///
/// The point balls are first reduced to the vertices of their convex hull (a capsule is convex,
/// so containing those contains all). For an axis direction the balls are projected to a
/// position along the axis and a 2-D offset; the centre line starts at the minimal enclosing
/// circle of the offsets (Welzl) and, for each radius no smaller than the largest offset, the
/// segment is as short as containment allows; the radius minimising the volume is found by a
/// grid and golden-section search. The axis starts on each principal direction of the centres
/// and is refined, with the centre line's offset, by Nelder-Mead on the volume; the best
/// capsule wins (never worse than the best principal axis). Finally containment is checked
/// exactly and the radius grown by the worst excess plus 1e-9 m, so that every ball is inside.
#[must_use]
pub fn fit_capsule(balls: &[Ball]) -> Option<FittedCapsule> {
    if balls.is_empty()
        || balls
            .iter()
            .any(|b| !b.center.is_finite() || !b.radius_m.is_finite() || b.radius_m < 0.0)
    {
        return None;
    }
    let reduced = reduce_to_hull(balls);
    let frames = principal_frames(&reduced);
    let scale = reduced
        .iter()
        .map(|b| b.center.distance(reduced[0].center) + b.radius_m)
        .fold(0.0, f64::max)
        .max(1e-6);
    let mut best: Option<(f64, FittedCapsule)> = None;
    for frame in frames {
        let eval = |x: &[f64; 4]| fit_on_axis(&reduced, &frame, x, scale);
        let start = eval(&[0.0; 4]);
        let refined = nelder_mead(
            |x| eval(x).0,
            [0.0; 4],
            [0.2, 0.2, 0.05 * scale, 0.05 * scale],
            160,
        );
        for candidate in [start, eval(&refined)] {
            if best.as_ref().is_none_or(|(v, _)| candidate.0 < *v) {
                best = Some(candidate);
            }
        }
    }
    let (_, mut capsule) = best?;
    let worst = balls
        .iter()
        .map(|b| capsule.excess_m(b))
        .fold(f64::NEG_INFINITY, f64::max);
    capsule.radius_m += worst.max(0.0) + 1e-9;
    Some(capsule)
}

/// The balls with the point balls replaced by the vertices of their convex hull (all of them
/// when the hull cannot be built, e.g. for flat or tiny sets).
fn reduce_to_hull(balls: &[Ball]) -> Vec<Ball> {
    let (points, mut out): (Vec<Ball>, Vec<Ball>) = balls.iter().partition(|b| b.radius_m == 0.0);
    if points.len() > 8 {
        let centers: Vec<DVec3> = points.iter().map(|b| b.center).collect();
        match parry3d_f64::transformation::try_convex_hull(&centers) {
            Ok((vertices, _)) if vertices.len() >= 4 => {
                out.extend(vertices.into_iter().map(|center| Ball {
                    center,
                    radius_m: 0.0,
                }));
            }
            _ => out.extend(points),
        }
    } else {
        out.extend(points);
    }
    out
}

/// Orthonormal frames whose first column is each principal direction of the centres.
fn principal_frames(balls: &[Ball]) -> Vec<DMat3> {
    let n = balls.len() as f64;
    let mean = balls.iter().map(|b| b.center).sum::<DVec3>() / n;
    let mut cov = Matrix3::<f64>::zeros();
    for b in balls {
        let d = b.center - mean;
        for i in 0..3 {
            for j in 0..3 {
                cov[(i, j)] += d[i] * d[j];
            }
        }
    }
    let eig = SymmetricEigen::new(cov);
    let axes: Vec<DVec3> = (0..3)
        .map(|k| {
            let v = eig.eigenvectors.column(k);
            let v = DVec3::new(v[0], v[1], v[2]);
            if v.is_finite() && v.length() > 0.5 {
                v.normalize()
            } else {
                [DVec3::X, DVec3::Y, DVec3::Z][k]
            }
        })
        .collect();
    (0..3)
        .map(|k| {
            let d = axes[k];
            let u = (axes[(k + 1) % 3] - d * d.dot(axes[(k + 1) % 3]))
                .normalize_or(d.any_orthonormal_vector());
            DMat3::from_cols(d, u, d.cross(u))
        })
        .collect()
}

/// The best capsule for the axis `frame.x_axis + x0 y + x1 z` (normalised) with its centre line
/// shifted by `(x2, x3)` from the minimal enclosing circle of the offsets; `(volume, capsule)`.
fn fit_on_axis(balls: &[Ball], frame: &DMat3, x: &[f64; 4], scale: f64) -> (f64, FittedCapsule) {
    let d = (frame.x_axis + frame.y_axis * x[0] + frame.z_axis * x[1]).normalize();
    let u = (frame.y_axis - d * d.dot(frame.y_axis)).normalize_or(d.any_orthonormal_vector());
    let v = d.cross(u);
    let offsets: Vec<DVec2> = balls
        .iter()
        .map(|b| DVec2::new(b.center.dot(u), b.center.dot(v)))
        .collect();
    let centre = enclosing_circle_centre(&offsets) + DVec2::new(x[2], x[3]);
    let rho: Vec<f64> = offsets.iter().map(|o| o.distance(centre)).collect();
    let t: Vec<f64> = balls.iter().map(|b| b.center.dot(d)).collect();
    // Segment ends for radius r: every ball's sphere-of-allowed-centres along the line.
    let ends = |r: f64| -> (f64, f64) {
        let mut hi = f64::NEG_INFINITY; // the segment must reach up to here
        let mut lo = f64::INFINITY; // and down to here
        for ((b, &ti), &ri) in balls.iter().zip(&t).zip(&rho) {
            let reach = r - b.radius_m;
            let h = (reach * reach - ri * ri).max(0.0).sqrt();
            hi = hi.max(ti - h);
            lo = lo.min(ti + h);
        }
        (lo, hi)
    };
    let volume = |r: f64| {
        let (lo, hi) = ends(r);
        capsule_volume_m3((hi - lo).max(0.0), r)
    };
    let r_min = balls
        .iter()
        .zip(&rho)
        .map(|(b, r)| r + b.radius_m)
        .fold(0.0, f64::max);
    let t_mid = {
        let (a, b) = t
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        0.5 * (a + b)
    };
    let r_max = balls
        .iter()
        .zip(&rho)
        .zip(&t)
        .map(|((b, r), ti)| b.radius_m + r.hypot(ti - t_mid))
        .fold(r_min, f64::max);
    let r = minimise_1d(volume, r_min, r_max.max(r_min + 1e-12 * scale));
    let (lo, hi) = ends(r);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (0.5 * (lo + hi), 0.5 * (lo + hi))
    };
    let line = u * centre.x + v * centre.y;
    let capsule = FittedCapsule {
        a: line + d * lo,
        b: line + d * hi,
        radius_m: r,
    };
    (capsule.volume_m3(), capsule)
}

/// The minimiser of `f` on `[lo, hi]`: the best of a grid, refined by golden section between
/// its neighbours.
fn minimise_1d(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    const GRID: usize = 16;
    let step = (hi - lo) / GRID as f64;
    let best = (0..=GRID)
        .map(|i| lo + step * i as f64)
        .map(|r| (f(r), r))
        .fold((f64::INFINITY, lo), |a, b| if b.0 < a.0 { b } else { a });
    let (mut a, mut b) = ((best.1 - step).max(lo), (best.1 + step).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..24 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let mid = 0.5 * (a + b);
    if f(mid) < best.0 { mid } else { best.1 }
}

/// Centre of the smallest circle containing every point (Welzl's algorithm, iterative, on a
/// fixed pseudo-random order).
fn enclosing_circle_centre(points: &[DVec2]) -> DVec2 {
    let mut p = points.to_vec();
    // A fixed shuffle keeps the expected linear time and the result reproducible.
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    for i in (1..p.len()).rev() {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let j = ((state >> 33) % (i as u64 + 1)) as usize;
        p.swap(i, j);
    }
    let inside = |c: DVec2, r: f64, q: DVec2| q.distance(c) <= r * (1.0 + 1e-12) + 1e-15;
    let Some(&first) = p.first() else {
        return DVec2::ZERO;
    };
    let (mut c, mut r) = (first, 0.0);
    for i in 1..p.len() {
        if inside(c, r, p[i]) {
            continue;
        }
        (c, r) = (p[i], 0.0);
        for j in 0..i {
            if inside(c, r, p[j]) {
                continue;
            }
            c = 0.5 * (p[i] + p[j]);
            r = c.distance(p[i]);
            for k in 0..j {
                if !inside(c, r, p[k]) {
                    c = circumcentre(p[i], p[j], p[k]).unwrap_or(c);
                    r = c.distance(p[i]).max(c.distance(p[j])).max(c.distance(p[k]));
                }
            }
        }
    }
    c
}

/// Centre of the circle through three points, `None` when they are collinear.
fn circumcentre(a: DVec2, b: DVec2, c: DVec2) -> Option<DVec2> {
    let (b, c) = (b - a, c - a);
    let d = 2.0 * (b.x * c.y - b.y * c.x);
    if d.abs() < 1e-300 {
        return None;
    }
    let (b2, c2) = (b.length_squared(), c.length_squared());
    let centre = DVec2::new(c.y * b2 - b.y * c2, b.x * c2 - c.x * b2) / d;
    centre.is_finite().then_some(a + centre)
}

/// Nelder-Mead minimisation of `f` from `x0` with initial steps `step`, at most `evaluations`.
fn nelder_mead(
    f: impl Fn(&[f64; 4]) -> f64,
    x0: [f64; 4],
    step: [f64; 4],
    evaluations: usize,
) -> [f64; 4] {
    let mut simplex: Vec<([f64; 4], f64)> = Vec::with_capacity(5);
    simplex.push((x0, f(&x0)));
    for k in 0..4 {
        let mut x = x0;
        x[k] += step[k];
        simplex.push((x, f(&x)));
    }
    let mut used = 5;
    let lerp = |a: &[f64; 4], b: &[f64; 4], t: f64| -> [f64; 4] {
        std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
    };
    while used < evaluations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let worst = simplex[4];
        let centroid: [f64; 4] =
            std::array::from_fn(|i| simplex[..4].iter().map(|s| s.0[i]).sum::<f64>() / 4.0);
        let reflected = lerp(&centroid, &worst.0, -1.0);
        let fr = f(&reflected);
        used += 1;
        if fr < simplex[0].1 {
            let expanded = lerp(&centroid, &worst.0, -2.0);
            let fe = f(&expanded);
            used += 1;
            simplex[4] = if fe < fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr < simplex[3].1 {
            simplex[4] = (reflected, fr);
        } else {
            let contracted = lerp(&centroid, &worst.0, 0.5);
            let fc = f(&contracted);
            used += 1;
            if fc < worst.1 {
                simplex[4] = (contracted, fc);
            } else {
                let best = simplex[0].0;
                for s in &mut simplex[1..] {
                    s.0 = lerp(&best, &s.0, 0.5);
                    s.1 = f(&s.0);
                }
                used += 4;
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0].0
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn points(v: &[DVec3]) -> Vec<Ball> {
        v.iter()
            .map(|&center| Ball {
                center,
                radius_m: 0.0,
            })
            .collect()
    }

    #[test]
    fn random_point_sets_are_inside_and_never_worse_than_the_principal_axis() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..30 {
            let n = rng.random_range(1..200);
            let stretch = DVec3::new(rng.random_range(0.01..1.0), 0.1, 0.05);
            let pts: Vec<DVec3> = (0..n)
                .map(|_| {
                    DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    ) * stretch
                        + DVec3::new(0.3, -0.2, 0.1)
                })
                .collect();
            let balls = points(&pts);
            let fit = fit_capsule(&balls).expect("a fit");
            for b in &balls {
                assert!(
                    fit.excess_m(b) <= 0.0,
                    "point outside by {}",
                    fit.excess_m(b)
                );
            }
            let reduced = reduce_to_hull(&balls);
            let principal = principal_frames(&reduced)
                .iter()
                .map(|f| fit_on_axis(&reduced, f, &[0.0; 4], 1.0).0)
                .fold(f64::INFINITY, f64::min);
            assert!(fit.volume_m3() <= principal * (1.0 + 1e-6) + 1e-12);
        }
    }

    #[test]
    fn points_on_a_capsule_surface_fit_within_a_few_percent_of_its_volume() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let axis = DVec3::new(1.0, 2.0, -0.5).normalize();
        let (a, b, r) = (
            DVec3::new(0.1, 0.0, 0.2),
            DVec3::new(0.1, 0.0, 0.2) + axis * 0.4,
            0.06,
        );
        let u = axis.any_orthonormal_vector();
        let v = axis.cross(u);
        let mut pts = Vec::new();
        for _ in 0..2000 {
            let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let radial = u * ang.cos() + v * ang.sin();
            match rng.random_range(0..3) {
                0 => pts.push(a.lerp(b, rng.random_range(0.0..1.0)) + radial * r),
                k => {
                    let dir = DVec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    )
                    .normalize();
                    let (end, out) = if k == 1 { (a, -axis) } else { (b, axis) };
                    let dir = if dir.dot(out) < 0.0 {
                        dir - 2.0 * dir.dot(out) * out
                    } else {
                        dir
                    };
                    pts.push(end + dir * r);
                }
            }
        }
        let fit = fit_capsule(&points(&pts)).expect("a fit");
        let truth = capsule_volume_m3(0.4, r);
        assert!(
            fit.volume_m3() <= truth * 1.03,
            "{} vs {truth}",
            fit.volume_m3()
        );
        assert!(
            fit.volume_m3() >= truth * 0.97,
            "{} vs {truth}",
            fit.volume_m3()
        );
    }

    #[test]
    fn balls_are_contained_with_their_radius() {
        let balls = [
            Ball {
                center: DVec3::ZERO,
                radius_m: 0.1,
            },
            Ball {
                center: DVec3::new(0.0, 0.0, 0.5),
                radius_m: 0.1,
            },
        ];
        let fit = fit_capsule(&balls).expect("a fit");
        assert!((fit.radius_m - 0.1).abs() < 1e-3, "{fit:?}");
        assert!(fit.volume_m3() <= capsule_volume_m3(0.5, 0.1) * 1.01);
        for b in &balls {
            assert!(fit.excess_m(b) <= 0.0);
        }
    }

    #[test]
    fn empty_or_non_finite_input_has_no_fit() {
        assert!(fit_capsule(&[]).is_none());
        assert!(fit_capsule(&points(&[DVec3::new(f64::NAN, 0.0, 0.0)])).is_none());
        let one = fit_capsule(&points(&[DVec3::ONE])).expect("a point");
        assert!(one.radius_m > 0.0 && one.radius_m < 1e-6 && one.a.distance(DVec3::ONE) < 1e-6);
    }
}
