//! Obstacles: adding spheres, boxes, capsules, cylinders, point clouds, triangle meshes and
//! scene clouds, their padding and the links allowed to touch them, moving and removing them,
//! each value checked before it is sent; the cache keeps what a restarted service must get again.

use cik_schemas::{
    MAX_CLOUD_POINTS, MAX_OBSTACLE_POSES, ObstaclePose, ObstacleTransforms, PoseMsg, ShapeCommand,
    ShapeFlags, ShapeKind, ShapeOp, wake,
};

use crate::client::Client;
use crate::error::ObstacleError;
use crate::ports::publish_and_wake;
use cik_rt::monotonic_ns;

impl Client {
    /// Sends the next shape command (numbered here) to the service; returns its number.
    fn send_command(
        &mut self,
        mut cmd: ShapeCommand,
        points: &[[f64; 3]],
    ) -> Result<u64, ObstacleError> {
        cmd.seq = self.shape_seq;
        if !self.ensure_connected() {
            return Err(ObstacleError::Disconnected);
        }
        self.connection.send_shape(cmd, points)?;
        self.shape_seq += 1;
        Ok(cmd.seq)
    }

    fn add_shape(
        &mut self,
        id: u32,
        kind: ShapeKind,
        size: [f64; 4],
        pose: PoseMsg,
        points: &[[f64; 3]],
    ) -> Result<u64, ObstacleError> {
        self.add_shape_with(id, kind, size, pose, points, (0, 0))
    }

    /// As `add_shape`, with the command's flags and vertex count.
    fn add_shape_with(
        &mut self,
        id: u32,
        kind: ShapeKind,
        size: [f64; 4],
        pose: PoseMsg,
        points: &[[f64; 3]],
        (flags, vertex_count): (u32, u32),
    ) -> Result<u64, ObstacleError> {
        let pose = checked_pose(id, &pose)?;
        if points.len() > MAX_CLOUD_POINTS {
            return Err(ObstacleError::Capacity {
                found: points.len(),
                capacity: MAX_CLOUD_POINTS,
            });
        }
        let clearance = self.shapes.clearance(id);
        let cmd = ShapeCommand {
            seq: 0,
            op: ShapeOp::Replace as u32,
            id,
            kind: kind as u32,
            flags,
            vertex_count,
            reserved: 0,
            size,
            padding_m: clearance.padding_m,
            touch_links: clearance.touch_links,
            pose,
        };
        let seq = self.send_command(cmd, points)?;
        self.shapes.added(ShapeCommand { seq, ..cmd }, points);
        Ok(seq)
    }

    /// Adds (or replaces) a sphere of `radius_m` at `pose`. Returns the command's number.
    ///
    /// # Errors
    /// [`ObstacleError`] for a bad size or pose, or a vanished service.
    pub fn add_sphere(
        &mut self,
        id: u32,
        radius_m: f64,
        pose: PoseMsg,
    ) -> Result<u64, ObstacleError> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(ObstacleError::Invalid {
                id,
                reason: "radius must be a positive number",
            });
        }
        self.add_shape(id, ShapeKind::Sphere, [radius_m, 0.0, 0.0, 0.0], pose, &[])
    }

    /// Adds (or replaces) a box with `half_extents_m` at `pose`.
    ///
    /// # Errors
    /// As [`Client::add_sphere`].
    pub fn add_box(
        &mut self,
        id: u32,
        half_extents_m: [f64; 3],
        pose: PoseMsg,
    ) -> Result<u64, ObstacleError> {
        if !half_extents_m.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(ObstacleError::Invalid {
                id,
                reason: "half extents must be positive numbers",
            });
        }
        let [x, y, z] = half_extents_m;
        self.add_shape(id, ShapeKind::Box, [x, y, z, 0.0], pose, &[])
    }

    /// Adds (or replaces) a capsule along local z: core half length and radius (m).
    ///
    /// # Errors
    /// As [`Client::add_sphere`].
    pub fn add_capsule(
        &mut self,
        id: u32,
        half_length_m: f64,
        radius_m: f64,
        pose: PoseMsg,
    ) -> Result<u64, ObstacleError> {
        if !(half_length_m.is_finite()
            && half_length_m >= 0.0
            && radius_m.is_finite()
            && radius_m > 0.0)
        {
            return Err(ObstacleError::Invalid {
                id,
                reason: "half length must be >= 0 and radius > 0",
            });
        }
        self.add_shape(
            id,
            ShapeKind::Capsule,
            [half_length_m, radius_m, 0.0, 0.0],
            pose,
            &[],
        )
    }

    /// Adds (or replaces) a cylinder along local z, centred on `pose`: its half height (half
    /// its length along the axis) and radius (m), as `ShapeKind::Cylinder` carries them.
    ///
    /// # Errors
    /// As [`Client::add_sphere`].
    pub fn add_cylinder(
        &mut self,
        id: u32,
        half_height_m: f64,
        radius_m: f64,
        pose: PoseMsg,
    ) -> Result<u64, ObstacleError> {
        if !(half_height_m.is_finite()
            && half_height_m > 0.0
            && radius_m.is_finite()
            && radius_m > 0.0)
        {
            return Err(ObstacleError::Invalid {
                id,
                reason: "half height and radius must be positive numbers",
            });
        }
        self.add_shape(
            id,
            ShapeKind::Cylinder,
            [half_height_m, radius_m, 0.0, 0.0],
            pose,
            &[],
        )
    }

    /// Adds (or replaces) a point cloud (obstacle frame, m), which the service turns into a
    /// convex hull. Degenerate clouds are refused by the service (see `LoopStats`).
    ///
    /// # Errors
    /// [`ObstacleError`] for non-finite points, too many points, or a vanished service.
    pub fn add_point_cloud(
        &mut self,
        id: u32,
        points: &[[f64; 3]],
        pose: PoseMsg,
    ) -> Result<u64, ObstacleError> {
        if points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(ObstacleError::Invalid {
                id,
                reason: "a point is not finite",
            });
        }
        if points.len() < 4 {
            return Err(ObstacleError::Invalid {
                id,
                reason: "a point cloud needs at least 4 points",
            });
        }
        self.add_shape(id, ShapeKind::PointCloud, [0.0; 4], pose, points)
    }

    /// Adds (or replaces) a triangle mesh (obstacle frame, m; triangles as indices into
    /// `vertices`). The service builds one conservative convex hull of it, or, with
    /// `decompose`, convex parts by decomposition (for a non-convex object the arm must reach
    /// into; far slower to build, on the service's shape worker). Malformed meshes are
    /// refused here; the service checks them again and counts what it refuses.
    ///
    /// # Errors
    /// [`ObstacleError::Invalid`] for an empty mesh, a vertex that is not finite, an index out
    /// of range or a triangle of zero area; [`ObstacleError::Capacity`] beyond
    /// `MAX_CLOUD_POINTS` vertices plus triangles; as [`Client::add_sphere`] otherwise.
    pub fn add_mesh(
        &mut self,
        id: u32,
        vertices: &[[f64; 3]],
        triangles: &[[u32; 3]],
        pose: PoseMsg,
        decompose: bool,
    ) -> Result<u64, ObstacleError> {
        let invalid = |reason| ObstacleError::Invalid { id, reason };
        if vertices.is_empty() || triangles.is_empty() {
            return Err(invalid("a mesh needs at least one vertex and one triangle"));
        }
        if vertices.iter().flatten().any(|v| !v.is_finite()) {
            return Err(invalid("a vertex is not finite"));
        }
        let n = vertices.len();
        if triangles.iter().flatten().any(|&i| i as usize >= n) {
            return Err(invalid("a triangle index is out of range"));
        }
        let total = n + triangles.len();
        if total > MAX_CLOUD_POINTS {
            return Err(ObstacleError::Capacity {
                found: total,
                capacity: MAX_CLOUD_POINTS,
            });
        }
        let area_zero = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let e = |p: [f64; 3], q: [f64; 3]| [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let (u, v) = (e(a, b), e(a, c));
            let cross = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            cross.iter().all(|x| *x == 0.0)
        };
        if triangles.iter().any(area_zero) {
            return Err(invalid("a triangle has zero area"));
        }
        let mut points = Vec::with_capacity(total);
        points.extend_from_slice(vertices);
        points.extend(triangles.iter().map(|t| t.map(f64::from)));
        let flags = if decompose { ShapeFlags::DECOMPOSE } else { 0 };
        self.add_shape_with(
            id,
            ShapeKind::Mesh,
            [0.0; 4],
            pose,
            &points,
            (flags, n as u32),
        )
    }

    /// Adds (or replaces) a scene cloud: a depth camera's whole cloud (obstacle frame, m; `pose`
    /// the camera's pose in the base frame), which the service segments into convex parts (a
    /// slab for the table top, a hull per cluster of the rest) holding every point, off its
    /// solver thread; a new cloud with the same id replaces the old one whole (send one per
    /// camera frame). Clouds the service refuses (one plane only, bad settings) are counted in
    /// `LoopStats::shapes_refused`.
    ///
    /// # Errors
    /// [`ObstacleError`] for no point, a point that is not finite, too many points, a bad
    /// setting, a bad pose, or a vanished service.
    pub fn add_scene_cloud(
        &mut self,
        id: u32,
        points: &[[f64; 3]],
        pose: PoseMsg,
        settings: &SceneCloudOptions,
    ) -> Result<u64, ObstacleError> {
        if points.is_empty() {
            return Err(ObstacleError::Invalid {
                id,
                reason: "a scene cloud needs at least one point",
            });
        }
        if points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(ObstacleError::Invalid {
                id,
                reason: "a point is not finite",
            });
        }
        let size = settings.to_size().ok_or(ObstacleError::Invalid {
            id,
            reason: "scene cloud settings must be finite and >= 0, max_parts at most 256",
        })?;
        self.add_shape(id, ShapeKind::SceneCloud, size, pose, points)
    }

    /// Sets the clearance (m, finite, `>= 0`) kept from obstacle `id` beyond its surface, as
    /// MoveIt's padding does: the service treats the obstacle as grown by it, and reports
    /// distances to that grown surface (`Solution::min_distance_m`, near collision). It holds
    /// for the obstacle's current shape (sent again, with the padding, if it was added) and
    /// for every later add of `id`, until it is removed. Set it before adding an obstacle to
    /// have it padded from its first cycle. Returns the number of the command sent again, if
    /// any.
    ///
    /// # Errors
    /// [`ObstacleError::Invalid`] for a bad padding; as [`Client::add_sphere`] otherwise.
    pub fn set_padding(&mut self, id: u32, padding_m: f64) -> Result<Option<u64>, ObstacleError> {
        if !(padding_m.is_finite() && padding_m >= 0.0) {
            return Err(ObstacleError::Invalid {
                id,
                reason: "padding must be a number >= 0",
            });
        }
        let resend = self.shapes.set_clearance(id, |c| c.padding_m = padding_m);
        self.resend(resend)
    }

    /// Allows these links of the robot (names as in [`RobotDescription::link_names`](crate::RobotDescription::link_names),
    /// e.g. the gripper's) to touch obstacle `id`, the object to grasp: they keep no
    /// clearance from it at all (the service leaves their pairs out of the environment term,
    /// the minimum distance and the near-collision flag), while every other link keeps the
    /// full clearance. Replaces the set given before; an empty list allows no link. Held like
    /// the padding: for the obstacle's current shape (sent again) and every later add of
    /// `id`, until it is removed. Returns the number of the command sent again, if any.
    ///
    /// # Errors
    /// [`ObstacleError::UnknownLink`] for a name the robot does not have; as
    /// [`Client::add_sphere`] otherwise.
    pub fn allow_touch(&mut self, id: u32, links: &[&str]) -> Result<Option<u64>, ObstacleError> {
        let touch_links = self
            .robot_info()
            .link_mask(links.iter().copied())
            .map_err(|error| ObstacleError::UnknownLink { id, error })?;
        let resend = self
            .shapes
            .set_clearance(id, |c| c.touch_links = touch_links);
        self.resend(resend)
    }

    /// Sends an obstacle's last command again (with a changed clearance), if it was added.
    fn resend(
        &mut self,
        last: Option<(ShapeCommand, Vec<[f64; 3]>)>,
    ) -> Result<Option<u64>, ObstacleError> {
        let Some((cmd, points)) = last else {
            return Ok(None);
        };
        let seq = self.send_command(cmd, &points)?;
        self.shapes.added(ShapeCommand { seq, ..cmd }, &points);
        Ok(Some(seq))
    }

    /// Removes an obstacle this client added.
    ///
    /// # Errors
    /// [`ObstacleError::UnknownId`] or [`ObstacleError::Disconnected`].
    pub fn remove_obstacle(&mut self, id: u32) -> Result<u64, ObstacleError> {
        if !self.shapes.knows(id) {
            return Err(ObstacleError::UnknownId(id));
        }
        let cmd = ShapeCommand {
            op: ShapeOp::Remove as u32,
            id,
            ..ShapeCommand::default()
        };
        let seq = self.send_command(cmd, &[])?;
        self.shapes.removed(id);
        Ok(seq)
    }

    /// Moves one obstacle.
    ///
    /// # Errors
    /// As [`Client::move_obstacles`].
    pub fn move_obstacle(&mut self, id: u32, pose: PoseMsg) -> Result<(), ObstacleError> {
        self.move_obstacles(&[(id, pose)])
    }

    /// Moves many obstacles in one sample (at most [`MAX_OBSTACLE_POSES`]).
    ///
    /// # Errors
    /// [`ObstacleError`] for too many poses, a pose that is not finite, an unknown id, or a
    /// vanished service.
    pub fn move_obstacles(&mut self, poses: &[(u32, PoseMsg)]) -> Result<(), ObstacleError> {
        if poses.len() > MAX_OBSTACLE_POSES {
            return Err(ObstacleError::Capacity {
                found: poses.len(),
                capacity: MAX_OBSTACLE_POSES,
            });
        }
        let mut msg = ObstacleTransforms {
            seq: self.transforms_seq,
            stamp_ns: monotonic_ns(),
            count: poses.len() as u32,
            ..ObstacleTransforms::default()
        };
        for (slot, (id, pose)) in msg.poses.iter_mut().zip(poses) {
            let pose = checked_pose(*id, pose)?;
            if !self.shapes.knows(*id) {
                return Err(ObstacleError::UnknownId(*id));
            }
            *slot = ObstaclePose {
                id: *id,
                reserved: 0,
                pose,
            };
        }
        if !self.ensure_connected() {
            return Err(ObstacleError::Disconnected);
        }
        let ports = &self.connection.ports;
        if !publish_and_wake(&ports.transforms, &ports.wake, msg, wake::TRANSFORMS) {
            return Err(ObstacleError::Disconnected);
        }
        self.transforms_seq += 1;
        // Remember the poses for re-adding after a reconnect.
        self.shapes.moved(msg.poses());
        Ok(())
    }
}

/// How the service segments a scene cloud ([`Client::add_scene_cloud`]); 0 (the default of
/// each) takes the service's default. The service checks the ranges and refuses (and counts)
/// a cloud whose settings are out of them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SceneCloudOptions {
    /// Voxel edge (m, 1e-4 to 1; default 0.01): the grid the cloud is binned into, and the
    /// least thickness of every part.
    pub voxel_m: f64,
    /// Points closer than this stay in one cluster (m, at most 4 voxels; default the voxel).
    pub cluster_tolerance_m: f64,
    /// Points within this of the support plane (the table top) belong to its slab (m, at most
    /// 0.1; default 0.01).
    pub plane_tolerance_m: f64,
    /// Most parts (1 to 256; default 32): beyond it the nearest clusters are merged.
    pub max_parts: u32,
}

impl SceneCloudOptions {
    /// The settings as `ShapeCommand::size` carries them, if finite, `>= 0` and `max_parts`
    /// at most 256.
    #[must_use]
    pub fn to_size(&self) -> Option<[f64; 4]> {
        let size = [
            self.voxel_m,
            self.cluster_tolerance_m,
            self.plane_tolerance_m,
            f64::from(self.max_parts),
        ];
        (size.iter().all(|v| v.is_finite() && *v >= 0.0) && self.max_parts <= 256).then_some(size)
    }
}

/// An obstacle's pose, normalised, or the reason it is refused.
fn checked_pose(id: u32, p: &PoseMsg) -> Result<PoseMsg, ObstacleError> {
    p.normalized().map_err(|_| ObstacleError::Invalid {
        id,
        reason: "pose is not finite, beyond 1e6 m, or its quaternion is zero",
    })
}
