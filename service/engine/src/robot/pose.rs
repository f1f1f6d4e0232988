//! Rigid transforms in f64: rotation matrix plus translation, the currency of kinematics.

use glam::{DMat3, DQuat, DVec3};

/// A rigid transform `x -> rotation * x + translation` (metres, radians).
///
/// Stored as a rotation matrix rather than a quaternion because forward kinematics composes
/// many transforms and maps many points, both cheaper with a matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Orthonormal rotation matrix.
    pub rotation: DMat3,
    /// Translation in metres.
    pub translation: DVec3,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Self = Self {
        rotation: DMat3::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// A pose from a rotation and a translation.
    #[must_use]
    pub fn new(rotation: DMat3, translation: DVec3) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pose from a unit quaternion and a translation.
    #[must_use]
    pub fn from_quat(rotation: DQuat, translation: DVec3) -> Self {
        Self::new(DMat3::from_quat(rotation), translation)
    }

    /// The URDF `<origin xyz rpy>` transform: `R = Rz(yaw) * Ry(pitch) * Rx(roll)`.
    #[must_use]
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rotation = DMat3::from_rotation_z(rpy[2])
            * DMat3::from_rotation_y(rpy[1])
            * DMat3::from_rotation_x(rpy[0]);
        Self::new(rotation, DVec3::from_array(xyz))
    }

    /// `self * other`: first `other`, then `self`.
    #[inline]
    #[must_use]
    pub fn mul(&self, other: &Self) -> Self {
        Self {
            rotation: self.rotation * other.rotation,
            translation: self.translation + self.rotation * other.translation,
        }
    }

    /// The inverse transform.
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// Maps a point given in this pose's frame into the parent frame.
    #[inline]
    #[must_use]
    pub fn transform_point(&self, p: DVec3) -> DVec3 {
        self.rotation * p + self.translation
    }

    /// Rotates a vector (no translation).
    #[inline]
    #[must_use]
    pub fn transform_vector(&self, v: DVec3) -> DVec3 {
        self.rotation * v
    }

    /// The rotation as a unit quaternion (x, y, z, w), sign chosen with `w >= 0`.
    #[must_use]
    pub fn quaternion(&self) -> DQuat {
        let q = DQuat::from_mat3(&self.rotation).normalize();
        if q.w < 0.0 { -q } else { q }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_fixed_axis_convention() {
        let p = Pose::from_xyz_rpy([0.0; 3], [0.3, -0.2, 1.1]);
        let q = DQuat::from_rotation_z(1.1)
            * DQuat::from_rotation_y(-0.2)
            * DQuat::from_rotation_x(0.3);
        assert!((p.rotation - DMat3::from_quat(q)).abs_diff_eq(DMat3::ZERO, 1e-14));
    }

    #[test]
    fn inverse_composes_to_identity() {
        let p = Pose::from_xyz_rpy([0.1, -0.4, 2.0], [0.5, 0.25, -1.0]);
        let id = p.mul(&p.inverse());
        assert!(id.rotation.abs_diff_eq(DMat3::IDENTITY, 1e-14));
        assert!(id.translation.abs_diff_eq(DVec3::ZERO, 1e-14));
    }
}
