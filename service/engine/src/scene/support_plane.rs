//! Support-plane extraction (a table top, a floor): seeded RANSAC over a sample of the cloud,
//! refined by a least-squares fit of its inliers, with the plane's own in-plane axes.

use glam::{DMat3, DVec3};
use nalgebra::{Matrix3, SymmetricEigen};

/// A plane found in a cloud: a frame whose z axis is its normal and whose x axis is the
/// main direction of its inliers, and its height along that normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SupportPlane {
    /// Rows: the plane frame's axes (x main in-plane direction, y, z normal), cloud frame.
    pub rotation: DMat3,
    /// Height of the plane along its normal (m): `normal . p` of its points.
    pub height_m: f64,
    /// Sample points within the tolerance of it.
    pub inliers: usize,
}

/// What RANSAC found in a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum PlaneSearch {
    /// A plane holding at least the asked share of the sample.
    Found(SupportPlane),
    /// No plane holds enough of the sample.
    None,
    /// Every triple drawn was (nearly) collinear: the cloud may span no plane at all.
    Degenerate,
}

/// A small seeded generator (splitmix64): the same seed draws the same triples.
#[derive(Debug, Clone, Copy)]
pub(super) struct SplitMix(pub u64);

impl SplitMix {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

/// Searches `sample` for the plane with the most points within `tolerance_m`, over
/// `iterations` random triples; a plane is kept if it holds at least `min_fraction` of the
/// sample.
pub(super) fn find_support_plane(
    sample: &[DVec3],
    tolerance_m: f64,
    iterations: u32,
    min_fraction: f64,
    rng: &mut SplitMix,
) -> PlaneSearch {
    let n = sample.len();
    if n < 3 {
        return PlaneSearch::Degenerate;
    }
    let mut best: Option<(usize, DVec3, f64)> = None;
    for _ in 0..iterations {
        let (a, b, c) = (
            sample[rng.below(n)],
            sample[rng.below(n)],
            sample[rng.below(n)],
        );
        let normal = (b - a).cross(c - a);
        let len = normal.length();
        if len <= 1e-12 * (b - a).length() * (c - a).length() || len == 0.0 {
            continue;
        }
        let normal = normal / len;
        let offset = normal.dot(a);
        let count = sample
            .iter()
            .filter(|p| (normal.dot(**p) - offset).abs() <= tolerance_m)
            .count();
        if best.is_none_or(|(c, _, _)| count > c) {
            best = Some((count, normal, offset));
        }
    }
    let Some((count, normal, offset)) = best else {
        return PlaneSearch::Degenerate;
    };
    if (count as f64) < min_fraction * n as f64 || count < 3 {
        return PlaneSearch::None;
    }
    let inliers = || {
        sample
            .iter()
            .copied()
            .filter(move |p| (normal.dot(*p) - offset).abs() <= tolerance_m)
    };
    // Least squares: the inliers' covariance, smallest axis the normal, largest the main
    // in-plane direction.
    let centre = inliers().sum::<DVec3>() / count as f64;
    let mut cov = Matrix3::<f64>::zeros();
    for p in inliers() {
        let d = p - centre;
        let v = nalgebra::Vector3::new(d.x, d.y, d.z);
        cov += v * v.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|i, j| eig.eigenvalues[*j].total_cmp(&eig.eigenvalues[*i]));
    let axis = |i: usize| {
        let c = eig.eigenvectors.column(order[i]);
        DVec3::new(c[0], c[1], c[2]).normalize()
    };
    let mut z = axis(2);
    if !z.is_finite() || z.length_squared() < 0.5 {
        z = normal;
    }
    // Keep the sign RANSAC gave, so the normal does not flip between similar clouds.
    if z.dot(normal) < 0.0 {
        z = -z;
    }
    let mut x = axis(0);
    x = (x - z * x.dot(z)).normalize_or_zero();
    if x == DVec3::ZERO {
        x = z.any_orthonormal_vector();
    }
    let y = z.cross(x);
    PlaneSearch::Found(SupportPlane {
        rotation: DMat3::from_cols(x, y, z).transpose(),
        height_m: z.dot(centre),
        inliers: count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tilted_plane_under_clutter_is_found_with_its_normal_and_height() {
        let normal = DVec3::new(0.2, -0.3, 1.0).normalize();
        let u = normal.any_orthonormal_vector();
        let v = normal.cross(u);
        let mut rng = SplitMix(7);
        let mut unit = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let mut sample = Vec::new();
        for _ in 0..1500 {
            let (s, t) = (unit() * 1.2 - 0.6, unit() * 0.8 - 0.4);
            sample.push(normal * 0.7 + u * s + v * t + normal * (unit() - 0.5) * 0.004);
        }
        for _ in 0..500 {
            sample.push(normal * (0.7 + unit() * 0.3) + u * (unit() * 0.2) + v * unit() * 0.2);
        }
        let mut rng = SplitMix(1);
        let PlaneSearch::Found(plane) = find_support_plane(&sample, 0.01, 64, 0.2, &mut rng) else {
            panic!("no plane found");
        };
        let z = plane.rotation.row(2);
        assert!(z.dot(normal).abs() > 0.9999, "{z} vs {normal}");
        assert!(
            (plane.height_m.abs() - 0.7).abs() < 0.002,
            "{}",
            plane.height_m
        );
        assert!(plane.inliers >= 1500);
        // The frame is a rotation.
        assert!((plane.rotation.determinant() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn collinear_samples_are_degenerate_and_scattered_ones_hold_no_plane() {
        let line: Vec<DVec3> = (0..100).map(|i| DVec3::X * f64::from(i)).collect();
        let mut rng = SplitMix(3);
        assert_eq!(
            find_support_plane(&line, 0.01, 32, 0.2, &mut rng),
            PlaneSearch::Degenerate
        );
        let mut g = SplitMix(9);
        let mut unit = || (g.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let ball: Vec<DVec3> = (0..1000)
            .map(|_| DVec3::new(unit(), unit(), unit()))
            .collect();
        assert_eq!(
            find_support_plane(&ball, 0.001, 64, 0.2, &mut rng),
            PlaneSearch::None
        );
    }
}
