//! The service's shape worker sleeps unless a shape command comes: a stream of goals at 1 kHz
//! does not wake it, it does not poll, and it still takes a command as soon as one is sent.
//! (Each wake-up of a helper thread takes its core from whatever runs there: in busy-poll
//! set-ups, the client.)

use std::time::{Duration, Instant};

use cik_client::ChainTarget;
use cik_tests::{IDENTITY, at, check, start_service, wait_stats, with_timeout};

/// Context switches so far of the thread named `name` in process `pid` (Linux /proc).
fn switches(pid: u32, name: &str) -> u64 {
    for task in std::fs::read_dir(format!("/proc/{pid}/task")).expect("the service's tasks") {
        let dir = task.expect("a task").path();
        let comm = std::fs::read_to_string(dir.join("comm")).unwrap_or_default();
        if comm.trim() == name {
            let status = std::fs::read_to_string(dir.join("status")).expect("task status");
            return status
                .lines()
                .filter(|l| l.contains("ctxt_switches"))
                .filter_map(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
                .sum();
        }
    }
    panic!("no thread named {name} in process {pid}");
}

#[test]
fn the_shape_worker_sleeps_through_a_goal_stream_and_wakes_for_a_shape() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("wakeups", &["--robot", "ur5"]);
        let pid = service.pid();
        let mut c = service.connect().unwrap();
        // Connected and answering.
        let seq = c
            .set_goal(ChainTarget::relative([0.01, 0.0, 0.0], IDENTITY))
            .unwrap();
        let first = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        check(&c, &first);

        let before = switches(pid, "cik-shapes");
        let started = Instant::now();
        let mut answered = 0;
        while started.elapsed() < Duration::from_secs(2) {
            let x = 0.03 * (started.elapsed().as_secs_f64() * 3.0).sin();
            let seq = c
                .set_goal(ChainTarget::relative([x, 0.0, 0.0], IDENTITY))
                .unwrap();
            if c.wait_for_goal(seq, Duration::from_millis(100)).is_ok() {
                answered += 1;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let woken = switches(pid, "cik-shapes") - before;
        assert!(answered > 500, "only {answered} goals answered in 2 s");
        // Its idle wake-ups (every 100 ms) and nothing else: polling every 5 ms would be 400,
        // waking with every goal about 2 per goal.
        assert!(
            woken <= 40,
            "the shape worker switched {woken} times during {answered} goals in 2 s"
        );

        // And a shape command still reaches the scene.
        c.add_sphere(1, 0.05, at([0.0, 0.6, 0.8])).unwrap();
        let s = wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        assert_eq!(s.shapes_applied, 1);
    });
}
