//! `Solver`: owns the model, the objective and the optimizer workspace; one `solve` per instant.

use std::time::{Duration, Instant};

use glam::{DMat3, DQuat, DVec3};

use super::{
    EeGoal, GoalFrame, Mode, ResetError, SolveError, SolveStatus, SolverCreateError, SolverSettings,
};
use crate::config::Robot;
use crate::objective::{Objective, Singularity, Term, Weights};
use crate::optimizer::{BoxOptimizer, Budget, ProjectedLbfgs, Termination};
use crate::robot::{DofMismatchError, Kinematics, Pose, RobotModel};
use crate::scene::{CollisionScene, LinkCapsule, fit_link_capsules, self_collision_pairs};

/// The per-instant CollisionIK solver.
///
/// Everything is allocated in [`Solver::new`]; [`Solver::solve`] allocates nothing. Each
/// solve is warm-started from the previous solution and bounded, per joint, by the joint
/// limits intersected with `q_prev +- v_max * dt`, so no output ever leaves the joint or
/// velocity limits.
///
/// The optimizer is a type parameter behind [`BoxOptimizer`]; the default is our
/// [`ProjectedLbfgs`], chosen by measurement (see `cik-bench solve --optimizer`).
#[derive(Debug, Clone)]
pub struct Solver<O = ProjectedLbfgs> {
    model: RobotModel,
    settings: SolverSettings,
    objective: Objective,
    optimizer: O,
    start_poses: Vec<Pose>,
    q: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    grad: Vec<f64>,
    min_distance_m: f64,
    scene: CollisionScene,
    kin_prev: Kinematics,
    /// Scene version whose distances `scene` holds at `q`; `None` after a reset.
    scene_seen: Option<u64>,
    /// Solutions since the last reset (or creation).
    solves_since_reset: usize,
    /// Tip pose per chain at the last two solutions, newest first.
    tips: Vec<(Pose, Pose)>,
    /// Pose goal per chain as given (base frame), before any smoothing.
    goals: Vec<(DVec3, DMat3)>,
    /// More joints than pose rows (6 per chain): the warm start drops its null-space step.
    redundant: bool,
    /// Tip Jacobians, `dof` columns per chain, and the `J J^T` system of that projection.
    jac: Vec<[f64; 6]>,
    jjt: Vec<f64>,
    jd: Vec<f64>,
    smooth_step: Vec<f64>,
}

impl Solver<ProjectedLbfgs> {
    /// A solver for `model` starting at configuration `start`.
    ///
    /// # Errors
    /// [`SolverCreateError`] for invalid settings, a start outside the limits, or a robot
    /// without joints.
    pub fn new(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
    ) -> Result<Self, SolverCreateError> {
        let capsules = fit_link_capsules(&model, |_| 0.05, |_| None);
        Self::with_capsules(model, start, settings, capsules)
    }

    /// A solver with the given link capsules (see [`fit_link_capsules`]).
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn with_capsules(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
        capsules: Vec<LinkCapsule>,
    ) -> Result<Self, SolverCreateError> {
        let mut optimizer = ProjectedLbfgs::new(model.dof(), settings.lbfgs_memory);
        optimizer.gradient_tolerance = settings.gradient_tolerance;
        Solver::with_optimizer(model, start, settings, capsules, optimizer)
    }

    /// A solver for a loaded robot: its starting configuration and `cik.toml` weights.
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn for_robot(robot: &Robot, settings: SolverSettings) -> Result<Self, SolverCreateError> {
        let mut optimizer = ProjectedLbfgs::new(robot.model.dof(), settings.lbfgs_memory);
        optimizer.gradient_tolerance = settings.gradient_tolerance;
        Solver::for_robot_with_optimizer(robot, settings, optimizer)
    }
}

impl<O: BoxOptimizer> Solver<O> {
    /// A solver with the given link capsules and optimizer.
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn with_optimizer(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
        capsules: Vec<LinkCapsule>,
        optimizer: O,
    ) -> Result<Self, SolverCreateError> {
        settings.validate()?;
        let n = model.dof();
        if n == 0 {
            return Err(SolverCreateError::NoJoint);
        }
        check_configuration(&model, start)?;
        let mut kin = Kinematics::new(&model);
        kin.update(&model, start).map_err(ResetError::from)?;
        let start_poses: Vec<Pose> = model
            .chains()
            .iter()
            .map(|c| *kin.link_pose(c.tip))
            .collect();
        // Singularity floor per chain: a fraction of the starting manipulability. With fewer
        // than six joints J J^T is always singular, so the term is off (floor -inf).
        let mut jac = vec![[0.0; 6]; n];
        let floors = model
            .chains()
            .iter()
            .map(|c| {
                kin.jacobian(&model, c.tip, kin.link_pose(c.tip).translation, &mut jac);
                match Singularity::log_manipulability(&jac, 1e-9) {
                    Some((s, _))
                        if c.dofs.len() >= 6 && settings.manipulability_floor_ratio > 0.0 =>
                    {
                        s + settings.manipulability_floor_ratio.ln()
                    }
                    _ => f64::NEG_INFINITY,
                }
            })
            .collect();
        let mut objective = Objective::new(&model, start, settings.weights, floors);
        objective.set_weights(settings.mode.effective_weights(
            &settings.weights,
            &settings,
            f64::INFINITY,
        ));
        let self_pairs = self_collision_pairs(
            &model,
            &capsules,
            settings.acm_samples,
            settings.acm_never_m,
        );
        objective.set_collision_model(
            capsules.clone(),
            self_pairs,
            settings.scene.max_active * capsules.len(),
        );
        let scene = CollisionScene::new(capsules, settings.scene);
        Ok(Self {
            model,
            objective,
            optimizer,
            start_poses: start_poses.clone(),
            q: start.to_vec(),
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            grad: vec![0.0; n],
            min_distance_m: f64::INFINITY,
            scene,
            kin_prev: kin,
            scene_seen: None,
            solves_since_reset: 0,
            tips: start_poses.iter().map(|p| (*p, *p)).collect(),
            goals: start_poses
                .iter()
                .map(|p| (p.translation, p.rotation))
                .collect(),
            redundant: n > 6 * start_poses.len(),
            jac: vec![[0.0; 6]; n * start_poses.len()],
            jjt: vec![0.0; 36 * start_poses.len() * start_poses.len()],
            jd: vec![0.0; 6 * start_poses.len()],
            smooth_step: vec![0.0; n],
            settings,
        })
    }

    /// A solver for a loaded robot with the given optimizer.
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn for_robot_with_optimizer(
        robot: &Robot,
        mut settings: SolverSettings,
        optimizer: O,
    ) -> Result<Self, SolverCreateError> {
        settings.weights = robot.config.weights.to_weights();
        let config = &robot.config;
        let capsules = fit_link_capsules(
            &robot.model,
            |link| config.link_radius_m(link),
            |link| config.collision.radius_m.get(link).copied(),
        );
        Self::with_optimizer(
            robot.model.clone(),
            &robot.config.start,
            settings,
            capsules,
            optimizer,
        )
    }

    /// The collision scene (obstacles, link capsules).
    #[must_use]
    pub fn scene(&self) -> &CollisionScene {
        &self.scene
    }

    /// The collision scene, to add, move or remove obstacles between solves.
    pub fn scene_mut(&mut self) -> &mut CollisionScene {
        &mut self.scene
    }

    /// The objective (terms, self-collision pairs, active environment pairs).
    #[must_use]
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// The robot model.
    #[must_use]
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The settings in use.
    #[must_use]
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// The last solution (or the configuration of the last reset).
    #[must_use]
    pub fn current(&self) -> &[f64] {
        &self.q
    }

    /// Tip pose of chain `c` at the starting configuration: the origin of relative goals.
    #[must_use]
    pub fn start_pose(&self, c: usize) -> &Pose {
        &self.start_poses[c]
    }

    /// The objective (term parameters may be tuned through it).
    pub fn objective_mut(&mut self) -> &mut Objective {
        &mut self.objective
    }

    /// Moves the solver to `q` and forgets the motion history (velocity, acceleration, jerk).
    ///
    /// # Errors
    /// [`ResetError`] if `q` has the wrong length, is not finite or is outside the limits.
    pub fn reset(&mut self, q: &[f64]) -> Result<(), ResetError> {
        check_configuration(&self.model, q)?;
        self.q.copy_from_slice(q);
        self.objective.history.reset(q);
        self.optimizer.forget();
        // The tip poses are refreshed after the next two solves, before any use.
        self.scene_seen = None;
        self.solves_since_reset = 0;
        Ok(())
    }

    /// Sets the base weights (the mode is applied on top). Finite, non-negative weights only;
    /// others are ignored and `false` returned.
    pub fn set_weights(&mut self, weights: Weights) -> bool {
        if !weights.is_valid() {
            return false;
        }
        self.settings.weights = weights;
        self.apply_mode();
        true
    }

    /// Switches the objective mode.
    pub fn set_mode(&mut self, mode: Mode) {
        self.settings.mode = mode;
        self.apply_mode();
    }

    /// Changes the time between solves (s); ignored unless positive and finite.
    pub fn set_dt(&mut self, dt_s: f64) -> bool {
        if dt_s.is_finite() && dt_s > 0.0 {
            self.settings.dt_s = dt_s;
            true
        } else {
            false
        }
    }

    fn apply_mode(&mut self) {
        let mut w = self.settings.mode.effective_weights(
            &self.settings.weights,
            &self.settings,
            self.min_distance_m,
        );
        // A difference over the padded history would penalise a motion that never happened
        // (the history of a reset is the same configuration three times, a robot at rest for
        // ever): the acceleration term needs two solutions since the reset, the jerk term three.
        if self.solves_since_reset < 1 {
            w.set(Term::MinAcceleration, 0.0);
        }
        if self.solves_since_reset < 2 {
            w.set(Term::MinJerk, 0.0);
        }
        // The tip's smoothing moves the pose goals (see `smoothed_goal`); completing the square
        // of `w |x - goal|^2 + rho w |x - x_pred|^2` leaves `(1 + rho) w` on the moved goal, so
        // the pull toward the goal itself, against every other term, stays `w`.
        if self.tip_smoothing_active() {
            let k = 1.0 + self.settings.tip_smoothing;
            for t in [Term::EePosition, Term::EeOrientation] {
                w.set(t, w.get(t) * k);
            }
        }
        self.objective.set_weights(w);
    }

    /// Solves one instant: writes the configuration that best meets `goals` (one per chain)
    /// into `out` and makes it the new warm start.
    ///
    /// # Errors
    /// [`SolveError`] for malformed goals or output; then `out` and the solver state are
    /// untouched, and the previous solution stays in force.
    pub fn solve(&mut self, goals: &[EeGoal], out: &mut [f64]) -> Result<SolveStatus, SolveError> {
        let started = Instant::now();
        let n = self.model.dof();
        if goals.len() != self.start_poses.len() {
            return Err(SolveError::GoalCount {
                expected: self.start_poses.len(),
                found: goals.len(),
            });
        }
        if out.len() != n {
            return Err(SolveError::OutputLength {
                expected: n,
                found: out.len(),
            });
        }
        for (c, g) in goals.iter().enumerate() {
            if !(g.position_m.is_finite() && g.rotation.is_finite()) {
                return Err(SolveError::GoalNotFinite { chain: c });
            }
            if g.rotation.length() < 1e-6 {
                return Err(SolveError::ZeroQuaternion { chain: c });
            }
        }
        for (c, g) in goals.iter().enumerate() {
            let r = DMat3::from_quat(g.rotation.normalize());
            let (p, r) = match g.frame {
                GoalFrame::Base => (g.position_m, r),
                GoalFrame::RelativeToStart => {
                    let s = &self.start_poses[c];
                    (s.translation + g.position_m, r * s.rotation)
                }
            };
            self.goals[c] = (p, r);
            let (p, r) = self.smoothed_goal(c, p, r);
            self.objective.set_goal(c, p, r);
        }
        // Distances at the warm start: reuse those computed at the last output unless an
        // obstacle changed since (or the solver was reset).
        if self.scene_seen != Some(self.scene.version()) {
            let _ = self.kin_prev.update(&self.model, &self.q);
            self.scene.update(&self.kin_prev);
        }
        self.min_distance_m = self.scene.min_distance_m();
        self.objective.set_env_pairs(self.scene.pairs());
        // The weights follow the distance to obstacles and the history's length.
        self.apply_mode();

        let dt = self.settings.dt_s;
        for (i, joint) in self.model.joints().iter().enumerate() {
            let step = joint.velocity_limit * dt;
            let lo = joint.lower.max(self.q[i] - step);
            let hi = joint.upper.min(self.q[i] + step);
            // q is inside the limits, so lo <= q <= hi.
            self.lower[i] = lo.min(self.q[i]);
            self.upper[i] = hi.max(self.q[i]);
        }

        // Warm start: the motion so far extrapolated (constant acceleration, or velocity when
        // the history is shorter), inside the box. The optimizer then starts at the smooth
        // continuation, close to the optimum, instead of at the last solution, a whole step
        // behind it; whatever residual it stops at is a residual from a smooth prediction.
        let order = self.settings.warm_start_order.min(self.solves_since_reset);
        self.extrapolate(order, out);
        if order > 0 && self.redundant {
            self.split_null_space_step(out);
        }
        let budget = Budget {
            max_iterations: self.settings.max_iterations,
            max_time: self.settings.max_time_s.map(Duration::from_secs_f64),
            started,
        };
        let model = &self.model;
        let objective = &mut self.objective;
        let report = self.optimizer.minimize(
            |x, g| objective.evaluate(model, x, g),
            out,
            &self.lower,
            &self.upper,
            budget,
        );

        let fell_back = out.iter().any(|v| !v.is_finite());
        if fell_back {
            out.copy_from_slice(&self.q);
        }
        for ((v, lo), hi) in out.iter_mut().zip(&self.lower).zip(&self.upper) {
            *v = v.clamp(*lo, *hi);
        }
        // Term values and errors at the output itself (the optimizer's last call may have
        // been a rejected trial point).
        let objective_value = self.evaluate_at(out);
        let mut position_error_m = 0.0f64;
        let mut rotation_error_rad = 0.0f64;
        // Errors to the goals as given (the objective's may be smoothed).
        for c in 0..self.start_poses.len() {
            let pose = *self
                .objective
                .kinematics()
                .link_pose(self.model.chains()[c].tip);
            self.tips[c] = (pose, self.tips[c].0);
            let (p, r) = self.goals[c];
            position_error_m = position_error_m.max((pose.translation - p).length());
            let q = DQuat::from_mat3(&pose.rotation).normalize();
            rotation_error_rad =
                rotation_error_rad.max(q.angle_between(DQuat::from_mat3(&r).normalize()));
        }
        // Distances at the output: reported now, and the warm start of the next solve.
        self.scene.update(self.objective.kinematics());
        self.scene_seen = Some(self.scene.version());
        let min_distance_m = self.scene.min_distance_m();
        let self_distance_m = self.objective.self_distance_m();
        self.q.copy_from_slice(out);
        self.objective.history.push(out);
        self.solves_since_reset = self.solves_since_reset.saturating_add(1);
        Ok(SolveStatus {
            termination: report.termination,
            iterations: report.iterations,
            evaluations: report.evaluations + 1,
            objective: objective_value,
            terms: *self.objective.values(),
            position_error_m,
            rotation_error_rad,
            out_of_reach: report.termination == Termination::Converged
                && position_error_m > self.settings.out_of_reach_m,
            fell_back,
            min_distance_m,
            self_distance_m,
        })
    }

    /// The pose goal of chain `c` with the tip's acceleration penalised: the minimiser of
    /// `|x - goal|^2 + rho |x - x_pred|^2`, `x_pred` the constant-velocity continuation of the
    /// tip's last two poses, is the goal moved toward `x_pred` by `rho / (1 + rho)` (slerp for
    /// the rotation). The pose terms then carry a task-space acceleration penalty of weight
    /// `rho` times theirs, exactly where they are quadratic, at no cost per evaluation (their
    /// weights are raised by `1 + rho` to match, see `apply_mode`). Off until two solutions
    /// follow a reset.
    fn smoothed_goal(&self, c: usize, p: DVec3, r: DMat3) -> (DVec3, DMat3) {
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
    fn split_null_space_step(&mut self, out: &mut [f64]) {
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
        let (wv, wa, wj) = (
            w.get(Term::MinVelocity),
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
    fn tip_smoothing_active(&self) -> bool {
        self.settings.tip_smoothing > 0.0 && self.solves_since_reset >= 2
    }

    /// The last solutions extrapolated at constant acceleration (order 2), velocity (1) or
    /// held (0), inside the box of this solve.
    fn extrapolate(&self, order: usize, out: &mut [f64]) {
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

    fn evaluate_at(&mut self, q: &[f64]) -> f64 {
        self.objective.evaluate(&self.model, q, &mut self.grad)
    }
}

/// Solves `(A + damping I) x = b` in place (`b` becomes `x`) for a symmetric positive
/// definite `m x m` matrix `a` of which the lower triangle is read (and overwritten by its
/// Cholesky factor). `false` if the matrix is not positive definite.
fn cholesky_solve(a: &mut [f64], b: &mut [f64], m: usize, damping: f64) -> bool {
    for i in 0..m {
        for j in 0..=i {
            let mut v = a[i * m + j] - (0..j).map(|k| a[i * m + k] * a[j * m + k]).sum::<f64>();
            if i == j {
                v += damping;
                if v.is_nan() || v <= 0.0 {
                    return false;
                }
                a[i * m + i] = v.sqrt();
            } else {
                a[i * m + j] = v / a[j * m + j];
            }
        }
    }
    for i in 0..m {
        b[i] = (b[i] - (0..i).map(|k| a[i * m + k] * b[k]).sum::<f64>()) / a[i * m + i];
    }
    for i in (0..m).rev() {
        b[i] = (b[i] - (i + 1..m).map(|k| a[k * m + i] * b[k]).sum::<f64>()) / a[i * m + i];
    }
    true
}

fn check_configuration(model: &RobotModel, q: &[f64]) -> Result<(), ResetError> {
    if q.len() != model.dof() {
        return Err(DofMismatchError {
            expected: model.dof(),
            found: q.len(),
        }
        .into());
    }
    for (i, (joint, &v)) in model.joints().iter().zip(q).enumerate() {
        if !v.is_finite() {
            return Err(ResetError::NotFinite { joint: i });
        }
        if v < joint.lower || v > joint.upper {
            return Err(ResetError::OutsideLimits {
                joint: i,
                value: v,
                lower: joint.lower,
                upper: joint.upper,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::cholesky_solve;

    #[test]
    fn cholesky_solves_a_symmetric_positive_definite_system() {
        // A = [[4, 2, 0], [2, 5, 1], [0, 1, 3]] (lower triangle read), x = [1, -2, 3].
        let mut a = [4.0, 0.0, 0.0, 2.0, 5.0, 0.0, 0.0, 1.0, 3.0];
        let mut b = [0.0, -5.0, 7.0];
        assert!(cholesky_solve(&mut a, &mut b, 3, 0.0));
        for (x, want) in b.iter().zip([1.0, -2.0, 3.0]) {
            assert!((x - want).abs() < 1e-12, "{b:?}");
        }
        let mut singular = [1.0, 0.0, 1.0, 1.0];
        let mut b = [1.0, 1.0];
        assert!(!cholesky_solve(&mut singular, &mut b, 2, 0.0));
    }
}
