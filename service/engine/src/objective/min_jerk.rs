//! `MinJerk`: groove of the third difference `|q - 3 q1 + 3 q2 - q3|` over the history.

use crate::groove::Groove;

use super::EvalContext;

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

impl MinJerk {
    /// Adds `weight * d value / dq` to `grad` and returns the unweighted value.
    pub(crate) fn eval(&self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let h = ctx.history;
        let d = |i: usize| ctx.q[i] - 3.0 * h.q1[i] + 3.0 * h.q2[i] - h.q3[i];
        super::min_acceleration::difference_term(&self.groove, ctx.q.len(), d, weight, grad)
    }
}
