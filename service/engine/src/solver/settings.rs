//! Solver settings: built, validated once, then used; modes of the paper.

use crate::objective::{Term, Weights};
use crate::scene::SceneSettings;

/// Objective modes of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Every term (CollisionIK).
    #[default]
    Cik,
    /// Position only: orientation weight 0 (CIK-3).
    Cik3,
    /// Orientation weight lowered near collision, restored away from it (CIK-A).
    CikA,
    /// No environment term (RelaxedIK).
    Rik,
}

impl Mode {
    /// Every mode, in the paper's order (the wire numbers them 1 to 4 in this order; their
    /// names are the wire's, `cik_schemas::ModeMsg`).
    pub const ALL: [Self; 4] = [Self::Cik, Self::Cik3, Self::CikA, Self::Rik];

    /// The weights in force under this mode, given the base weights and the smallest
    /// link-obstacle distance (m; `+inf` when there is none). In every mode the min-velocity
    /// weight is scaled down away from obstacles (`velocity_*` settings).
    #[must_use]
    pub fn effective_weights(
        self,
        base: &Weights,
        settings: &SolverSettings,
        min_distance_m: f64,
    ) -> Weights {
        let mut w = *base;
        match self {
            Self::Cik => {}
            Self::Cik3 => w.set(Term::EeOrientation, 0.0),
            Self::Rik => w.set(Term::EnvCollision, 0.0),
            Self::CikA => {
                let t = ramp(
                    min_distance_m,
                    settings.adaptive_near_m,
                    settings.adaptive_far_m,
                );
                let scale = settings.adaptive_min_scale + (1.0 - settings.adaptive_min_scale) * t;
                w.set(Term::EeOrientation, base.get(Term::EeOrientation) * scale);
            }
        }
        // The velocity term damps the reaction to obstacles; away from them it only makes the
        // tip lag a moving goal (0.84 mm on ur5's lissajous at period 400).
        let t = ramp(
            min_distance_m,
            settings.velocity_near_m,
            settings.velocity_far_m,
        );
        let scale = 1.0 - t * (1.0 - settings.velocity_free_scale);
        w.set(Term::MinVelocity, base.get(Term::MinVelocity) * scale);
        // Away from obstacles the null-space velocity term takes over, where it costs the tip
        // nothing; near them it would slow the self-motion that keeps the links clear (sawyer's
        // Isolated Rotations: 1.00 -> 1.13-1.15 cm at weights 0.03-0.1), and the velocity term
        // damps every direction there already.
        w.set(Term::NullVelocity, base.get(Term::NullVelocity) * t);
        w
    }
}

/// Where `d` lies between `near` (0) and `far` (1), clamped.
fn ramp(d: f64, near: f64, far: f64) -> f64 {
    ((d - near) / (far - near)).clamp(0.0, 1.0)
}

/// A setting is out of range; names the field.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("solver setting `{field}` is invalid: {reason}")]
pub struct SettingsError {
    /// The field.
    pub field: &'static str,
    /// Why.
    pub reason: &'static str,
}

/// Everything that tunes the solver. Build with `SolverSettings::default()` and the fields
/// you need, then [`SolverSettings::validate`] (the solver does so on creation).
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// Time between solves (s): each joint moves at most `v_max * dt_s` per solve.
    pub dt_s: f64,
    /// Iteration cap per solve.
    pub max_iterations: usize,
    /// Time cap per solve (s); `None` for none.
    pub max_time_s: Option<f64>,
    /// Optimizer stops when every projected-gradient component is below this.
    pub gradient_tolerance: f64,
    /// Curvature pairs kept by the quasi-Newton method.
    pub lbfgs_memory: usize,
    /// Weight of the tip's acceleration relative to its pose error (`rho`, 0 for none): each
    /// pose goal is moved toward the constant-velocity continuation of the tip's last two
    /// poses by `rho / (1 + rho)`, the minimiser of `|x - goal|^2 + rho |x - x_pred|^2`. A
    /// task-space smoothness term: it damps a noisy goal in position and orientation alike,
    /// where the joint-space terms weigh joints, not the tip, and lag in some directions long
    /// before they smooth others.
    pub tip_smoothing: f64,
    /// Warm start of each solve: the last solutions extrapolated at constant acceleration
    /// (2), velocity (1), or the last solution itself (0).
    pub warm_start_order: usize,
    /// Start each solve's quasi-Newton method from the Gauss-Newton Hessian of the pose and
    /// joint-space terms ([`crate::Objective::hessian_estimate`]) instead of a scaled
    /// identity: the same minimum, reached in fewer iterations.
    pub hessian_start: bool,
    /// Objective mode.
    pub mode: Mode,
    /// Base weights per term.
    pub weights: Weights,
    /// Singularity floor as a fraction of the manipulability at the starting configuration.
    pub manipulability_floor_ratio: f64,
    /// A tip farther than this (m) from its position goal is not at its goal (the blocked
    /// flag needs it): the 1 mm a held goal is pursued to.
    pub at_goal_m: f64,
    /// A tip turned farther than this (rad) from its goal orientation is not at its goal,
    /// while the orientation term weighs.
    pub at_goal_rad: f64,
    /// CIK-A: at or below this distance (m) the orientation weight is at its minimum.
    pub adaptive_near_m: f64,
    /// CIK-A: at or above this distance (m) the orientation weight is fully restored.
    pub adaptive_far_m: f64,
    /// CIK-A: smallest fraction of the orientation weight.
    pub adaptive_min_scale: f64,
    /// At or below this link-obstacle distance (m) the min-velocity weight is whole.
    pub velocity_near_m: f64,
    /// At or above this distance (m), and with no obstacle, the min-velocity weight is
    /// `velocity_free_scale` of itself.
    pub velocity_far_m: f64,
    /// Fraction of the min-velocity weight in force away from obstacles.
    pub velocity_free_scale: f64,
    /// Broad phase and active set.
    pub scene: SceneSettings,
    /// Configurations sampled to build the allowed-collision matrix.
    pub acm_samples: usize,
    /// Capsule pairs never closer than this over the samples are not checked (m).
    pub acm_never_m: f64,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            dt_s: 0.001,
            max_iterations: 60,
            max_time_s: Some(0.002),
            gradient_tolerance: 1e-7,
            lbfgs_memory: 6,
            warm_start_order: 2,
            tip_smoothing: 1.0,
            hessian_start: true,
            mode: Mode::Cik,
            weights: Weights::default(),
            manipulability_floor_ratio: 0.1,
            at_goal_m: 1e-3,
            at_goal_rad: 1e-2,
            adaptive_near_m: 0.05,
            adaptive_far_m: 0.3,
            adaptive_min_scale: 0.1,
            velocity_near_m: 0.1,
            velocity_far_m: 0.3,
            velocity_free_scale: 0.0,
            scene: SceneSettings::default(),
            acm_samples: 2000,
            acm_never_m: 0.15,
        }
    }
}

impl SolverSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SettingsError`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let bad = |field, reason| Err(SettingsError { field, reason });
        if !positive(self.dt_s) {
            return bad("dt_s", "must be a positive number of seconds");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "must be at least 1");
        }
        if let Some(t) = self.max_time_s
            && !positive(t)
        {
            return bad("max_time_s", "must be a positive number of seconds");
        }
        if !(self.gradient_tolerance.is_finite() && self.gradient_tolerance >= 0.0) {
            return bad("gradient_tolerance", "must be a non-negative number");
        }
        if !(self.tip_smoothing.is_finite() && self.tip_smoothing >= 0.0) {
            return bad("tip_smoothing", "must be a non-negative number");
        }
        if self.warm_start_order > 2 {
            return bad("warm_start_order", "must be 0, 1 or 2");
        }
        if self.lbfgs_memory == 0 || self.lbfgs_memory > 64 {
            return bad("lbfgs_memory", "must be between 1 and 64");
        }
        if !self.weights.is_valid() {
            return bad("weights", "every weight must be a non-negative number");
        }
        if !(self.manipulability_floor_ratio.is_finite() && self.manipulability_floor_ratio >= 0.0)
        {
            return bad(
                "manipulability_floor_ratio",
                "must be a non-negative number",
            );
        }
        if !positive(self.at_goal_m) {
            return bad("at_goal_m", "must be a positive distance");
        }
        if !positive(self.at_goal_rad) {
            return bad("at_goal_rad", "must be a positive angle");
        }
        // Distance bands (near, far) and the fraction of a weight kept at one end.
        let band = |near: f64, far: f64| near >= 0.0 && far > near && far.is_finite();
        let fraction = |v: f64| (0.0..=1.0).contains(&v);
        if !band(self.adaptive_near_m, self.adaptive_far_m) {
            return bad("adaptive_far_m", "must exceed adaptive_near_m >= 0");
        }
        if !fraction(self.adaptive_min_scale) {
            return bad("adaptive_min_scale", "must be in [0, 1]");
        }
        if !band(self.velocity_near_m, self.velocity_far_m) {
            return bad("velocity_far_m", "must exceed velocity_near_m >= 0");
        }
        if !fraction(self.velocity_free_scale) {
            return bad("velocity_free_scale", "must be in [0, 1]");
        }
        if !(self.scene.margin_m.is_finite() && self.scene.margin_m > 0.0) {
            return bad("scene.margin_m", "must be a positive distance");
        }
        if self.scene.max_active == 0 {
            return bad("scene.max_active", "must be at least 1");
        }
        if self.scene.capacity == 0 {
            return bad("scene.capacity", "must be at least 1");
        }
        if !(self.acm_never_m.is_finite() && self.acm_never_m > 0.0) {
            return bad("acm_never_m", "must be a positive distance");
        }
        Ok(())
    }
}
