//! The Hessian start (`SolverSettings::hessian_start`) changes how fast a solve converges,
//! not where: along BENCH.md's lissajous through the spheres4 scene, with and without it.

mod common;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Obstacle, ObstacleShape, Pose, Solver, SolverSettings, TouchLinks};
use common::robot;

/// Solves `instants` goals of the lissajous (period 400) among the robot's spheres4 scene;
/// returns the outputs, the total iterations and the closest obstacle distance (m).
fn run(name: &str, hessian_start: bool, instants: usize) -> (Vec<Vec<f64>>, usize, f64) {
    let robot = robot(name);
    let settings = SolverSettings {
        dt_s: 0.01,
        max_time_s: None,
        hessian_start,
        ..SolverSettings::default()
    };
    let mut solver = Solver::for_robot(&robot, settings).unwrap();
    let scene = robot.config.scene.iter().find(|s| s.name == "spheres4");
    for (i, sphere) in scene.expect("a spheres4 scene").sphere.iter().enumerate() {
        let obstacle = Obstacle {
            padding_m: 0.0,
            touch_links: TouchLinks::NONE,
            id: u32::try_from(i).unwrap(),
            shape: ObstacleShape::Sphere {
                radius_m: sphere.radius_m,
            },
            pose: Pose::new(DMat3::IDENTITY, DVec3::from_array(sphere.center_m)),
        };
        solver.scene_mut().add(obstacle).unwrap();
    }
    let w = std::f64::consts::TAU / 400.0;
    let mut q = vec![0.0; solver.current().len()];
    let (mut out, mut iterations, mut closest) = (Vec::new(), 0, f64::INFINITY);
    for k in 1..=instants {
        let t = w * k as f64;
        let offset = DVec3::new(
            0.10 * t.sin(),
            0.20 * (1.0 - t.cos()),
            0.10 * (2.0 * t).sin(),
        );
        let goal = EeGoal::relative(offset, DQuat::from_rotation_z(0.3 * t.sin()));
        let status = solver.solve(&[goal], &mut q).unwrap();
        iterations += status.iterations;
        closest = closest.min(status.min_distance_m);
        out.push(q.clone());
    }
    (out, iterations, closest)
}

#[test]
fn same_solutions_in_fewer_iterations_near_obstacles() {
    for name in ["ur5", "sawyer"] {
        let instants = 300;
        let (plain, plain_iterations, _) = run(name, false, instants);
        let (started, started_iterations, closest) = run(name, true, instants);
        // The path passes the spheres: the environment term is in play.
        assert!(closest < 0.1, "{name}: closest obstacle {closest} m");
        let largest = plain
            .iter()
            .zip(&started)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0f64, f64::max);
        assert!(largest < 1e-4, "{name}: outputs differ by {largest} rad");
        assert!(
            2 * started_iterations < plain_iterations,
            "{name}: {started_iterations} iterations with the start, {plain_iterations} without"
        );
    }
}
