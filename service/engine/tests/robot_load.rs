//! Loading robots: every robot folder loads, and every error variant is produced by a broken input.

use std::path::{Path, PathBuf};

use cik_engine::{
    ChainSpec, DofMismatchError, Kinematics, Robot, RobotLoadError, RobotModel, RobotSearchPath,
    UrdfLoadError,
};

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

const ARM: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="l1"><collision><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <link name="l2"/>
  <link name="tip"/>
  <link name="side"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="2"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/><axis xyz="1 1 0"/>
    <limit lower="0" upper="0.5" effort="1" velocity="0.5"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="l2"/><child link="tip"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="jside" type="JOINT_TYPE">
    <parent link="base"/><child link="side"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="AXIS"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#;

fn arm(joint_type: &str, axis: &str) -> String {
    ARM.replace("JOINT_TYPE", joint_type).replace("AXIS", axis)
}

fn chain(tip: &str) -> Vec<ChainSpec> {
    vec![ChainSpec::new("base", tip)]
}

#[test]
fn every_robot_folder_loads_with_its_starting_configuration() {
    for name in ["ur5", "sawyer", "jaco7", "iiwa7", "hubo8"] {
        let robot = Robot::from_dir(&robots_dir().join(name)).unwrap();
        assert_eq!(robot.model.dof(), robot.config.joints.len(), "{name}");
        assert_eq!(robot.model.chains().len(), 1);
        let mut kin = Kinematics::new(&robot.model);
        kin.update(&robot.model, &robot.config.start).unwrap();
        let tip = kin.link_pose(robot.model.chains()[0].tip).translation;
        assert!(
            tip.is_finite() && tip.length() > 0.1,
            "{name}: tip at {tip}"
        );
    }
}

#[test]
fn general_urdf_joint_types_and_order() {
    let model = RobotModel::from_urdf_str(&arm("fixed", "0 0 1"), &chain("tip"), None).unwrap();
    assert_eq!(model.dof(), 3);
    let names: Vec<_> = model.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["j1", "j2", "j3"]);
    assert!(model.joints()[2].upper.is_infinite());
    assert_eq!(model.joints()[1].velocity_limit, 0.5);
    let order = ["j3".to_string(), "j1".to_string(), "j2".to_string()];
    let reordered =
        RobotModel::from_urdf_str(&arm("fixed", "0 0 1"), &chain("tip"), Some(&order)).unwrap();
    assert_eq!(reordered.joints()[0].name, "j3");
    // Same pose for the same joint values in the other order.
    let (mut a, mut b) = (Kinematics::new(&model), Kinematics::new(&reordered));
    a.update(&model, &[0.3, 0.2, -1.0]).unwrap();
    b.update(&reordered, &[-1.0, 0.3, 0.2]).unwrap();
    let (ta, tb) = (
        a.link_pose(model.chains()[0].tip),
        b.link_pose(reordered.chains()[0].tip),
    );
    assert!(ta.translation.abs_diff_eq(tb.translation, 1e-15));
    // Prismatic: the tip moves along the normalised axis by q.
    let mut k = Kinematics::new(&model);
    k.update(&model, &[0.0, 0.0, 0.0]).unwrap();
    let p0 = k.link_pose(model.chains()[0].tip).translation;
    k.update(&model, &[0.0, 0.4, 0.0]).unwrap();
    assert!(((k.link_pose(model.chains()[0].tip).translation - p0).length() - 0.4).abs() < 1e-12);
}

#[test]
fn urdf_file_not_found() {
    let e = RobotModel::from_urdf_file(Path::new("/nonexistent/robot.urdf"), &chain("tip"), None)
        .unwrap_err();
    assert!(
        matches!(e, UrdfLoadError::FileNotFound { ref path, .. } if path.ends_with("robot.urdf")),
        "{e}"
    );
}

#[test]
fn urdf_parse_error() {
    let e = RobotModel::from_urdf_str("<robot name='x'><link", &chain("tip"), None).unwrap_err();
    assert!(matches!(e, UrdfLoadError::Parse { .. }), "{e}");
}

#[test]
fn urdf_malformed_number() {
    let bad = arm("fixed", "0 0 1").replace(r#"xyz="0 0 0.3""#, r#"xyz="0 zero 0.3""#);
    let e = RobotModel::from_urdf_str(&bad, &chain("tip"), None).unwrap_err();
    assert!(matches!(e, UrdfLoadError::MalformedNumber { .. }), "{e}");
    let nan = arm("fixed", "0 0 1").replace(r#"xyz="0 0 0.3""#, r#"xyz="0 NaN 0.3""#);
    let e = RobotModel::from_urdf_str(&nan, &chain("tip"), None).unwrap_err();
    assert!(
        matches!(e, UrdfLoadError::MalformedNumber { ref element, .. } if element.contains("j2")),
        "{e}"
    );
}

#[test]
fn urdf_link_not_found() {
    let e = RobotModel::from_urdf_str(&arm("fixed", "0 0 1"), &chain("gripper"), None).unwrap_err();
    assert_eq!(
        e,
        UrdfLoadError::LinkNotFound {
            link: "gripper".into()
        }
    );
}

#[test]
fn urdf_no_path() {
    let e = RobotModel::from_urdf_str(&arm("fixed", "0 0 1"), &[ChainSpec::new("tip", "l1")], None)
        .unwrap_err();
    assert_eq!(
        e,
        UrdfLoadError::NoPath {
            base: "tip".into(),
            tip: "l1".into()
        }
    );
}

#[test]
fn urdf_unsupported_joint_type() {
    let e = RobotModel::from_urdf_str(&arm("floating", "0 0 1"), &chain("side"), None).unwrap_err();
    assert_eq!(
        e,
        UrdfLoadError::UnsupportedJointType {
            joint: "jside".into(),
            kind: "floating".into()
        }
    );
}

#[test]
fn urdf_degenerate_axis() {
    let e = RobotModel::from_urdf_str(&arm("revolute", "0 0 0"), &chain("side"), None).unwrap_err();
    assert_eq!(
        e,
        UrdfLoadError::DegenerateAxis {
            joint: "jside".into()
        }
    );
}

#[test]
fn urdf_invalid_limits() {
    let bad = arm("fixed", "0 0 1").replace(
        r#"lower="-1" upper="1" effort="1" velocity="2""#,
        r#"lower="1" upper="-1" effort="1" velocity="2""#,
    );
    let e = RobotModel::from_urdf_str(&bad, &chain("tip"), None).unwrap_err();
    assert!(
        matches!(e, UrdfLoadError::InvalidLimits { ref joint, .. } if joint == "j1"),
        "{e}"
    );
}

#[test]
fn urdf_chain_errors() {
    let urdf = arm("fixed", "0 0 1");
    assert_eq!(
        RobotModel::from_urdf_str(&urdf, &[], None).unwrap_err(),
        UrdfLoadError::NoChain
    );
    let e = RobotModel::from_urdf_str(
        &urdf,
        &[ChainSpec::new("base", "tip"), ChainSpec::new("l1", "tip")],
        None,
    )
    .unwrap_err();
    assert!(matches!(e, UrdfLoadError::ChainBaseMismatch { .. }), "{e}");
    let order = ["j1".to_string(), "nope".to_string(), "j3".to_string()];
    let e = RobotModel::from_urdf_str(&urdf, &chain("tip"), Some(&order)).unwrap_err();
    assert_eq!(
        e,
        UrdfLoadError::UnknownJoint {
            joint: "nope".into()
        }
    );
    let order = ["j1".to_string(), "j3".to_string()];
    let e = RobotModel::from_urdf_str(&urdf, &chain("tip"), Some(&order)).unwrap_err();
    assert_eq!(
        e,
        UrdfLoadError::JointCountMismatch {
            expected: 3,
            found: 2
        }
    );
}

#[test]
fn fk_dof_mismatch() {
    let model = RobotModel::from_urdf_str(&arm("fixed", "0 0 1"), &chain("tip"), None).unwrap();
    let mut k = Kinematics::new(&model);
    assert_eq!(
        k.update(&model, &[0.0; 2]),
        Err(DofMismatchError {
            expected: 3,
            found: 2
        })
    );
}

/// Copies the ur5 folder to a temporary one with `cik.toml` edited by `edit`.
fn broken_ur5(tag: &str, edit: impl Fn(String) -> String) -> Result<Robot, RobotLoadError> {
    let src = robots_dir().join("ur5");
    let dir = std::env::temp_dir().join(format!("cik-broken-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(src.join("robot.urdf"), dir.join("robot.urdf")).unwrap();
    let toml = std::fs::read_to_string(src.join("cik.toml")).unwrap();
    std::fs::write(dir.join("cik.toml"), edit(toml)).unwrap();
    let r = Robot::from_dir(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    r
}

fn replace_line(toml: &str, key: &str, new_line: &str) -> String {
    toml.lines()
        .map(|l| {
            if l.trim_start().starts_with(key) {
                new_line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn config_not_found_and_unreadable() {
    let search = RobotSearchPath::new([robots_dir()]);
    let e = Robot::load("no-such-robot", &search).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::NotFound { ref name, ref searched } if name == "no-such-robot" && searched == &robots_dir().display().to_string()),
        "{e}"
    );
    let e = Robot::from_dir(Path::new("/nonexistent")).unwrap_err();
    assert!(matches!(e, RobotLoadError::ConfigUnreadable { .. }), "{e}");
}

#[test]
fn robots_are_found_by_name_in_the_callers_search_path_or_by_path() {
    let by_name = Robot::load("ur5", &RobotSearchPath::new([robots_dir()])).unwrap();
    assert_eq!(by_name.dir, robots_dir().join("ur5"));
    let nowhere = RobotSearchPath::new([]);
    let folder = robots_dir().join("ur5");
    let by_folder = Robot::load(folder.to_str().unwrap(), &nowhere).unwrap();
    let file = folder.join("cik.toml");
    let by_file = Robot::load(file.to_str().unwrap(), &nowhere).unwrap();
    assert_eq!(by_folder.dir, folder);
    assert_eq!(by_file.dir, folder);
    assert!(matches!(
        Robot::load("ur5", &nowhere),
        Err(RobotLoadError::NotFound { .. })
    ));
}

#[test]
fn the_environment_folders_come_first_then_robots_then_the_fallback() {
    let env = std::env::join_paths(["/a", "/b"]).unwrap();
    let search = RobotSearchPath::with_env_value(Some(env), [PathBuf::from("/tree/robots")]);
    let dirs: Vec<PathBuf> = ["/a", "/b", "robots", "/tree/robots"]
        .map(PathBuf::from)
        .into();
    assert_eq!(search.dirs(), dirs);
    let unset = RobotSearchPath::with_env_value(None, []);
    assert_eq!(unset.dirs(), [PathBuf::from("robots")]);
}

#[test]
fn config_unknown_key_is_named() {
    let e = broken_ur5("unknown", |t| format!("colour = \"red\"\n{t}")).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::ConfigParse { ref message, .. } if message.contains("colour")),
        "{e}"
    );
}

#[test]
fn config_wrong_joint_count() {
    let e = broken_ur5("count", |t| replace_line(&t, "start", "start = [0.0, 0.0]")).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::JointCountMismatch { ref key, expected: 6, found: 2, .. } if key == "start"),
        "{e}"
    );
}

#[test]
fn config_missing_link() {
    let e = broken_ur5("link", |t| replace_line(&t, "tip", "tip = \"gripper\"")).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::MissingLink { ref key, ref link, .. } if key == "chain[0].tip" && link == "gripper"),
        "{e}"
    );
}

#[test]
fn config_unknown_joint() {
    let e = broken_ur5("joint", |t| {
        t.replace("\"wrist_3_joint\"]", "\"wrist_9_joint\"]")
    })
    .unwrap_err();
    assert!(
        matches!(e, RobotLoadError::UnknownJoint { ref joint, .. } if joint == "wrist_9_joint"),
        "{e}"
    );
}

#[test]
fn config_invalid_value() {
    let e = broken_ur5("weight", |t| {
        replace_line(&t, "ee-position", "ee-position = -1.0")
    })
    .unwrap_err();
    assert!(
        matches!(e, RobotLoadError::InvalidValue { ref key, .. } if key == "weights.ee-position"),
        "{e}"
    );
}

#[test]
fn config_broken_urdf_is_reported_with_its_path() {
    let e = broken_ur5("urdf", |t| {
        replace_line(&t, "urdf", "urdf = \"missing.urdf\"")
    })
    .unwrap_err();
    assert!(
        matches!(
            e,
            RobotLoadError::Urdf {
                source: UrdfLoadError::FileNotFound { .. },
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn bare_urdf_tip_is_the_arms_last_moving_link_or_the_tie_is_named() {
    let dir = std::env::temp_dir().join(format!("cik-bare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("arm.urdf");
    // A fixed leaf (side) and a one-joint branch beside the three-joint arm: the arm wins.
    for side in ["fixed", "revolute"] {
        std::fs::write(&path, arm(side, "0 0 1")).unwrap();
        let robot = Robot::from_urdf(&path, None, None).unwrap();
        assert_eq!(robot.config.chain[0].tip, "tip", "{side}");
        assert_eq!(robot.model.dof(), 3);
        assert_eq!(robot.config.start, vec![0.0, 0.0, 0.0]);
    }
    // Two arms of one joint each: a tie, named.
    let two = r#"<robot name="two"><link name="base"/><link name="left"/><link name="right"/>
      <joint name="jl" type="revolute"><parent link="base"/><child link="left"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="jr" type="revolute"><parent link="base"/><child link="right"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    std::fs::write(&path, two).unwrap();
    let e = Robot::from_urdf(&path, None, None).unwrap_err();
    assert!(
        matches!(e, RobotLoadError::AmbiguousChain { ref reason, .. } if reason.contains("left") && reason.contains("right")),
        "{e}"
    );
    let robot = Robot::from_urdf(&path, None, Some("right")).unwrap();
    assert_eq!(robot.model.dof(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
