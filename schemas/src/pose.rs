//! A rigid pose on the wire: position (m) and unit quaternion (x, y, z, w).

use iceoryx2::prelude::*;

/// Position in metres and orientation as a unit quaternion `[x, y, z, w]` (ROS order).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("cik.Pose.v1")]
#[repr(C)]
pub struct PoseMsg {
    /// Position (m).
    pub position_m: [f64; 3],
    /// Orientation, `[x, y, z, w]`.
    pub quaternion_xyzw: [f64; 4],
}

impl PoseMsg {
    /// The identity pose.
    pub const IDENTITY: Self = Self {
        position_m: [0.0; 3],
        quaternion_xyzw: [0.0, 0.0, 0.0, 1.0],
    };
}

impl Default for PoseMsg {
    fn default() -> Self {
        Self::IDENTITY
    }
}

const _: () = assert!(size_of::<PoseMsg>() == 56);
const _: () = assert!(align_of::<PoseMsg>() == 8);
