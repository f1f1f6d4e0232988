//! What a solve reports: how the optimizer ended, the objective, and the pose errors.

use crate::objective::TermValues;
use crate::optimizer::Termination;

/// Outcome of a successful solve. Not converging in budget is a status, not an error: the
/// output is still the best point found, inside every limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveStatus {
    /// Converged, iteration cap or time cap.
    pub termination: Termination,
    /// Optimizer iterations.
    pub iterations: usize,
    /// Objective evaluations (each with its gradient).
    pub evaluations: usize,
    /// Objective at the output.
    pub objective: f64,
    /// Unweighted value of each term at the output.
    pub terms: TermValues,
    /// Largest tip position error over the chains (m).
    pub position_error_m: f64,
    /// Largest tip rotation error over the chains (rad).
    pub rotation_error_rad: f64,
    /// A chain's position goal lies beyond the chain's reach (the sum of its joint-to-joint
    /// offsets from its first moving joint, plus its prismatic travel): no configuration
    /// reaches it. Nothing else sets it.
    pub out_of_reach: bool,
    /// A collision term holds a tip back from its goal: the tip is not at the goal
    /// (`at_goal_m`, `at_goal_rad`), the step was not lagging, and moving along the pose
    /// terms' descent direction raises the self- and environment-collision terms at least
    /// half as fast as it lowers the pose terms (see `SolverSettings::at_goal_m`).
    pub blocked: bool,
    /// The velocity bound cut the step: a joint moved its whole `v_max * dt` and the
    /// objective's gradient at the output points on past that bound.
    pub lagging: bool,
    /// The optimizer produced a non-finite point and the previous solution was kept.
    pub fell_back: bool,
    /// Smallest distance from a link capsule to an obstacle within the broad-phase margin at
    /// the output (m); `+inf` when none is within it. Negative means overlap.
    pub min_distance_m: f64,
    /// Smallest distance between two link capsules the self-collision term checks (m).
    pub self_distance_m: f64,
}
