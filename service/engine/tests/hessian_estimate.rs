//! `Objective::hessian_estimate` against central differences of the analytic gradient, on
//! every robot, where the estimate is exact: at zero pose and joint-difference residuals.

mod common;

use cik_engine::{Objective, Term, Weights};
use common::{ROBOTS, random_q, robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The default weights with the terms the estimate leaves out switched off, and 1 for every
/// joint-difference term (the acceleration and jerk terms are off at a reset in the solver,
/// not here), so that every modelled term is checked.
fn modelled_weights() -> Weights {
    let mut w = Weights::default();
    for term in [Term::Singularity, Term::SelfCollision, Term::EnvCollision] {
        w.set(term, 0.0);
    }
    for term in [Term::MinVelocity, Term::MinAcceleration, Term::MinJerk] {
        w.set(term, 1.0);
    }
    w
}

#[test]
fn estimate_is_the_exact_hessian_at_zero_residuals_on_every_robot() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for name in ROBOTS {
        let model = robot(name).model;
        let n = model.dof();
        for _ in 0..5 {
            // The goals are the tips' poses at q0 and the history is q0: every residual is
            // zero there, so the Gauss-Newton matrix is the Hessian itself.
            let q0 = random_q(&model, &mut rng);
            let floors = vec![f64::NEG_INFINITY; model.chains().len()];
            let mut obj = Objective::new(&model, &q0, modelled_weights(), floors);
            let mut grad = vec![0.0; n];
            let _ = obj.evaluate(&model, &q0, &mut grad);
            let mut h = vec![0.0; n * n];
            obj.hessian_estimate(&model, &q0, &mut h);

            let step = 1e-5;
            let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
            let mut diff = 0.0f64;
            let mut scale = 0.0f64;
            for i in 0..n {
                let mut q = q0.clone();
                q[i] = q0[i] + step;
                let _ = obj.evaluate(&model, &q, &mut plus);
                q[i] = q0[i] - step;
                let _ = obj.evaluate(&model, &q, &mut minus);
                for k in 0..n {
                    let fd = (plus[k] - minus[k]) / (2.0 * step);
                    diff = diff.max((h[k * n + i] - fd).abs());
                    scale = scale.max(fd.abs());
                }
            }
            assert!(scale > 1.0, "{name}: the pose terms weigh ({scale})");
            assert!(
                diff <= 1e-5 * scale,
                "{name} at {q0:?}: estimate off by {diff} (largest entry {scale})"
            );
        }
    }
}
