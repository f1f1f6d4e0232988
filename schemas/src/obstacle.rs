//! Obstacle messages (client -> service): poses of many obstacles per sample, and shape
//! commands (add, replace, remove) whose point clouds travel as a dynamic slice.

use iceoryx2::prelude::*;

use crate::capacity::MAX_OBSTACLE_POSES;
use crate::pose::PoseMsg;

/// Pose of one obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.ObstaclePose.v1")]
#[repr(C)]
pub struct ObstaclePose {
    /// Obstacle id (chosen by the client when adding it).
    pub id: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// New pose in the robot's base frame.
    pub pose: PoseMsg,
}

/// New poses of up to [`MAX_OBSTACLE_POSES`] obstacles, applied at the next cycle.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.ObstacleTransforms.v1")]
#[repr(C)]
pub struct ObstacleTransforms {
    /// Sequence number chosen by the client.
    pub seq: u64,
    /// When the poses were sampled (ns, `CLOCK_MONOTONIC`).
    pub stamp_ns: u64,
    /// Number of valid entries in `poses`.
    pub count: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// The poses; only the first `count` are read.
    pub poses: [ObstaclePose; MAX_OBSTACLE_POSES],
}

impl Default for ObstacleTransforms {
    fn default() -> Self {
        Self {
            seq: 0,
            stamp_ns: 0,
            count: 0,
            reserved: 0,
            poses: [ObstaclePose::default(); MAX_OBSTACLE_POSES],
        }
    }
}

impl ObstacleTransforms {
    /// The valid poses; a `count` beyond capacity is clamped, never trusted.
    #[must_use]
    pub fn poses(&self) -> &[ObstaclePose] {
        &self.poses[..(self.count as usize).min(MAX_OBSTACLE_POSES)]
    }
}

/// What a shape command does (`ShapeCommand::op`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ShapeOp {
    /// Add a new obstacle; its id must be free.
    Add = 1,
    /// Replace the shape and pose of an obstacle (adds it if new).
    Replace = 2,
    /// Remove an obstacle.
    Remove = 3,
}

impl ShapeOp {
    /// Reads the wire value.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        match v {
            1 => Some(Self::Add),
            2 => Some(Self::Replace),
            3 => Some(Self::Remove),
            _ => None,
        }
    }
}

/// The shape of an obstacle (`ShapeCommand::kind`), with the meaning of `ShapeCommand::size`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ShapeKind {
    /// `size[0]` = radius (m).
    Sphere = 1,
    /// `size[0..3]` = half extents (m).
    Box = 2,
    /// Along local z: `size[0]` = half length of the core segment, `size[1]` = radius (m).
    Capsule = 3,
    /// The points of the sample's slice (obstacle frame, m), turned into a convex hull.
    PointCloud = 4,
    /// Along local z, centred on the origin: `size[0]` = half height, `size[1]` = radius (m).
    Cylinder = 5,
    /// A triangle mesh in the slice: its first `vertex_count` points are the vertices
    /// (obstacle frame, m), each later point one triangle's three vertex indices (whole
    /// numbers, exact in `f64`). One conservative hull, or convex parts with
    /// [`ShapeFlags::DECOMPOSE`].
    Mesh = 6,
    /// A depth camera's whole cloud (the slice, obstacle frame, m), segmented into convex
    /// parts (a slab for the support plane, a hull per cluster) that hold every point.
    /// Settings, each 0 for its default: `size[0]` voxel edge (m, default 0.01), `size[1]`
    /// cluster tolerance (m, default the voxel edge), `size[2]` support-plane tolerance (m,
    /// default 0.01), `size[3]` most parts (a whole number 1 to 256, default 32).
    SceneCloud = 7,
}

impl ShapeKind {
    /// Reads the wire value.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        match v {
            1 => Some(Self::Sphere),
            2 => Some(Self::Box),
            3 => Some(Self::Capsule),
            4 => Some(Self::PointCloud),
            5 => Some(Self::Cylinder),
            6 => Some(Self::Mesh),
            7 => Some(Self::SceneCloud),
            _ => None,
        }
    }
}

/// Bits of [`ShapeCommand::flags`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShapeFlags;

impl ShapeFlags {
    /// A mesh becomes convex parts by decomposition instead of one hull.
    pub const DECOMPOSE: u32 = 1;
    /// Every bit with a meaning; a command with another bit set is refused.
    pub const ALL: u32 = Self::DECOMPOSE;
}

/// Why the service refused a shape command (`LoopStats::last_refused_shape_reason`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ShapeRefusal {
    /// Nothing refused yet.
    None = 0,
    /// Unknown op, kind or flag.
    Kind = 1,
    /// A size is not finite, not positive or too large.
    Size = 2,
    /// The pose is not finite, beyond 1e6 m, or its quaternion is zero.
    Pose = 3,
    /// The padding is not finite, negative or too large.
    Padding = 4,
    /// A point cloud without a hull (too few points, NaN, coincident, collinear, coplanar).
    Cloud = 5,
    /// A mesh without a vertex or a triangle, or `vertex_count` beyond the slice.
    MeshEmpty = 6,
    /// A triangle index out of range or not a whole number.
    MeshIndex = 7,
    /// A triangle of zero area.
    MeshDegenerate = 8,
    /// A mesh vertex that is not finite or beyond 1e6 m.
    MeshVertex = 9,
    /// The mesh has no hull or no convex parts (e.g. it is flat).
    MeshHull = 10,
    /// The touch mask names a link the robot does not have.
    TouchLinks = 11,
    /// The scene refused it: duplicate id (add), unknown id (remove), or full.
    Scene = 12,
    /// The scene cloud was refused (bad settings or points, one point, line or plane only).
    SceneCloud = 13,
}

impl ShapeRefusal {
    /// Reads the wire value.
    #[must_use]
    pub const fn from_wire(v: u32) -> Option<Self> {
        Some(match v {
            0 => Self::None,
            1 => Self::Kind,
            2 => Self::Size,
            3 => Self::Pose,
            4 => Self::Padding,
            5 => Self::Cloud,
            6 => Self::MeshEmpty,
            7 => Self::MeshIndex,
            8 => Self::MeshDegenerate,
            9 => Self::MeshVertex,
            10 => Self::MeshHull,
            11 => Self::TouchLinks,
            12 => Self::Scene,
            13 => Self::SceneCloud,
            _ => return None,
        })
    }
}

/// Header of a shape command; the payload slice holds a cloud's points, or a mesh's vertices
/// then its triangles, as `[x, y, z]` (empty for primitives and removals).
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.ShapeCommand.v3")]
#[repr(C)]
pub struct ShapeCommand {
    /// Sequence number chosen by the client; echoed in the status's shape counters.
    pub seq: u64,
    /// A [`ShapeOp`] as `u32`.
    pub op: u32,
    /// Obstacle id.
    pub id: u32,
    /// A [`ShapeKind`] as `u32` (ignored for removals).
    pub kind: u32,
    /// [`ShapeFlags`] bits.
    pub flags: u32,
    /// Mesh: how many of the slice's first points are vertices (the rest are triangles).
    pub vertex_count: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// Sizes, see [`ShapeKind`] (m).
    pub size: [f64; 4],
    /// Clearance kept from the obstacle beyond its surface (m, `>= 0`): the robot treats it
    /// as grown by this much, as MoveIt's padding does.
    pub padding_m: f64,
    /// Links allowed to touch the obstacle (the object to grasp): bit `i` for the `i`-th of
    /// the status's `robot.link_names`. They keep no clearance from it; the others keep the
    /// full clearance.
    pub touch_links: u64,
    /// Pose in the robot's base frame.
    pub pose: PoseMsg,
}

/// A point of a cloud (m).
pub type PointMsg = [f64; 3];

const _: () = assert!(size_of::<ObstaclePose>() == 64);
const _: () = assert!(size_of::<ObstacleTransforms>() == 24 + 64 * MAX_OBSTACLE_POSES);
const _: () = assert!(size_of::<ShapeCommand>() == 32 + 32 + 8 + 8 + 56);
const _: () = assert!(align_of::<ShapeCommand>() == 8);
