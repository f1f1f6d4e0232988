//! The solver's warm start: the last solutions extrapolated, the redundant joints' share of
//! that step handed to the joint smoothness terms, and the tips' smoothed pose goals.

use glam::{DMat3, DQuat, DVec3};

use super::Solver;
use crate::objective::Term;
use crate::optimizer::{BoxOptimizer, cholesky_solve};

impl<O: BoxOptimizer> Solver<O> {
    /// The pose goal of chain `c` with the tip's acceleration penalised: the minimiser of
    /// `|x - goal|^2 + rho |x - x_pred|^2`, `x_pred` the constant-velocity continuation of the
    /// tip's last two poses, is the goal moved toward `x_pred` by `rho / (1 + rho)` (slerp for
    /// the rotation). The pose terms then carry a task-space acceleration penalty of weight
    /// `rho` times theirs, exactly where they are quadratic, at no cost per evaluation (their
    /// weights are raised by `1 + rho` to match, see `apply_mode`). Off until two solutions
    /// follow a reset.
    pub(super) fn smoothed_goal(&self, c: usize, p: DVec3, r: DMat3) -> (DVec3, DMat3) {
        let rho = self.settings.tip_smoothing;
        if !self.tip_smoothing_active() {
            return (p, r);
        }
        let (t1, t2) = &self.tips[c];
        let p_pred = 2.0 * t1.translation - t2.translation;
        let r_pred = t1.rotation * t2.rotation.transpose() * t1.rotation;
        let a = rho / (1.0 + rho);
        let goal = DQuat::from_mat3(&r).normalize();
        let pred = DQuat::from_mat3(&r_pred).normalize();
        (p + a * (p_pred - p), DMat3::from_quat(goal.slerp(pred, a)))
    }

    /// Splits the warm start's step from the last solution into what moves the tips and the
    /// rest (the redundant joints' null space, `J` the tips' Jacobians at the last solution):
    /// the first stays the extrapolated step `d`, the second becomes the step `s` the joint
    /// smoothness terms in force would take alone (the weighted mean of the constant-velocity
    /// and constant-acceleration steps, none without those terms), i.e.
    /// `s + J^T (J J^T)^-1 J (d - s)`. No pose term pulls back along the null space, so an
    /// extrapolated step there would carry the optimizer's residuals on as a drift.
    pub(super) fn split_null_space_step(&mut self, out: &mut [f64]) {
        let n = out.len();
        let m = 6 * self.start_poses.len();
        let kin = self.objective.kinematics();
        for (c, chain) in self.model.chains().iter().enumerate() {
            let cols = &mut self.jac[c * n..(c + 1) * n];
            kin.jacobian(
                &self.model,
                chain.tip,
                kin.link_pose(chain.tip).translation,
                cols,
            );
        }
        let w = self.objective.weights();
        // The null-space velocity term acts there as the joint velocity term does.
        let (wv, wa, wj) = (
            w.get(Term::MinVelocity) + w.get(Term::NullVelocity),
            w.get(Term::MinAcceleration),
            w.get(Term::MinJerk),
        );
        let h = &self.objective.history;
        let total = wv + wa + wj;
        for j in 0..n {
            let (velocity, acceleration) =
                (h.q1[j] - h.q2[j], 2.0 * h.q1[j] - 3.0 * h.q2[j] + h.q3[j]);
            self.smooth_step[j] = if total > 0.0 {
                (wa * velocity + wj * acceleration) / total
            } else {
                0.0
            };
        }
        let row = |r: usize, j: usize| self.jac[(r / 6) * n + j][r % 6];
        let step = |j: usize| out[j] - h.q1[j] - self.smooth_step[j];
        for r in 0..m {
            self.jd[r] = (0..n).map(|j| row(r, j) * step(j)).sum();
            for k in 0..=r {
                self.jjt[r * m + k] = (0..n).map(|j| row(r, j) * row(k, j)).sum();
            }
        }
        let trace: f64 = (0..m).map(|r| self.jjt[r * m + r]).sum();
        if !cholesky_solve(&mut self.jjt, &mut self.jd, m, 1e-9 * trace.max(1e-12)) {
            return;
        }
        for (j, x) in out.iter_mut().enumerate() {
            let d: f64 = (0..m).map(|r| row(r, j) * self.jd[r]).sum();
            *x = (h.q1[j] + self.smooth_step[j] + d).clamp(self.lower[j], self.upper[j]);
        }
    }

    /// Whether the tip's smoothing is on: a weight, and two solutions since the reset.
    pub(super) fn tip_smoothing_active(&self) -> bool {
        self.settings.tip_smoothing > 0.0 && self.solves_since_reset >= 2
    }

    /// The last solutions extrapolated at constant acceleration (order 2), velocity (1) or
    /// held (0), inside the box of this solve.
    pub(super) fn extrapolate(&self, order: usize, out: &mut [f64]) {
        let h = &self.objective.history;
        for (i, out) in out.iter_mut().enumerate() {
            let x = match order {
                0 => h.q1[i],
                1 => 2.0 * h.q1[i] - h.q2[i],
                _ => 3.0 * h.q1[i] - 3.0 * h.q2[i] + h.q3[i],
            };
            *out = x.clamp(self.lower[i], self.upper[i]);
        }
    }
}
