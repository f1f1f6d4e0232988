//! The joint attraction's target and weight, set by whoever follows an escape path.

use super::Solver;
use crate::optimizer::BoxOptimizer;

impl<O: BoxOptimizer> Solver<O> {
    /// Pulls the next solves toward `target` (one value per dof, clamped into the joint
    /// limits) with the joint-attraction term at `weight`; a weight of 0 (or a non-finite one)
    /// switches the pull off. Allocation-free. Returns `false`, changing nothing, if `target`
    /// does not have one finite value per dof.
    pub fn set_joint_attraction(&mut self, target: &[f64], weight: f64) -> bool {
        if target.len() != self.model.dof() || target.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let t = &mut self.objective.terms.joint_attraction.target;
        for ((out, v), joint) in t.iter_mut().zip(target).zip(self.model.joints()) {
            *out = v.clamp(joint.lower, joint.upper);
        }
        self.attraction_weight = if weight.is_finite() {
            weight.max(0.0)
        } else {
            0.0
        };
        true
    }

    /// Switches the joint attraction off (the plain per-instant objective again).
    pub fn clear_joint_attraction(&mut self) {
        self.attraction_weight = 0.0;
    }

    /// Weight of the joint attraction in force (0 when no path is followed).
    #[must_use]
    pub fn joint_attraction_weight(&self) -> f64 {
        self.attraction_weight
    }
}
