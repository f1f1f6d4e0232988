//! What a solve's flags mean, computed where they are decided: a chain's reach (out of reach
//! only beyond it), an arm held back by a collision term (blocked), and a step cut by the
//! velocity bound (lagging).

use glam::DVec3;

use super::Solver;
use crate::objective::Term;
use crate::optimizer::BoxOptimizer;
use crate::robot::{JointKind, Kinematics, RobotModel};

/// A chain's reach: no configuration puts its tip farther than `reach_m` from `origin_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ChainReach {
    /// Origin of the chain's first moving joint (base frame, m): it moves with no joint.
    pub origin_m: DVec3,
    /// Sum of the joint-to-joint offsets from that origin to the tip, plus every prismatic
    /// joint's largest travel (m): the triangle inequality bounds the tip's distance by it.
    pub reach_m: f64,
}

/// Each chain's reach, from the kinematics `kin` at any configuration.
pub(super) fn chain_reaches(model: &RobotModel, kin: &Kinematics) -> Vec<ChainReach> {
    model
        .chains()
        .iter()
        .map(|chain| {
            let Some(&first) = chain.dofs.first() else {
                // No joint moves the tip: it reaches exactly where it is.
                return ChainReach {
                    origin_m: kin.link_pose(chain.tip).translation,
                    reach_m: 0.0,
                };
            };
            let first_link = model.joints()[first].child;
            let after = chain.links.iter().skip_while(|&&l| l != first_link).skip(1);
            let offsets: f64 = after
                .map(|&l| model.links()[l].origin.translation.length())
                .sum();
            let travel: f64 = chain
                .dofs
                .iter()
                .map(|&d| &model.joints()[d])
                .filter(|j| j.kind == JointKind::Prismatic)
                .map(|j| j.lower.abs().max(j.upper.abs()))
                .sum();
            ChainReach {
                origin_m: kin.joint_origin(first),
                reach_m: offsets + travel,
            }
        })
        .collect()
}

impl<O: BoxOptimizer> Solver<O> {
    /// Whether some chain's position goal (as given, base frame) lies beyond its reach.
    pub(super) fn goal_out_of_reach(&self) -> bool {
        self.goals
            .iter()
            .zip(&self.reach)
            .any(|((p, _), r)| (*p - r.origin_m).length() > r.reach_m)
    }

    /// Whether the velocity bound cut the step that just ended at `out`: a joint moved the
    /// whole `v_max * dt` from the last solution, and the objective's gradient there (in
    /// `self.grad`, from the evaluation at `out`) points on past that bound, so the
    /// unconstrained step would have been longer. A bound that is the joint limit is no cut.
    pub(super) fn step_lagging(&self, out: &[f64]) -> bool {
        let dt = self.settings.dt_s;
        let tol = self.settings.gradient_tolerance;
        self.model.joints().iter().enumerate().any(|(i, joint)| {
            let step = joint.velocity_limit * dt;
            let moved = out[i] - self.q[i];
            let g = self.grad[i];
            let full = moved.abs() >= 0.999 * step && step > 0.0;
            let on = if moved > 0.0 {
                // Moved up to q + step; the gradient asks for more (descent is -g).
                out[i] < joint.upper && g < -tol
            } else {
                out[i] > joint.lower && g > tol
            };
            full && on
        })
    }

    /// Whether a collision term holds the tips back from their goals at `out` (the
    /// objective's kinematics at `out`): a tip is not at its goal (position error above
    /// `settings.at_goal_m`, or rotation error above `settings.at_goal_rad` while the
    /// orientation term weighs), and moving along the pose terms' descent direction raises
    /// the collision terms (self and environment, at their weights) at least half as fast
    /// as it lowers the pose terms: `-(g_c . g_p) >= |g_p|^2 / 2`. At a point where the
    /// optimizer stopped inside the velocity box, `g_p + g_c + g_rest = 0`, so this says that
    /// the collision terms, not the joint limits, the singularity term or the smoothness
    /// terms, take up the pull toward the goal. Allocation-free; two evaluations at `out`,
    /// only when a collision term is active there (`self_collision`, the self-collision
    /// term's value at `out`, above zero, or an obstacle pair in the active set).
    pub(super) fn tips_blocked(
        &mut self,
        out: &[f64],
        (position_error_m, rotation_error_rad): (f64, f64),
        self_collision: f64,
    ) -> bool {
        if self_collision <= 0.0 && self.scene.pairs().is_empty() {
            return false;
        }
        let w = *self.objective.weights();
        let not_at_goal = position_error_m > self.settings.at_goal_m
            || (rotation_error_rad > self.settings.at_goal_rad && w.get(Term::EeOrientation) > 0.0);
        let collision = [Term::SelfCollision, Term::EnvCollision];
        if !not_at_goal || collision.iter().all(|t| w.get(*t) <= 0.0) {
            return false;
        }
        let (model, objective) = (&self.model, &mut self.objective);
        objective.evaluate_terms(
            model,
            out,
            &mut self.grad_pose,
            &[Term::EePosition, Term::EeOrientation],
        );
        // Its own buffer: `grad` holds the whole objective's gradient at the output, which the
        // next solve starts from.
        objective.evaluate_terms(model, out, &mut self.grad_collision, &collision);
        let pull: f64 = self.grad_pose.iter().map(|g| g * g).sum();
        let against: f64 = -self
            .grad_pose
            .iter()
            .zip(&self.grad_collision)
            .map(|(p, c)| p * c)
            .sum::<f64>();
        pull > 0.0 && against >= 0.5 * pull
    }
}
