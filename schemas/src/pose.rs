//! A rigid pose on the wire: position (m) and unit quaternion (x, y, z, w), and the one check
//! that every reader and writer of a wire pose applies.

use iceoryx2::prelude::*;

use crate::capacity::MAX_COORDINATE_M;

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

/// Why a pose cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PoseError {
    /// A position or quaternion component is NaN or infinite.
    #[error("a position or quaternion value is not finite")]
    NotFinite,
    /// A position component is beyond [`MAX_COORDINATE_M`].
    #[error("a position coordinate is beyond {MAX_COORDINATE_M} m")]
    TooFar,
    /// The quaternion is too short to read an orientation from.
    #[error("the quaternion has length {norm}, which has no orientation")]
    ZeroQuaternion {
        /// Its length.
        norm: f64,
    },
}

/// Quaternions shorter than this have no orientation.
const MIN_QUATERNION_NORM: f64 = 1e-6;

impl PoseMsg {
    /// The identity pose.
    pub const IDENTITY: Self = Self {
        position_m: [0.0; 3],
        quaternion_xyzw: [0.0, 0.0, 0.0, 1.0],
    };

    /// The pose with its quaternion normalised, once checked: every value finite, every
    /// coordinate within [`MAX_COORDINATE_M`], a quaternion of non-zero length.
    ///
    /// # Errors
    /// [`PoseError`] naming the first check that fails.
    pub fn normalized(&self) -> Result<Self, PoseError> {
        if self
            .position_m
            .iter()
            .chain(&self.quaternion_xyzw)
            .any(|v| !v.is_finite())
        {
            return Err(PoseError::NotFinite);
        }
        if self.position_m.iter().any(|v| v.abs() > MAX_COORDINATE_M) {
            return Err(PoseError::TooFar);
        }
        // Scaled by the largest component first, so that a huge quaternion (components past
        // 1e154, whose squares overflow) still normalises instead of dividing into zeros.
        let largest = self
            .quaternion_xyzw
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let scaled = self
            .quaternion_xyzw
            .map(|v| if largest > 0.0 { v / largest } else { 0.0 });
        let scaled_norm = scaled.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm = largest * scaled_norm;
        if norm < MIN_QUATERNION_NORM {
            return Err(PoseError::ZeroQuaternion { norm });
        }
        Ok(Self {
            position_m: self.position_m,
            quaternion_xyzw: scaled.map(|v| v / scaled_norm),
        })
    }
}

impl Default for PoseMsg {
    fn default() -> Self {
        Self::IDENTITY
    }
}

const _: () = assert!(size_of::<PoseMsg>() == 56);
const _: () = assert!(align_of::<PoseMsg>() == 8);

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(position_m: [f64; 3], quaternion_xyzw: [f64; 4]) -> PoseMsg {
        PoseMsg {
            position_m,
            quaternion_xyzw,
        }
    }

    #[test]
    fn normalized_scales_the_quaternion_to_unit_length() {
        let p = pose([1.0, 2.0, 3.0], [0.0, 0.0, 0.0, 2.0])
            .normalized()
            .unwrap();
        assert_eq!(p.quaternion_xyzw, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(p.position_m, [1.0, 2.0, 3.0]);
    }

    #[test]
    fn a_huge_quaternion_normalises_to_unit_length() {
        for big in [1.340_780_792_994_259_7e154, 1e300, f64::MAX] {
            let p = pose([0.0; 3], [big, 0.0, 0.0, big]).normalized().unwrap();
            let norm = p.quaternion_xyzw.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-12, "{big}: {:?}", p.quaternion_xyzw);
        }
    }

    #[test]
    fn normalized_names_what_is_wrong() {
        assert_eq!(
            pose([f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]).normalized(),
            Err(PoseError::NotFinite)
        );
        assert_eq!(
            pose([0.0; 3], [0.0, f64::INFINITY, 0.0, 1.0]).normalized(),
            Err(PoseError::NotFinite)
        );
        assert_eq!(
            pose([0.0, -2.0e6, 0.0], [0.0, 0.0, 0.0, 1.0]).normalized(),
            Err(PoseError::TooFar)
        );
        assert!(matches!(
            pose([0.0; 3], [0.0, 0.0, 1e-9, 0.0]).normalized(),
            Err(PoseError::ZeroQuaternion { .. })
        ));
        assert!(
            pose([MAX_COORDINATE_M; 3], [0.0, 0.0, 1e-3, 0.0])
                .normalized()
                .is_ok()
        );
    }
}
