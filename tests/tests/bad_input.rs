//! Bad input over the real shared-memory topics: samples written with iceoryx2 directly (not
//! through the validating client), with NaN, zero quaternions, wrong chain counts, unknown
//! frames and modes, and counts far beyond capacity. The service answers each goal with the
//! rejected flag, keeps its previous goal and runs on; every goal is accounted for.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, SolutionFlags};
use cik_schemas::{
    ChainGoal, Goal, ObstaclePose, ObstacleTransforms, PoseMsg, ServiceKind, ServiceName, wake,
};
use cik_tests::{ServiceProcess, check_solution, wait_stats, with_timeout};
use iceoryx2::prelude::*;

const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

struct Raw {
    _node: Node<ipc::Service>,
    goal: iceoryx2::port::publisher::Publisher<ipc::Service, Goal, ()>,
    transforms: iceoryx2::port::publisher::Publisher<ipc::Service, ObstacleTransforms, ()>,
    wake: iceoryx2::port::notifier::Notifier<ipc::Service>,
}

fn raw(instance: &str) -> Raw {
    let name = ServiceName::new(instance).unwrap();
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .unwrap();
    let svc = |k: ServiceKind| -> iceoryx2::prelude::ServiceName {
        name.topic(k).as_str().try_into().unwrap()
    };
    let goal = node
        .service_builder(&svc(ServiceKind::Goal))
        .publish_subscribe::<Goal>()
        .open()
        .unwrap()
        .publisher_builder()
        .create()
        .unwrap();
    let transforms = node
        .service_builder(&svc(ServiceKind::ObstacleTransforms))
        .publish_subscribe::<ObstacleTransforms>()
        .open()
        .unwrap()
        .publisher_builder()
        .create()
        .unwrap();
    let wake = node
        .service_builder(&svc(ServiceKind::Wake))
        .event()
        .open()
        .unwrap()
        .notifier_builder()
        .create()
        .unwrap();
    Raw {
        _node: node,
        goal,
        transforms,
        wake,
    }
}

fn goal(seq: u64, position: [f64; 3], q: [f64; 4]) -> Goal {
    let mut g = Goal {
        seq,
        chain_count: 1,
        ..Goal::default()
    };
    g.chains[0] = ChainGoal {
        pose: PoseMsg {
            position_m: position,
            quaternion_xyzw: q,
        },
        frame: 1,
        reserved: 0,
    };
    g
}

#[test]
fn malformed_goals_are_flagged_and_the_previous_goal_kept() {
    with_timeout(Duration::from_secs(60), || {
        let service = ServiceProcess::start("badgoal", &["--robot", "ur5"]);
        let mut c = Client::connect(&service.instance).unwrap();
        let robot = c.robot_info().clone();
        let r = raw(&service.instance);
        // A good goal first, so there is a previous goal to keep.
        let mut good = None;
        for _ in 0..200 {
            let seq = c
                .set_goal(ChainTarget::relative([0.03, 0.0, 0.0], IDENTITY))
                .unwrap();
            good = Some(c.wait_for_goal(seq, Duration::from_secs(2)).unwrap());
            std::thread::sleep(Duration::from_millis(2));
        }
        let good = good.unwrap();
        assert!(
            good.position_error_m < 1e-3,
            "the good goal was not reached first"
        );
        let mut bad = vec![
            goal(0, [f64::NAN, 0.0, 0.0], IDENTITY),
            goal(0, [0.0, f64::INFINITY, 0.0], IDENTITY),
            goal(0, [0.0; 3], [0.0; 4]),
            goal(0, [0.0; 3], [f64::NAN, 0.0, 0.0, 1.0]),
        ];
        let mut g = goal(0, [0.0; 3], IDENTITY);
        g.chain_count = u32::MAX; // far beyond capacity: must be clamped, never indexed
        bad.push(g);
        let mut g = goal(0, [0.0; 3], IDENTITY);
        g.chain_count = 2; // the robot has one chain
        bad.push(g);
        let mut g = goal(0, [0.0; 3], IDENTITY);
        g.chains[0].frame = 99;
        bad.push(g);
        let mut g = goal(0, [0.0; 3], IDENTITY);
        g.mode = 1234;
        bad.push(g);
        let mut g = goal(0, [0.0; 3], IDENTITY);
        g.has_weights = 1;
        g.weights[0] = -5.0;
        bad.push(g);
        let mut prev = good;
        for (k, mut g) in bad.into_iter().enumerate() {
            g.seq = 1000 + k as u64;
            r.goal.send_copy(g).unwrap();
            r.wake
                .notify_with_custom_event_id(EventId::new(wake::GOAL))
                .unwrap();
            // The raw goals carry client id 0: wait for the solution naming that goal.
            let deadline = Instant::now() + Duration::from_secs(2);
            let s = loop {
                let s = c
                    .wait_solution(Duration::from_secs(2))
                    .expect("the service answers a bad goal too");
                if s.goal_client_id == 0 && s.goal_seq == g.seq {
                    break s;
                }
                assert!(Instant::now() < deadline, "bad goal {k} was never answered");
            };
            assert_eq!(s.goal_seq, g.seq);
            assert!(
                s.flags.contains(SolutionFlags::GOAL_REJECTED),
                "bad goal {k} not flagged: {:#x}",
                s.flags.0
            );
            check_solution(&robot, Some(&prev), &s, 0.1);
            // The previous goal is kept: the tip stays on it.
            assert!(
                s.position_error_m < 1e-3,
                "bad goal {k} moved the arm off the previous goal ({} m)",
                s.position_error_m
            );
            prev = s;
        }
        // And it still serves good goals.
        let seq = c
            .set_goal(ChainTarget::relative([0.0, 0.03, 0.0], IDENTITY))
            .unwrap();
        let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        assert!(!s.flags.contains(SolutionFlags::GOAL_REJECTED));
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.goals_rejected == 9);
        // The raw publisher numbered its goals from 1000: the service counts 1..999 as lost
        // (superseded) goals of that publisher, and the books still balance.
        assert_eq!(
            stats.goals_received,
            stats.goals_answered + stats.goals_superseded
        );
    });
}

#[test]
fn obstacle_poses_with_unknown_ids_bad_values_or_huge_counts_are_refused() {
    with_timeout(Duration::from_secs(60), || {
        let service = ServiceProcess::start("badpose", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(&service.instance).unwrap();
        c.add_sphere(
            1,
            0.05,
            PoseMsg {
                position_m: [0.6, 0.5, 0.3],
                quaternion_xyzw: IDENTITY,
            },
        )
        .unwrap();
        wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);
        let r = raw(&service.instance);
        let mut t = ObstacleTransforms {
            count: u32::MAX,
            ..ObstacleTransforms::default()
        };
        for (i, p) in t.poses.iter_mut().enumerate() {
            *p = ObstaclePose {
                id: 1000 + i as u32,
                reserved: 0,
                pose: PoseMsg {
                    position_m: [0.0; 3],
                    quaternion_xyzw: IDENTITY,
                },
            };
        }
        t.poses[0] = ObstaclePose {
            id: 1,
            reserved: 0,
            pose: PoseMsg {
                position_m: [f64::NAN, 0.0, 0.0],
                quaternion_xyzw: IDENTITY,
            },
        };
        t.poses[1] = ObstaclePose {
            id: 1,
            reserved: 0,
            pose: PoseMsg {
                position_m: [0.6, 0.5, 0.3],
                quaternion_xyzw: [0.0; 4],
            },
        };
        r.transforms.send_copy(t).unwrap();
        r.wake
            .notify_with_custom_event_id(EventId::new(wake::TRANSFORMS))
            .unwrap();
        // 64 poses read (the count clamped to capacity), all refused: 62 unknown ids, a NaN
        // and a zero quaternion.
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.poses_refused == 64);
        assert_eq!(stats.poses_applied, 0);
        assert_eq!(stats.obstacles, 1);
        // Still solving, at rate.
        let s = c.wait_solution(Duration::from_secs(1)).unwrap();
        assert!(s.q().iter().all(|v| v.is_finite()));
        let started = Instant::now();
        let _ = wait_stats(&mut c, Duration::from_secs(3), |s| s.rate_hz > 450.0);
        assert!(started.elapsed() < Duration::from_secs(3));
    });
}

#[test]
fn every_goal_of_a_fast_stream_is_answered_or_reported_superseded() {
    with_timeout(Duration::from_secs(120), || {
        let service = ServiceProcess::start("flood", &["--robot", "ur5", "--rate-hz", "1000"]);
        let mut c = Client::connect(&service.instance).unwrap();
        // 100k goals as fast as the client can send them: most are superseded (latest wins),
        // some overflow the buffer and show up as sequence gaps; none may vanish.
        let n = 100_000u64;
        for k in 0..n {
            let x = 0.02 * ((k as f64) * 1e-3).sin();
            c.set_goal(ChainTarget::relative([x, 0.0, 0.0], IDENTITY))
                .unwrap();
        }
        let stats = wait_stats(&mut c, Duration::from_secs(10), |s| s.goals_received >= n);
        assert_eq!(
            stats.goals_received, n,
            "goals received {} of {n}",
            stats.goals_received
        );
        assert_eq!(
            stats.goals_answered + stats.goals_superseded,
            n,
            "{stats:?}"
        );
        assert!(stats.goals_answered > 0 && stats.goals_superseded > 0);
    });
}
