//! Conversions between the wire messages of cik-schemas and the engine's types, with every
//! value checked: nothing read from shared memory reaches the solver unvalidated.

use cik_engine::glam::{DQuat, DVec3};
use std::sync::Arc;

use cik_engine::{
    DecomposeSettings, EeGoal, GoalFrame, HullSettings, Kinematics, MeshBuildError, Mode, Obstacle,
    ObstacleShape, Pose, Robot, SceneCloudBuildError, SceneCloudBuilder, SceneCloudSettings, Term,
    TouchLinks, TriangleMesh, Weights,
};
use cik_schemas::{
    ChainInfo, Goal, GoalEscape, GoalFrame as WireFrame, GoalKind, MAX_CHAINS, MAX_COORDINATE_M,
    MAX_DOF, MAX_LINKS, MAX_TERMS, ModeMsg, NameMsg, PoseMsg, RobotInfo, ShapeCommand, ShapeFlags,
    ShapeKind, ShapeRefusal,
};

// The wire has room for a weight per engine term, and bounds positions as the engine does.
const _: () = assert!(Term::COUNT <= MAX_TERMS);
const _: () = assert!(MAX_COORDINATE_M == cik_engine::MAX_COORDINATE_M);
// A wire touch mask's bit `i` is the engine's link id `i`, for every link the status names.
const _: () = assert!(MAX_LINKS == TouchLinks::CAPACITY);

/// Why a goal sample was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalReject {
    /// `kind` is not a pose goal.
    Kind,
    /// `chain_count` differs from the robot's.
    ChainCount,
    /// A frame value is unknown.
    Frame,
    /// The mode value is unknown.
    Mode,
    /// A position or quaternion is not finite, a position is beyond 1e6 m, or a quaternion
    /// is near zero.
    Pose,
    /// A weight is negative or not finite.
    Weights,
    /// The escape value is unknown.
    Escape,
}

/// A goal read from the wire.
#[derive(Debug, Clone, Copy)]
pub struct GoalRequest {
    /// Mode to switch to, if any.
    pub mode: Option<Mode>,
    /// Weights to switch to, if any.
    pub weights: Option<Weights>,
    /// Whether to escape dead ends toward this goal; `None`: the service's default.
    pub escape: Option<bool>,
}

/// Reads `goal` into `out` (one entry per robot chain). On error `out` may be partly written;
/// the caller keeps its previous goals in a separate buffer.
pub fn read_goal(goal: &Goal, out: &mut [EeGoal]) -> Result<GoalRequest, GoalReject> {
    if GoalKind::from_wire(goal.kind) != Some(GoalKind::Pose) {
        return Err(GoalReject::Kind);
    }
    if goal.chain_count as usize != out.len() || out.len() > MAX_CHAINS {
        return Err(GoalReject::ChainCount);
    }
    for (slot, c) in out.iter_mut().zip(goal.chains()) {
        let frame = match WireFrame::from_wire(c.frame) {
            Some(WireFrame::Base) => GoalFrame::Base,
            Some(WireFrame::RelativeToStart) => GoalFrame::RelativeToStart,
            None => return Err(GoalReject::Frame),
        };
        let (position_m, rotation) = read_position_rotation(&c.pose).ok_or(GoalReject::Pose)?;
        *slot = EeGoal {
            position_m,
            rotation,
            frame,
        };
    }
    let mode = match ModeMsg::from_wire(goal.mode) {
        Some(ModeMsg::Keep) => None,
        Some(m) => Some(Mode::ALL[m as usize - 1]),
        None => return Err(GoalReject::Mode),
    };
    let weights = if goal.has_weights != 0 {
        let mut w = Weights::default();
        w.0.copy_from_slice(&goal.weights[..Term::COUNT]);
        if !w.is_valid() {
            return Err(GoalReject::Weights);
        }
        Some(w)
    } else {
        None
    };
    let escape = match GoalEscape::from_wire(goal.escape) {
        Some(GoalEscape::ServiceDefault) => None,
        Some(GoalEscape::On) => Some(true),
        Some(GoalEscape::Off) => Some(false),
        None => return Err(GoalReject::Escape),
    };
    Ok(GoalRequest {
        mode,
        weights,
        escape,
    })
}

/// A wire pose as an engine pose; `None` if not finite, farther than
/// [`MAX_COORDINATE_M`], or the quaternion is near zero.
#[must_use]
pub fn read_pose(p: &PoseMsg) -> Option<Pose> {
    read_position_rotation(p).map(|(t, q)| Pose::from_quat(q, t))
}

/// A wire pose checked by [`PoseMsg::normalized`], as a position and a unit quaternion.
fn read_position_rotation(p: &PoseMsg) -> Option<(DVec3, DQuat)> {
    let p = p.normalized().ok()?;
    let [x, y, z, w] = p.quaternion_xyzw;
    Some((
        DVec3::from_array(p.position_m),
        DQuat::from_xyzw(x, y, z, w),
    ))
}

/// Why a shape command was refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShapeReject {
    /// Unknown kind or op.
    Kind,
    /// A size is not finite or not positive.
    Size,
    /// The pose is not finite.
    Pose,
    /// The padding is not finite, negative or beyond the size bound.
    Padding,
    /// The cloud has no hull.
    Cloud(cik_engine::HullBuildError),
    /// The mesh is malformed or has no hull.
    Mesh(MeshBuildError),
    /// The touch mask names a link the robot does not have.
    TouchLinks,
    /// The scene cloud was refused (bad settings, bad points, one plane only, ...).
    SceneCloud(SceneCloudBuildError),
}

impl ShapeReject {
    /// The reason as the status reports it.
    #[must_use]
    pub fn wire(&self) -> ShapeRefusal {
        match self {
            Self::Kind => ShapeRefusal::Kind,
            Self::Size => ShapeRefusal::Size,
            Self::Pose => ShapeRefusal::Pose,
            Self::Padding => ShapeRefusal::Padding,
            Self::Cloud(_) => ShapeRefusal::Cloud,
            Self::Mesh(e) => match e {
                MeshBuildError::Empty => ShapeRefusal::MeshEmpty,
                MeshBuildError::IndexOutOfRange { .. } => ShapeRefusal::MeshIndex,
                MeshBuildError::DegenerateTriangle { .. } => ShapeRefusal::MeshDegenerate,
                MeshBuildError::NotFinite { .. } | MeshBuildError::OutOfRange { .. } => {
                    ShapeRefusal::MeshVertex
                }
                MeshBuildError::Hull(_) | MeshBuildError::NoParts => ShapeRefusal::MeshHull,
            },
            Self::TouchLinks => ShapeRefusal::TouchLinks,
            Self::SceneCloud(_) => ShapeRefusal::SceneCloud,
        }
    }
}

/// The mesh of a [`ShapeKind::Mesh`] command: the slice's first `vertex_count` points are
/// the vertices, each later one a triangle's indices (whole numbers below the vertex count).
fn read_mesh(vertex_count: u32, points: &[[f64; 3]]) -> Result<TriangleMesh, MeshBuildError> {
    let n = vertex_count as usize;
    if n == 0 || n >= points.len() {
        return Err(MeshBuildError::Empty);
    }
    let vertices = points[..n].iter().map(|p| DVec3::from_array(*p)).collect();
    let index = |v: f64| {
        (v.fract() == 0.0 && (0.0..f64::from(vertex_count)).contains(&v)).then_some(v as u32)
    };
    let triangles = points[n..]
        .iter()
        .enumerate()
        .map(|(triangle, t)| match t.map(index) {
            [Some(a), Some(b), Some(c)] => Ok([a, b, c]),
            _ => Err(MeshBuildError::IndexOutOfRange { triangle }),
        })
        .collect::<Result<Vec<_>, _>>()?;
    TriangleMesh::new(vertices, triangles)
}

/// What the shape worker keeps between commands: the hull settings, and the scene-cloud
/// builder with its buffers (a camera sends one cloud after another).
#[derive(Debug, Default)]
pub struct ShapeBuilder {
    /// How point clouds become hulls.
    pub hull: HullSettings,
    /// Segments scene clouds.
    pub scene_cloud: SceneCloudBuilder,
}

/// The scene-cloud settings a command's `size` carries (each 0 for its default; see
/// `ShapeKind::SceneCloud`). A value out of range is kept as given (a whole-number part
/// count as 0), for the builder's validation to refuse by name.
#[must_use]
pub fn scene_cloud_settings(size: &[f64; 4]) -> SceneCloudSettings {
    let d = SceneCloudSettings::default();
    let or = |v: f64, default: f64| if v == 0.0 { default } else { v };
    let voxel_m = or(size[0], d.voxel_m);
    let max_parts = match size[3] {
        0.0 => d.max_parts,
        v if v.fract() == 0.0 && (1.0..=256.0).contains(&v) => v as usize,
        _ => 0,
    };
    SceneCloudSettings {
        voxel_m,
        cluster_tolerance_m: or(size[1], voxel_m),
        plane_tolerance_m: or(size[2], d.plane_tolerance_m),
        max_parts,
        ..d
    }
}

/// Builds the obstacle of an add/replace command (hulls for clouds and meshes, convex parts
/// for decomposed meshes) for a robot of `link_count` links. Allocates and may take
/// milliseconds (a decomposition, far more): the worker thread calls it, never the solver
/// thread.
pub fn build_obstacle(
    cmd: &ShapeCommand,
    points: &[[f64; 3]],
    builder: &mut ShapeBuilder,
    link_count: usize,
) -> Result<Obstacle, ShapeReject> {
    let pose = read_pose(&cmd.pose).ok_or(ShapeReject::Pose)?;
    let s = cmd.size;
    let kind = ShapeKind::from_wire(cmd.kind).ok_or(ShapeReject::Kind)?;
    let decompose = cmd.flags & ShapeFlags::DECOMPOSE != 0;
    if cmd.flags & !ShapeFlags::ALL != 0 || (decompose && kind != ShapeKind::Mesh) {
        return Err(ShapeReject::Kind);
    }
    if link_count < MAX_LINKS && cmd.touch_links >> link_count != 0 {
        return Err(ShapeReject::TouchLinks);
    }
    let shape = match kind {
        ShapeKind::Sphere => ObstacleShape::Sphere { radius_m: s[0] },
        ShapeKind::Box => ObstacleShape::Box {
            half_extents_m: DVec3::new(s[0], s[1], s[2]),
        },
        ShapeKind::Capsule => ObstacleShape::Capsule {
            half_length_m: s[0],
            radius_m: s[1],
        },
        ShapeKind::Cylinder => ObstacleShape::Cylinder {
            half_height_m: s[0],
            radius_m: s[1],
        },
        ShapeKind::PointCloud => {
            let pts: Vec<DVec3> = points.iter().map(|p| DVec3::from_array(*p)).collect();
            ObstacleShape::hull(
                cik_engine::ConvexHull::build(&pts, &builder.hull).map_err(ShapeReject::Cloud)?,
            )
        }
        ShapeKind::Mesh => {
            let mesh = read_mesh(cmd.vertex_count, points).map_err(ShapeReject::Mesh)?;
            if decompose {
                let settings = DecomposeSettings {
                    hull: builder.hull,
                    ..DecomposeSettings::default()
                };
                let parts = mesh.convex_parts(&settings).map_err(ShapeReject::Mesh)?;
                ObstacleShape::Convex(parts.into())
            } else {
                ObstacleShape::hull(mesh.hull(&builder.hull).map_err(ShapeReject::Mesh)?)
            }
        }
        ShapeKind::SceneCloud => {
            let cloud = builder
                .scene_cloud
                .build(points, &scene_cloud_settings(&s))
                .map_err(ShapeReject::SceneCloud)?;
            ObstacleShape::Convex(Arc::from(cloud.parts))
        }
    };
    if !shape.is_valid() {
        return Err(ShapeReject::Size);
    }
    let obstacle = Obstacle {
        id: cmd.id,
        shape,
        pose,
        padding_m: cmd.padding_m,
        touch_links: TouchLinks(cmd.touch_links),
    };
    if !obstacle.is_valid() {
        return Err(ShapeReject::Padding);
    }
    Ok(obstacle)
}

/// The robot description for the status message.
#[must_use]
pub fn robot_info(robot: &Robot) -> RobotInfo {
    let model = &robot.model;
    let mut info = RobotInfo {
        name: NameMsg::new(&robot.config.name),
        dof: model.dof().min(MAX_DOF) as u32,
        chain_count: model.chains().len().min(MAX_CHAINS) as u32,
        term_count: Term::COUNT as u32,
        link_count: model.links().len().min(MAX_LINKS) as u32,
        ..RobotInfo::default()
    };
    for (slot, link) in info.link_names.iter_mut().zip(model.links()) {
        *slot = NameMsg::new(&link.name);
    }
    for (i, j) in model.joints().iter().take(MAX_DOF).enumerate() {
        info.joint_names[i] = NameMsg::new(&j.name);
        info.lower[i] = j.lower;
        info.upper[i] = j.upper;
        info.velocity[i] = j.velocity_limit;
        info.start[i] = robot.config.start[i];
    }
    let mut kin = Kinematics::new(model);
    let at_start = kin.update(model, &robot.config.start).is_ok();
    for (i, c) in model.chains().iter().take(MAX_CHAINS).enumerate() {
        let tip = kin.link_pose(c.tip);
        let q = DQuat::from_mat3(&tip.rotation);
        info.chains[i] = ChainInfo {
            base: NameMsg::new(&model.links()[c.base].name),
            tip: NameMsg::new(&model.links()[c.tip].name),
            start_tip_pose: if at_start {
                PoseMsg {
                    position_m: tip.translation.to_array(),
                    quaternion_xyzw: [q.x, q.y, q.z, q.w],
                }
            } else {
                PoseMsg::IDENTITY
            },
        };
    }
    let weights = robot.config.weights.to_weights();
    for term in Term::ALL {
        info.term_names[term as usize] = NameMsg::new(term.name());
        info.default_weights[term as usize] = weights.get(term);
    }
    info
}

#[cfg(test)]
mod tests {
    use super::*;
    use cik_schemas::ChainGoal;

    fn goal(position: [f64; 3], q: [f64; 4]) -> Goal {
        let mut g = Goal {
            chain_count: 1,
            seq: 1,
            ..Goal::default()
        };
        g.chains[0] = ChainGoal {
            pose: PoseMsg {
                position_m: position,
                quaternion_xyzw: q,
            },
            frame: 0,
            reserved: 0,
        };
        g
    }

    #[test]
    fn scene_cloud_settings_take_zero_for_default_and_keep_bad_values_for_refusal() {
        let d = SceneCloudSettings::default();
        assert_eq!(scene_cloud_settings(&[0.0; 4]), d);
        let s = scene_cloud_settings(&[0.005, 0.0, 0.02, 8.0]);
        assert_eq!(
            (
                s.voxel_m,
                s.cluster_tolerance_m,
                s.plane_tolerance_m,
                s.max_parts
            ),
            (0.005, 0.005, 0.02, 8)
        );
        assert!(s.validate().is_ok());
        for bad in [
            [f64::NAN, 0.0, 0.0, 0.0],
            [-0.01, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 2.5],
        ] {
            assert!(scene_cloud_settings(&bad).validate().is_err(), "{bad:?}");
        }
        let mut points = Vec::new();
        for i in 0..20 {
            for j in 0..20 {
                points.push([f64::from(i) * 0.01, f64::from(j) * 0.01, 0.0]);
            }
        }
        let cmd = ShapeCommand {
            op: 1,
            id: 3,
            kind: ShapeKind::SceneCloud as u32,
            pose: PoseMsg::IDENTITY,
            ..ShapeCommand::default()
        };
        let mut builder = ShapeBuilder::default();
        assert_eq!(
            build_obstacle(&cmd, &points, &mut builder, 10).unwrap_err(),
            ShapeReject::SceneCloud(SceneCloudBuildError::Coplanar)
        );
        points.push([0.05, 0.05, 0.1]);
        let o = build_obstacle(&cmd, &points, &mut builder, 10).expect("a plane and a point");
        let ObstacleShape::Convex(parts) = &o.shape else {
            panic!("a scene cloud is convex parts");
        };
        assert_eq!(parts.len(), 2, "the slab and the point above it");
    }

    #[test]
    fn wire_modes_one_to_four_are_the_engine_modes_in_order() {
        for (i, mode) in Mode::ALL.iter().enumerate() {
            let wire = ModeMsg::from_wire(i as u32 + 1).expect("the wire numbers every mode");
            assert_eq!(format!("{wire:?}"), format!("{mode:?}"));
        }
        assert_eq!(ModeMsg::from_wire(Mode::ALL.len() as u32 + 1), None);
    }

    #[test]
    fn robot_info_names_every_term_with_the_robots_weight() {
        let robot = Robot::load("ur5", &crate::robot_search_path()).expect("robots/ur5 loads");
        let info = robot_info(&robot);
        let weights = robot.config.weights.to_weights();
        assert_eq!(info.term_names().len(), Term::COUNT);
        for term in Term::ALL {
            assert_eq!(info.term_names()[term as usize].as_str(), term.name());
            assert_eq!(info.default_weights()[term as usize], weights.get(term));
        }
        // The start pose of the tip is read off a configuration: a unit quaternion, and the
        // UR5's tip is about 0.5-1 m from its base.
        let start = info.chains[0].start_tip_pose;
        let norm: f64 = start.quaternion_xyzw.iter().map(|v| v * v).sum();
        assert!((norm - 1.0).abs() < 1e-9, "{start:?}");
        let reach: f64 = start.position_m.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((0.3..1.2).contains(&reach), "{start:?}");
    }

    #[test]
    fn malformed_goals_are_rejected_with_a_reason() {
        let mut out = [EeGoal::HOLD_START];
        assert!(read_goal(&goal([0.1, 0.2, 0.3], [0.0, 0.0, 0.0, 2.0]), &mut out).is_ok());
        assert!((out[0].rotation.length() - 1.0).abs() < 1e-12);
        assert_eq!(
            read_goal(&goal([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]), &mut out).unwrap_err(),
            GoalReject::Pose
        );
        assert_eq!(
            read_goal(&goal([0.0; 3], [0.0; 4]), &mut out).unwrap_err(),
            GoalReject::Pose
        );
        assert_eq!(
            read_goal(&goal([0.0; 3], [f64::INFINITY, 0.0, 0.0, 1.0]), &mut out).unwrap_err(),
            GoalReject::Pose
        );
        let mut g = goal([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
        g.chain_count = 99;
        assert_eq!(read_goal(&g, &mut out).unwrap_err(), GoalReject::ChainCount);
        let mut g = goal([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
        g.chains[0].frame = 7;
        assert_eq!(read_goal(&g, &mut out).unwrap_err(), GoalReject::Frame);
        let mut g = goal([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
        g.mode = 42;
        assert_eq!(read_goal(&g, &mut out).unwrap_err(), GoalReject::Mode);
        let mut g = goal([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
        g.has_weights = 1;
        g.weights[0] = -1.0;
        assert_eq!(read_goal(&g, &mut out).unwrap_err(), GoalReject::Weights);
        let mut g = goal([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
        g.kind = 9;
        assert_eq!(read_goal(&g, &mut out).unwrap_err(), GoalReject::Kind);
        let mut g = goal([0.0; 3], [0.0, 0.0, 0.0, 1.0]);
        g.escape = 3;
        assert_eq!(read_goal(&g, &mut out).unwrap_err(), GoalReject::Escape);
        for (wire, expected) in [(0, None), (1, Some(true)), (2, Some(false))] {
            g.escape = wire;
            assert_eq!(read_goal(&g, &mut out).map(|r| r.escape), Ok(expected));
        }
    }
}
