//! Every objective term's analytic gradient against central finite differences, on every robot.

mod common;

use cik_engine::glam::{DMat3, DQuat, DVec3, EulerRot};
use cik_engine::{Objective, Term, Weights};
use common::{ROBOTS, error_and_scale, fourth_order_gradient, random_q, robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Terms whose gradient this file does not check, each with the file that does: every other
/// term of [`Term::ALL`] is checked here, so a new term is covered without editing this list.
const CHECKED_ELSEWHERE: [Term; 2] = [
    // Needs link capsules and self-collision pairs: tests/collision.rs.
    Term::SelfCollision,
    // Needs obstacles and active environment pairs: tests/collision.rs.
    Term::EnvCollision,
];

/// The weights of the check: the defaults, with 1 for a term that is off by default (a term
/// at weight 0 is skipped and would pass with a zero gradient).
fn check_weights() -> Weights {
    let mut w = Weights::default();
    for term in Term::ALL {
        if w.get(term) == 0.0 {
            w.set(term, 1.0);
        }
    }
    w
}

fn near_limits(model: &cik_engine::RobotModel, rng: &mut ChaCha8Rng) -> Vec<f64> {
    // Inside the 10% band next to a limit, so the joint-limit term is active.
    model
        .joints()
        .iter()
        .map(|j| {
            if j.upper.is_finite() {
                let r = j.upper - j.lower;
                if rng.random_bool(0.5) {
                    j.upper - rng.random_range(0.01..0.09) * r
                } else {
                    j.lower + rng.random_range(0.01..0.09) * r
                }
            } else {
                rng.random_range(-3.0..3.0)
            }
        })
        .collect()
}

#[test]
fn every_term_gradient_matches_central_differences_on_every_robot() {
    let terms: Vec<Term> = Term::ALL
        .into_iter()
        .filter(|t| !CHECKED_ELSEWHERE.contains(t))
        .collect();
    let mut active = [false; Term::COUNT];
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for name in ROBOTS {
        let model = robot(name).model;
        let n = model.dof();
        for trial in 0..20 {
            let q = if trial % 2 == 0 {
                random_q(&model, &mut rng)
            } else {
                near_limits(&model, &mut rng)
            };
            // History a little behind q, so the difference terms are not at their minimum.
            let hist: Vec<Vec<f64>> = (0..3)
                .map(|k| {
                    q.iter()
                        .map(|v| v - 0.02 * (k + 1) as f64 + rng.random_range(-0.01..0.01))
                        .collect()
                })
                .collect();
            // A floor above the manipulability everywhere keeps the singularity term active.
            let floors = vec![5.0; model.chains().len()];
            let mut obj = Objective::new(&model, &hist[2], check_weights(), floors);
            obj.record(&hist[1]);
            obj.record(&hist[0]);
            for c in 0..model.chains().len() {
                let p = DVec3::new(
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                    rng.random_range(0.0..0.8),
                );
                let r = DQuat::from_euler(
                    EulerRot::ZYX,
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-1.5..1.5),
                    rng.random_range(-3.0..3.0),
                );
                obj.set_goal(c, p, DMat3::from_quat(r));
            }
            // The null-space projector at the last solution, as a solve freezes it.
            let mut at_last = vec![0.0; n];
            let _ = obj.evaluate(&model, &hist[0], &mut at_last);
            obj.update_null_projector();
            for &term in &terms {
                let mut grad = vec![0.0; n];
                let value = obj.evaluate_terms(&model, &q, &mut grad, &[term]);
                assert!(value.is_finite());
                let mut scratch = vec![0.0; n];
                // Fourth-order central differences: near a singularity the terms curve
                // sharply and the two-point formula's h^2 error would dominate.
                let fd = fourth_order_gradient(&q, 1e-5, |qd| {
                    obj.evaluate_terms(&model, qd, &mut scratch, &[term])
                });
                let (diff, scale) = error_and_scale(&grad, &fd);
                active[term as usize] |= scale > 0.0;
                let rel = diff / scale.max(1e-6);
                assert!(
                    rel <= 1e-5,
                    "{name} trial {trial} {term:?}: relative error {rel:e}\n analytic {grad:?}\n differences {fd:?}"
                );
                if term == Term::JointLimits && trial % 2 == 1 {
                    assert!(
                        scale > 0.0,
                        "{name}: joint-limit term inactive near the limits"
                    );
                }
            }
        }
    }
    for term in terms {
        assert!(
            active[term as usize],
            "{term:?}: zero gradient on every robot and trial, so its check proves nothing"
        );
    }
}
