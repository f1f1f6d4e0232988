//! `Solver::set_configuration`: the robot's measured state is checked, and the solver goes on
//! from it with no pull back toward the configuration it had before.

mod common;

use cik_engine::glam::{DQuat, DVec3};
use cik_engine::{DofMismatchError, EeGoal, SetConfigurationError, Solver, SolverSettings};
use common::{ROBOTS, robot};

#[test]
fn bad_configurations_are_refused_by_type_and_change_nothing() {
    let mut s = Solver::for_robot(&robot("ur5"), SolverSettings::default()).unwrap();
    let before = s.current().to_vec();
    let n = before.len();
    assert_eq!(
        s.set_configuration(&before[..n - 1]),
        Err(SetConfigurationError::Dof(DofMismatchError {
            expected: n,
            found: n - 1
        }))
    );
    let mut nan = before.clone();
    nan[2] = f64::NAN;
    assert_eq!(
        s.set_configuration(&nan),
        Err(SetConfigurationError::NotFinite { joint: 2 })
    );
    let mut far = before.clone();
    let upper = s.model().joints()[1].upper;
    far[1] = upper + 0.1;
    assert!(matches!(
        s.set_configuration(&far),
        Err(SetConfigurationError::OutsideLimits { joint: 1, .. })
    ));
    assert_eq!(s.current(), &before[..]);
}

#[test]
fn after_a_resync_the_solver_moves_on_from_the_given_configuration_without_pulling_back() {
    for name in ROBOTS {
        let mut s = Solver::for_robot(
            &robot(name),
            SolverSettings {
                dt_s: 0.01,
                ..SolverSettings::default()
            },
        )
        .unwrap();
        let n = s.current().len();
        let mut q = vec![0.0; n];
        // Build up motion history: the arm moving fast toward a goal.
        let goal = EeGoal::relative(DVec3::new(0.1, 0.1, -0.05), DQuat::IDENTITY);
        for _ in 0..20 {
            s.solve(&[goal], &mut q).unwrap();
        }
        let old = s.current().to_vec();
        // The measured state: the start, where the arm is not.
        let synced = robot(name).config.start.clone();
        s.set_configuration(&synced).unwrap();
        assert_eq!(s.current(), &synced[..]);
        let mut hold = vec![EeGoal::HOLD_START; 1];
        s.hold_goals(&mut hold);
        for k in 0..5 {
            s.solve(&hold, &mut q).unwrap();
            let mut toward_old = 0.0;
            let mut dist_old = 0.0;
            for (i, j) in s.model().joints().iter().enumerate() {
                let step = (q[i] - synced[i]).abs();
                assert!(
                    step <= j.velocity_limit * 0.01 * (k + 1) as f64 + 1e-12,
                    "{name}: joint {i} left the velocity bound"
                );
                toward_old += (q[i] - synced[i]) * (old[i] - synced[i]);
                dist_old += (old[i] - synced[i]).powi(2);
            }
            // Moving toward the old configuration by more than 1e-4 of the way would be the
            // history pulling back; holding the tips at the synced pose, nothing else does.
            assert!(
                toward_old <= 1e-4 * dist_old,
                "{name}: solve {k} moved back toward the old configuration"
            );
        }
    }
}
