//! `Solver::set_configuration`: the robot's measured state. The solver continues from the
//! given configuration with its motion history forgotten.

use super::Solver;
use crate::optimizer::BoxOptimizer;
use crate::robot::{DofMismatchError, RobotModel};
use crate::solver::SetConfigurationError;

impl<O: BoxOptimizer> Solver<O> {
    /// Moves the solver to `q` (the robot's measured configuration) and forgets the motion
    /// that led to the old one: the velocity, acceleration and jerk terms see `q` as a robot
    /// at rest, the warm start extrapolates nothing, the optimizer's curvature memory is
    /// cleared and the tip's smoothing starts again from the tip poses at `q`. The next solve
    /// moves at most one velocity-bounded step from `q`. Allocation-free.
    ///
    /// # Errors
    /// [`SetConfigurationError`] if `q` has the wrong length, a value is not finite or
    /// outside its joint's limits; then nothing changes.
    pub fn set_configuration(&mut self, q: &[f64]) -> Result<(), SetConfigurationError> {
        check_configuration(&self.model, q)?;
        self.q.copy_from_slice(q);
        self.objective.history.reset(q);
        self.optimizer.forget();
        // Tip poses at `q`: the hold goals, and the tip smoothing's history once it resumes
        // (two solves after this).
        let _ = self.kin_prev.update(&self.model, q);
        for (tips, chain) in self.tips.iter_mut().zip(self.model.chains()) {
            let pose = *self.kin_prev.link_pose(chain.tip);
            *tips = (pose, pose);
        }
        // The scene's distances are those of the old configuration.
        self.scene_seen = None;
        self.solves_since_reset = 0;
        // The self-collision pairs closer than the margin here may only not get closer.
        self.rebase_self_collision();
        Ok(())
    }

    /// The former name of [`Solver::set_configuration`].
    ///
    /// # Errors
    /// As [`Solver::set_configuration`].
    #[deprecated(note = "renamed `set_configuration`")]
    pub fn reset(&mut self, q: &[f64]) -> Result<(), SetConfigurationError> {
        self.set_configuration(q)
    }
}

/// Checks a configuration against `model`: one finite value per joint, inside its limits.
pub(in crate::solver) fn check_configuration(
    model: &RobotModel,
    q: &[f64],
) -> Result<(), SetConfigurationError> {
    if q.len() != model.dof() {
        return Err(DofMismatchError {
            expected: model.dof(),
            found: q.len(),
        }
        .into());
    }
    for (i, (joint, &v)) in model.joints().iter().zip(q).enumerate() {
        if !v.is_finite() {
            return Err(SetConfigurationError::NotFinite { joint: i });
        }
        if v < joint.lower || v > joint.upper {
            return Err(SetConfigurationError::OutsideLimits {
                joint: i,
                value: v,
                lower: joint.lower,
                upper: joint.upper,
            });
        }
    }
    Ok(())
}
