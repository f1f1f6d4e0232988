//! Smoothness of the motion along BENCH.md's lissajous path (ur5 and the redundant sawyer,
//! period 400, dt 10 ms): the mean joint jerk by finite differences over the solutions, with
//! and without the smoothness terms. No timing: the figures are the same on any machine.
//!
//! Before the optimizer's fix (a loose stopping rule leaving a residual that changed from one
//! instant to the next, a warm start one whole step behind, smoothness terms over a padded
//! history), these runs gave a mean jerk of 28.93 rad/s^3 with the default weights and 34.28
//! with the smoothness terms off; following the path exactly gives 10.78 (pink, a
//! differential IK, gives 10.83 on the same goals over 2000 instants). Now: 11.04 and 10.78.

mod common;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{EeGoal, Kinematics, Solver, SolverSettings, Term};

const DT_S: f64 = 0.01;
const PERIOD: f64 = 400.0;
const INSTANTS: usize = 800;
/// Hubo8's run: a slow goal (period 4000), long enough for its null space to reach its own
/// links (after about 1,550 instants).
const HUBO8_PERIOD: f64 = 4000.0;
const HUBO8_INSTANTS: usize = 2400;
/// Today's 11.04 and a margin.
const JERK_DEFAULT_MAX: f64 = 11.5;
/// Today's 10.78 (the path's own jerk) and a margin.
const JERK_SMOOTH0_MAX: f64 = 11.0;
/// Sawyer (7 joints, so a null space the pose terms leave free) without the smoothness
/// terms: 8.84 today, pink 8.79 on the same goals over 2000 instants; 18,292 over 2000
/// instants before the Hessian start had a curvature floor in that null space.
const SAWYER_JERK_SMOOTH0_MAX: f64 = 9.5;
/// Hubo8 (8 joints, a two-dimensional null space) on the slow path without the smoothness
/// terms: its null space drifts until the forearm meets the torso's self-collision margin.
/// Before the estimate carried that margin's curvature the null space slid along it in jumps
/// of up to 0.02 rad every few instants: 2,767 rad/s^3 over these instants (1,678 over
/// 4000; pink 5.88); now 9.75 (5.85 over 4000).
const HUBO8_JERK_SMOOTH0_MAX: f64 = 20.0;
/// Jaco7 (7 joints) on the slow path with the default weights: away from obstacles only the
/// acceleration term acted in its null space, whose optimum there is the constant-velocity
/// continuation, so the self-motion coasted at 0.58 rad/s until a joint limit or a
/// self-collision margin turned it back: 8.37 rad/s^3 over these instants (11.6 over 4000,
/// pink 0.071). With the null-space velocity term: 0.105 (0.081 over 4000).
const JACO7_JERK_DEFAULT_MAX: f64 = 1.0;

/// The lissajous goal at solve `k` of a path of `period` solves, relative to the start pose.
fn lissajous(k: usize, period: f64) -> EeGoal {
    let t = 2.0 * std::f64::consts::PI / period * k as f64;
    let offset = DVec3::new(
        0.10 * t.sin(),
        0.20 * (1.0 - t.cos()),
        0.10 * (2.0 * t).sin(),
    );
    EeGoal::relative(
        offset,
        DQuat::from_mat3(&DMat3::from_rotation_z(0.3 * t.sin())),
    )
}

/// Mean joint jerk norm (rad/s^3) and mean tip position error (m) along the path at period
/// 400, over `INSTANTS`.
fn run(robot: &str, smoothness: bool) -> (f64, f64) {
    run_path(robot, smoothness, PERIOD, INSTANTS)
}

/// [`run`] along a path of `period` solves, over `instants`.
fn run_path(robot: &str, smoothness: bool, period: f64, instants: usize) -> (f64, f64) {
    let r = common::robot(robot);
    let settings = SolverSettings {
        dt_s: DT_S,
        max_time_s: None,
        tip_smoothing: if smoothness {
            SolverSettings::default().tip_smoothing
        } else {
            0.0
        },
        ..SolverSettings::default()
    };
    let mut solver = Solver::for_robot(&r, settings).unwrap();
    if !smoothness {
        let mut w = solver.settings().weights;
        for t in [
            Term::MinVelocity,
            Term::MinAcceleration,
            Term::MinJerk,
            Term::NullVelocity,
        ] {
            w.set(t, 0.0);
        }
        assert!(solver.set_weights(w));
    }
    let start = *solver.start_pose(0);
    let tip = solver.model().chains()[0].tip;
    let mut kin = Kinematics::new(solver.model());
    let mut q = vec![0.0; solver.model().dof()];
    let mut history = vec![r.config.start.clone()];
    let mut pos_err = 0.0;
    for k in 1..=instants {
        let goal = lissajous(k, period);
        solver.solve(&[goal], &mut q).unwrap();
        kin.update(solver.model(), &q).unwrap();
        pos_err +=
            (kin.link_pose(tip).translation - (start.translation + goal.position_m)).length();
        history.push(q.clone());
    }
    let diff = |x: &[Vec<f64>]| -> Vec<Vec<f64>> {
        x.windows(2)
            .map(|w| {
                w[1].iter()
                    .zip(&w[0])
                    .map(|(b, a)| (b - a) / DT_S)
                    .collect()
            })
            .collect()
    };
    let jerk = diff(&diff(&diff(&history)));
    let mean_jerk = jerk
        .iter()
        .map(|j| j.iter().map(|v| v * v).sum::<f64>().sqrt())
        .sum::<f64>()
        / jerk.len() as f64;
    (mean_jerk, pos_err / instants as f64)
}

#[test]
fn default_weights_track_the_lissajous_without_adding_jerk() {
    let (jerk, err) = run("ur5", true);
    assert!(jerk <= JERK_DEFAULT_MAX, "mean jerk {jerk} rad/s^3");
    assert!(err <= 1e-4, "mean position error {err} m");
}

#[test]
fn without_smoothness_terms_the_motion_is_the_path_itself() {
    let (jerk, err) = run("ur5", false);
    assert!(jerk <= JERK_SMOOTH0_MAX, "mean jerk {jerk} rad/s^3");
    assert!(err <= 2e-5, "mean position error {err} m");
}

#[test]
fn a_redundant_arm_without_smoothness_terms_does_not_wander_in_its_null_space() {
    let (jerk, err) = run("sawyer", false);
    assert!(jerk <= SAWYER_JERK_SMOOTH0_MAX, "mean jerk {jerk} rad/s^3");
    assert!(err <= 2e-5, "mean position error {err} m");
}

#[test]
fn a_null_space_that_reaches_the_arm_s_own_links_slides_along_them_smoothly() {
    let (jerk, err) = run_path("hubo8", false, HUBO8_PERIOD, HUBO8_INSTANTS);
    assert!(jerk <= HUBO8_JERK_SMOOTH0_MAX, "mean jerk {jerk} rad/s^3");
    assert!(err <= 2e-5, "mean position error {err} m");
}

#[test]
fn a_redundant_arm_s_self_motion_does_not_coast_along_a_slow_path() {
    let (jerk, err) = run_path("jaco7", true, HUBO8_PERIOD, HUBO8_INSTANTS);
    assert!(jerk <= JACO7_JERK_DEFAULT_MAX, "mean jerk {jerk} rad/s^3");
    assert!(err <= 1e-4, "mean position error {err} m");
}
