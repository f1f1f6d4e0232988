//! Holding still: the goals that keep every tip where it is, and whether an obstacle is near
//! enough for the environment term to act (the caller solves only then).

use super::Solver;
use crate::optimizer::BoxOptimizer;
use crate::solver::EeGoal;

impl<O: BoxOptimizer> Solver<O> {
    /// Writes into `out` (one entry per chain) the goals that hold every tip where it is at
    /// the current configuration ([`Solver::current`]): absolute poses in the base frame.
    pub fn hold_goals(&self, out: &mut [EeGoal]) {
        for (goal, (pose, _)) in out.iter_mut().zip(&self.tips) {
            *goal = EeGoal::absolute(pose.translation, pose.quaternion());
        }
    }

    /// Whether an obstacle lies within the scene's margin of a link at the current
    /// configuration: the environment-collision term's reach (pairs beyond it are dropped
    /// from the term). Recomputes the distances only when the scene changed since they were
    /// last computed there. Allocation-free.
    pub fn obstacle_within_margin(&mut self) -> bool {
        if self.scene_seen != Some(self.scene.version()) {
            let _ = self.kin_prev.update(&self.model, &self.q);
            self.scene.update(&self.kin_prev);
            self.scene_seen = Some(self.scene.version());
        }
        self.scene.min_distance_m().is_finite()
    }
}
