//! `NullVelocity`: groove of the joint step's share in the tips' null space, `|P (q - q1)|`.

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// The joint step from the previous solution projected onto the tips' null space (`P` frozen
/// at the solve's start, see [`crate::Objective::update_null_projector`]), `groove(|P (q -
/// q1)|)`: a redundant arm's self-motion pays for its speed, the tips' motion does not. Without
/// it the joint acceleration term alone keeps whatever velocity the null space has (its
/// optimum there is the constant-velocity continuation) until a joint limit or a
/// self-collision margin turns it back. Zero on an arm without a null space.
#[derive(Debug, Clone, PartialEq)]
pub struct NullVelocity {
    /// Groove over the projected step's norm (rad).
    pub groove: Groove,
    /// Scratch: the projected step `P (q - q1)` of an evaluation (`dof`).
    projected: Vec<f64>,
}

impl ObjectiveTerm for NullVelocity {
    fn build(build: &TermBuild<'_>) -> Self {
        Self {
            groove: Groove::POSE,
            projected: vec![0.0; build.dof],
        }
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let Some(p) = ctx.null_projector else {
            return 0.0;
        };
        let n = ctx.q.len();
        let h = ctx.history;
        for (i, x) in self.projected.iter_mut().enumerate().take(n) {
            *x = (0..n)
                .map(|k| p[i * n + k] * (ctx.q[k] - h.q1[k]))
                .sum::<f64>();
        }
        let projected = &self.projected[..n];
        let norm = projected.iter().map(|x| x.powi(2)).sum::<f64>().sqrt();
        let (v, ratio) = self.groove.value_and_ratio(norm);
        if ratio != 0.0 {
            // d |P x| / dx = P^T P x / |P x|, P symmetric (and a projector up to the rounding
            // of its factorisation, so P^T P is kept rather than taken as P).
            let s = weight * ratio;
            for (i, g) in grad.iter_mut().enumerate().take(n) {
                let pp: f64 = (0..n).map(|k| p[i * n + k] * projected[k]).sum();
                *g += s * pp;
            }
        }
        v
    }
}
