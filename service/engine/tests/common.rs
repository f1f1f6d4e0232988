//! Fixtures shared by the engine's integration tests: the robots of robots/ and random draws.
#![allow(dead_code)]

use cik_engine::glam::DVec3;
use cik_engine::{Robot, RobotModel, Solver, SolverSettings};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Every robot shipped in robots/.
pub const ROBOTS: [&str; 5] = ["ur5", "sawyer", "jaco7", "iiwa7", "hubo8"];

/// Loads `robots/<name>`.
pub fn robot(name: &str) -> Robot {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name);
    Robot::from_dir(&dir).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The default solver of `robot` at a 10 ms step.
pub fn solver_10ms(robot: &Robot) -> Solver {
    Solver::for_robot(
        robot,
        SolverSettings {
            dt_s: 0.01,
            ..SolverSettings::default()
        },
    )
    .unwrap()
}

/// A configuration drawn uniformly inside the limits (unbounded joints in [-pi, pi]).
pub fn random_q(model: &RobotModel, rng: &mut ChaCha8Rng) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower.max(-3.1)..=j.upper.min(3.1)))
        .collect()
}

/// Gradient of `f` at `q` by fourth-order central differences with step `h`.
pub fn fourth_order_gradient(q: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> f64) -> Vec<f64> {
    (0..q.len())
        .map(|i| {
            let mut at = |dx: f64| {
                let mut qd = q.to_vec();
                qd[i] += dx;
                f(&qd)
            };
            (-at(2.0 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2.0 * h)) / (12.0 * h)
        })
        .collect()
}

/// `(|analytic - reference|, |reference|)`: the pieces of a relative gradient error.
pub fn error_and_scale(analytic: &[f64], reference: &[f64]) -> (f64, f64) {
    let diff = analytic
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let scale = reference.iter().map(|v| v * v).sum::<f64>().sqrt();
    (diff, scale)
}

/// A closed U-shaped channel, open along +z (20 cm wide, 16 cm tall, 8 cm deep, walls
/// 3 cm): non-convex, its notch outside the mesh and inside its hull.
pub fn channel_mesh() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let profile = [
        (-0.1, -0.08),
        (0.1, -0.08),
        (0.1, 0.08),
        (0.07, 0.08),
        (0.07, -0.05),
        (-0.07, -0.05),
        (-0.07, 0.08),
        (-0.1, 0.08),
    ];
    let n = profile.len() as u32;
    let v = [-0.04, 0.04]
        .iter()
        .flat_map(|y| profile.iter().map(move |(x, z)| DVec3::new(*x, *y, *z)))
        .collect();
    let mut t: Vec<[u32; 3]> = (0..n)
        .flat_map(|i| {
            let j = (i + 1) % n;
            [[i, j, n + j], [i, n + j, n + i]]
        })
        .collect();
    // The caps as convex pieces of the profile: the floor and the two walls.
    for [a, b, c, d] in [[0, 1, 4, 5], [1, 2, 3, 4], [5, 6, 7, 0]] {
        t.extend([
            [a, c, b],
            [a, d, c],
            [n + a, n + b, n + c],
            [n + a, n + c, n + d],
        ]);
    }
    (v, t)
}
