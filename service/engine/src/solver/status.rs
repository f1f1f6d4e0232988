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
    /// The optimizer converged but the position error exceeds the out-of-reach threshold.
    pub out_of_reach: bool,
    /// The optimizer produced a non-finite point and the previous solution was kept.
    pub fell_back: bool,
    /// Smallest distance from a link capsule to an obstacle within the broad-phase margin at
    /// the output (m); `+inf` when none is within it. Negative means overlap.
    pub min_distance_m: f64,
    /// Smallest distance between two link capsules the self-collision term checks (m).
    pub self_distance_m: f64,
}
