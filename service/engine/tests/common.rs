//! Fixtures shared by the engine's integration tests: the robots of robots/ and random draws.
#![allow(dead_code)]

use cik_engine::{Robot, RobotModel};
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

/// A configuration drawn uniformly inside the limits (unbounded joints in [-pi, pi]).
pub fn random_q(model: &RobotModel, rng: &mut ChaCha8Rng) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower.max(-3.1)..=j.upper.min(3.1)))
        .collect()
}
