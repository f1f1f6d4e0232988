//! Per-obstacle padding: a sphere swept through the UR5's forearm is kept at least its padding
//! away, measured by parry's exact distance between the link capsules and the (unpadded)
//! sphere, and the solver's minimum distance is that distance minus the padding.

mod common;

use cik_engine::glam::{DMat3, DVec3};
use cik_engine::{EeGoal, Kinematics, Obstacle, ObstacleShape, Pose, Solver};
use common::{robot, solver_10ms};
use parry3d_f64::math::Pose as PPose;
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule};

const RADIUS_M: f64 = 0.05;

/// parry's smallest distance from any link capsule at `q` to the bare sphere at `centre`.
fn true_distance_m(solver: &Solver, q: &[f64], centre: DVec3) -> f64 {
    let model = solver.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, q).unwrap();
    solver
        .scene()
        .capsules()
        .iter()
        .map(|c| {
            let (a, b) = c.world_segment(kin.link_pose(c.link));
            query::distance(
                &PPose::IDENTITY,
                &Capsule::new(a, b, c.radius_m),
                &PPose::from_translation(centre),
                &Ball::new(RADIUS_M),
            )
            .unwrap()
            .distance
        })
        .fold(f64::INFINITY, f64::min)
}

/// Sweeps the sphere, padded by `padding_m`, through the forearm at 5 mm per solve; returns
/// the closest true distance and checks the solver's reported distances against it.
fn sweep(padding_m: f64) -> f64 {
    let r = robot("ur5");
    let mut solver = solver_10ms(&r);
    let start = r.config.start.clone();
    let model = solver.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, &start).unwrap();
    let forearm = model.link_id("forearm_link").unwrap();
    let (a, b) = solver
        .scene()
        .capsules()
        .iter()
        .find(|c| c.link == forearm)
        .unwrap()
        .world_segment(kin.link_pose(forearm));
    let target = (a + b) * 0.5;
    let dir = DVec3::new(0.0, 1.0, 0.2).normalize();
    let from = target - dir * 0.6;
    solver
        .scene_mut()
        .add(Obstacle {
            id: 1,
            shape: ObstacleShape::Sphere { radius_m: RADIUS_M },
            pose: Pose::new(DMat3::IDENTITY, from),
            padding_m,
            touch_links: cik_engine::TouchLinks::NONE,
        })
        .unwrap();
    let mut q = vec![0.0; 6];
    let mut closest = f64::INFINITY;
    for k in 0..240 {
        let centre = from + dir * (0.005 * k as f64);
        solver
            .scene_mut()
            .set_pose(1, Pose::new(DMat3::IDENTITY, centre))
            .unwrap();
        let s = solver.solve(&[EeGoal::HOLD_START], &mut q).unwrap();
        let d = true_distance_m(&solver, &q, centre);
        if s.min_distance_m.is_finite() {
            assert!(
                (s.min_distance_m - (d - padding_m)).abs() < 1e-6,
                "solve {k}: reported {} m, parry {d} m less the padding {padding_m} m",
                s.min_distance_m
            );
        }
        closest = closest.min(d);
    }
    closest
}

#[test]
fn a_padded_sphere_is_kept_its_padding_away() {
    let bare = sweep(0.0);
    assert!((0.0..0.05).contains(&bare), "bare sphere: closest {bare} m");
    for padding_m in [0.03, 0.08] {
        let padded = sweep(padding_m);
        assert!(
            padded >= padding_m,
            "padding {padding_m} m: the arm came within {padded} m"
        );
        // The padding adds to the clearance the term keeps, no more and no less.
        assert!(
            (padded - padding_m - bare).abs() < 0.01,
            "padding {padding_m} m: closest {padded} m, bare {bare} m"
        );
        eprintln!("padding {padding_m} m: closest {padded} m (bare: {bare} m)");
    }
}
