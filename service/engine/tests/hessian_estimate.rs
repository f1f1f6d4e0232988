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

/// An objective at `q0` (its history and goals there), evaluated there once and with the
/// null-space projector of that evaluation, as a solve starts.
fn objective_at(model: &cik_engine::RobotModel, q0: &[f64], weights: Weights) -> Objective {
    let floors = vec![f64::NEG_INFINITY; model.chains().len()];
    let mut obj = Objective::new(model, q0, weights, floors);
    let mut grad = vec![0.0; model.dof()];
    let _ = obj.evaluate(model, q0, &mut grad);
    obj.update_null_projector();
    obj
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
            let mut obj = objective_at(&model, &q0, modelled_weights());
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

#[test]
fn a_redundant_arm_gets_a_curvature_floor_in_its_null_space_and_nowhere_else() {
    // Sawyer (7 joints, one tip: a one-dimensional null space) with only the pose terms:
    // the Gauss-Newton matrix J^T W J is singular, and the estimate adds mu N, N the
    // projector on J's null space. So H z = mu z for z in the null space, and H v equals
    // the pose terms' J^T W J v for v in J's row space.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let model = robot("sawyer").model;
    let n = model.dof();
    let mut weights = Weights::default();
    for term in Term::ALL {
        if !matches!(term, Term::EePosition | Term::EeOrientation) {
            weights.set(term, 0.0);
        }
    }
    for _ in 0..5 {
        let q0 = random_q(&model, &mut rng);
        let mut obj = objective_at(&model, &q0, weights);
        let mut h = vec![0.0; n * n];
        obj.hessian_estimate(&model, &q0, &mut h);

        let mut kin = cik_engine::Kinematics::new(&model);
        kin.update(&model, &q0).unwrap();
        let tip = model.chains()[0].tip;
        let mut columns = vec![[0.0; 6]; n];
        kin.jacobian(&model, tip, kin.link_pose(tip).translation, &mut columns);
        let j = nalgebra::DMatrix::from_fn(6, n, |r, i| columns[i][r]);
        // The eigenvector of J^T J of the least eigenvalue (0) spans the null space.
        let eigen = (j.transpose() * &j).symmetric_eigen();
        let least = eigen.eigenvalues.imin();
        let z: Vec<f64> = eigen.eigenvectors.column(least).iter().copied().collect();
        let jz = &j * nalgebra::DVector::from_column_slice(&z);
        assert!(jz.norm() < 1e-9, "z is in the null space ({})", jz.norm());
        let hz: Vec<f64> = (0..n)
            .map(|r| (0..n).map(|c| h[r * n + c] * z[c]).sum())
            .collect();
        let mu = (0..n).map(|i| hz[i] * z[i]).sum::<f64>();
        let trace: f64 = (0..n).map(|i| h[i * n + i]).sum();
        assert!(
            mu > 1e-4 * trace / n as f64,
            "a floor: z^T H z = {mu}, trace {trace}"
        );
        assert!(
            mu < 1e-2 * trace / n as f64,
            "a small one: {mu}, trace {trace}"
        );
        for i in 0..n {
            assert!(
                (hz[i] - mu * z[i]).abs() < 1e-9 * trace,
                "H z = mu z: {hz:?}"
            );
        }
        // A row-space direction sees no floor: H v = J^T W J v with W the pose weights
        // times their grooves' ratios, i.e. H v - mu_v v has no null-space component, and
        // the floor leaves z^T H v = 0.
        let v: Vec<f64> = (0..n).map(|i| columns[i][0]).collect();
        let zhv: f64 = (0..n)
            .map(|r| z[r] * (0..n).map(|c| h[r * n + c] * v[c]).sum::<f64>())
            .sum();
        assert!(zhv.abs() < 1e-9 * trace, "z^T H v = {zhv}");
    }
}

#[test]
fn the_null_space_projector_annihilates_the_tips_jacobian_and_is_a_projector() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for name in ROBOTS {
        let model = robot(name).model;
        let n = model.dof();
        for _ in 0..5 {
            let q0 = random_q(&model, &mut rng);
            let obj = objective_at(&model, &q0, Weights::default());
            let p = obj
                .null_projector()
                .expect("a projector at a random configuration");
            let mut kin = cik_engine::Kinematics::new(&model);
            kin.update(&model, &q0).unwrap();
            let p = nalgebra::DMatrix::from_row_slice(n, n, p);
            assert!((&p - p.transpose()).amax() < 1e-9, "{name}: symmetric");
            // (J J^T)^-1 is damped by 1e-9 of its mean diagonal: a projector to about 1e-5 at
            // configurations this close to a singularity.
            let e = (&p * &p - &p).amax();
            assert!(e < 1e-4, "{name}: idempotent ({e})");
            for chain in model.chains() {
                let mut columns = vec![[0.0; 6]; n];
                let tip = kin.link_pose(chain.tip).translation;
                kin.jacobian(&model, chain.tip, tip, &mut columns);
                let j = nalgebra::DMatrix::from_fn(6, n, |r, i| columns[i][r]);
                let e = (&j * &p).amax();
                assert!(e < 1e-4, "{name}: J P = 0 ({e})");
            }
            // Its rank is the null space's dimension: the joints beyond the tips' six.
            let trace = p.trace();
            let expected = n.saturating_sub(6 * model.chains().len()) as f64;
            assert!((trace - expected).abs() < 1e-4, "{name}: trace {trace}");
        }
    }
}
