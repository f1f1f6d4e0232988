//! `Solution`: one solution of the service as Python sees it, its status bits as properties.

use cik_client::SolutionFlags;
use pyo3::prelude::*;

use crate::convert::F64Array;

/// One solution of the service: joint positions answering a goal.
#[pyclass(frozen, module = "collisionik._native")]
#[derive(Debug, Clone)]
pub(crate) struct Solution {
    /// Joint positions (rad or m) in the robot's joint order, as a float64 array.
    #[pyo3(get)]
    q: F64Array,
    /// Sequence number of the goal this answers.
    #[pyo3(get)]
    goal_seq: u64,
    /// Solver cycle that produced it.
    #[pyo3(get)]
    cycle: u64,
    /// Time spent in the solver (s).
    #[pyo3(get)]
    solve_time_s: f64,
    /// Status bits (see the ``converged``, ``goal_rejected``, ... properties).
    #[pyo3(get)]
    flags: u32,
    /// Smallest link-obstacle distance within the 1 m margin (m); ``inf`` if none.
    #[pyo3(get)]
    min_distance_m: f64,
    /// Largest tip position error (m).
    #[pyo3(get)]
    position_error_m: f64,
    /// Largest tip rotation error (rad).
    #[pyo3(get)]
    rotation_error_rad: f64,
    /// Optimizer iterations.
    #[pyo3(get)]
    iterations: u32,
    /// The optimizer met its tolerance.
    #[pyo3(get)]
    converged: bool,
    /// The goal was rejected and the previous goal kept.
    #[pyo3(get)]
    goal_rejected: bool,
    /// A link is within 5 cm of an obstacle.
    #[pyo3(get)]
    near_collision: bool,
    /// No new goal arrived since the previous solution.
    #[pyo3(get)]
    stale_goal: bool,
    /// The goal lies beyond the arm's reach (best effort).
    #[pyo3(get)]
    out_of_reach: bool,
    /// The first solution from a configuration set with ``Client.set_configuration``.
    #[pyo3(get)]
    resynced: bool,
    /// A collision term holds the tip back from its goal.
    #[pyo3(get)]
    blocked: bool,
    /// The velocity bound cut the step: the arm is behind its goal.
    #[pyo3(get)]
    lagging: bool,
    /// Held, not solved: no goal since the start or the last configuration set.
    #[pyo3(get)]
    held: bool,
    /// A dead end was found: a way out is being planned (the solver keeps solving).
    #[pyo3(get)]
    escape_planning: bool,
    /// A planned way out is being followed; ``position_error_m`` is to the goal.
    #[pyo3(get)]
    escape_following: bool,
    /// No way out was found for the goal: the plain solver holds it.
    #[pyo3(get)]
    escape_failed: bool,
}

impl Solution {
    pub(crate) fn from_wire(s: &cik_client::Solution) -> Self {
        let has = |bit| s.flags.contains(bit);
        Self {
            q: F64Array(s.q().to_vec()),
            goal_seq: s.goal_seq,
            cycle: s.cycle,
            solve_time_s: s.solve_time_ns as f64 * 1e-9,
            flags: s.flags.0,
            min_distance_m: s.min_distance_m,
            position_error_m: s.position_error_m,
            rotation_error_rad: s.rotation_error_rad,
            iterations: s.iterations,
            converged: has(SolutionFlags::CONVERGED),
            goal_rejected: has(SolutionFlags::GOAL_REJECTED),
            near_collision: has(SolutionFlags::NEAR_COLLISION),
            stale_goal: has(SolutionFlags::STALE_GOAL),
            out_of_reach: has(SolutionFlags::OUT_OF_REACH),
            resynced: has(SolutionFlags::RESYNCED),
            blocked: has(SolutionFlags::BLOCKED),
            lagging: has(SolutionFlags::LAGGING),
            held: has(SolutionFlags::HELD),
            escape_planning: has(SolutionFlags::ESCAPE_PLANNING),
            escape_following: has(SolutionFlags::ESCAPE_FOLLOWING),
            escape_failed: has(SolutionFlags::ESCAPE_FAILED),
        }
    }
}

#[pymethods]
impl Solution {
    fn __repr__(&self) -> String {
        format!(
            "Solution(goal_seq={}, q={:?}, solve_time_s={:.6}, min_distance_m={:.4}, flags={:#x})",
            self.goal_seq, self.q.0, self.solve_time_s, self.min_distance_m, self.flags
        )
    }
}
