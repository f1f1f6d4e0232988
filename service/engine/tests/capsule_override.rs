//! `[collision.link.NAME]` in cik.toml: a segment and radius, or a radius alone, override a
//! link's capsule; bad tables are refused by key.

use std::path::PathBuf;

use cik_engine::{CapsuleSource, Robot, RobotLoadError, Solver, SolverSettings};
use glam::DVec3;

/// The ur5 robot folder copied to a temporary one with `extra` appended to its cik.toml.
fn ur5_with(extra: &str) -> Result<Robot, RobotLoadError> {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5");
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::copy(src.join("robot.urdf"), dir.path().join("robot.urdf")).expect("urdf");
    let toml = std::fs::read_to_string(src.join("cik.toml")).expect("toml");
    std::fs::write(dir.path().join("cik.toml"), format!("{toml}\n{extra}\n")).expect("write");
    Robot::from_dir(dir.path())
}

#[test]
fn a_segment_and_radius_replace_the_links_capsule_and_the_solver_uses_it() {
    let robot = ur5_with(
        "[collision.link.forearm_link]\na-m = [0.0, 0.0, 0.05]\nb-m = [0.0, 0.0, 0.35]\nradius-m = 0.055",
    )
    .expect("loads");
    let forearm = robot.model.link_id("forearm_link").expect("forearm");
    let solver = Solver::for_robot(&robot, SolverSettings::default()).expect("solver");
    let mine: Vec<_> = solver
        .objective()
        .capsules()
        .iter()
        .filter(|c| c.link == forearm)
        .collect();
    assert_eq!(mine.len(), 1);
    assert_eq!(mine[0].source, CapsuleSource::Override);
    assert_eq!(
        (mine[0].a, mine[0].b),
        (DVec3::new(0.0, 0.0, 0.05), DVec3::new(0.0, 0.0, 0.35))
    );
    assert_eq!(mine[0].radius_m, 0.055);
    // The other links keep their primitive capsules.
    let upper = robot.model.link_id("upper_arm_link").expect("upper arm");
    let theirs = robot.link_capsules();
    let upper_cap = theirs
        .iter()
        .find(|c| c.link == upper)
        .expect("upper capsule");
    assert_eq!(upper_cap.source, CapsuleSource::Primitive);
    assert_eq!(upper_cap.radius_m, 0.06);
}

#[test]
fn a_radius_alone_keeps_the_fitted_segment() {
    let plain = ur5_with("").expect("loads");
    let robot = ur5_with("[collision.link.upper_arm_link]\nradius-m = 0.07").expect("loads");
    let upper = robot.model.link_id("upper_arm_link").expect("upper arm");
    let before = plain
        .link_capsules()
        .into_iter()
        .find(|c| c.link == upper)
        .expect("cap");
    let after = robot
        .link_capsules()
        .into_iter()
        .find(|c| c.link == upper)
        .expect("cap");
    assert_eq!((after.a, after.b), (before.a, before.b));
    assert_eq!(after.radius_m, 0.07);
    assert_eq!(after.source, CapsuleSource::Override);
}

#[test]
fn bad_override_tables_are_refused_by_key() {
    let cases = [
        (
            "[collision.link.forearm_link]\nradius-m = -0.1",
            "collision.link.forearm_link.radius-m",
        ),
        (
            "[collision.link.forearm_link]\na-m = [0.0, 0.0, 0.0]",
            "collision.link.forearm_link",
        ),
        (
            "[collision.link.forearm_link]\na-m = [0.0, 0.0, nan]\nb-m = [0.0, 0.0, 1.0]",
            "collision.link.forearm_link",
        ),
        (
            "[collision.link.forearm_link]\n",
            "collision.link.forearm_link",
        ),
    ];
    for (extra, want) in cases {
        match ur5_with(extra) {
            Err(RobotLoadError::InvalidValue { key, .. }) => assert_eq!(key, want, "{extra}"),
            other => panic!("{extra}: {other:?}"),
        }
    }
    match ur5_with("[collision.link.no_such_link]\nradius-m = 0.1") {
        Err(RobotLoadError::MissingLink { key, link, .. }) => {
            assert_eq!(key, "collision.link.no_such_link");
            assert_eq!(link, "no_such_link");
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        ur5_with("[collision.link.forearm_link]\nradius = 0.1"),
        Err(RobotLoadError::ConfigParse { .. })
    ));
}
