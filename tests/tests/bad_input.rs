//! Bad input over the real shared-memory topics: samples written with iceoryx2 directly (not
//! through the validating client), with NaN, zero quaternions, wrong chain counts, unknown
//! frames and modes, and counts far beyond capacity. The service answers each goal with the
//! rejected flag, keeps its previous goal and runs on; every goal is accounted for.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, SolutionFlags};
use cik_schemas::{ChainGoal, Goal, ObstaclePose, ObstacleTransforms, PoseMsg, ServiceKind, wake};
use cik_tests::{
    IDENTITY, check, check_solution, goal_publisher, raw_node, start_service, topic, wait_stats,
    wake_notifier, with_timeout,
};
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;

struct Raw {
    _node: Node<ipc::Service>,
    goal: iceoryx2::port::publisher::Publisher<ipc::Service, Goal, ()>,
    transforms: iceoryx2::port::publisher::Publisher<ipc::Service, ObstacleTransforms, ()>,
    wake: iceoryx2::port::notifier::Notifier<ipc::Service>,
}

fn raw(instance: &str) -> Raw {
    let node = raw_node();
    let goal = goal_publisher(&node, instance);
    let transforms = node
        .service_builder(&topic(instance, ServiceKind::ObstacleTransforms))
        .publish_subscribe::<ObstacleTransforms>()
        .open()
        .unwrap()
        .publisher_builder()
        .create()
        .unwrap();
    let wake = wake_notifier(&node, instance);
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
        let service = start_service("badgoal", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        let r = raw(service.instance());
        // A good goal first, so there is a previous goal to keep.
        let mut good = None;
        for _ in 0..200 {
            let seq = c
                .set_goal(ChainTarget::relative([0.03, 0.0, 0.0], IDENTITY))
                .unwrap();
            let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
            check_solution(&robot, good.as_ref(), &s, 0.1);
            good = Some(s);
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
        check_solution(&robot, Some(&prev), &s, 0.1);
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
        let service = start_service("badpose", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = service.connect().unwrap();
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
        let r = raw(service.instance());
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
        check(&c, &s);
        let started = Instant::now();
        let _ = wait_stats(&mut c, Duration::from_secs(3), |s| s.rate_hz > 450.0);
        assert!(started.elapsed() < Duration::from_secs(3));
    });
}

#[test]
fn every_goal_of_a_fast_stream_is_answered_or_reported_superseded() {
    with_timeout(Duration::from_secs(120), || {
        let service = start_service("flood", &["--robot", "ur5", "--rate-hz", "1000"]);
        let mut c = service.connect().unwrap();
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

/// Publishes `g` raw and returns the solution that answers it.
fn answer(r: &Raw, c: &mut Client, g: Goal) -> cik_client::Solution {
    r.goal.send_copy(g).unwrap();
    r.wake
        .notify_with_custom_event_id(EventId::new(wake::GOAL))
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(2);
    loop {
        let s = c.wait_solution(Duration::from_secs(2)).expect("an answer");
        if s.goal_client_id == 0 && s.goal_seq == g.seq {
            return s;
        }
        assert!(
            Instant::now() < deadline,
            "goal {} was never answered",
            g.seq
        );
    }
}

#[test]
fn non_unit_quaternions_are_normalised_and_far_goals_flagged() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("normq", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let robot = c.robot_info().clone();
        let r = raw(service.instance());
        // The identity scaled by 3 and by 1e-3: sound, normalised, accepted and reached.
        let mut prev: Option<cik_client::Solution> = None;
        let mut seq = 1;
        for scale in [3.0, 1e-3] {
            let mut last = None;
            for _ in 0..100 {
                let s = answer(
                    &r,
                    &mut c,
                    goal(seq, [0.02, 0.0, 0.0], [0.0, 0.0, 0.0, scale]),
                );
                seq += 1;
                assert!(
                    !s.flags.contains(SolutionFlags::GOAL_REJECTED),
                    "a quaternion of norm {scale} is sound"
                );
                check_solution(&robot, prev.as_ref(), &s, 0.1);
                prev = Some(s);
                last = Some(s);
                std::thread::sleep(Duration::from_millis(2));
            }
            let s = last.unwrap();
            assert!(
                s.position_error_m < 1e-3,
                "norm {scale}: {} m",
                s.position_error_m
            );
            assert!(
                s.rotation_error_rad < 1e-2,
                "norm {scale}: {} rad",
                s.rotation_error_rad
            );
        }
        // 10 m away: best effort, flagged, within every limit.
        let mut flagged = false;
        for _ in 0..300 {
            let s = answer(&r, &mut c, goal(seq, [10.0, 0.0, 0.0], IDENTITY));
            seq += 1;
            check_solution(&robot, prev.as_ref(), &s, 0.1);
            flagged |= s.flags.contains(SolutionFlags::OUT_OF_REACH);
            assert!(!s.flags.contains(SolutionFlags::GOAL_REJECTED));
            prev = Some(s);
            std::thread::sleep(Duration::from_millis(2));
        }
        assert!(flagged, "a goal 10 m away was never flagged out of reach");
    });
}

#[test]
fn a_service_of_another_schema_version_is_refused_naming_both_versions() {
    with_timeout(Duration::from_secs(30), || {
        // A stand-in for a service built against the next schema version: it publishes only
        // the version message, which is all a client reads before refusing.
        let instance = cik_tests::unique_instance("schema");
        let theirs = cik_schemas::SCHEMA_VERSION + 1;
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let fake = {
            let (instance, stop) = (instance.clone(), stop.clone());
            std::thread::spawn(move || {
                let node = raw_node();
                let publisher = node
                    .service_builder(&topic(&instance, ServiceKind::Version))
                    .publish_subscribe::<cik_schemas::SchemaVersionMsg>()
                    .history_size(1)
                    .subscriber_max_buffer_size(1)
                    .create()
                    .unwrap()
                    .publisher_builder()
                    .create()
                    .unwrap();
                publisher
                    .send_copy(cik_schemas::SchemaVersionMsg {
                        version: theirs,
                        pid: std::process::id(),
                    })
                    .unwrap();
                ready_tx.send(()).unwrap();
                // Hands the history to subscribers as they connect, as the real service does.
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let _ = publisher.update_connections();
                    std::thread::sleep(Duration::from_millis(1));
                }
            })
        };
        ready_rx.recv().unwrap();
        let err = Client::connect(&instance).expect_err("another schema version must be refused");
        assert_eq!(
            err,
            cik_client::ConnectError::SchemaMismatch {
                instance: instance.clone(),
                client: cik_schemas::SCHEMA_VERSION,
                service: theirs,
            }
        );
        let text = err.to_string();
        let ours = format!("version {}", cik_schemas::SCHEMA_VERSION);
        let other = format!("version {theirs}");
        assert!(
            text.contains(&ours) && text.contains(&other),
            "the message must name both versions: {text}"
        );
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        fake.join().unwrap();
    });
}
