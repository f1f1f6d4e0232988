//! Links beyond the chains: tools, grippers and brackets are in the model, rigidly attached or
//! held, with the configuration vector of the chains alone; `held-joints` is validated.

use std::collections::BTreeMap;

use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{
    ChainSpec, EeGoal, GoalFrame, Kinematics, MeshResolver, Pose, RobotModel, Solver,
    SolverSettings, UrdfLoadError,
};

mod common;

/// A 3-joint arm with, below its tip, a fixed tool with a TCP frame and a gripper (a
/// prismatic finger and a mimic finger); a fixed camera bracket on `l1`; and another limb
/// (a revolute joint) on the base, which stays out.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="tip"/>
  <link name="tool"><collision><origin xyz="0 0 0.075"/><geometry><cylinder radius="0.02" length="0.15"/></geometry></collision></link>
  <link name="tcp"/>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <link name="camera"/>
  <link name="other_limb"/>
  <link name="other_hand"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="tip"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="tip"/><child link="tool"/>
    <origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="tool"/><child link="tcp"/>
    <origin xyz="0 0 0.15"/>
  </joint>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="tool"/><child link="finger_a"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="0.01" upper="0.04" effort="1" velocity="1"/>
  </joint>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="tool"/><child link="finger_b"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/>
    <mimic joint="finger_a_joint" multiplier="0.5" offset="0.001"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="l1"/><child link="camera"/>
    <origin xyz="0.05 0 0.1"/>
  </joint>
  <joint name="other_joint" type="revolute">
    <parent link="base"/><child link="other_limb"/>
    <origin xyz="0 0.2 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="other_hand_joint" type="fixed">
    <parent link="other_limb"/><child link="other_hand"/>
  </joint>
</robot>"#;

fn load(tip: &str, held: &[(&str, f64)]) -> Result<RobotModel, UrdfLoadError> {
    let robot = urdf_rs::read_from_string(ARM).unwrap();
    let held: BTreeMap<String, f64> = held.iter().map(|(k, v)| ((*k).into(), *v)).collect();
    RobotModel::from_urdf_holding(
        &robot,
        &MeshResolver::from_env(None),
        &[ChainSpec::new("base", tip)],
        None,
        &held,
    )
}

/// The URDF's transform of a joint at value `v` (rotation about z or translation along y only,
/// as in ARM), written out by hand.
fn xyz_rpy(xyz: [f64; 3], pitch: f64) -> Pose {
    Pose::new(DMat3::from_rotation_y(pitch), DVec3::from_array(xyz))
}

#[test]
fn tools_grippers_and_brackets_are_in_the_model_other_limbs_are_not() {
    let model = load("tip", &[]).unwrap();
    let names: Vec<&str> = model.links().iter().map(|l| l.name.as_str()).collect();
    for link in ["tool", "tcp", "finger_a", "finger_b", "camera"] {
        assert!(names.contains(&link), "{link} missing from {names:?}");
    }
    for link in ["other_limb", "other_hand"] {
        assert!(
            !names.contains(&link),
            "{link} should be left out: {names:?}"
        );
    }
    // The configuration vector is the chain's alone.
    assert_eq!(model.dof(), 3);
    let joints: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["j1", "j2", "j3"]);
    // Held at zero clamped into the limits (0.01); the mimic at 0.5 * 0.01 + 0.001.
    let held: Vec<(&str, f64)> = model
        .held_joints()
        .iter()
        .map(|h| (h.name.as_str(), h.value))
        .collect();
    assert_eq!(held.len(), 2, "{held:?}");
    assert_eq!(held[0], ("finger_a_joint", 0.01));
    assert!((held[1].1 - 0.006).abs() < 1e-15, "{held:?}");
    // Links under the tip move with the tip: the same degrees of freedom.
    let tip = model.link_id("tip").unwrap();
    for link in ["tool", "tcp", "finger_a", "finger_b"] {
        assert_eq!(
            model.dof_path(model.link_id(link).unwrap()),
            model.dof_path(tip)
        );
    }
    assert_eq!(model.dof_path(model.link_id("camera").unwrap()), &[0]);
}

#[test]
fn links_beyond_follow_the_tip_as_the_urdf_composes_them() {
    let model = load("tip", &[("finger_a_joint", 0.03)]).unwrap();
    let mut kin = Kinematics::new(&model);
    let q = [0.4, -0.7, 1.1];
    kin.update(&model, &q).unwrap();
    // By hand: base -> l1 (Rz q0) -> l2 (Ry q1) -> tip (Ry q2) -> tool -> tcp / finger_a.
    let l1 = Pose::new(DMat3::from_rotation_z(q[0]), DVec3::new(0.0, 0.0, 0.1));
    let l2 = l1.mul(&Pose::new(
        DMat3::from_rotation_y(q[1]),
        DVec3::new(0.0, 0.0, 0.3),
    ));
    let tip = l2.mul(&Pose::new(
        DMat3::from_rotation_y(q[2]),
        DVec3::new(0.3, 0.0, 0.0),
    ));
    let tool = tip.mul(&xyz_rpy([0.05, 0.0, 0.0], std::f64::consts::FRAC_PI_2));
    let tcp = tool.mul(&xyz_rpy([0.0, 0.0, 0.15], 0.0));
    let finger_a = tool.mul(&xyz_rpy([0.0, 0.03, 0.1], 0.0));
    let finger_b = tool.mul(&xyz_rpy([0.0, -(0.5 * 0.03 + 0.001), 0.1], 0.0));
    let camera = l1.mul(&xyz_rpy([0.05, 0.0, 0.1], 0.0));
    for (name, want) in [
        ("tool", tool),
        ("tcp", tcp),
        ("finger_a", finger_a),
        ("finger_b", finger_b),
        ("camera", camera),
    ] {
        let got = kin.link_pose(model.link_id(name).unwrap());
        assert!(
            got.translation.distance(want.translation) < 1e-12
                && (got.rotation - want.rotation)
                    .abs()
                    .to_cols_array()
                    .iter()
                    .all(|v| *v < 1e-12),
            "{name}: {got:?} vs {want:?}"
        );
    }
}

#[test]
fn held_joints_are_validated() {
    let err = |held: &[(&str, f64)]| load("tip", held).unwrap_err();
    assert!(
        matches!(err(&[("nope", 0.0)]), UrdfLoadError::HeldJointUnknown { ref joint } if joint == "nope")
    );
    assert!(
        matches!(err(&[("j2", 0.0)]), UrdfLoadError::HeldJointOnChain { ref joint } if joint == "j2")
    );
    assert!(
        matches!(err(&[("other_joint", 0.0)]), UrdfLoadError::HeldJointNotModelled { ref joint } if joint == "other_joint")
    );
    for bad in [0.05, -0.01, f64::NAN] {
        assert!(
            matches!(err(&[("finger_a_joint", bad)]), UrdfLoadError::HeldJointValue { ref joint, .. } if joint == "finger_a_joint"),
            "{bad}"
        );
    }
}

#[test]
fn a_tcp_below_a_fixed_joint_is_a_chain_tip_and_its_goals_are_reached() {
    let model = load("tcp", &[]).unwrap();
    assert_eq!(model.dof(), 3);
    let tcp = model.link_id("tcp").unwrap();
    assert_eq!(model.chains()[0].tip, tcp);
    let start = [0.2, -0.5, 0.8];
    let mut settings = SolverSettings::default();
    settings.weights.set(cik_engine::Term::EeOrientation, 0.0);
    let mut solver = Solver::new(model.clone(), &start, settings).unwrap();
    let mut kin = Kinematics::new(&model);
    kin.update(&model, &start).unwrap();
    let goal = kin.link_pose(tcp).translation + DVec3::new(0.0, 0.0, 0.03);
    let g = [EeGoal {
        position_m: goal,
        rotation: DQuat::IDENTITY,
        frame: GoalFrame::Base,
    }];
    let mut q = vec![0.0; 3];
    for _ in 0..3000 {
        solver.solve(&g, &mut q).unwrap();
    }
    kin.update(&model, &q).unwrap();
    let err = kin.link_pose(tcp).translation.distance(goal);
    assert!(err < 1e-3, "TCP {err} m from its goal");
}

#[test]
fn the_five_robots_carry_no_link_beyond_their_chains() {
    for name in common::ROBOTS {
        let robot = common::robot(name);
        let model = &robot.model;
        let on_chains: std::collections::BTreeSet<usize> = model
            .chains()
            .iter()
            .flat_map(|c| c.links.iter().copied())
            .collect();
        assert_eq!(on_chains.len(), model.links().len(), "{name}");
        assert!(model.held_joints().is_empty(), "{name}");
    }
}
