//! Capsule-cylinder and capsule-box proximity against parry's own exact queries on its
//! `Capsule`, `Cylinder` and `Cuboid`: the distance when apart (`query::distance`), the signed
//! depth when the shapes overlap (`query::contact`), and witnesses and normal that reproduce
//! the distance.

use std::f64::consts::FRAC_PI_2;

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{ObstacleShape, Pose, capsule_obstacle};
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query;
use parry3d_f64::shape::{Capsule, Cuboid, Cylinder, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn unit_quat(rng: &mut ChaCha8Rng) -> DQuat {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let w: f64 = rng.random_range(-1.0..1.0);
        let q = DQuat::from_xyzw(v.x, v.y, v.z, w);
        if q.length() > 0.1 {
            return q.normalize();
        }
    }
}

fn point(rng: &mut ChaCha8Rng, half_m: f64) -> DVec3 {
    DVec3::new(
        rng.random_range(-half_m..half_m),
        rng.random_range(-half_m..half_m),
        rng.random_range(-half_m..half_m),
    )
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Cylinder,
    Box,
}

struct Case {
    a: DVec3,
    b: DVec3,
    capsule_radius_m: f64,
    shape: ObstacleShape,
    pose: Pose,
    ppose: PPose,
}

impl Case {
    fn random(kind: Kind, rng: &mut ChaCha8Rng, spread_m: f64) -> Self {
        let q = unit_quat(rng);
        let centre = point(rng, 0.5);
        let pose = Pose::from_quat(q, centre);
        let a = centre + point(rng, spread_m);
        // Some cores are points (a sphere), the rest up to 0.6 m long.
        let b = if rng.random_bool(0.1) {
            a
        } else {
            a + point(rng, 0.3)
        };
        let capsule_radius_m = rng.random_range(0.01..0.08);
        let shape = match kind {
            Kind::Cylinder => ObstacleShape::Cylinder {
                half_height_m: rng.random_range(0.02..0.3),
                radius_m: rng.random_range(0.01..0.2),
            },
            Kind::Box => ObstacleShape::Box {
                half_extents_m: DVec3::new(
                    rng.random_range(0.005..0.3),
                    rng.random_range(0.005..0.3),
                    rng.random_range(0.005..0.3),
                ),
            },
        };
        Self {
            a,
            b,
            capsule_radius_m,
            shape,
            pose,
            ppose: PPose::from_parts(centre, q),
        }
    }

    /// parry's signed distance: `distance` apart, minus the `contact` depth when overlapping.
    fn reference(&self) -> f64 {
        let capsule = Capsule::new(self.a, self.b, self.capsule_radius_m);
        let (obstacle, pose): (Box<dyn Shape>, PPose) = match self.shape {
            // parry's cylinder lies along y; ours along z.
            ObstacleShape::Cylinder {
                half_height_m,
                radius_m,
            } => (
                Box::new(Cylinder::new(half_height_m, radius_m)),
                PPose::from_parts(
                    self.ppose.translation,
                    self.ppose.rotation * DQuat::from_rotation_x(FRAC_PI_2),
                ),
            ),
            ObstacleShape::Box { half_extents_m } => {
                (Box::new(Cuboid::new(half_extents_m)), self.ppose)
            }
            _ => unreachable!("only cylinders and boxes"),
        };
        let d = query::distance(&PPose::IDENTITY, &capsule, &pose, obstacle.as_ref())
            .unwrap()
            .distance;
        if d > 0.0 {
            return d;
        }
        query::contact(&PPose::IDENTITY, &capsule, &pose, obstacle.as_ref(), 0.0)
            .unwrap()
            .expect("overlapping shapes are in contact")
            .dist
    }

    fn ours(&self) -> cik_engine::Proximity {
        capsule_obstacle(
            self.a,
            self.b,
            self.capsule_radius_m,
            &self.shape,
            &self.pose,
            &self.ppose,
            10.0,
        )
        .expect("within the margin")
    }

    /// Whether the local point is on the obstacle's surface.
    fn on_surface(&self, local: DVec3) -> bool {
        match self.shape {
            ObstacleShape::Cylinder {
                half_height_m: h,
                radius_m: r,
            } => {
                let (z, rho) = (local.z.abs(), local.truncate().length());
                z <= h + 1e-9 && rho <= r + 1e-9 && (z >= h - 1e-9 || rho >= r - 1e-9)
            }
            ObstacleShape::Box { half_extents_m } => {
                (local.abs() - half_extents_m).max_element().abs() <= 1e-9
            }
            _ => unreachable!("only cylinders and boxes"),
        }
    }

    /// The least distance from the core's points to the box (exact for points) at 2001
    /// places along the core, less the capsule radius; `+inf` for other shapes.
    fn sampled_box_distance_m(&self) -> f64 {
        let ObstacleShape::Box { half_extents_m: h } = self.shape else {
            return f64::INFINITY;
        };
        let inv = self.pose.inverse();
        let (la, lb) = (inv.transform_point(self.a), inv.transform_point(self.b));
        (0..=2000)
            .map(|j| {
                let q = la.lerp(lb, f64::from(j) / 2000.0);
                q.distance(q.clamp(-h, h))
            })
            .fold(f64::INFINITY, f64::min)
            - self.capsule_radius_m
    }
}

/// `cases` random pairs of `kind`: ours against parry's within `depth_tol_m` when
/// overlapping; apart, never below parry's by more than `apart_tol_m` (its GJK stops within a
/// tolerance) and never above it.
fn check(kind: Kind, seed: u64, cases: usize, apart_tol_m: f64, depth_tol_m: f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut apart, mut shell, mut core) = (0, 0, 0);
    for i in 0..cases {
        // Wide spreads give distant pairs, narrow ones overlapping cores.
        let spread = if i % 2 == 0 { 0.8 } else { 0.15 };
        let case = Case::random(kind, &mut rng, spread);
        let reference = case.reference();
        let p = case.ours();
        // The witnesses and normal give back the distance (what the gradient builds on).
        let from_witness = p.normal.dot(p.link_point - p.obstacle_point) - p.radius_sum_m;
        assert!(
            (from_witness - p.distance_m).abs() < 1e-9,
            "case {i}: witnesses give {from_witness}, distance {}",
            p.distance_m
        );
        assert!((p.normal.length() - 1.0).abs() < 1e-9);
        let core_depth = p.distance_m + case.capsule_radius_m;
        if reference > 0.0 {
            // Apart, the witnesses are real points of the core and of the obstacle's
            // surface, so ours is never below the true distance.
            let local = case.pose.inverse().transform_point(p.obstacle_point);
            assert!(
                case.on_surface(local),
                "case {i}: obstacle witness {local} is not on the surface"
            );
            let (_, on_core) = cik_engine::closest_on_segment(case.a, case.b, p.link_point);
            assert!(
                on_core.distance(p.link_point) < 1e-9,
                "case {i}: link witness off the core"
            );
            assert!(
                p.distance_m <= reference + 1e-9 && p.distance_m >= reference - apart_tol_m,
                "case {i}: ours {} parry {reference}",
                p.distance_m
            );
            let sampled = case.sampled_box_distance_m();
            assert!(
                p.distance_m <= sampled + 1e-12,
                "case {i}: ours {} above the sampled {sampled}",
                p.distance_m
            );
        } else {
            assert!(
                (p.distance_m - reference).abs() < depth_tol_m,
                "case {i}: ours {} parry {reference} (core {core_depth})",
                p.distance_m
            );
        }
        if reference > 0.0 {
            apart += 1;
        } else if core_depth > 0.0 {
            shell += 1;
        } else {
            core += 1;
        }
    }
    assert!(
        apart > 500 && shell > 200 && core > 200,
        "apart {apart}, capsule overlaps {shell}, core overlaps {core}: too few of a kind"
    );
}

#[test]
fn cylinder_distance_and_depth_match_parry_over_random_poses() {
    // The cylinder's depth is refined numerically (golden section).
    check(Kind::Cylinder, 17, 40000, 5e-5, 2e-5);
}

#[test]
fn box_distance_and_depth_match_parry_over_random_poses() {
    // Closed form both apart and overlapping.
    check(Kind::Box, 18, 40000, 5e-5, 1e-7);
}
