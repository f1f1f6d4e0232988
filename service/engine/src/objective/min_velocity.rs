//! `MinVelocity`: groove of the joint step `|q - q1|` (rad per solve) from the previous solution.

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// Joint velocity as the first difference over the history, `groove(|q - q1|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinVelocity {
    /// Groove over the step norm (rad).
    pub groove: Groove,
}

impl Default for MinVelocity {
    fn default() -> Self {
        Self {
            groove: Groove::POSE,
        }
    }
}

impl ObjectiveTerm for MinVelocity {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let h = ctx.history;
        let d = |i: usize| ctx.q[i] - h.q1[i];
        super::min_acceleration::difference_term(&self.groove, ctx.q.len(), d, weight, grad)
    }
}
