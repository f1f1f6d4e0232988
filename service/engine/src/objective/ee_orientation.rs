//! `EeOrientation`: groove of the rotation angle (rad) between each chain's tip and its goal.

use glam::{DMat3, DQuat, DVec3};

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// End-effector orientation error, summed over chains: `groove(angle(R_tip R_goal^T))`.
///
/// The angle is read from the relative quaternion with its sign chosen so that `w >= 0`, so
/// `q` and `-q` are the same orientation (sign-invariant), and lies in `[0, pi]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EeOrientation {
    /// Groove over the angle in radians.
    pub groove: Groove,
}

impl Default for EeOrientation {
    fn default() -> Self {
        Self {
            groove: Groove::POSE,
        }
    }
}

/// Rotation vector (axis * angle, angle in `[0, pi]`) of `r`, base frame.
#[inline]
pub(crate) fn rotation_error(r: DMat3) -> DVec3 {
    let mut q = DQuat::from_mat3(&r);
    if q.w < 0.0 {
        q = -q;
    }
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-12 {
        // Small angle: log(q) ~ 2 v.
        return 2.0 * v;
    }
    let angle = 2.0 * s.atan2(q.w);
    v * (angle / s)
}

impl ObjectiveTerm for EeOrientation {
    fn build(_: &TermBuild<'_>) -> Self {
        Self::default()
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let mut value = 0.0;
        for chain in ctx.chains {
            let e = rotation_error(chain.rotation * chain.goal_rotation.transpose());
            let (v, ratio) = self.groove.value_and_ratio(e.length());
            value += v;
            // d angle / dt = (e / |e|) . omega, so d groove / dq = ratio * e . J_w.
            let s = weight * ratio;
            for (g, col) in grad.iter_mut().zip(&chain.jacobian) {
                *g += s * (e.x * col[3] + e.y * col[4] + e.z * col[5]);
            }
        }
        value
    }
}
