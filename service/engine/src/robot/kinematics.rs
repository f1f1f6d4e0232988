//! Forward kinematics of every link frame and the geometric Jacobian, into preallocated storage.

use glam::{DMat3, DVec3};

use super::model::{LinkId, Motion, RobotModel};
use super::pose::Pose;

/// The configuration vector has the wrong length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("configuration has {found} values, the robot has {expected} degrees of freedom")]
pub struct DofMismatchError {
    /// The robot's degrees of freedom.
    pub expected: usize,
    /// Length given.
    pub found: usize,
}

/// `r * Rot(axis, angle)`, with the cheap column rotation for a principal axis.
#[inline]
fn rotate_about(r: &DMat3, axis: DVec3, angle: f64) -> DMat3 {
    let (sin, cos) = angle.sin_cos();
    let turn = |a: DVec3, b: DVec3| (a * cos + b * sin, b * cos - a * sin);
    if axis == DVec3::Z {
        let (x, y) = turn(r.x_axis, r.y_axis);
        DMat3::from_cols(x, y, r.z_axis)
    } else if axis == DVec3::Y {
        let (z, x) = turn(r.z_axis, r.x_axis);
        DMat3::from_cols(x, r.y_axis, z)
    } else if axis == DVec3::X {
        let (y, z) = turn(r.y_axis, r.z_axis);
        DMat3::from_cols(r.x_axis, y, z)
    } else {
        *r * DMat3::from_axis_angle(axis, angle)
    }
}

/// Link frames and joint axes of one configuration, in the base frame.
///
/// Created once per model with [`Kinematics::new`] and refilled by [`Kinematics::update`]
/// without allocating.
#[derive(Debug, Clone)]
pub struct Kinematics {
    link_poses: Vec<Pose>,
    /// World axis of each degree of freedom.
    joint_axes: Vec<DVec3>,
    /// World position of each degree of freedom's joint frame.
    joint_origins: Vec<DVec3>,
}

impl Kinematics {
    /// Storage for `model`, filled with the zero configuration.
    #[must_use]
    pub fn new(model: &RobotModel) -> Self {
        let mut k = Self {
            link_poses: vec![Pose::IDENTITY; model.links().len()],
            joint_axes: vec![DVec3::Z; model.dof()],
            joint_origins: vec![DVec3::ZERO; model.dof()],
        };
        let zero = vec![0.0; model.dof()];
        k.update_unchecked(model, &zero);
        k
    }

    /// Computes every link frame at configuration `q`.
    ///
    /// # Errors
    /// [`DofMismatchError`] if `q.len()` is not the model's degrees of freedom.
    #[inline]
    pub fn update(&mut self, model: &RobotModel, q: &[f64]) -> Result<(), DofMismatchError> {
        if q.len() != model.dof() || self.link_poses.len() != model.links().len() {
            return Err(DofMismatchError {
                expected: model.dof(),
                found: q.len(),
            });
        }
        self.update_unchecked(model, q);
        Ok(())
    }

    fn update_unchecked(&mut self, model: &RobotModel, q: &[f64]) {
        for (i, link) in model.links().iter().enumerate() {
            let parent = match link.parent {
                Some(p) => self.link_poses[p],
                None => Pose::IDENTITY,
            };
            let frame = if link.origin_is_translation {
                Pose {
                    rotation: parent.rotation,
                    translation: parent.transform_point(link.origin.translation),
                }
            } else {
                parent.mul(&link.origin)
            };
            self.link_poses[i] = match link.motion {
                Motion::Fixed => frame,
                Motion::Revolute { axis, dof } => {
                    self.joint_axes[dof] = frame.rotation * axis;
                    self.joint_origins[dof] = frame.translation;
                    Pose {
                        rotation: rotate_about(&frame.rotation, axis, q[dof]),
                        translation: frame.translation,
                    }
                }
                Motion::Prismatic { axis, dof } => {
                    let world_axis = frame.rotation * axis;
                    self.joint_axes[dof] = world_axis;
                    self.joint_origins[dof] = frame.translation;
                    Pose {
                        rotation: frame.rotation,
                        translation: frame.translation + world_axis * q[dof],
                    }
                }
            };
        }
    }

    /// Pose of a link frame in the base frame.
    #[inline]
    #[must_use]
    pub fn link_pose(&self, link: LinkId) -> &Pose {
        &self.link_poses[link]
    }

    /// Poses of all link frames, indexed by [`LinkId`].
    #[must_use]
    pub fn link_poses(&self) -> &[Pose] {
        &self.link_poses
    }

    /// World axis of a degree of freedom.
    #[inline]
    #[must_use]
    pub fn joint_axis(&self, dof: usize) -> DVec3 {
        self.joint_axes[dof]
    }

    /// World position of a degree of freedom's joint frame.
    #[inline]
    #[must_use]
    pub fn joint_origin(&self, dof: usize) -> DVec3 {
        self.joint_origins[dof]
    }

    /// Geometric Jacobian at `point` (base frame, m) rigidly attached to `link`.
    ///
    /// `out[dof]` receives column `dof` as `[vx, vy, vz, wx, wy, wz]`: linear velocity of the
    /// point and angular velocity of the link per unit joint velocity. Columns of joints that
    /// do not move the link are zero.
    ///
    /// # Panics
    /// If `out.len()` is not the model's degrees of freedom.
    #[inline]
    pub fn jacobian(&self, model: &RobotModel, link: LinkId, point: DVec3, out: &mut [[f64; 6]]) {
        assert_eq!(out.len(), model.dof(), "Jacobian needs one column per dof");
        out.fill([0.0; 6]);
        for &dof in model.dof_path(link) {
            out[dof] = self.jacobian_column(model, dof, point);
        }
    }

    /// Column `dof` of the geometric Jacobian at `point`, whether or not the joint moves it.
    #[inline]
    #[must_use]
    pub fn jacobian_column(&self, model: &RobotModel, dof: usize, point: DVec3) -> [f64; 6] {
        let z = self.joint_axes[dof];
        match model.joints()[dof].kind {
            super::model::JointKind::Prismatic => [z.x, z.y, z.z, 0.0, 0.0, 0.0],
            _ => {
                let v = z.cross(point - self.joint_origins[dof]);
                [v.x, v.y, v.z, z.x, z.y, z.z]
            }
        }
    }
}
