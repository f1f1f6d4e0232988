//! `JointAttraction`: groove of the joint-space distance `|q - q_target|` (rad) to a moving
//! sub-goal, the pull along an escape path (weight 0 unless a path is followed).

use crate::groove::Groove;

use super::context::{EvalContext, ObjectiveTerm, TermBuild};

/// Joint attraction toward a target configuration, `groove(|q - q_target|)`.
///
/// The target is a point of a planned joint path a little ahead of the arm (see
/// `escape::PathFollower`); the term is what makes the per-instant solver follow the path
/// while every other term (velocity limits, smoothness, self and environment collision)
/// still holds. Its groove is wider than the pose terms' (`c = 0.3` rad): the sub-goal sits
/// up to a look-ahead away, and the pull should stay strong over that whole distance.
#[derive(Debug, Clone, PartialEq)]
pub struct JointAttraction {
    /// Groove over the distance (rad).
    pub groove: Groove,
    /// The configuration pulled toward, one entry per dof.
    pub target: Vec<f64>,
}

/// The joint attraction's groove: well at 0, `c = 0.3` rad, `r = 5`, `p = 2`.
pub const JOINT_ATTRACTION_GROOVE: Groove = Groove {
    well: true,
    shift: 0.0,
    spread: 0.3,
    poly: 5.0,
    exponent: 2,
};

impl ObjectiveTerm for JointAttraction {
    fn build(build: &TermBuild<'_>) -> Self {
        Self {
            groove: JOINT_ATTRACTION_GROOVE,
            target: vec![0.0; build.dof],
        }
    }

    #[inline]
    fn eval(&mut self, ctx: &EvalContext<'_>, weight: f64, grad: &mut [f64]) -> f64 {
        let t = &self.target;
        let d = |i: usize| ctx.q[i] - t[i];
        super::min_acceleration::difference_term(&self.groove, ctx.q.len(), d, weight, grad)
    }
}

#[cfg(test)]
mod tests {
    use crate::objective::{Objective, Term, Weights};
    use crate::robot::RobotModel;

    fn ur5() -> RobotModel {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5");
        crate::Robot::from_dir(&dir).unwrap().model
    }

    #[test]
    fn gradient_matches_differences_and_pulls_toward_the_target() {
        let model = ur5();
        let q0 = vec![0.1, -0.5, 0.7, -1.0, 0.3, 0.2];
        let mut w = Weights([0.0; Term::COUNT]);
        w.set(Term::JointAttraction, 3.0);
        let mut obj = Objective::new(&model, &q0, w, vec![f64::NEG_INFINITY]);
        obj.terms.joint_attraction.target = vec![0.3, -0.2, 0.5, -1.2, 0.0, 0.4];
        let mut g = vec![0.0; 6];
        let f0 = obj.evaluate(&model, &q0, &mut g);
        let mut scratch = vec![0.0; 6];
        for i in 0..6 {
            let h = 1e-6;
            let mut a = q0.clone();
            a[i] += h;
            let fa = obj.evaluate(&model, &a, &mut scratch);
            a[i] -= 2.0 * h;
            let fb = obj.evaluate(&model, &a, &mut scratch);
            let fd = (fa - fb) / (2.0 * h);
            assert!(
                (fd - g[i]).abs() < 1e-5 * (1.0 + fd.abs()),
                "{i}: {fd} vs {}",
                g[i]
            );
        }
        // A step against the gradient lowers it: toward the target.
        let step: Vec<f64> = q0.iter().zip(&g).map(|(q, g)| q - 1e-3 * g).collect();
        assert!(obj.evaluate(&model, &step, &mut scratch) < f0);
        let target = obj.terms.joint_attraction.target.clone();
        assert!(obj.evaluate(&model, &target, &mut scratch) <= -3.0 + 1e-12);
    }
}
