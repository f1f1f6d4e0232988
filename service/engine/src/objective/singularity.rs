//! `Singularity`: keeps each chain's manipulability above a threshold.
//!
//! The paper treats singularity avoidance as a constraint. A hard constraint would need a
//! constrained solver and makes infeasible instants possible; we use its soft, one-sided form:
//! zero while `ln m >= ln m_min`, quadratic below, where `m = sqrt(det(J J^T))` is Yoshikawa's
//! manipulability of the tip Jacobian. The term does not pull a healthy arm anywhere (so it
//! never trades pose accuracy for "more manipulable" poses) and grows fast as `m -> 0`
//! because `ln m -> -inf`. Its gradient is analytic: `d ln m / dq_k = sum_i (A^-1 J)_i .
//! dJ_i/dq_k` with `A = J J^T`, and `dJ/dq_k` from the joint axes (no second FK).

use glam::DVec3;
use nalgebra::{Cholesky, Matrix6, U6, Vector6};

use super::context::{EvalContext, ObjectiveTerm, TermBuild};
use crate::robot::JointKind;

/// Manipulability floor per chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Singularity {
    /// `ln m_min` per chain; the term is zero above it.
    pub(crate) log_threshold: Vec<f64>,
    /// Tikhonov term added to `J J^T` so that `ln det` stays finite at a singularity.
    pub damping: f64,
    /// Scratch: `A^-1 J`, one column per dof.
    scratch: Vec<[f64; 6]>,
}

impl Singularity {
    /// `ln m` of a tip Jacobian and the Cholesky factor of `A = J J^T + damping I`;
    /// `None` if `A` is not positive definite.
    pub(crate) fn log_manipulability(
        jacobian: &[[f64; 6]],
        damping: f64,
    ) -> Option<(f64, Cholesky<f64, U6>)> {
        let mut a = Matrix6::<f64>::identity() * damping;
        for col in jacobian {
            let c = Vector6::from_column_slice(col);
            a.syger(1.0, &c, &c, 1.0);
        }
        let chol = a.cholesky()?;
        let l = chol.l_dirty();
        // ln m = ln sqrt(det A) = sum ln L_ii; one logarithm of the product.
        let log_m = (0..6).map(|i| l[(i, i)]).product::<f64>().ln();
        Some((log_m, chol))
    }
}

impl ObjectiveTerm for Singularity {
    /// One threshold per chain (`ln m_min`, the build's floors), scratch for every joint.
    fn build(build: &TermBuild<'_>) -> Self {
        Self {
            log_threshold: build.log_manipulability_floor.to_vec(),
            damping: 1e-9,
            scratch: vec![[0.0; 6]; build.dof],
        }
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let mut value = 0.0;
        for (c, chain) in ctx.chains.iter().enumerate() {
            if self.log_threshold[c] == f64::NEG_INFINITY {
                continue;
            }
            let Some((s, chol)) = Self::log_manipulability(&chain.jacobian, self.damping) else {
                continue;
            };
            let gap = self.log_threshold[c] - s;
            if gap <= 0.0 {
                continue;
            }
            value += gap * gap;
            // B = A^-1 J, only now that the term is active.
            for (b, col) in self.scratch.iter_mut().zip(&chain.jacobian) {
                let v = chol.solve(&Vector6::from_column_slice(col));
                b.copy_from_slice(v.as_slice());
            }
            let dofs = &ctx.model.chains()[c].dofs;
            let joints = ctx.model.joints();
            let col = |i: usize| {
                let j = &chain.jacobian[i];
                (DVec3::new(j[0], j[1], j[2]), DVec3::new(j[3], j[4], j[5]))
            };
            for (pk, &k) in dofs.iter().enumerate() {
                let zk = ctx.kin.joint_axis(k);
                let k_revolute = joints[k].kind != JointKind::Prismatic;
                let (vk, _) = col(k);
                let mut ds = 0.0;
                for (pi, &i) in dofs.iter().enumerate() {
                    let (vi, wi) = col(i);
                    let i_revolute = joints[i].kind != JointKind::Prismatic;
                    let (dv, dw) = if pk <= pi {
                        // Joint k is at or before joint i: it rotates column i with it.
                        if k_revolute {
                            (
                                zk.cross(vi),
                                if i_revolute {
                                    zk.cross(wi)
                                } else {
                                    DVec3::ZERO
                                },
                            )
                        } else {
                            (DVec3::ZERO, DVec3::ZERO)
                        }
                    } else if i_revolute {
                        // Joint k is after joint i: only the tip moves, by v_k.
                        (wi.cross(vk), DVec3::ZERO)
                    } else {
                        (DVec3::ZERO, DVec3::ZERO)
                    };
                    let b = &self.scratch[i];
                    ds += b[0] * dv.x
                        + b[1] * dv.y
                        + b[2] * dv.z
                        + b[3] * dw.x
                        + b[4] * dw.y
                        + b[5] * dw.z;
                }
                grad[k] += weight * -2.0 * gap * ds;
            }
        }
        value
    }
}
