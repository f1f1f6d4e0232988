//! Convex hulls: conservative simplification (property test over random clouds) and typed
//! errors for degenerate clouds.

use cik_engine::glam::DVec3;
use cik_engine::{ConvexHull, HullBuildError, HullSettings};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::ConvexPolyhedron;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn cloud(rng: &mut ChaCha8Rng, n: usize, kind: u32) -> Vec<DVec3> {
    (0..n)
        .map(|_| {
            let v = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            match kind {
                // On a sphere: every point a hull vertex, so simplification must bound them all.
                0 => v.normalize() * 0.3,
                // A flattened, skewed box.
                1 => DVec3::new(v.x * 0.5, v.y * 0.05 + v.x * 0.2, v.z * 0.2),
                // A solid ball offset from the origin.
                _ => v * 0.2 + DVec3::new(1.0, -2.0, 0.5),
            }
        })
        .collect()
}

#[test]
fn simplified_hulls_contain_every_input_point() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for trial in 0..60 {
        let n = [10, 60, 300, 3000, 6000][trial % 5];
        let points = cloud(&mut rng, n, (trial % 3) as u32);
        let budget = [8, 16, 32, 64][trial % 4];
        let hull = ConvexHull::build(
            &points,
            &HullSettings {
                max_vertices: budget,
                ..HullSettings::default()
            },
        )
        .unwrap();
        // Error-bounded: within the bound of parry's exact hull (an independent reference),
        // and the reported excess never below what that reference measures.
        let exact = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        let excess = hull
            .vertices()
            .iter()
            .map(|v| exact.distance_to_local_point(*v, true))
            .fold(0.0, f64::max);
        assert!(
            excess <= hull.tolerance_m + 1e-9,
            "trial {trial}: {excess} m beyond the exact hull, bound {}",
            hull.tolerance_m
        );
        assert!(
            excess <= hull.excess_m + 1e-9,
            "trial {trial}: reported {} m, below the measured {excess} m",
            hull.excess_m
        );
        for (i, p) in points.iter().enumerate() {
            let d = hull.distance_to_point(*p);
            assert!(
                d <= 1e-9,
                "trial {trial} ({n} points, budget {budget}): point {i} is {d} m outside"
            );
        }
    }
}

#[test]
fn small_clouds_keep_their_exact_hull() {
    let cube: Vec<DVec3> = (0..8)
        .map(|i| DVec3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2)))
        .collect();
    let hull = ConvexHull::build(&cube, &HullSettings::default()).unwrap();
    assert!(hull.is_exact);
    assert_eq!(hull.vertices().len(), 8);
    assert!((hull.distance_to_point(DVec3::new(2.0, 0.5, 0.5)) - 1.0).abs() < 1e-12);
    assert!((hull.distance_to_point(DVec3::splat(0.5)) + 0.5).abs() < 1e-12);
}

#[test]
fn degenerate_clouds_are_typed_errors() {
    let s = HullSettings::default();
    let three = [DVec3::ZERO, DVec3::X, DVec3::Y];
    assert_eq!(
        ConvexHull::build(&three, &s).unwrap_err(),
        HullBuildError::TooFewPoints { found: 3 }
    );
    let coplanar: Vec<DVec3> = (0..50)
        .map(|i| DVec3::new(f64::from(i % 7), f64::from(i / 7), 0.0))
        .collect();
    assert_eq!(
        ConvexHull::build(&coplanar, &s).unwrap_err(),
        HullBuildError::Coplanar
    );
    let collinear: Vec<DVec3> = (0..20).map(|i| DVec3::X * f64::from(i)).collect();
    assert_eq!(
        ConvexHull::build(&collinear, &s).unwrap_err(),
        HullBuildError::Collinear
    );
    let same = vec![DVec3::new(0.3, 0.2, 0.1); 10];
    assert_eq!(
        ConvexHull::build(&same, &s).unwrap_err(),
        HullBuildError::Coincident
    );
    let mut nan = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    nan[2].y = f64::NAN;
    assert_eq!(
        ConvexHull::build(&nan, &s).unwrap_err(),
        HullBuildError::NotFinite { index: 2 }
    );
    assert_eq!(
        ConvexHull::build(
            &[DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            &HullSettings {
                max_vertices: 4,
                ..HullSettings::default()
            }
        )
        .unwrap_err(),
        HullBuildError::Settings
    );
    // Duplicated points in a cloud with volume are fine.
    let mut dup = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    dup.extend_from_within(..);
    assert!(ConvexHull::build(&dup, &s).is_ok());
}

/// A closed L-shaped prism: two boxes side by side, one twice as tall.
fn l_mesh() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    // Profile in the x-z plane, extruded along y.
    let profile = [
        (0.0, 0.0),
        (0.4, 0.0),
        (0.4, 0.1),
        (0.1, 0.1),
        (0.1, 0.4),
        (0.0, 0.4),
    ];
    let mut v = Vec::new();
    for y in [0.0, 0.2] {
        for (x, z) in profile {
            v.push(DVec3::new(x, y, z));
        }
    }
    let n = profile.len() as u32;
    let mut t = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        t.push([i, j, n + j]);
        t.push([i, n + j, n + i]);
    }
    // Caps: the L as two quads (0,1,2,3) and (0,3,4,5).
    for (a, b, c, d) in [(0, 1, 2, 3), (0, 3, 4, 5)] {
        t.push([a, c, b]);
        t.push([a, d, c]);
        t.push([n + a, n + b, n + c]);
        t.push([n + a, n + c, n + d]);
    }
    (v, t)
}

#[test]
fn a_non_convex_mesh_decomposes_into_several_parts_that_cover_it() {
    let (v, t) = l_mesh();
    let parts =
        cik_engine::decompose_mesh(&v, &t, &cik_engine::DecomposeSettings::default()).unwrap();
    assert!(
        parts.len() >= 2,
        "an L shape needs at least two convex parts, got {}",
        parts.len()
    );
    // The notch of the L (outside the mesh) is outside every part, and the mesh's corners are
    // covered (within the voxel size).
    let notch = DVec3::new(0.3, 0.1, 0.3);
    assert!(
        parts.iter().all(|p| p.distance_to_point(notch) > 0.05),
        "the notch must stay free"
    );
    for corner in &v {
        let d = parts
            .iter()
            .map(|p| p.distance_to_point(*corner))
            .fold(f64::INFINITY, f64::min);
        assert!(d < 0.02, "corner {corner} is {d} m from every part");
    }
    assert_eq!(
        cik_engine::decompose_mesh(&v, &[[0, 1, 99]], &cik_engine::DecomposeSettings::default())
            .unwrap_err(),
        cik_engine::DecomposeError::BadMesh
    );
}

/// A can of radius 30 mm and height 120 mm, sampled densely on its surface: its simplified
/// hull stays within 2 mm or 5 % of its smallest width (3 mm) of the exact hull.
#[test]
fn a_dense_can_is_simplified_within_the_error_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (r, h) = (0.03, 0.06);
    let points: Vec<DVec3> = (0..20_000)
        .map(|_| {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let (z, rho) = if rng.random_bool(0.7) {
                (rng.random_range(-h..h), r)
            } else {
                (
                    if rng.random_bool(0.5) { h } else { -h },
                    r * rng.random::<f64>().sqrt(),
                )
            };
            DVec3::new(rho * a.cos(), rho * a.sin(), z)
        })
        .collect();
    let hull = ConvexHull::build(&points, &HullSettings::default()).unwrap();
    assert!(!hull.is_exact);
    assert!(
        (hull.size_m - 2.0 * r).abs() < 0.003,
        "size {}",
        hull.size_m
    );
    assert!(
        (hull.tolerance_m - 0.003).abs() < 2e-4,
        "bound {}",
        hull.tolerance_m
    );
    let exact = ConvexPolyhedron::from_convex_hull(&points).unwrap();
    let excess = hull
        .vertices()
        .iter()
        .map(|v| exact.distance_to_local_point(*v, true))
        .fold(0.0, f64::max);
    assert!(
        excess <= hull.tolerance_m + 1e-9,
        "{excess} m beyond the can's hull"
    );
    for p in &points {
        assert!(hull.distance_to_point(*p) <= 1e-9);
    }
}
