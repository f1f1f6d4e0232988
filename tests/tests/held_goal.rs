//! A held goal is pursued and a moving obstacle avoided in every mode of the real service: a
//! goal sent once is reached, a sphere swept through the forearm by poses alone (no new goal)
//! is avoided (the distances checked again with the engine's own kinematics and capsules at
//! every published configuration), a goal the scene blocks is approached and then left (the
//! loop settles), and with nothing to pursue the event loop publishes nothing.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, Solution, SolutionFlags};
use cik_engine::glam::DVec3;
use cik_tests::{
    ArmCapsules, IDENTITY, at, check, check_solution, poll_until, start_service, wait_stats,
    wait_status, with_timeout,
};

/// The three ways the service waits for work, as command-line arguments.
const EVENT: &[&str] = &["--robot", "ur5"];
const FIXED_RATE: &[&str] = &["--robot", "ur5", "--rate-hz", "1000"];
const BUSY_POLL: &[&str] = &["--robot", "ur5", "--wait", "busy-poll"];

/// Longest a solve's time step can be in event mode (s): the service clamps it there.
const DT_MAX_S: f64 = 0.1;

/// Longest the arm may take to reach a goal 5 cm away: far above the ~0.1 s it needs.
const REACH_TIMEOUT: Duration = Duration::from_secs(10);

/// Polls the newest solution until `done` holds of it.
///
/// # Panics
/// If it does not within `timeout`.
fn poll_solution(c: &mut Client, timeout: Duration, done: impl Fn(&Solution) -> bool) -> Solution {
    let every = Duration::from_millis(5);
    poll_until(timeout, every, || c.latest_solution(), done).unwrap_or_else(|last| {
        panic!("condition not met within {timeout:?}; latest solution {last:?}")
    })
}

/// Waits until the service has settled: two statuses at least 0.9 s apart with the same count
/// of published solutions. Returns that count.
///
/// # Panics
/// If the service keeps publishing for 15 s.
fn settled(c: &mut Client) -> u64 {
    let deadline = Instant::now() + Duration::from_secs(15);
    let mut before = wait_status(c, Duration::from_secs(5), |s| s.published_ns > 0);
    loop {
        let after = wait_status(c, Duration::from_secs(5), |s| {
            s.published_ns >= before.published_ns + 900_000_000
        });
        if after.stats.solutions_published == before.stats.solutions_published {
            return after.stats.solutions_published;
        }
        assert!(
            Instant::now() < deadline,
            "the service never settled: {} solutions in the last second",
            after.stats.solutions_published - before.stats.solutions_published
        );
        before = after;
    }
}

/// Sends a goal 5 cm from the start once and waits until the arm is within 1 mm of it; then
/// the service settles and publishes nothing more.
fn reaches_a_goal_sent_once(tag: &'static str, args: &'static [&'static str]) {
    with_timeout(Duration::from_secs(60), move || {
        let service = start_service(tag, args);
        let mut c = service.connect().unwrap();
        let seq = c
            .set_goal(ChainTarget::relative([0.05, 0.0, 0.0], IDENTITY))
            .unwrap();
        let sent = Instant::now();
        let first = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        check(&c, &first);
        let reached = poll_solution(&mut c, REACH_TIMEOUT, |s| s.position_error_m < 1e-3);
        check(&c, &reached);
        assert_eq!(reached.goal_seq, seq, "answers the one goal sent");
        assert!(
            reached.flags.contains(SolutionFlags::STALE_GOAL),
            "reached by steps that pursue the held goal"
        );
        let reached_after = sent.elapsed();
        let published = settled(&mut c);
        eprintln!(
            "{tag}: within 1 mm after {reached_after:?}; settled after {published} solutions"
        );
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.goals_received == 1);
        assert_eq!(
            stats.goals_answered, 1,
            "pursuit steps are no extra answers"
        );
        assert_eq!(stats.goals_superseded, 0);
    });
}

#[test]
fn event_mode_reaches_a_goal_sent_once_and_then_sleeps() {
    reaches_a_goal_sent_once("reach-event", EVENT);
}

#[test]
fn fixed_rate_reaches_a_goal_sent_once() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("reach-rate", FIXED_RATE);
        let mut c = service.connect().unwrap();
        let seq = c
            .set_goal(ChainTarget::relative([0.05, 0.0, 0.0], IDENTITY))
            .unwrap();
        c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        let reached = poll_solution(&mut c, REACH_TIMEOUT, |s| s.position_error_m < 1e-3);
        check(&c, &reached);
        assert_eq!(reached.goal_seq, seq, "answers the one goal sent");
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.goals_received == 1);
        assert_eq!(stats.goals_answered, 1);
    });
}

#[test]
fn busy_poll_reaches_a_goal_sent_once_and_then_stops_publishing() {
    reaches_a_goal_sent_once("reach-busy", BUSY_POLL);
}

/// Holds the start with one goal, then sweeps a sphere through the forearm by obstacle poses
/// alone: every solution keeps its distance, solutions keep coming, and the arm moves away.
fn avoids_a_sphere_swept_through_the_held_arm(tag: &'static str, args: &'static [&'static str]) {
    with_timeout(Duration::from_secs(60), move || {
        let service = start_service(tag, args);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        // The forearm of the UR5 at its start passes near (0.35, -0.02, 0.48).
        let target = [0.35, -0.02, 0.48];
        let from = [target[0], target[1] - 0.6, target[2]];
        c.add_sphere(1, 0.06, at(from)).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        let seq = c
            .set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        let mut prev = Some(c.wait_for_goal(seq, Duration::from_secs(2)).unwrap());
        let mut closest = f64::INFINITY;
        let mut moved = 0.0f64;
        let mut capsules = ArmCapsules::of("ur5");
        let mut last_y = from[1];
        // Into the arm and through where the forearm was, 0.5 mm per solution and about 1 ms:
        // a step per solution, not per unit of time, so that a stall of either process
        // cannot make the sphere jump into the arm.
        for step in 0..1600 {
            let y = from[1] + 0.0005 * f64::from(step);
            c.move_obstacle(1, at([target[0], y, target[2]])).unwrap();
            std::thread::sleep(Duration::from_millis(1));
            let s = c
                .wait_solution(Duration::from_secs(1))
                .expect("a moved obstacle brings a solution");
            check_solution(&robot, prev.as_ref(), &s, DT_MAX_S);
            assert_eq!(s.goal_seq, seq, "no goal but the held one");
            assert!(
                s.min_distance_m >= 0.0,
                "penetration of {} m",
                s.min_distance_m
            );
            // Checked again with the engine's capsules, against the sphere where it is now
            // and where it was one move ago (the solution may predate the move's arrival).
            let now = capsules.sphere_distance_m(s.q(), DVec3::new(target[0], y, target[2]), 0.06);
            let before =
                capsules.sphere_distance_m(s.q(), DVec3::new(target[0], last_y, target[2]), 0.06);
            assert!(
                now.max(before) >= 0.0,
                "the engine's capsules overlap the sphere by {} m",
                -now.max(before)
            );
            last_y = y;
            closest = closest.min(s.min_distance_m);
            for (q, q0) in s.q().iter().zip(&robot.start) {
                moved = moved.max((q - q0).abs());
            }
            prev = Some(s);
        }
        assert!(
            closest < 0.15,
            "the sphere never came near the arm ({closest} m): the test proves nothing"
        );
        assert!(
            moved > 0.05,
            "the arm moved only {moved} rad out of the way"
        );
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.poses_applied > 100);
        assert_eq!(stats.poses_refused, 0);
        assert_eq!(stats.goals_received, 1);
        assert_eq!(
            stats.goals_received,
            stats.goals_answered + stats.goals_superseded
        );
    });
}

#[test]
fn event_mode_avoids_a_sphere_swept_through_the_held_arm() {
    avoids_a_sphere_swept_through_the_held_arm("sweep-event", EVENT);
}

#[test]
fn fixed_rate_avoids_a_sphere_swept_through_the_held_arm() {
    avoids_a_sphere_swept_through_the_held_arm("sweep-rate", FIXED_RATE);
}

#[test]
fn busy_poll_avoids_a_sphere_swept_through_the_held_arm() {
    avoids_a_sphere_swept_through_the_held_arm("sweep-busy", BUSY_POLL);
}

#[test]
fn event_mode_settles_short_of_a_goal_inside_an_obstacle() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("blocked", EVENT);
        let mut c = service.connect().unwrap();
        let tip = c.robot_info().start_tip_poses[0].position_m;
        // A goal 10 cm ahead of the tip, at the centre of a sphere: out of reach for good.
        let goal = [tip[0] + 0.1, tip[1], tip[2]];
        c.add_sphere(1, 0.06, at(goal)).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        let seq = c
            .set_goal(ChainTarget::relative([0.1, 0.0, 0.0], IDENTITY))
            .unwrap();
        c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        let published = settled(&mut c);
        let last = c.latest_solution().expect("solutions came");
        check(&c, &last);
        assert!(published > 1, "the held goal was never pursued");
        assert!(
            last.min_distance_m >= 0.0,
            "penetration of {} m",
            last.min_distance_m
        );
        assert!(
            last.position_error_m > 0.01,
            "the goal inside the sphere was reached ({} m): the test proves nothing",
            last.position_error_m
        );
    });
}

#[test]
fn event_mode_publishes_nothing_without_a_goal() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("idle", EVENT);
        let mut c = service.connect().unwrap();
        assert_eq!(settled(&mut c), 0);
        let stats = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        assert_eq!(stats.cycles, 0, "the idle loop ran cycles");
    });
}
