//! Robots as vendors ship them: example-robot-data's UR5 and Panda as bare URDFs get the chain
//! a user expects (tip the arm's last moving link, or the SRDF's end effector), carry their
//! tools and fingers beyond the tip, and the Panda's SRDF pairs are read and never checked;
//! `srdf` and `[self-collision]` in cik.toml, and the SRDF's errors.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use cik_engine::{Robot, RobotLoadError, Solver, SolverSettings, SrdfLoadError};

fn erd(relative: &str) -> Option<PathBuf> {
    cik_tests::example_robot_data().map(|d| d.join("robots").join(relative))
}

fn link_names(robot: &Robot) -> Vec<&str> {
    robot
        .model
        .links()
        .iter()
        .map(|l| l.name.as_str())
        .collect()
}

/// The checked self-collision pairs of a solver, as sorted link-name pairs.
fn checked_pairs(robot: &Robot) -> BTreeSet<(String, String)> {
    let solver = Solver::for_robot(robot, SolverSettings::default()).unwrap();
    let caps = solver.objective().capsules();
    let links = robot.model.links();
    solver
        .objective()
        .self_pairs()
        .iter()
        .map(|&(i, j)| sorted(&links[caps[i].link].name, &links[caps[j].link].name))
        .collect()
}

fn sorted(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.into(), b.into())
    } else {
        (b.into(), a.into())
    }
}

/// `<disable_collisions link1=".." link2=".."/>` pairs by a plain text scan, no XML parser.
fn scan_disabled(srdf: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(srdf).unwrap();
    let attr = |element: &str, name: &str| {
        let key = format!("{name}=\"");
        let start = element.find(&key).unwrap() + key.len();
        element[start..].split('"').next().unwrap().to_string()
    };
    text.split("<disable_collisions")
        .skip(1)
        .map(|rest| {
            let element = rest.split("/>").next().unwrap();
            sorted(&attr(element, "link1"), &attr(element, "link2"))
        })
        .collect()
}

#[test]
fn ur5_bare_urdfs_end_at_wrist_3_with_tool0_beyond() {
    for file in ["ur5_robot.urdf", "ur5_gripper.urdf"] {
        let Some(path) = erd(&format!("ur_description/urdf/{file}")) else {
            return;
        };
        let robot = Robot::from_urdf(&path, None, None).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(robot.config.chain[0].tip, "wrist_3_link", "{file}");
        assert_eq!(robot.model.dof(), 6, "{file}");
        let names = link_names(&robot);
        for beyond in ["ee_link", "tool0"] {
            assert!(names.contains(&beyond), "{file}: {beyond} not in {names:?}");
        }
        // tool0 rides on wrist_3_link: the same joints move it.
        let tip = robot.model.chains()[0].tip;
        let tool0 = robot.model.link_id("tool0").unwrap();
        assert_eq!(robot.model.dof_path(tool0), robot.model.dof_path(tip));
    }
}

#[test]
fn panda_bare_urdf_ends_at_the_hands_moving_parent_its_fingers_held() {
    let Some(path) = erd("panda_description/urdf/panda.urdf") else {
        return;
    };
    let robot = Robot::from_urdf(&path, None, None).unwrap();
    assert_eq!(robot.config.chain[0].tip, "panda_link7");
    assert_eq!(
        robot.model.dof(),
        7,
        "the fingers are held, not degrees of freedom"
    );
    let names = link_names(&robot);
    for beyond in [
        "panda_link8",
        "panda_hand",
        "panda_hand_tcp",
        "panda_leftfinger",
        "panda_rightfinger",
    ] {
        assert!(names.contains(&beyond), "{beyond} not in {names:?}");
    }
    let held: Vec<&str> = robot
        .model
        .held_joints()
        .iter()
        .map(|h| h.name.as_str())
        .collect();
    assert_eq!(held, ["panda_finger_joint1", "panda_finger_joint2"]);
}

#[test]
fn panda_srdf_gives_the_tcp_tip_the_start_and_pairs_never_checked() {
    let (Some(urdf), Some(srdf)) = (
        erd("panda_description/urdf/panda.urdf"),
        erd("panda_description/srdf/panda.srdf"),
    ) else {
        return;
    };
    let robot = Robot::from_urdf_with_srdf(&urdf, None, None, Some(&srdf)).unwrap();
    assert_eq!(robot.config.chain[0].tip, "panda_hand_tcp");
    // The SRDF's group state `default` (its only one) is the start: each arm joint's value as
    // a plain text scan of the file reads it.
    let text = std::fs::read_to_string(&srdf).unwrap();
    for (dof, joint) in robot.model.joints().iter().enumerate() {
        let key = format!("name=\"{}\" value=\"", joint.name);
        let at = text
            .find(&key)
            .unwrap_or_else(|| panic!("{} not in the SRDF", joint.name))
            + key.len();
        let written: f64 = text[at..].split('"').next().unwrap().parse().unwrap();
        assert_eq!(robot.config.start[dof], written, "{}", joint.name);
    }

    let scanned = scan_disabled(&srdf);
    assert!(scanned.len() > 20, "{} pairs scanned", scanned.len());
    let read: BTreeSet<(String, String)> = robot
        .disabled_pairs
        .iter()
        .map(|[a, b]| sorted(a, b))
        .collect();
    let scanned: BTreeSet<(String, String)> = scanned.into_iter().collect();
    // Every SRDF link is in this model, so every pair is read.
    assert_eq!(read, scanned);

    let with = checked_pairs(&robot);
    assert!(with.is_disjoint(&read), "{:?}", with.intersection(&read));
    // Without the SRDF some of those pairs are checked: the SRDF is what drops them.
    let bare = Robot::from_urdf(&urdf, None, Some("panda_hand_tcp")).unwrap();
    let without = checked_pairs(&bare);
    let dropped: Vec<_> = without.intersection(&read).collect();
    assert!(!dropped.is_empty(), "no SRDF pair would have been checked");
}

/// robots/ur5 copied into a temp folder, `cik.toml` with `extra` appended (before any table).
fn ur5_with(tag: &str, extra: &str, files: &[(&str, &str)]) -> Result<Robot, RobotLoadError> {
    let src = cik_tests::robots_dir().join("ur5");
    let dir = std::env::temp_dir().join(format!("cik-tree-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(src.join("robot.urdf"), dir.join("robot.urdf")).unwrap();
    let toml = std::fs::read_to_string(src.join("cik.toml")).unwrap();
    let at = toml.find("\n[").unwrap();
    std::fs::write(
        dir.join("cik.toml"),
        format!("{}\n{extra}\n{}", &toml[..at], &toml[at..]),
    )
    .unwrap();
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let robot = Robot::from_dir(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    robot
}

#[test]
fn cik_toml_srdf_and_self_collision_disable_drop_their_pairs() {
    let plain = ur5_with("plain", "", &[]).unwrap();
    let checked = checked_pairs(&plain);
    let mut it = checked.iter();
    let (a, b) = it.next().expect("ur5 checks some pair").clone();
    let (c, d) = it.next().expect("ur5 checks two pairs").clone();
    let srdf = format!(
        "<robot name=\"ur5\"><disable_collisions link1=\"{c}\" link2=\"{d}\" reason=\"Never\"/></robot>"
    );
    let robot = ur5_with(
        "both",
        &format!("srdf = \"ur5.srdf\"\n[self-collision]\ndisable = [[\"{a}\", \"{b}\"]]"),
        &[("ur5.srdf", &srdf)],
    )
    .unwrap();
    let now = checked_pairs(&robot);
    assert!(
        !now.contains(&(a.clone(), b.clone())),
        "{a}-{b} still checked"
    );
    assert!(
        !now.contains(&(c.clone(), d.clone())),
        "{c}-{d} still checked"
    );
    assert_eq!(now.len(), checked.len() - 2);

    let e = ur5_with(
        "bad-link",
        "[self-collision]\ndisable = [[\"base_link\", \"nope\"]]",
        &[],
    )
    .unwrap_err();
    assert!(
        matches!(e, RobotLoadError::MissingLink { ref key, ref link, .. } if key == "self-collision.disable[0]" && link == "nope"),
        "{e}"
    );
}

#[test]
fn srdf_errors_name_the_file_the_element_and_the_link() {
    let e = ur5_with("missing", "srdf = \"none.srdf\"", &[]).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::Srdf(SrdfLoadError::Unreadable { ref path, .. }) if path.ends_with("none.srdf")),
        "{e}"
    );
    let e = ur5_with(
        "broken",
        "srdf = \"x.srdf\"",
        &[("x.srdf", "<robot><disable_collisions")],
    )
    .unwrap_err();
    assert!(
        matches!(e, RobotLoadError::Srdf(SrdfLoadError::Parse { .. })),
        "{e}"
    );
    let e = ur5_with(
        "no-attr",
        "srdf = \"x.srdf\"",
        &[(
            "x.srdf",
            "<robot>\n<disable_collisions link1=\"base_link\"/></robot>",
        )],
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            RobotLoadError::Srdf(SrdfLoadError::MissingAttribute {
                attribute: "link2",
                line: 2,
                ..
            })
        ),
        "{e}"
    );
    let unknown = "<robot><disable_collisions link1=\"base_link\" link2=\"panda_link3\"/></robot>";
    let e = ur5_with("unknown", "srdf = \"x.srdf\"", &[("x.srdf", unknown)]).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::Srdf(SrdfLoadError::UnknownLink { ref link, .. }) if link == "panda_link3"),
        "{e}"
    );
}

#[test]
fn held_joints_in_cik_toml_are_checked_against_the_model() {
    // ur5 has no joint off its chain: any held joint is refused, naming the key.
    for (joint, why) in [("elbow_joint", "on a chain"), ("nope", "not a joint")] {
        let e = ur5_with(joint, &format!("[held-joints]\n{joint} = 0.0"), &[]).unwrap_err();
        assert!(
            matches!(e, RobotLoadError::InvalidValue { ref key, .. } if *key == format!("held-joints.{joint}")),
            "{why}: {e}"
        );
    }
}

/// The `cik-service` binary as the launcher finds it: `$CIK_SERVICE_BIN`, else beside the
/// test binary or one folder up.
/// A ur5 configuration (inside its limits) at which exactly one checked self-collision pair
/// overlaps, by 5 to 20 mm, found by a deterministic search; the pair's link names and the
/// overlap (m).
fn ur5_overlapping_start() -> (Vec<f64>, String, String, f64) {
    let robot = Robot::from_dir(&cik_tests::robots_dir().join("ur5")).unwrap();
    let solver = Solver::for_robot(&robot, SolverSettings::default()).unwrap();
    let (caps, pairs) = (
        solver.objective().capsules(),
        solver.objective().self_pairs(),
    );
    let model = &robot.model;
    let mut kin = cik_engine::Kinematics::new(model);
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut unit = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..50_000 {
        let q: Vec<f64> = model
            .joints()
            .iter()
            .map(|j| {
                let (lo, hi) = (j.lower.max(-3.1), j.upper.min(3.1));
                lo + (hi - lo) * unit()
            })
            .collect();
        kin.update(model, &q).unwrap();
        let hits: Vec<(usize, usize, f64)> = pairs
            .iter()
            .map(|&(i, j)| (i, j, caps[i].distance_to_m(&caps[j], &kin)))
            .filter(|(_, _, d)| *d < 0.0)
            .collect();
        if let [(i, j, d)] = hits.as_slice()
            && (-0.02..-0.005).contains(d)
        {
            let name = |c: usize| model.links()[caps[c].link].name.clone();
            return (q, name(*i), name(*j), -*d);
        }
    }
    panic!("no ur5 start with one overlapping pair found");
}

#[test]
fn the_service_logs_the_start_pairs_that_may_only_not_get_closer() {
    use std::io::BufRead;
    let (start, a, b, overlap_m) = ur5_overlapping_start();
    let start: Vec<String> = start.iter().map(|v| format!("{v}")).collect();
    let instance = cik_tests::unique_instance("floor-log");
    let mut child = std::process::Command::new(cik_tests::service_bin())
        .args(["--robot", "ur5", "--instance", &instance, "--start"])
        .arg(start.join(","))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut found = None;
    while let Ok(line) = rx.recv_timeout(std::time::Duration::from_secs(30)) {
        if line.contains("may not get closer") {
            found = Some(line);
            break;
        }
    }
    // The status says so too.
    let floored = found.as_ref().map(|_| {
        // The line comes before the services exist: connect once they do.
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
        let mut c = loop {
            match cik_client::Client::connect(&instance) {
                Ok(c) => break c,
                Err(e) => {
                    assert!(std::time::Instant::now() < deadline, "connect: {e:?}");
                    std::thread::sleep(std::time::Duration::from_millis(50));
                }
            }
        };
        cik_tests::wait_stats(&mut c, std::time::Duration::from_secs(10), |s| {
            s.floored_self_pairs > 0
        })
        .floored_self_pairs
    });
    child.kill().ok();
    child.wait().ok();
    let line = found.expect("no floored pair logged");
    assert_eq!(floored, Some(1), "the status's floored_self_pairs");
    let expected = format!(
        "links {a} and {b} overlap by {:.1} mm at the start configuration",
        overlap_m * 1e3
    );
    assert!(line.contains(&expected), "{line}\nexpected: {expected}");
}

#[test]
fn the_service_takes_a_bare_urdf_with_its_srdf() {
    let (Some(urdf), Some(srdf)) = (
        erd("panda_description/urdf/panda.urdf"),
        erd("panda_description/srdf/panda.srdf"),
    ) else {
        return;
    };
    let (urdf, srdf) = (
        urdf.to_string_lossy().into_owned(),
        srdf.to_string_lossy().into_owned(),
    );
    cik_tests::with_timeout(std::time::Duration::from_secs(60), move || {
        let service = cik_tests::start_service("srdf", &["--robot", &urdf, "--srdf", &srdf]);
        let c = cik_client::Client::connect(service.instance()).expect("connect");
        let info = c.robot_info();
        assert_eq!(info.dof(), 7);
        assert_eq!(
            info.chains,
            vec![("panda_link0".to_string(), "panda_hand_tcp".to_string())]
        );
    });
}
