//! `EePosition`: groove of the distance (m) from each chain's tip to its goal position.

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// End-effector position error, summed over chains: `groove(|p_tip - p_goal|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EePosition {
    /// Groove over the distance in metres.
    pub groove: Groove,
}

impl Default for EePosition {
    fn default() -> Self {
        Self {
            groove: Groove::POSE,
        }
    }
}

impl ObjectiveTerm for EePosition {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let mut value = 0.0;
        for chain in ctx.chains {
            let e = chain.position - chain.goal_position;
            let (v, ratio) = self.groove.value_and_ratio(e.length());
            value += v;
            // d groove / dq = ratio * e . J_v
            let s = weight * ratio;
            for (g, col) in grad.iter_mut().zip(&chain.jacobian) {
                *g += s * (e.x * col[0] + e.y * col[1] + e.z * col[2]);
            }
        }
        value
    }
}
