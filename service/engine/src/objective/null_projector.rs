//! `Objective::update_null_projector`: the projector onto the tips' null space, `I - J^T (J
//! J^T)^-1 J` with `J` the chains' stacked tip Jacobians at the last solution, frozen for the
//! solve for the terms and the estimate that act in that null space.

use super::total::Objective;
use crate::optimizer::{cholesky_factor, cholesky_substitute};

/// Chains whose stacked Jacobian is projected with a stack buffer; a robot with more has no
/// projector (the null-space terms then act in no direction, the estimate's floor in all).
pub(super) const MAX_CHAINS_PROJECTED: usize = 4;

impl Objective {
    /// Computes the projector onto the tips' null space from the chains' Jacobians at the
    /// last evaluation (the last solution's, as a solve starts), `n x n`, row-major,
    /// symmetric; zero on an arm with no more joints than its tips' pose coordinates.
    /// Without one (`J J^T` singular, or more than four chains)
    /// [`Objective::null_projector`] is `None`. (At the warm start instead, measured: the
    /// same figures, and jerkier without the smoothness terms on iiwa7.) Allocation-free.
    pub fn update_null_projector(&mut self) {
        let n = self.history.q1.len();
        let m = 6 * self.chains.len();
        self.null_projector_valid = false;
        if self.chains.len() > MAX_CHAINS_PROJECTED {
            return;
        }
        let (rows, gram, solved) = &mut self.null_space_scratch;
        for (c, chain) in self.chains.iter().enumerate() {
            for (i, column) in chain.jacobian.iter().enumerate() {
                for (r, v) in column.iter().enumerate() {
                    rows[(6 * c + r) * n + i] = *v;
                }
            }
        }
        let mut trace = 0.0;
        for a in 0..m {
            for b in 0..=a {
                let v: f64 = (0..n).map(|i| rows[a * n + i] * rows[b * n + i]).sum();
                gram[a * m + b] = v;
                if a == b {
                    trace += v;
                }
            }
        }
        if !(trace > 0.0 && cholesky_factor(gram, m, 1e-9 * trace / m as f64)) {
            return;
        }
        // solved = (J J^T)^-1 J, one column of J at a time.
        let mut column = [0.0; 6 * MAX_CHAINS_PROJECTED];
        for i in 0..n {
            for r in 0..m {
                column[r] = rows[r * n + i];
            }
            cholesky_substitute(gram, &mut column[..m], m);
            for r in 0..m {
                solved[r * n + i] = column[r];
            }
        }
        let p = &mut self.null_projector;
        if n <= m {
            // J has full row rank and no more columns: no null space, exactly.
            p.fill(0.0);
            self.null_projector_valid = true;
            return;
        }
        for i in 0..n {
            for k in 0..=i {
                let range: f64 = (0..m).map(|r| rows[r * n + i] * solved[r * n + k]).sum();
                let v = if i == k { 1.0 } else { 0.0 } - range;
                p[i * n + k] = v;
                p[k * n + i] = v;
            }
        }
        self.null_projector_valid = true;
    }

    /// The projector of the last [`Objective::update_null_projector`] (`n x n`, row-major),
    /// if there is one.
    #[must_use]
    pub fn null_projector(&self) -> Option<&[f64]> {
        self.null_projector_valid
            .then_some(self.null_projector.as_slice())
    }
}
