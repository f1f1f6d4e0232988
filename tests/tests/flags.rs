//! The solution flags through the real service: a reachable goal far from the arm sets
//! lagging and never out of reach; a goal 10 m away sets out of reach; a goal inside an
//! obstacle ends blocked; a goal reached ends with neither.

use std::time::Duration;

use cik_client::{ChainTarget, Client, Solution, SolutionFlags};
use cik_tests::{IDENTITY, at, check, poll_until, start_service, wait_stats, with_timeout};

/// Solutions until one is settled (not lagging) and within `timeout`; all of them.
fn until_settled(c: &mut Client, timeout: Duration) -> Vec<Solution> {
    let mut all = Vec::new();
    let every = Duration::from_millis(2);
    let last = poll_until(
        timeout,
        every,
        || {
            let s = c.wait_solution(Duration::from_millis(50)).ok();
            if let Some(s) = s {
                all.push(s);
            }
            s
        },
        |s: &Solution| !s.flags.contains(SolutionFlags::LAGGING),
    );
    assert!(last.is_ok(), "never settled");
    all
}

#[test]
fn lagging_out_of_reach_and_blocked_mean_what_they_say() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("flags", &["--robot", "ur5"]);
        let mut c = service.connect().unwrap();
        // 30 cm away, reachable: lagging at first, never out of reach, then reached.
        let seq = c
            .set_goal(ChainTarget::relative([0.0, 0.3, 0.0], IDENTITY))
            .unwrap();
        let first = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        assert!(first.flags.contains(SolutionFlags::LAGGING), "{first:?}");
        let all = until_settled(&mut c, Duration::from_secs(10));
        for s in std::iter::once(&first).chain(&all) {
            check(&c, s);
            assert!(!s.flags.contains(SolutionFlags::OUT_OF_REACH), "{s:?}");
        }
        let reached = poll_until(
            Duration::from_secs(10),
            Duration::from_millis(5),
            || c.latest_solution(),
            |s| s.position_error_m < 1e-3,
        )
        .expect("reached");
        assert!(
            !reached.flags.contains(SolutionFlags::BLOCKED)
                && !reached.flags.contains(SolutionFlags::LAGGING),
            "{reached:?}"
        );
        // 10 m away: out of reach from the first answer on.
        let seq = c
            .set_goal(ChainTarget::absolute([10.0, 0.0, 0.5], IDENTITY))
            .unwrap();
        let far = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        assert!(far.flags.contains(SolutionFlags::OUT_OF_REACH), "{far:?}");
        // Back to the start, then a goal inside a sphere: it ends blocked, not out of reach.
        let tip = c.robot_info().start_tip_poses[0].position_m;
        let goal = [tip[0], tip[1], tip[2] - 0.15];
        c.add_sphere(1, 0.06, at(goal)).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
        let seq = c.set_configuration(&c.robot_info().start.clone()).unwrap();
        c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        let seq = c
            .set_goal(ChainTarget::relative([0.0, 0.0, -0.15], IDENTITY))
            .unwrap();
        c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
        let blocked = poll_until(
            Duration::from_secs(10),
            Duration::from_millis(5),
            || c.latest_solution(),
            |s| s.flags.contains(SolutionFlags::BLOCKED),
        )
        .expect("held back by the sphere, flagged blocked");
        assert!(blocked.position_error_m > 0.03, "{blocked:?}");
        assert!(!blocked.flags.contains(SolutionFlags::OUT_OF_REACH));
        assert!(blocked.min_distance_m >= 0.0, "{blocked:?}");
    });
}
