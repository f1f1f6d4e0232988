//! `set_configuration` through the real service: bad vectors are refused by type in the
//! client and, sent raw past it, by the service, which runs on; a good one re-syncs the
//! solver (the answer says so and starts from it), even while a goal is pursued and when a
//! goal follows at once; the next goal moves on from it by one velocity-bounded step.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, ConfigurationError, Solution, SolutionFlags};
use cik_schemas::{Goal, GoalKind, wake};
use cik_tests::{
    IDENTITY, check, check_solution, goal_publisher, max_joint_difference, raw_node, start_service,
    wait_stats, wake_notifier, with_timeout,
};
use iceoryx2::prelude::*;

/// Longest a solve's time step can be in event mode (s): the service clamps it there.
const DT_MAX_S: f64 = 0.1;

/// A configuration of the UR5 away from its start, inside every limit.
const SYNCED: [f64; 6] = [2.5, -0.8, -1.6, -1.2, -1.57, -1.0];

/// Receives solutions until one answers `seq` of this client; returns them all, in order.
fn until_answered(c: &mut Client, seq: u64) -> Vec<Solution> {
    let me = c.client_id();
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut all = Vec::new();
    loop {
        let s = c
            .wait_solution(Duration::from_secs(2))
            .expect("solutions come");
        all.push(s);
        if s.goal_client_id == me && s.goal_seq >= seq {
            return all;
        }
        assert!(Instant::now() < deadline, "{seq} never answered");
    }
}

#[test]
fn bad_configurations_are_refused_by_type_before_sending() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("cfg-bad", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        assert_eq!(
            c.set_configuration(&SYNCED[..5]),
            Err(ConfigurationError::Length {
                expected: 6,
                found: 5
            })
        );
        let mut nan = SYNCED;
        nan[3] = f64::NAN;
        assert_eq!(
            c.set_configuration(&nan),
            Err(ConfigurationError::NotFinite {
                joint: robot.joint_names[3].clone()
            })
        );
        let mut far = SYNCED;
        far[1] = robot.upper[1] + 0.5;
        assert!(matches!(
            c.set_configuration(&far),
            Err(ConfigurationError::OutsideLimits { joint, .. }) if joint == robot.joint_names[1]
        ));
        let stats = wait_stats(&mut c, Duration::from_secs(3), |_| true);
        assert_eq!(stats.goals_received, 0, "nothing was sent");
    });
}

#[test]
fn bad_configurations_sent_raw_are_refused_and_the_loop_runs_on() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("cfg-raw", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        let node = raw_node();
        let publisher = goal_publisher(&node, service.instance());
        let notifier = wake_notifier(&node, service.instance());
        let config = |seq: u64, dof: u32, q: [f64; 6]| {
            let mut g = Goal {
                seq,
                kind: GoalKind::Configuration as u32,
                dof,
                ..Goal::default()
            };
            g.q[..6].copy_from_slice(&q);
            g
        };
        let mut nan = SYNCED;
        nan[0] = f64::NAN;
        let mut far = SYNCED;
        far[2] = robot.upper[2] + 1.0;
        let bad = [
            config(1, 5, SYNCED),
            config(2, 99, SYNCED),
            config(3, 6, nan),
            config(4, 6, far),
        ];
        for g in bad {
            publisher.send_copy(g).unwrap();
            notifier
                .notify_with_custom_event_id(EventId::new(wake::GOAL))
                .unwrap();
            let s = loop {
                let s = c.wait_solution(Duration::from_secs(2)).expect("an answer");
                if s.goal_client_id == 0 && s.goal_seq == g.seq {
                    break s;
                }
            };
            check(&c, &s);
            assert!(
                s.flags.contains(SolutionFlags::GOAL_REJECTED),
                "configuration {} refused",
                g.seq
            );
            assert!(!s.flags.contains(SolutionFlags::RESYNCED));
            assert!(
                max_joint_difference(s.q(), &robot.start) <= 1e-6,
                "the arm stays"
            );
        }
        // The loop runs on: a good goal is answered and moves the arm.
        let seq = c
            .set_goal(ChainTarget::relative([0.05, 0.0, 0.0], IDENTITY))
            .unwrap();
        let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        assert!(!s.flags.contains(SolutionFlags::GOAL_REJECTED));
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.goals_received == 5);
        assert_eq!(stats.goals_rejected, 4);
    });
}

#[test]
fn a_configuration_set_mid_pursuit_resyncs_and_the_next_goal_moves_on_from_it() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("cfg-resync", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        // A goal 30 cm away: the arm is still on its way when the configuration comes.
        let seq = c
            .set_goal(ChainTarget::relative([0.0, 0.3, 0.0], IDENTITY))
            .unwrap();
        c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        let seq = c.set_configuration(&SYNCED).unwrap();
        let answers = until_answered(&mut c, seq);
        let s = answers.last().unwrap();
        assert!(s.flags.contains(SolutionFlags::RESYNCED), "{:?}", s.flags);
        assert!(s.flags.contains(SolutionFlags::HELD), "{:?}", s.flags);
        assert!(
            max_joint_difference(s.q(), &SYNCED) <= 1e-9,
            "starts from it: {:?}",
            s.q()
        );
        // A goal from there: one velocity-bounded step from the synced configuration, no pull
        // back toward where the arm was.
        let seq = c
            .set_goal(ChainTarget::relative([0.0, 0.0, 0.05], IDENTITY))
            .unwrap();
        let next = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        check_solution(&robot, Some(s), &next, DT_MAX_S);
        assert!(!next.flags.contains(SolutionFlags::RESYNCED));

        // A configuration with a goal right behind it: neither is lost.
        let cfg = c.set_configuration(&robot.start).unwrap();
        let goal = c
            .set_goal(ChainTarget::relative([0.05, 0.0, 0.0], IDENTITY))
            .unwrap();
        assert_eq!(goal, cfg + 1);
        let answers = until_answered(&mut c, goal);
        let first = answers
            .iter()
            .position(|s| s.flags.contains(SolutionFlags::RESYNCED))
            .expect("the configuration was applied");
        let resynced = &answers[first];
        assert!(
            max_joint_difference(resynced.q(), &robot.start) <= robot.velocity[0] * DT_MAX_S,
            "the answer starts from the configuration: {:?}",
            resynced.q()
        );
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.goals_received == 5);
        assert_eq!(stats.goals_rejected, 0);
        assert_eq!(
            stats.goals_received,
            stats.goals_answered + stats.goals_superseded
        );
    });
}
