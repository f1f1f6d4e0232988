//! Box-constrained minimisation over slices and a callback: the solver's numerical core.
//!
//! The optimizer knows nothing of robots. It sees `f(x, grad) -> value`, bounds and a budget,
//! and keeps all its buffers in a workspace allocated once.

mod cholesky;
mod projected_lbfgs;

pub(crate) use cholesky::{cholesky_factor, cholesky_solve, cholesky_substitute};

pub use projected_lbfgs::ProjectedLbfgs;

use std::time::{Duration, Instant};

/// How a minimisation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The projected gradient or the step fell below tolerance.
    Converged,
    /// The iteration cap was reached.
    IterationCap,
    /// The time cap was reached.
    TimeCap,
}

/// Per-call limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Most iterations (gradient evaluations after the first).
    pub max_iterations: usize,
    /// Wall-clock cap, checked between iterations.
    pub max_time: Option<Duration>,
    /// Start of the call (the time cap counts from here).
    pub started: Instant,
}

/// Outcome of one minimisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerReport {
    /// Why it stopped.
    pub termination: Termination,
    /// Iterations taken.
    pub iterations: usize,
    /// Objective evaluations (with gradient).
    pub evaluations: usize,
    /// Objective at the returned point.
    pub value: f64,
}

/// A box-constrained minimiser with a reusable workspace.
pub trait BoxOptimizer {
    /// Minimises `f` over `lower <= x <= upper`, starting from (and writing the result to) `x`.
    ///
    /// `f(x, grad)` returns the value at `x` and writes the gradient. `x` is projected into the
    /// box first; the result is always inside it.
    fn minimize<F>(
        &mut self,
        f: F,
        x: &mut [f64],
        lower: &[f64],
        upper: &[f64],
        budget: Budget,
    ) -> OptimizerReport
    where
        F: FnMut(&[f64], &mut [f64]) -> f64;

    /// Gives the next calls an estimate `B0` of the objective's Hessian (`n x n`, row-major,
    /// symmetric, positive semi-definite), or `None` for none. A quasi-Newton method takes its
    /// inverse as the initial inverse Hessian, in place of a scaled identity; an optimizer
    /// that cannot use it ignores it (the default).
    fn set_initial_hessian(&mut self, _hessian: Option<&[f64]>) {}

    /// Drops whatever the optimizer carries from one call to the next (curvature memory), so
    /// that the next call starts afresh; called when the problem jumps (a solver reset).
    fn forget(&mut self) {}
}
