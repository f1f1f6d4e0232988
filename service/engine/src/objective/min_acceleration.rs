//! `MinAcceleration`: groove of the second difference `|q - 2 q1 + q2|` over the history.

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// Joint acceleration as the second difference over the history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinAcceleration {
    /// Groove over the difference norm (rad).
    pub groove: Groove,
}

impl Default for MinAcceleration {
    fn default() -> Self {
        Self {
            groove: Groove::POSE,
        }
    }
}

impl ObjectiveTerm for MinAcceleration {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let h = ctx.history;
        let d = |i: usize| ctx.q[i] - 2.0 * h.q1[i] + h.q2[i];
        difference_term(&self.groove, ctx.q.len(), d, weight, grad)
    }
}

/// `groove(|d|)` for a finite difference `d(q)` whose derivative in `q` is the identity:
/// the shared core of the velocity, acceleration and jerk terms.
#[inline]
pub(crate) fn difference_term(
    groove: &Groove,
    n: usize,
    d: impl Fn(usize) -> f64,
    weight: f64,
    grad: &mut [f64],
) -> f64 {
    let norm = (0..n).map(|i| d(i) * d(i)).sum::<f64>().sqrt();
    let (v, ratio) = groove.value_and_ratio(norm);
    let s = weight * ratio;
    for (i, g) in grad.iter_mut().enumerate().take(n) {
        *g += s * d(i);
    }
    v
}
