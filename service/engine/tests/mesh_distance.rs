//! Triangle-mesh obstacles against parry's exact distance to the mesh itself (its `TriMesh`)
//! and a winding-number inside test: over random capsules, apart and overlapping, the one hull
//! and the convex parts never report more clearance than the mesh has, report overlap
//! whenever the capsule reaches into the mesh, and are no looser than their error bound
//! allows; the mesh checks refuse what they must, typed; links allowed to touch an obstacle
//! drop out of the scene's pairs and minimum distance while the others stay.

use std::f64::consts::PI;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    CollisionScene, DecomposeSettings, HullSettings, Kinematics, MeshBuildError, Obstacle,
    ObstacleShape, Pose, SceneSettings, TouchLinks, TriangleMesh, capsule_obstacle,
    fit_link_capsules,
};
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query;
use parry3d_f64::shape::{Capsule, ConvexPolyhedron, TriMesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;

/// A closed, non-convex "lumpy ball": a latitude-longitude sphere whose vertices lie at random
/// radii (outward-facing triangles, counter-clockwise seen from outside).
fn lumpy_ball(rng: &mut ChaCha8Rng, rings: u32, sectors: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut v = vec![DVec3::Z * rng.random_range(0.06..0.14)];
    for i in 1..rings {
        let theta = PI * f64::from(i) / f64::from(rings);
        for j in 0..sectors {
            let phi = 2.0 * PI * f64::from(j) / f64::from(sectors);
            let r = rng.random_range(0.05..0.15);
            v.push(
                DVec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ) * r,
            );
        }
    }
    v.push(DVec3::NEG_Z * rng.random_range(0.06..0.14));
    let south = v.len() as u32 - 1;
    let at = |i: u32, j: u32| 1 + (i - 1) * sectors + j % sectors;
    let mut t = Vec::new();
    for j in 0..sectors {
        t.push([0, at(1, j), at(1, j + 1)]);
        t.push([south, at(rings - 1, j + 1), at(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..sectors {
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
            t.push([a, c, d]);
            t.push([a, d, b]);
        }
    }
    (v, t)
}

/// Whether `p` is inside the closed mesh: its winding number (the triangles' solid angles
/// seen from `p`, over 4 pi) is one inside and zero outside.
fn inside(v: &[DVec3], t: &[[u32; 3]], p: DVec3) -> bool {
    let omega: f64 = t
        .iter()
        .map(|tri| {
            let [a, b, c] = tri.map(|i| v[i as usize] - p);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let num = a.dot(b.cross(c));
            let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
            2.0 * num.atan2(den)
        })
        .sum();
    (omega / (4.0 * PI)).abs() > 0.5
}

fn unit_quat(rng: &mut ChaCha8Rng) -> DQuat {
    let v = DVec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    DQuat::from_xyzw(v.x, v.y, v.z, rng.random_range(-1.0..1.0)).normalize()
}

#[test]
fn mesh_hulls_and_parts_never_overstate_the_clearance_to_the_mesh() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (mut apart, mut overlapping) = (0, 0);
    for m in 0..6 {
        let (v, t) = lumpy_ball(&mut rng, 8, 12);
        let mesh = TriangleMesh::new(v.clone(), t.clone()).unwrap();
        let hull = mesh.hull(&HullSettings::default()).unwrap();
        let parts = mesh.convex_parts(&DecomposeSettings::default()).unwrap();
        let excess = parts
            .iter()
            .map(|p| p.excess_m)
            .fold(hull.excess_m, f64::max);
        let exact = ConvexPolyhedron::from_convex_hull(&v).unwrap();
        let trimesh = TriMesh::new(v.clone(), t.clone()).unwrap();
        let shapes = [
            ("hull", ObstacleShape::hull(hull)),
            ("parts", ObstacleShape::Convex(parts.into())),
        ];
        let q = unit_quat(&mut rng);
        let centre = DVec3::new(0.3, -0.2, 0.5);
        let (pose, ppose) = (Pose::from_quat(q, centre), PPose::from_parts(centre, q));
        for i in 0..1500 {
            // Capsules from well outside to deep inside, some reduced to spheres.
            let spread = [0.35, 0.2, 0.1][i % 3];
            let local_a = DVec3::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            );
            let local_b = if rng.random_bool(0.1) {
                local_a
            } else {
                local_a + (DVec3::new(rng.random(), rng.random(), rng.random()) - 0.5) * 0.3
            };
            let radius = rng.random_range(0.005..0.05);
            let (a, b) = (pose.transform_point(local_a), pose.transform_point(local_b));
            let capsule = Capsule::new(a, b, radius);
            let to_mesh = query::distance(&PPose::IDENTITY, &capsule, &ppose, &trimesh)
                .unwrap()
                .distance;
            let into = to_mesh <= 0.0 || inside(&v, &t, local_a) || inside(&v, &t, local_b);
            let to_exact_hull = query::distance(&PPose::IDENTITY, &capsule, &ppose, &exact)
                .unwrap()
                .distance;
            for (name, shape) in &shapes {
                let ours = capsule_obstacle(a, b, radius, shape, &pose, &ppose, 10.0)
                    .expect("within the margin")
                    .distance_m;
                let case = format!("mesh {m} case {i} {name}");
                if into {
                    assert!(ours <= 1e-9, "{case}: reaches into the mesh, ours {ours}");
                } else {
                    assert!(
                        ours <= to_mesh + 1e-7,
                        "{case}: ours {ours} > the mesh's {to_mesh}"
                    );
                }
                // Never looser than the error bound beyond the exact hull of the vertices
                // (every part lies inside that hull grown by its excess, and a flat part's
                // thickening of 1e-4 of the mesh's size).
                if to_exact_hull > 0.0 {
                    assert!(
                        ours >= to_exact_hull - excess - 1e-4,
                        "{case}: ours {ours}, exact hull {to_exact_hull}, excess {excess}"
                    );
                }
            }
            if into {
                overlapping += 1;
            } else {
                apart += 1;
            }
        }
    }
    assert!(
        apart > 1500 && overlapping > 1500,
        "{apart} apart, {overlapping} overlapping"
    );
}

#[test]
fn convex_parts_keep_a_non_convex_meshs_notch_free_and_hold_every_triangle() {
    let (v, t) = common::channel_mesh();
    let mesh = TriangleMesh::new(v.clone(), t.clone()).unwrap();
    let parts = mesh.convex_parts(&DecomposeSettings::default()).unwrap();
    assert!(parts.len() >= 2, "{} parts", parts.len());
    // Every triangle, sampled densely, lies inside some part.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (k, tri) in t.iter().enumerate() {
        let [a, b, c] = tri.map(|i| v[i as usize]);
        for _ in 0..200 {
            let (mut s, mut r) = (rng.random::<f64>(), rng.random::<f64>());
            if s + r > 1.0 {
                (s, r) = (1.0 - s, 1.0 - r);
            }
            let p = a + (b - a) * s + (c - a) * r;
            let d = parts
                .iter()
                .map(|part| part.distance_to_point(p))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 1e-9, "triangle {k}: a point {d} m outside every part");
        }
    }
    // A ball of 2 cm in the middle of the notch touches neither the mesh nor the parts; the
    // one hull swallows it.
    let notch = DVec3::new(0.0, 0.0, 0.03);
    let nearest = parts
        .iter()
        .map(|p| p.distance_to_point(notch))
        .fold(f64::INFINITY, f64::min);
    assert!(nearest > 0.02, "the notch is {nearest} m from the parts");
    let hull = mesh.hull(&HullSettings::default()).unwrap();
    assert!(hull.distance_to_point(notch) < 0.0);
}

#[test]
fn malformed_meshes_are_typed_errors() {
    let (v, t) = common::channel_mesh();
    assert_eq!(
        TriangleMesh::new(Vec::new(), t.clone()).unwrap_err(),
        MeshBuildError::Empty
    );
    assert_eq!(
        TriangleMesh::new(v.clone(), Vec::new()).unwrap_err(),
        MeshBuildError::Empty
    );
    let mut bad = t.clone();
    bad[5] = [0, 1, 16];
    assert_eq!(
        TriangleMesh::new(v.clone(), bad).unwrap_err(),
        MeshBuildError::IndexOutOfRange { triangle: 5 }
    );
    let mut bad = t.clone();
    bad[7] = [3, 3, 4];
    assert_eq!(
        TriangleMesh::new(v.clone(), bad).unwrap_err(),
        MeshBuildError::DegenerateTriangle { triangle: 7 }
    );
    // Three distinct points on a line: zero area too.
    let line = vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0, DVec3::Y];
    assert_eq!(
        TriangleMesh::new(line, vec![[0, 1, 3], [0, 1, 2]]).unwrap_err(),
        MeshBuildError::DegenerateTriangle { triangle: 1 }
    );
    // A small but proper triangle is no degenerate one.
    let tiny = vec![DVec3::ZERO, DVec3::X * 1e-4, DVec3::Y * 1e-4];
    assert!(TriangleMesh::new(tiny, vec![[0, 1, 2]]).is_ok());
    for bad_value in [f64::NAN, f64::INFINITY] {
        let mut bad = v.clone();
        bad[2].y = bad_value;
        assert_eq!(
            TriangleMesh::new(bad, t.clone()).unwrap_err(),
            MeshBuildError::NotFinite { index: 2 }
        );
    }
    // A flat mesh has no hull.
    let flat = TriangleMesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]).unwrap();
    assert!(matches!(
        flat.hull(&HullSettings::default()),
        Err(MeshBuildError::Hull(_))
    ));
}

#[test]
fn links_allowed_to_touch_drop_out_of_the_pairs_and_the_minimum_distance() {
    let r = common::robot("ur5");
    let model = &r.model;
    let capsules = fit_link_capsules(model, |l| r.config.link_radius_m(l), |_| None);
    let mut kin = Kinematics::new(model);
    kin.update(model, &r.config.start).unwrap();
    let wrist = model.link_id("wrist_3_link").unwrap();
    let cap = capsules.iter().find(|c| c.link == wrist).unwrap();
    let (a, b) = cap.world_segment(kin.link_pose(wrist));
    // A ball on the wrist's capsule: overlapping the wrist, near its neighbours.
    let centre = (a + b) * 0.5;
    let ball = |touch_links| Obstacle {
        id: 1,
        shape: ObstacleShape::Sphere { radius_m: 0.03 },
        pose: Pose::new(DMat3::IDENTITY, centre),
        padding_m: 0.0,
        touch_links,
    };
    let settings = SceneSettings::default();
    let exact = |c: &cik_engine::LinkCapsule| {
        let (p, q) = c.world_segment(kin.link_pose(c.link));
        let (_, on) = cik_engine::closest_on_segment(p, q, centre);
        on.distance(centre) - c.radius_m - 0.03
    };
    let mut scene = CollisionScene::new(capsules.clone(), settings);
    scene.add(ball(TouchLinks::NONE)).unwrap();
    scene.update(&kin);
    assert!(
        scene.min_distance_m() < 0.0,
        "the ball must overlap the wrist"
    );
    assert!(scene.pairs().iter().any(|p| p.link == wrist));
    let mut scene = CollisionScene::new(capsules.clone(), settings);
    scene.add(ball(TouchLinks::of(&[wrist]).unwrap())).unwrap();
    scene.update(&kin);
    assert!(scene.pairs().iter().all(|p| p.link != wrist));
    // The minimum is the closest of the other links, as the exact distances give it.
    let others = capsules
        .iter()
        .filter(|c| c.link != wrist)
        .map(exact)
        .fold(f64::INFINITY, f64::min);
    assert!(
        (scene.min_distance_m() - others).abs() < 1e-9,
        "{} vs {others}",
        scene.min_distance_m()
    );
    assert!(!scene.pairs().is_empty(), "the neighbours keep their pairs");
    assert_eq!(TouchLinks::of(&[64]), None);
}
