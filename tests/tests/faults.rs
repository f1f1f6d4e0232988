//! Faults around the real service: a client killed mid-stream, and a subscriber that never
//! reads.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cik_client::ChainTarget;
use cik_tests::{IDENTITY, check, start_service, wait_stats, with_timeout};

/// The `roundtrip` example of cik-client, built beside this test binary by `cargo test`.
fn roundtrip_example() -> std::path::PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(|d| d.parent()).unwrap();
    let p = profile_dir.join("examples").join("roundtrip");
    assert!(
        p.is_file(),
        "{} is missing (cargo test builds the examples)",
        p.display()
    );
    p
}

#[test]
fn a_client_killed_mid_stream_leaves_the_service_serving_others() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("killc", &["--robot", "ur5"]);
        let mut victim = Command::new(roundtrip_example())
            .args([service.instance(), "100000000"])
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        let mut c = service.connect().unwrap();
        let before = wait_stats(&mut c, Duration::from_secs(5), |s| s.goals_answered > 200);
        victim.kill().unwrap(); // SIGKILL, mid-stream
        victim.wait().unwrap();
        // Only this client publishes now; its own sequence numbers restart at 1, below the
        // dead client's, so wait for the solution that names exactly our goal.
        for _ in 0..50 {
            let seq = c
                .set_goal(ChainTarget::relative([0.01, 0.0, 0.0], IDENTITY))
                .unwrap();
            let deadline = Instant::now() + Duration::from_secs(1);
            loop {
                let s = c
                    .wait_solution(Duration::from_secs(1))
                    .expect("the service still answers");
                check(&c, &s);
                if s.goal_seq == seq {
                    break;
                }
                assert!(Instant::now() < deadline, "goal {seq} never answered");
            }
        }
        let after = wait_stats(&mut c, Duration::from_secs(3), |s| {
            s.goals_answered >= before.goals_answered + 50
        });
        assert_eq!(
            after.goals_received,
            after.goals_answered + after.goals_superseded
        );
        // A new client can connect after the dead one (its resources are cleaned).
        let mut d = service.connect().unwrap();
        let seq = d
            .set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        let s = d.wait_for_goal(seq, Duration::from_secs(1)).unwrap();
        check(&d, &s);
    });
}

#[test]
fn a_stalled_subscriber_never_blocks_the_service() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("stall", &["--robot", "ur5", "--rate-hz", "1000"]);
        // Connects, then never reads a sample: its buffers fill within milliseconds.
        let _stalled = service.connect().unwrap();
        let mut c = service.connect().unwrap();
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        let started = Instant::now();
        let mut received = 0;
        while started.elapsed() < Duration::from_secs(2) {
            let s = c
                .wait_solution(Duration::from_secs(1))
                .expect("solutions keep coming");
            check(&c, &s);
            received += 1;
        }
        // A blocked service stops within 16 samples; the bounds below are far under 1 kHz so
        // that a host stall (10-70 ms here, a loaded CI machine's more) cannot fail the test.
        assert!(received > 200, "only {received} solutions in 2 s at 1 kHz");
        let stats = wait_stats(&mut c, Duration::from_secs(3), |s| s.cycles > 2000);
        // A service blocked on the stalled subscriber would stop within 16 samples (a rate near
        // 0); one that is merely preempted on a busy 2-core machine loses a few tens of per cent.
        assert!(
            stats.rate_hz > 200.0,
            "loop rate {} Hz with a stalled subscriber",
            stats.rate_hz
        );
    });
}

#[test]
fn two_clients_publishing_goals_latest_wins_and_every_goal_is_counted() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("two", &["--robot", "ur5"]);
        let mut a = service.connect().unwrap();
        let mut b = service.connect().unwrap();
        assert_ne!(a.client_id(), b.client_id());
        let ids = [a.client_id(), b.client_id()];
        let (mut own_a, mut own_b) = (0, 0);
        for k in 0..200 {
            let x = 0.01 * (k as f64 * 0.1).sin();
            let sa = a
                .set_goal(ChainTarget::relative([x, 0.0, 0.0], IDENTITY))
                .unwrap();
            let sb = b
                .set_goal(ChainTarget::relative([0.0, x, 0.0], IDENTITY))
                .unwrap();
            for (c, seq, own) in [(&mut a, sa, &mut own_a), (&mut b, sb, &mut own_b)] {
                let id = c.client_id();
                let r = c.wait_for_goal(seq, Duration::from_secs(1)).unwrap();
                check(c, &r);
                // Either the answer to this very goal, or to the other client's newer goal that
                // superseded it.
                if r.goal_client_id == id {
                    assert_eq!(r.goal_seq, seq);
                    *own += 1;
                } else {
                    assert!(
                        ids.contains(&r.goal_client_id),
                        "answer to an unknown client"
                    );
                }
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(
            own_a > 0 && own_b > 0,
            "answers of their own goals: a {own_a}, b {own_b}"
        );
        let stats = wait_stats(&mut a, Duration::from_secs(3), |s| s.goals_received >= 400);
        assert_eq!(stats.goals_received, 400);
        assert_eq!(
            stats.goals_received,
            stats.goals_answered + stats.goals_superseded,
            "{stats:?}"
        );
    });
}

/// Process ids of the iceoryx2 nodes on this host, alive or dead.
fn node_pids() -> Vec<(i64, bool)> {
    use iceoryx2::node::NodeView;
    use iceoryx2::prelude::*;
    let mut out = Vec::new();
    let _ = Node::<ipc::Service>::list(Config::global_config(), |state| {
        let (id, dead) = match &state {
            NodeState::Alive(v) => (Some(*v.id()), false),
            NodeState::Dead(v) => (Some(*v.id()), true),
            _ => (None, false),
        };
        if let Some(pid) = id.and_then(|id| id.pid::<ipc::Service>().ok()) {
            out.push((i64::from(pid.value()), dead));
        }
        CallbackProgression::Continue
    });
    out
}

#[test]
fn clients_killed_one_after_another_leave_nothing_behind() {
    with_timeout(Duration::from_secs(120), || {
        let service = start_service("reap", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        let mut killed = Vec::new();
        // More clients than the service has publisher slots (8): without cleanup the later
        // ones could not even connect.
        for k in 0..10u64 {
            let before = wait_stats(&mut c, Duration::from_secs(5), |_| true).goals_answered;
            let mut victim = Command::new(roundtrip_example())
                .args([service.instance(), "100000000"])
                .stdout(Stdio::null())
                .spawn()
                .unwrap();
            // It is connected and publishing before it dies.
            let answered = wait_stats(&mut c, Duration::from_secs(10), |s| {
                s.goals_answered > before + 100
            });
            assert!(
                answered.goals_answered > before,
                "client {k} never published"
            );
            killed.push(i64::from(victim.id()));
            victim.kill().unwrap(); // SIGKILL
            victim.wait().unwrap();
        }
        // The service removes what they left (within about a second).
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            let left: Vec<_> = node_pids()
                .into_iter()
                .filter(|(pid, _)| killed.contains(pid))
                .collect();
            if left.is_empty() {
                break;
            }
            assert!(
                Instant::now() < deadline,
                "nodes of killed clients are still there: {left:?}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        // And the service serves a new client as before.
        let mut d = service.connect().unwrap();
        let seq = d
            .set_goal(ChainTarget::relative([0.01, 0.0, 0.0], IDENTITY))
            .unwrap();
        let s = d.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        check(&d, &s);
    });
}
