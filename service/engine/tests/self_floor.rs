//! Self-collision floors: a pair that overlaps in the start configuration never pushes the arm
//! away (the arm holds still with its goal at the start pose), yet is kept from getting closer.

use cik_engine::{EeGoal, Kinematics, Robot, Solver, SolverSettings, Term};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

mod common;

/// The ur5 at a start where a checked self-collision pair overlaps by at least 5 mm, and that
/// pair (capsule indices).
fn overlapping_start() -> (Robot, (usize, usize), f64) {
    let mut robot = common::robot("ur5");
    let probe = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    let caps = probe.objective().capsules().to_vec();
    let pairs = probe.objective().self_pairs().to_vec();
    let mut kin = Kinematics::new(&robot.model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20_000 {
        let q = common::random_q(&robot.model, &mut rng);
        kin.update(&robot.model, &q).unwrap();
        let hits: Vec<((usize, usize), f64)> = pairs
            .iter()
            .map(|&(i, j)| ((i, j), caps[i].distance_to_m(&caps[j], &kin)))
            .filter(|(_, d)| *d < 0.0)
            .collect();
        // Exactly one pair overlapping, by 5 to 20 mm: a start as a user would meet it.
        if let [(pair, d)] = hits.as_slice()
            && (-0.02..-0.005).contains(d)
        {
            robot.config.start = q;
            return (robot, *pair, *d);
        }
    }
    panic!("no start with one overlapping pair found");
}

fn pair_distance(solver: &Solver, (i, j): (usize, usize), q: &[f64]) -> f64 {
    let model = solver.model();
    let mut kin = Kinematics::new(model);
    kin.update(model, q).unwrap();
    let caps = solver.objective().capsules();
    caps[i].distance_to_m(&caps[j], &kin)
}

/// The goal at the start tip pose: the arm has no reason to move.
fn start_goal(solver: &Solver) -> EeGoal {
    let pose = *solver.start_pose(0);
    EeGoal::absolute(pose.translation, pose.quaternion())
}

/// Asserts that no joint moves more than 1e-6 rad over 2000 solves (dt 1 ms) with the goal
/// at the start pose.
fn assert_holds_still(solver: &mut Solver) {
    let goal = start_goal(solver);
    let moved = hold_start_pose(solver, goal, 2000);
    assert!(
        moved <= 1e-6,
        "a joint moved {moved} rad with the goal at the start pose"
    );
}

fn hold_start_pose(solver: &mut Solver, goal: EeGoal, solves: usize) -> f64 {
    let start = solver.current().to_vec();
    let mut q = start.clone();
    let mut moved = 0.0f64;
    for _ in 0..solves {
        solver.solve(&[goal], &mut q).unwrap();
        for (a, b) in q.iter().zip(&start) {
            moved = moved.max((a - b).abs());
        }
    }
    moved
}

#[test]
fn an_overlapping_start_pair_does_not_push_the_arm_away() {
    let (robot, pair, d0) = overlapping_start();
    let mut solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    let floored = solver.floored_self_pairs();
    assert!(
        floored.iter().any(|p| (p.distance_m - d0).abs() < 1e-12),
        "the overlap {d0} m is not reported: {floored:?}"
    );
    assert_holds_still(&mut solver);

    // The same solver with its floors taken where that pair is apart pushes the arm: the
    // hold above is the floors' doing.
    let mut control = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    let apart = common::robot("ur5").config.start;
    assert!(pair_distance(&control, pair, &apart) > 0.03);
    control
        .objective_mut()
        .rebase_self_collision(&robot.model, &apart);
    let moved = hold_start_pose(&mut control, start_goal(&solver), 2000);
    assert!(
        moved > 1e-3,
        "without floors the overlap moved the arm only {moved} rad"
    );
}

#[test]
fn an_overlapping_start_pair_is_kept_from_getting_closer() {
    let (robot, pair, d0) = overlapping_start();
    let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    // A goal that pulls the pair together: the tip where a step down the pair distance's
    // gradient (by finite differences) takes it.
    let q0 = robot.config.start.clone();
    let grad = common::fourth_order_gradient(&q0, 1e-6, |q| pair_distance(&solver, pair, q));
    let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    let q_in: Vec<f64> = q0
        .iter()
        .zip(&grad)
        .zip(robot.model.joints())
        .map(|((q, g), j)| (q - 0.3 * g / norm).clamp(j.lower, j.upper))
        .collect();
    let mut kin = Kinematics::new(&robot.model);
    kin.update(&robot.model, &q_in).unwrap();
    let tip = *kin.link_pose(robot.model.chains()[0].tip);
    let goal = EeGoal::absolute(tip.translation, tip.quaternion());
    let pulled_in = pair_distance(&solver, pair, &q_in);
    assert!(
        pulled_in < d0 - 0.02,
        "the goal pose does not pull the pair in: {pulled_in}"
    );

    let closest = |self_collision_weight: Option<f64>| {
        let mut s = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
        if let Some(w) = self_collision_weight {
            let mut weights = s.settings().weights;
            weights.set(Term::SelfCollision, w);
            assert!(s.set_weights(weights));
        }
        let mut q = q0.clone();
        let mut closest = f64::INFINITY;
        for _ in 0..2000 {
            s.solve(&[goal], &mut q).unwrap();
            closest = closest.min(pair_distance(&s, pair, &q));
        }
        let tip_now = {
            let mut k = Kinematics::new(&robot.model);
            k.update(&robot.model, &q).unwrap();
            k.link_pose(robot.model.chains()[0].tip).translation
        };
        (closest, tip_now.distance(tip.translation))
    };
    let (with_term, _) = closest(None);
    let (without_term, reached) = closest(Some(0.0));
    eprintln!(
        "d0 {d0:.4} m, closest with the term {with_term:.4} m, without {without_term:.4} m (tip {reached:.4} m from goal)"
    );
    assert!(
        without_term < d0 - 0.01,
        "without the term the pair closes only to {without_term}"
    );
    assert!(
        with_term > d0 - 0.005,
        "with its floor the pair still closed from {d0} to {with_term}"
    );
}

#[test]
fn a_start_pair_inside_the_margin_is_an_ordinary_pair() {
    // iiwa7's own start puts links 5 and 7 within the 3 cm margin, apart: no floor, so the
    // term keeps its ordinary pull and the paper's figures for the robot stay as they were.
    let robot = common::robot("iiwa7");
    let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    assert!(solver.floored_self_pairs().is_empty());
    let floors = solver.objective().self_floors_m();
    assert!(floors.iter().all(|f| f.is_infinite()), "{floors:?}");
}
