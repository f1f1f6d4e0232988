//! Never move on its own: with no goal (and right after `set_configuration`), the real
//! service holds the arm where it is, for each of the five robots from its `cik.toml` start
//! and the UR5 folded (`--start`), at a fixed 1 kHz and on events: over 2 s no published
//! joint moves more than 1e-6 rad from the held configuration.

use std::time::{Duration, Instant};

use cik_client::{Client, SolutionFlags};
use cik_tests::{
    at, check, max_joint_difference, robot_names, start_service, wait_stats, with_timeout,
};

/// Largest joint motion allowed while holding (rad or m).
const HOLD_TOL: f64 = 1e-6;

/// How long each hold is watched.
const WATCH: Duration = Duration::from_secs(2);

/// The UR5 with its elbow folded near its limit, the forearm back along the upper arm.
const UR5_FOLDED: [f64; 6] = [3.0, -0.38, -2.9, -1.57, -1.57, -1.57];

/// Watches the solutions for [`WATCH`]: every one holds `held`. On events, a sphere 5 m above
/// the base (beyond the 1 m margin of every link) is moved every 5 ms so that the loop has
/// something to publish for. Returns how many solutions were checked.
fn watch_hold(c: &mut Client, held: &[f64], events: bool, what: &str) -> usize {
    let started = Instant::now();
    let mut seen = 0;
    let mut k = 0u32;
    while started.elapsed() < WATCH {
        if events {
            let x = 0.001 * f64::from(k % 100);
            c.move_obstacle(1, at([x, 0.0, 5.0])).unwrap();
            k += 1;
        }
        match c.wait_solution(Duration::from_millis(5)) {
            Ok(s) => {
                check(c, &s);
                let d = max_joint_difference(s.q(), held);
                assert!(d <= HOLD_TOL, "{what}: a joint moved {d} rad: {:?}", s.q());
                assert!(
                    s.flags.contains(SolutionFlags::HELD),
                    "{what}: held without a solve"
                );
                seen += 1;
            }
            Err(cik_client::WaitError::Timeout) => {}
            Err(e) => panic!("{what}: {e}"),
        }
    }
    seen
}

/// The robot `name` (with `start`, if given) held for 2 s, then re-synced to another
/// configuration and held there for 2 s.
fn holds(name: &str, start: Option<&[f64]>, events: bool) {
    holds_with(name, &[], start, events);
}

/// [`holds`] with `extra` arguments for the service.
fn holds_with(name: &str, extra: &[&str], start: Option<&[f64]>, events: bool) {
    let start_arg = start.map(|q| q.iter().map(f64::to_string).collect::<Vec<_>>().join(","));
    let mut args = vec!["--robot", name];
    args.extend(extra);
    if !events {
        args.extend(["--rate-hz", "1000"]);
    }
    if let Some(s) = &start_arg {
        args.extend(["--start", s.as_str()]);
    }
    let mode = if events { "events" } else { "1 kHz" };
    let what = format!("{name} ({mode})");
    let service = start_service("hold", &args);
    let mut c = service.connect().unwrap();
    let robot = c.robot_info().clone();
    if let Some(q) = start {
        assert_eq!(robot.start, q, "{what}: --start is the start");
    }
    if events {
        c.add_sphere(1, 0.1, at([0.0, 0.0, 5.0])).unwrap();
        wait_stats(&mut c, Duration::from_secs(5), |s| s.obstacles == 1);
    }
    let seen = watch_hold(&mut c, &robot.start, events, &what);
    assert!(seen > 20, "{what}: only {seen} solutions in 2 s");
    // Another configuration: every joint a tenth of the way toward its upper limit (or
    // 0.3 rad on for an unbounded one).
    let synced: Vec<f64> = robot
        .start
        .iter()
        .zip(&robot.upper)
        .map(|(q, u)| {
            if u.is_finite() {
                q + 0.1 * (u - q)
            } else {
                q + 0.3
            }
        })
        .collect();
    let seq = c.set_configuration(&synced).unwrap();
    let s = c.wait_for_goal(seq, Duration::from_secs(2)).unwrap();
    assert!(
        s.flags.contains(SolutionFlags::RESYNCED),
        "{what}: {:?}",
        s.flags
    );
    assert!(
        max_joint_difference(s.q(), &synced) <= HOLD_TOL,
        "{what}: {:?}",
        s.q()
    );
    let seen = watch_hold(&mut c, &synced, events, &format!("{what} after the resync"));
    assert!(seen > 20, "{what}: only {seen} solutions after the resync");
}

#[test]
fn every_robot_holds_its_start_and_a_synced_configuration_at_1khz() {
    with_timeout(Duration::from_secs(120), || {
        for name in robot_names() {
            holds(&name, None, false);
        }
        holds("ur5", Some(&UR5_FOLDED), false);
    });
}

#[test]
fn every_robot_holds_its_start_and_a_synced_configuration_on_events() {
    with_timeout(Duration::from_secs(120), || {
        for name in robot_names() {
            holds(&name, None, true);
        }
        holds("ur5", Some(&UR5_FOLDED), true);
    });
}

#[test]
fn example_robot_datas_ur5_folded_holds_still() {
    let Some(data) = cik_tests::example_robot_data() else {
        return;
    };
    with_timeout(Duration::from_secs(60), move || {
        let urdf = data.join("robots/ur_description/urdf/ur5_robot.urdf");
        let urdf = urdf.to_str().expect("a UTF-8 path");
        // The elbow folded to 0.24 rad from its limit of pi: the forearm back over the upper arm.
        let folded = [0.0, -1.2, 2.9, -1.57, -1.57, 0.0];
        holds_with(urdf, &["--tip", "ee_link"], Some(&folded), false);
        holds_with(urdf, &["--tip", "ee_link"], Some(&folded), true);
    });
}

#[test]
fn a_bare_urdf_starts_and_holds_where_start_says() {
    with_timeout(Duration::from_secs(60), || {
        let urdf = cik_tests::robots_dir().join("ur5/robot.urdf");
        let urdf = urdf.to_str().expect("a UTF-8 path");
        let start = "0.5,-1.2,1.8,-1.0,1.2,0.3";
        let service = start_service(
            "bare",
            &["--robot", urdf, "--rate-hz", "1000", "--start", start],
        );
        let mut c = service.connect().unwrap();
        let held: Vec<f64> = start.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(c.robot_info().start, held);
        let seen = watch_hold(&mut c, &held, false, "bare ur5 URDF");
        assert!(seen > 20, "only {seen} solutions in 2 s");
    });
}

#[test]
fn a_bad_start_is_refused_naming_the_flag_and_the_joint() {
    with_timeout(Duration::from_secs(60), || {
        for (start, expect) in [
            ("0,0", "--start has 2 values"),
            ("3.0,-0.38,99,-1.57,-1.57,-1.57", "elbow_joint"),
            ("3.0,-0.38,NaN,-1.57,-1.57,-1.57", "elbow_joint"),
        ] {
            let err = cik_client::ServiceProcess::builder()
                .args(["--robot", "ur5", "--start", start])
                .start()
                .expect_err("a bad --start is refused");
            let cik_client::ServiceStartError::Exited { status, output, .. } = &err else {
                panic!("expected an early exit, got {err}");
            };
            assert!(!status.success());
            assert!(output.contains(expect), "{start}: {output}");
        }
    });
}
