//! What the service models, for viewers (service -> clients): the robot's collision capsules
//! in their link frames (once), the capsule links' poses with their clearance (at a viewer's
//! frame rate), and the obstacles as modelled, with their hull vertices (on change).

use iceoryx2::prelude::*;

use crate::capacity::{MAX_CHAINS, MAX_VIEW_CAPSULES, MAX_VIEW_LINKS, MAX_VIEW_PARTS};
use crate::name::NameMsg;
use crate::pose::PoseMsg;

/// One collision capsule of the robot, in the frame of the link that carries it.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.CapsuleView.v1")]
#[repr(C)]
pub struct CapsuleView {
    /// Index of its link in [`RobotModelView::link_names`] and [`ViewFrame::link_poses`].
    pub link: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// One end of the core segment, link frame (m).
    pub a_m: [f64; 3],
    /// The other end, link frame (m).
    pub b_m: [f64; 3],
    /// Radius (m).
    pub radius_m: f64,
}

/// The robot's collision model as the solver sees it (history 1, published at start): the
/// links that carry capsules and the capsules, each in its link's frame.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.RobotModelView.v1")]
#[repr(C)]
pub struct RobotModelView {
    /// Valid entries of `link_names` (the links of [`ViewFrame::link_poses`]).
    pub link_count: u32,
    /// Valid entries of `capsules`.
    pub capsule_count: u32,
    /// Capsules the robot has beyond the capacity (not in `capsules`).
    pub capsules_truncated: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// Names of the links that carry capsules.
    pub link_names: [NameMsg; MAX_VIEW_LINKS],
    /// The capsules.
    pub capsules: [CapsuleView; MAX_VIEW_CAPSULES],
}

impl Default for RobotModelView {
    fn default() -> Self {
        Self {
            link_count: 0,
            capsule_count: 0,
            capsules_truncated: 0,
            reserved: 0,
            link_names: [NameMsg::default(); MAX_VIEW_LINKS],
            capsules: [CapsuleView::default(); MAX_VIEW_CAPSULES],
        }
    }
}

impl RobotModelView {
    /// The valid link names; a count beyond capacity is clamped.
    #[must_use]
    pub fn link_names(&self) -> &[NameMsg] {
        &self.link_names[..(self.link_count as usize).min(MAX_VIEW_LINKS)]
    }

    /// The valid capsules; a count beyond capacity is clamped.
    #[must_use]
    pub fn capsules(&self) -> &[CapsuleView] {
        &self.capsules[..(self.capsule_count as usize).min(MAX_VIEW_CAPSULES)]
    }
}

/// Where the robot is, as the last solution put it (history 1, at most
/// [`VIEW_FRAME_RATE_HZ`](crate::VIEW_FRAME_RATE_HZ) times a second, after a solution).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.ViewFrame.v1")]
#[repr(C)]
pub struct ViewFrame {
    /// The loop cycle of the solution shown.
    pub cycle: u64,
    /// When the frame was made (ns, `CLOCK_MONOTONIC`).
    pub stamp_ns: u64,
    /// Valid entries of `link_poses` and `link_clearance_m` (the model's `link_count`).
    pub link_count: u32,
    /// Valid entries of `tips` and `goals`.
    pub chain_count: u32,
    /// The solution's minimum distance to any obstacle (m; the scene's margin when none is
    /// within it).
    pub min_distance_m: f64,
    /// Pose of each link of [`RobotModelView::link_names`], base frame.
    pub link_poses: [PoseMsg; MAX_VIEW_LINKS],
    /// Each link's smallest distance to an obstacle (m; the scene's margin when none is
    /// within it; negative when penetrating).
    pub link_clearance_m: [f64; MAX_VIEW_LINKS],
    /// Each chain's tip pose, base frame.
    pub tips: [PoseMsg; MAX_CHAINS],
    /// Each chain's held goal pose, base frame.
    pub goals: [PoseMsg; MAX_CHAINS],
}

impl Default for ViewFrame {
    fn default() -> Self {
        Self {
            cycle: 0,
            stamp_ns: 0,
            link_count: 0,
            chain_count: 0,
            min_distance_m: 0.0,
            link_poses: [PoseMsg::default(); MAX_VIEW_LINKS],
            link_clearance_m: [0.0; MAX_VIEW_LINKS],
            tips: [PoseMsg::default(); MAX_CHAINS],
            goals: [PoseMsg::default(); MAX_CHAINS],
        }
    }
}

impl ViewFrame {
    /// The valid link poses; a count beyond capacity is clamped.
    #[must_use]
    pub fn link_poses(&self) -> &[PoseMsg] {
        &self.link_poses[..(self.link_count as usize).min(MAX_VIEW_LINKS)]
    }

    /// The valid link clearances.
    #[must_use]
    pub fn link_clearance_m(&self) -> &[f64] {
        &self.link_clearance_m[..(self.link_count as usize).min(MAX_VIEW_LINKS)]
    }

    /// The valid tip poses.
    #[must_use]
    pub fn tips(&self) -> &[PoseMsg] {
        &self.tips[..(self.chain_count as usize).min(MAX_CHAINS)]
    }

    /// The valid goal poses.
    #[must_use]
    pub fn goals(&self) -> &[PoseMsg] {
        &self.goals[..(self.chain_count as usize).min(MAX_CHAINS)]
    }
}

/// One convex part of an obstacle as the solver models it; its hull vertices (for kind
/// [`ShapeKind::PointCloud`](crate::ShapeKind), or any kind built from points) are
/// `vertex_count` entries of the sample's slice from `first_vertex`, in the obstacle frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("cik.PartView.v1")]
#[repr(C)]
pub struct PartView {
    /// Obstacle id.
    pub id: u32,
    /// Index of the part within its obstacle.
    pub part: u32,
    /// A [`ShapeKind`](crate::ShapeKind) as `u32`: the primitives' `size` as in
    /// [`ShapeCommand`](crate::ShapeCommand); a convex part is `PointCloud`.
    pub kind: u32,
    /// Hull vertices of a convex part (0 for primitives).
    pub vertex_count: u32,
    /// Index of its first vertex in the sample's slice.
    pub first_vertex: u32,
    /// Padding, always zero.
    pub reserved: u32,
    /// Sizes of a primitive, see [`ShapeKind`](crate::ShapeKind) (m).
    pub size: [f64; 4],
    /// The obstacle's padding (m).
    pub padding_m: f64,
    /// The obstacle's pose, base frame.
    pub pose: PoseMsg,
}

/// The obstacles as modelled (history 1, on a change of the scene, at most
/// [`VIEW_FRAME_RATE_HZ`](crate::VIEW_FRAME_RATE_HZ) times a second, and once a second);
/// the payload slice holds the convex parts' vertices as `[x, y, z]`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.SceneView.v1")]
#[repr(C)]
pub struct SceneView {
    /// The scene's version (changes with every added, replaced, removed or moved obstacle).
    pub version: u64,
    /// When it was made (ns, `CLOCK_MONOTONIC`).
    pub stamp_ns: u64,
    /// Obstacles in the scene.
    pub obstacle_count: u32,
    /// Valid entries of `parts`.
    pub part_count: u32,
    /// Parts left out: beyond [`MAX_VIEW_PARTS`], or whose vertices did not fit the slice.
    pub parts_truncated: u32,
    /// Vertices in the slice.
    pub vertex_count: u32,
    /// The parts.
    pub parts: [PartView; MAX_VIEW_PARTS],
}

impl Default for SceneView {
    fn default() -> Self {
        Self {
            version: 0,
            stamp_ns: 0,
            obstacle_count: 0,
            part_count: 0,
            parts_truncated: 0,
            vertex_count: 0,
            parts: [PartView::default(); MAX_VIEW_PARTS],
        }
    }
}

impl SceneView {
    /// The valid parts; a count beyond capacity is clamped.
    #[must_use]
    pub fn parts(&self) -> &[PartView] {
        &self.parts[..(self.part_count as usize).min(MAX_VIEW_PARTS)]
    }
}

const _: () = assert!(size_of::<CapsuleView>() == 64);
const _: () = assert!(size_of::<PartView>() == 24 + 32 + 8 + 56);
const _: () = assert!(align_of::<SceneView>() == 8);
