//! `Solver`: owns the model, the objective and the optimizer workspace; one `solve` per instant.

use std::time::{Duration, Instant};

use glam::{DMat3, DQuat, DVec3};

mod attraction;
mod build;
mod flags;
mod hold;
mod self_floor;
mod set_configuration;
mod warm_start;

pub use self_floor::FlooredSelfPair;

use super::{EeGoal, GoalFrame, Mode, SolveError, SolveStatus, SolverSettings};
use crate::objective::{Objective, Term, Weights};
use crate::optimizer::{BoxOptimizer, Budget, ProjectedLbfgs};
use crate::robot::{Kinematics, Pose, RobotModel};
use crate::scene::CollisionScene;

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
    /// Gradient of the pose terms alone, for the blocked test.
    grad_pose: Vec<f64>,
    /// Gradient of the collision terms alone, for the blocked test.
    grad_collision: Vec<f64>,
    /// Each chain's reach, for the out-of-reach test.
    reach: Vec<flags::ChainReach>,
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
    /// The optimizer's starting Hessian estimate, `dof x dof`.
    hessian: Vec<f64>,
    /// The optimizer's last evaluation: configuration and gradient.
    last_q: Vec<f64>,
    last_grad: Vec<f64>,
    /// Weight of the joint attraction while an escape path is followed, else 0 (it overrides
    /// the base weights' entry: the term is the follower's, not the user's).
    attraction_weight: f64,
}

impl<O: BoxOptimizer> Solver<O> {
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
        w.set(Term::JointAttraction, self.attraction_weight);
        if self.attraction_weight > 0.0 {
            // A followed joint path is well posed at a singular configuration (the joint
            // attraction fixes every joint), and a path that crosses one, as a wrist flip
            // does, would be blocked by the singularity term's barrier.
            w.set(Term::Singularity, 0.0);
        }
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
            let (p, r) = self.resolve_goal(c, g);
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
        // The tips' null space at the last solution, for the terms that act in it.
        self.objective.update_null_projector();
        if self.settings.hessian_start {
            self.objective
                .hessian_estimate(&self.model, out, &mut self.hessian);
            self.optimizer.set_initial_hessian(Some(&self.hessian));
        } else {
            self.optimizer.set_initial_hessian(None);
        }
        let budget = Budget {
            max_iterations: self.settings.max_iterations,
            max_time: self.settings.max_time_s.map(Duration::from_secs_f64),
            started,
        };
        let model = &self.model;
        let objective = &mut self.objective;
        let (last_q, last_grad) = (&mut self.last_q, &mut self.last_grad);
        let mut last_value = f64::NAN;
        let report = self.optimizer.minimize(
            |x, g| {
                last_value = objective.evaluate(model, x, g);
                last_q.copy_from_slice(x);
                last_grad.copy_from_slice(g);
                last_value
            },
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
        // Term values and errors at the output itself: the optimizer's last evaluation when
        // that was at the output (it usually is), else evaluated again (its last call was a
        // rejected trial point).
        let reused = *out == *self.last_q && last_value.is_finite();
        let objective_value = if reused {
            self.grad.copy_from_slice(&self.last_grad);
            last_value
        } else {
            self.evaluate_at(out)
        };
        let terms = *self.objective.values();
        let lagging = self.step_lagging(out);
        // A pair floored at the start that has moved apart keeps its new distance as floor.
        self.objective.raise_self_floors();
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
        let blocked = !lagging
            && self.tips_blocked(
                out,
                (position_error_m, rotation_error_rad),
                terms.get(Term::SelfCollision),
            );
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
            evaluations: report.evaluations + usize::from(!reused),
            objective: objective_value,
            terms,
            position_error_m,
            rotation_error_rad,
            out_of_reach: self.goal_out_of_reach(),
            blocked,
            lagging,
            fell_back,
            min_distance_m,
            self_distance_m,
        })
    }

    /// The pose in the base frame that `goal` asks of chain `chain`'s tip: position (m) and
    /// rotation (`goal.rotation` normalised; a goal relative to the start is composed with the
    /// chain's starting tip pose). `chain` must be below the chain count.
    #[must_use]
    pub fn resolve_goal(&self, chain: usize, goal: &EeGoal) -> (DVec3, DMat3) {
        let r = DMat3::from_quat(goal.rotation.normalize());
        match goal.frame {
            GoalFrame::Base => (goal.position_m, r),
            GoalFrame::RelativeToStart => {
                let s = &self.start_poses[chain];
                (s.translation + goal.position_m, r * s.rotation)
            }
        }
    }

    fn evaluate_at(&mut self, q: &[f64]) -> f64 {
        self.objective.evaluate(&self.model, q, &mut self.grad)
    }
}
