//! `Objective::hessian_estimate`: the Gauss-Newton Hessian of the pose, joint-space,
//! environment and self-collision terms, the metric the optimizer starts each solve from.

use glam::DVec3;

use super::ee_orientation::rotation_error;
use super::self_collision::{SelfPairs, for_each_distance_partial};
use super::term::Term;
use super::total::Objective;
use crate::robot::RobotModel;
use crate::scene::{EnvPair, pair_cost};

/// The curvature floor in the tips' null space, relative to the pose terms' mean diagonal:
/// the largest that leaves the default weights' iterations unchanged on every robot (their
/// smoothness terms' curvature lies above it); 3e-3 already adds iterations on sawyer.
const NULL_SPACE_FLOOR: f64 = 1e-3;

/// How far outside its margin a self-collision pair already gets its curvature in the
/// estimate, where the null-space floor is what bounds the steps (m).
const SELF_ANTICIPATION_M: f64 = 0.01;

impl Objective {
    /// Writes into `out` (`n x n`, row-major, symmetric) the Gauss-Newton estimate of the
    /// objective's Hessian at `q`, from the terms whose Hessian it knows in closed form:
    ///
    /// - each term `w groove(|e|)` (pose errors, joint differences) gives `w r J_e^T J_e` with
    ///   `r = groove'(|e|) / |e|` (at least 0) and `J_e` the error's Jacobian: the tips'
    ///   Jacobians from the last evaluation for the pose terms (the chain positions there,
    ///   against the goals now set), the identity for the joint differences at `q`;
    /// - the joint-limit band gives `2 w / width^2` on the diagonal of a joint inside it;
    /// - the environment term `w g(chi)`, `chi = sum_k c(dis_k)`, gives
    ///   `w (g''(chi) s s^T + g'(chi) sum_k c''(dis_k) a_k a_k^T)` with `a_k` the gradient of
    ///   pair `k`'s witness distance at the last evaluation and `s = sum_k c'(dis_k) a_k`
    ///   (`g''` and `c''` by central differences of their derivatives, floored at 0);
    /// - the self-collision term `w sum_k u_k^2`, `u_k = (zero_k - dis_k) / scale_k`, gives
    ///   `2 w / scale_k^2 a_k a_k^T` for each pair inside its margin, `a_k` the gradient of the
    ///   pair's distance at the last evaluation (and for a pair up to `SELF_ANTICIPATION_M`
    ///   outside it, where only the floor below bounds a redundant arm's null-space steps);
    /// - the null-space velocity term `w groove(|P x|)` gives `w r P`, `P` the projector of
    ///   the last [`Objective::update_null_projector`].
    ///
    /// The singularity term is left out: the optimizer learns its curvature from its steps.
    /// In the tips' null space, where the pose terms have no curvature, the joint-space
    /// terms' curvature is floored at 0.1 % of the pose terms' mean diagonal
    /// (`NULL_SPACE_FLOOR`, `mu P`; `mu I` without a projector), so that a redundant arm
    /// whose smoothness terms are off (or weak) takes bounded null-space steps. (Without the
    /// self-collision block, such an arm whose null space drifted to its own links met a wall
    /// 10^5 times stiffer than the floor and slid along it in jumps of up to 0.02 rad every
    /// few instants: hubo8's lissajous at period 4000 without smoothness terms had a mean
    /// jerk of 1,678 rad/s^3, 5.85 with it.) The estimate is positive semi-definite by
    /// construction.
    /// Allocation-free.
    ///
    /// # Panics
    /// If `q` does not have one entry per dof or `out` is not `n x n`.
    pub fn hessian_estimate(&mut self, model: &RobotModel, q: &[f64], out: &mut [f64]) {
        let n = model.dof();
        assert_eq!(q.len(), n, "one value per dof");
        assert_eq!(out.len(), n * n, "an n x n matrix");
        out.fill(0.0);
        let w = &self.weights;
        let (wp, wo) = (w.get(Term::EePosition), w.get(Term::EeOrientation));
        for chain in &self.chains {
            let e = (chain.position - chain.goal_position).length();
            let sp = wp * self.terms.ee_position.groove.value_and_ratio(e).1.max(0.0);
            let angle = rotation_error(chain.rotation * chain.goal_rotation.transpose()).length();
            let so = wo
                * self
                    .terms
                    .ee_orientation
                    .groove
                    .value_and_ratio(angle)
                    .1
                    .max(0.0);
            if sp <= 0.0 && so <= 0.0 {
                continue;
            }
            for (i, ji) in chain.jacobian.iter().enumerate() {
                for (k, jk) in chain.jacobian.iter().enumerate().take(i + 1) {
                    let v = sp * (ji[0] * jk[0] + ji[1] * jk[1] + ji[2] * jk[2])
                        + so * (ji[3] * jk[3] + ji[4] * jk[4] + ji[5] * jk[5]);
                    out[i * n + k] += v;
                }
            }
        }
        let pose_trace: f64 = (0..n).map(|i| out[i * n + i]).sum();
        let h = &self.history;
        let norm = |d: &dyn Fn(usize) -> f64| (0..n).map(|i| d(i) * d(i)).sum::<f64>().sqrt();
        let target = &self.terms.joint_attraction.target;
        let differences: [(Term, f64); 4] = [
            (Term::MinVelocity, norm(&|i| q[i] - h.q1[i])),
            (
                Term::MinAcceleration,
                norm(&|i| q[i] - 2.0 * h.q1[i] + h.q2[i]),
            ),
            (
                Term::MinJerk,
                norm(&|i| q[i] - 3.0 * h.q1[i] + 3.0 * h.q2[i] - h.q3[i]),
            ),
            (Term::JointAttraction, norm(&|i| q[i] - target[i])),
        ];
        let mut diagonal = 0.0;
        for (term, x) in differences {
            let groove = match term {
                Term::MinVelocity => &self.terms.min_velocity.groove,
                Term::MinAcceleration => &self.terms.min_acceleration.groove,
                Term::JointAttraction => &self.terms.joint_attraction.groove,
                _ => &self.terms.min_jerk.groove,
            };
            let weight = w.get(term);
            if weight > 0.0 {
                diagonal += weight * groove.value_and_ratio(x).1.max(0.0);
            }
        }
        let wl = w.get(Term::JointLimits);
        let band = self.terms.joint_limits.band;
        for (i, (joint, &qi)) in model.joints().iter().zip(q).enumerate() {
            let mut d = diagonal;
            // The band's `w u^2` has curvature `2 w / width^2` inside it.
            if wl > 0.0 && joint.limit_band(qi, band).is_some() {
                let width = band * (joint.upper - joint.lower);
                d += 2.0 * wl / (width * width);
            }
            out[i * n + i] += d;
        }
        self.add_env_estimate(model, out);
        // The tips' null space: the pose terms have no curvature there, and the terms that
        // act in it are left out of the estimate or may be weighted 0 (the smoothness terms
        // of a user's configuration); a Newton step of the estimate alone would then jump
        // along it as far as the box allows at every instant. A floor on its curvature, less
        // what the joint-space terms already give there, bounds those steps and leaves the
        // range of the tips' Jacobians untouched.
        // The null-space velocity term: `w r P` (its error's Jacobian is `P`, idempotent).
        let null_velocity = self.null_velocity_curvature(q);
        if null_velocity > 0.0
            && let Some(p) = self.null_projector()
        {
            add_lower_scaled(n, null_velocity, p, out);
        }
        let floor = NULL_SPACE_FLOOR * pose_trace / n as f64 - diagonal - null_velocity;
        // Where only that floor bounds a redundant arm's null space, its steps are long enough
        // to cross a self-collision margin from outside in one go, then be pulled back: pairs
        // near the margin get its curvature already. With the joint-space terms' curvature the steps
        // are short, and the anticipation would only stiffen the tip's own motion near the
        // arm's links (hubo8's noisy lissajous: more runs caught at joint limits).
        let redundant = n > 6 * self.chains.len();
        let anticipation_m = if floor > 0.0 && redundant {
            SELF_ANTICIPATION_M
        } else {
            0.0
        };
        self.add_self_estimate(model, anticipation_m, out);
        if floor > 0.0 {
            self.add_null_space_damping(n, floor, out);
        }
        for i in 0..n {
            for k in 0..i {
                out[k * n + i] = out[i * n + k];
            }
        }
    }

    /// `w r` of the null-space velocity term at `q`, `r = groove'(|P x|) / |P x|` (at least 0;
    /// 0 without a projector).
    fn null_velocity_curvature(&self, q: &[f64]) -> f64 {
        let weight = self.weights.get(Term::NullVelocity);
        let Some(p) = self.null_projector().filter(|_| weight > 0.0) else {
            return 0.0;
        };
        let n = q.len();
        let h = &self.history;
        let norm = (0..n)
            .map(|i| {
                let d: f64 = (0..n).map(|k| p[i * n + k] * (q[k] - h.q1[k])).sum();
                d * d
            })
            .sum::<f64>()
            .sqrt();
        weight
            * self
                .terms
                .null_velocity
                .groove
                .value_and_ratio(norm)
                .1
                .max(0.0)
    }

    /// Adds `mu P` to the lower triangle of `out`, `P` the tips' null-space projector of the
    /// solve ([`Objective::null_projector`]); `mu I` where there is none.
    fn add_null_space_damping(&self, n: usize, mu: f64, out: &mut [f64]) {
        match self.null_projector() {
            Some(p) => add_lower_scaled(n, mu, p, out),
            None => {
                for i in 0..n {
                    out[i * n + i] += mu;
                }
            }
        }
    }

    /// Adds the self-collision term's Gauss-Newton matrix to the lower triangle of `out`: for
    /// each pair inside its margin (as the term scores it at the last evaluation), or less
    /// than `anticipation_m` outside it, `2 w / scale^2 a a^T`, `a` the gradient of the
    /// pair's distance.
    fn add_self_estimate(&mut self, model: &RobotModel, anticipation_m: f64, out: &mut [f64]) {
        let weight = self.weights.get(Term::SelfCollision);
        if weight <= 0.0 || self.self_pairs.is_empty() {
            return;
        }
        let n = model.dof();
        let term = self.terms.self_collision;
        let pairs = SelfPairs {
            capsules: &self.capsules,
            capsule_world: &self.capsule_world,
            capsule_bound_m: &self.capsule_bound_m,
        };
        let (row, _) = &mut self.estimate_scratch;
        for (&(i, j), &floor) in self.self_pairs.iter().zip(&self.self_floors_m) {
            let Some(pair) = term.near_pair(&pairs, (i, j), floor, anticipation_m) else {
                continue;
            };
            row.fill(0.0);
            let links = (self.capsules[i].link, self.capsules[j].link);
            for_each_distance_partial(model, &self.kin, links, &pair, |dof, d| row[dof] += d);
            let s = 2.0 * weight / (pair.scale_m * pair.scale_m);
            for a in 0..n {
                if row[a] != 0.0 {
                    for b in 0..=a {
                        out[a * n + b] += s * row[a] * row[b];
                    }
                }
            }
        }
    }

    /// Adds the environment term's Gauss-Newton matrix to the lower triangle of `out`.
    fn add_env_estimate(&mut self, model: &RobotModel, out: &mut [f64]) {
        let weight = self.weights.get(Term::EnvCollision);
        if weight <= 0.0 || self.env_pairs.is_empty() {
            return;
        }
        let n = model.dof();
        let trace: f64 = (0..n).map(|i| out[i * n + i]).sum();
        let kin = &self.kin;
        let witness = |pair: &EnvPair| {
            let p = kin.link_pose(pair.link).transform_point(pair.local_point);
            (
                p,
                pair.normal.dot(p - pair.obstacle_point) - pair.radius_sum_m,
            )
        };
        let chi: f64 = self
            .env_pairs
            .iter()
            .map(|pair| pair.share * pair_cost(witness(pair).1).0)
            .sum();
        let groove = &self.terms.env_collision.groove;
        let dg = groove.value_and_derivative(chi).1.max(0.0);
        let h = 1e-6 * (1.0 + chi);
        let ddg = ((groove.value_and_derivative(chi + h).1
            - groove.value_and_derivative(chi - h).1)
            / (2.0 * h))
            .max(0.0);
        let (row, sum) = &mut self.estimate_scratch;
        sum.fill(0.0);
        for pair in &self.env_pairs {
            let (p, dis) = witness(pair);
            let dc = pair.share * pair_cost(dis).1;
            let h = 1e-6 * dis.abs().max(1e-3);
            let ddc =
                pair.share * ((pair_cost(dis + h).1 - pair_cost(dis - h).1) / (2.0 * h)).max(0.0);
            row.fill(0.0);
            let mut row_norm2 = 0.0;
            for &dof in model.dof_path(pair.link) {
                let c = kin.jacobian_column(model, dof, p);
                row[dof] = pair.normal.dot(DVec3::new(c[0], c[1], c[2]));
                row_norm2 += row[dof] * row[dof];
            }
            // A far pair's curvature is lost in the rounding of the rest: skip its update.
            let s = weight * dg * ddc;
            let s = if s * row_norm2 > 1e-9 * trace { s } else { 0.0 };
            for i in 0..n {
                sum[i] += dc * row[i];
                if s > 0.0 && row[i] != 0.0 {
                    for k in 0..=i {
                        out[i * n + k] += s * row[i] * row[k];
                    }
                }
            }
        }
        let s = weight * ddg;
        if s > 0.0 {
            for i in 0..n {
                for k in 0..=i {
                    out[i * n + k] += s * sum[i] * sum[k];
                }
            }
        }
    }
}

/// Adds `s m` to the lower triangle of `out`, both `n x n` row-major.
fn add_lower_scaled(n: usize, s: f64, m: &[f64], out: &mut [f64]) {
    for i in 0..n {
        for k in 0..=i {
            out[i * n + k] += s * m[i * n + k];
        }
    }
}
