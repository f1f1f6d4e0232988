//! Outputs are always finite and inside the joint and velocity limits, whatever the goal.

mod common;

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{EeGoal, Mode, SolveError, Solver, SolverSettings};
use common::{ROBOTS, robot, solver_10ms};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn check_step(solver: &Solver, prev: &[f64], q: &[f64], dt: f64, what: &str) {
    for (i, j) in solver.model().joints().iter().enumerate() {
        assert!(q[i].is_finite(), "{what}: joint {i} not finite");
        assert!(
            q[i] >= j.lower && q[i] <= j.upper,
            "{what}: joint {i} = {} outside [{}, {}]",
            q[i],
            j.lower,
            j.upper
        );
        let step = (q[i] - prev[i]).abs();
        assert!(
            step <= j.velocity_limit * dt * (1.0 + 1e-12),
            "{what}: joint {i} stepped {step} > {}",
            j.velocity_limit * dt
        );
    }
}

#[test]
fn outputs_stay_inside_joint_and_velocity_limits_for_any_goal() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for name in ROBOTS {
        let r = robot(name);
        let dt = 0.004;
        let settings = SolverSettings {
            dt_s: dt,
            mode: Mode::Cik,
            ..SolverSettings::default()
        };
        let mut solver = Solver::for_robot(&r, settings).unwrap();
        let n = solver.model().dof();
        let mut q = vec![0.0; n];
        let mut prev = r.config.start.clone();
        let mut goals = vec![EeGoal::HOLD_START; solver.model().chains().len()];
        for k in 0..600 {
            // Jumps between far, unreachable goals (10 m away) and random nearby ones.
            let far = k % 100 < 50;
            let p = if far {
                DVec3::new(
                    rng.random_range(-10.0..10.0),
                    rng.random_range(-10.0..10.0),
                    rng.random_range(-10.0..10.0),
                )
            } else {
                DVec3::new(
                    rng.random_range(-0.8..0.8),
                    rng.random_range(-0.8..0.8),
                    rng.random_range(-0.2..1.0),
                )
            };
            let rot = DQuat::from_rotation_arc(
                DVec3::Z,
                DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    1.0,
                )
                .normalize(),
            );
            goals[0] = EeGoal::absolute(p, rot);
            let status = solver.solve(&goals, &mut q).unwrap();
            check_step(&solver, &prev, &q, dt, &format!("{name} solve {k}"));
            assert!(status.objective.is_finite() && status.position_error_m.is_finite());
            // No arm here spans 3 m (tests/flags.rs checks the reach itself).
            if far && p.length() > 3.0 {
                assert!(
                    status.out_of_reach,
                    "{name} solve {k}: a goal {} m away must be flagged out of reach",
                    p.length()
                );
            }
            prev.copy_from_slice(&q);
        }
    }
}

#[test]
fn malformed_goals_are_errors_and_leave_the_state_untouched() {
    let r = robot("ur5");
    let mut solver = Solver::for_robot(&r, SolverSettings::default()).unwrap();
    let mut q = vec![0.0; 6];
    solver.solve(&[EeGoal::HOLD_START], &mut q).unwrap();
    let before = solver.current().to_vec();
    let nan = EeGoal::absolute(DVec3::new(f64::NAN, 0.0, 0.0), DQuat::IDENTITY);
    assert_eq!(
        solver.solve(&[nan], &mut q),
        Err(SolveError::GoalNotFinite { chain: 0 })
    );
    let zero = EeGoal::absolute(DVec3::ZERO, DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0));
    assert_eq!(
        solver.solve(&[zero], &mut q),
        Err(SolveError::ZeroQuaternion { chain: 0 })
    );
    assert_eq!(
        solver.solve(&[], &mut q),
        Err(SolveError::GoalCount {
            expected: 1,
            found: 0
        })
    );
    assert_eq!(
        solver.solve(&[EeGoal::HOLD_START], &mut [0.0; 3]),
        Err(SolveError::OutputLength {
            expected: 6,
            found: 3
        })
    );
    assert_eq!(solver.current(), &before[..]);
    // A non-unit quaternion is normalised, not rejected.
    let long = EeGoal::relative(DVec3::ZERO, DQuat::from_xyzw(0.0, 0.0, 0.0, 3.0));
    assert!(solver.solve(&[long], &mut q).is_ok());
}

#[test]
fn reaches_a_reachable_goal_and_reports_small_errors() {
    for name in ROBOTS {
        let r = robot(name);
        let mut solver = solver_10ms(&r);
        let mut q = vec![0.0; solver.model().dof()];
        let goal = EeGoal::relative(DVec3::new(0.05, -0.04, 0.03), DQuat::from_rotation_z(0.2));
        let mut status = None;
        for _ in 0..300 {
            status = Some(solver.solve(&[goal], &mut q).unwrap());
        }
        let s = status.unwrap();
        assert!(
            s.position_error_m < 1e-3,
            "{name}: position error {} m",
            s.position_error_m
        );
        assert!(
            s.rotation_error_rad < 1e-2,
            "{name}: rotation error {} rad",
            s.rotation_error_rad
        );
        assert!(!s.out_of_reach);
    }
}

#[test]
fn settings_are_validated_with_the_field_named() {
    let r = robot("ur5");
    let bad = SolverSettings {
        dt_s: -1.0,
        ..SolverSettings::default()
    };
    let e = Solver::for_robot(&r, bad).unwrap_err();
    assert!(e.to_string().contains("dt_s"), "{e}");
    let mut bad = SolverSettings::default();
    bad.weights.0[0] = f64::NAN;
    assert!(Solver::new(r.model.clone(), &r.config.start, bad).is_err());
    let e = Solver::new(
        r.model.clone(),
        &[0.0; 6].map(|_| 99.0),
        SolverSettings::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("outside its limits"), "{e}");
}
