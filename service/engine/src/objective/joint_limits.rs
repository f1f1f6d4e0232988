//! `JointLimits`: a soft penalty that rises in the band next to each joint's limits.

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// `sum_i u_i^2`, where `u_i` in `[0, 1]` is how far joint `i` has entered the band of width
/// `band` (a fraction of its range) next to either limit. Zero in the interior and 1 per joint
/// at a limit, so it is already on the groove's scale. Joints without finite limits are skipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Band width as a fraction of the joint's range.
    pub band: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self { band: 0.1 }
    }
}

impl ObjectiveTerm for JointLimits {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let mut value = 0.0;
        for ((joint, &q), g) in ctx.model.joints().iter().zip(ctx.q).zip(grad.iter_mut()) {
            if let Some((u, du)) = joint.limit_band(q, self.band) {
                value += u * u;
                *g += weight * 2.0 * u * du;
            }
        }
        value
    }
}
