//! `MinJerk`: groove of the third difference `|q - 3 q1 + 3 q2 - q3|` over the history.

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// Joint jerk as the third difference over the history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinJerk {
    /// Groove over the difference norm (rad).
    pub groove: Groove,
}

impl Default for MinJerk {
    fn default() -> Self {
        Self {
            groove: Groove::POSE,
        }
    }
}

impl ObjectiveTerm for MinJerk {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let h = ctx.history;
        let d = |i: usize| ctx.q[i] - 3.0 * h.q1[i] + 3.0 * h.q2[i] - h.q3[i];
        super::min_acceleration::difference_term(&self.groove, ctx.q.len(), d, weight, grad)
    }
}
