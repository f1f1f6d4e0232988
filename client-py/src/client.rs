//! `Client`: a connection to a service instance for Python, converting arguments and errors
//! and releasing the GIL while it waits.

use std::time::Duration;

use cik_client::{ChainTarget, Client as RustClient, GoalOptions, PoseMsg, SceneCloudOptions};
use numpy::{PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{mode, pose, quat, timeout, vec3, weights};
use crate::error::{DisconnectedError, GoalError, ObstacleError, py_err};
use crate::robot::RobotInfo;
use crate::solution::Solution;

/// A connection to a CollisionIK service instance. Use as a context manager:
/// ``with collisionik.Client("ur5") as c: ...``.
#[pyclass(module = "collisionik._native")]
pub(crate) struct Client {
    inner: Option<RustClient>,
}

impl Client {
    /// Connects to `instance` (without the GIL), waiting up to `timeout`.
    pub(crate) fn connect(py: Python<'_>, instance: &str, timeout: Duration) -> PyResult<Self> {
        let inner = py
            .detach(|| RustClient::connect_with_timeout(instance, timeout))
            .map_err(py_err)?;
        Ok(Self { inner: Some(inner) })
    }

    fn get(&mut self) -> PyResult<&mut RustClient> {
        self.inner
            .as_mut()
            .ok_or_else(|| DisconnectedError::new_err("the client is closed"))
    }
}

/// The rows of an (N, 3) array as numpy `dtype` (`T`'s), cast by numpy if it is another;
/// ObstacleError naming `what` otherwise.
fn rows3<T: numpy::Element + Copy>(
    array: &Bound<'_, PyAny>,
    what: &str,
    dtype: &str,
) -> PyResult<Vec<[T; 3]>> {
    let bad = || {
        ObstacleError::new_err(format!(
            "{what} must be an array of shape (N, 3) that numpy casts to {dtype}"
        ))
    };
    let arr: PyReadonlyArray2<'_, T> = match array.extract() {
        Ok(a) => a,
        Err(_) => numpy_module(array.py())?
            .call_method1("asarray", (array, dtype))
            .and_then(|a| a.extract())
            .map_err(|_| bad())?,
    };
    let view = arr.as_array();
    if view.shape()[1] != 3 {
        return Err(bad());
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect())
}

fn numpy_module(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    PyModule::import(py, "numpy")
}

/// An obstacle's pose from Python's arguments; ObstacleError if malformed.
fn obstacle_pose(position: &[f64], quaternion: &[f64]) -> PyResult<PoseMsg> {
    pose(position, quaternion).map_err(ObstacleError::new_err)
}

/// Points from an (N, 3) float64 array; ObstacleError if it is not one.
fn points_array(points: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 3]>> {
    let arr: PyReadonlyArrayDyn<'_, f64> = points
        .extract()
        .map_err(|_| ObstacleError::new_err("points must be a float64 array of shape (N, 3)"))?;
    if arr.ndim() != 2 || arr.shape()[1] != 3 {
        return Err(ObstacleError::new_err(format!(
            "points must have shape (N, 3), got {:?}",
            arr.shape()
        )));
    }
    let arr2: PyReadonlyArray2<'_, f64> = points.extract()?;
    let view = arr2.as_array();
    Ok(view
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect())
}

#[pymethods]
impl Client {
    /// Connects to the service instance ``instance``, waiting up to ``timeout`` seconds.
    /// ``remote=True`` (or ``$CIK_REMOTE``) takes it as served by ``cik-tunnel`` from another
    /// host or domain: its liveness is then its status heartbeat, and calls raise
    /// DisconnectedError once it has been silent for three seconds.
    ///
    /// Raises ServiceAbsentError if no such service runs, SchemaMismatchError if it speaks
    /// another schema version, ConnectError otherwise.
    #[new]
    #[pyo3(signature = (instance, timeout = 1.0, remote = false))]
    fn new(py: Python<'_>, instance: &str, timeout: f64, remote: bool) -> PyResult<Self> {
        let timeout = self::timeout(timeout)?;
        if !remote {
            return Self::connect(py, instance, timeout);
        }
        let inner = py
            .detach(|| RustClient::connect_remote_with_timeout(instance, timeout))
            .map_err(py_err)?;
        Ok(Self { inner: Some(inner) })
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, _args: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        self.inner = None;
        false
    }

    /// Closes the connection (the context manager does it on exit).
    fn close(&mut self) {
        self.inner = None;
    }

    /// Whether the client is open.
    #[getter]
    fn is_open(&self) -> bool {
        self.inner.is_some()
    }

    /// The robot: joint names, limits, chains, starting configuration, objective terms and
    /// their default weights.
    fn robot_info(&mut self) -> PyResult<RobotInfo> {
        Ok(self.get()?.robot_info().clone().into())
    }

    /// Sends the goal of chain 0 of a single-chain robot: ``position`` (m, 3 values) and
    /// ``quaternion`` (x, y, z, w), absolute in the base frame or ``relative`` to the start
    /// pose. ``mode`` ("cik", "cik3", "cika", "rik") optionally switches the service's mode;
    /// ``weights`` replaces its objective's weights: one per term in the order of
    /// ``RobotInfo.term_names``, or a dict {term name: weight} laid over
    /// ``RobotInfo.default_weights``; ``escape`` (True or False) switches the escape from dead
    /// ends on or off for this goal (None: the service's default, ``--escape``). Returns the
    /// goal's sequence number.
    #[pyo3(signature = (position, quaternion = vec![0.0, 0.0, 0.0, 1.0], relative = false, mode = None, weights = None, escape = None))]
    fn set_goal(
        &mut self,
        position: Vec<f64>,
        quaternion: Vec<f64>,
        relative: bool,
        mode: Option<&str>,
        weights: Option<&Bound<'_, PyAny>>,
        escape: Option<bool>,
    ) -> PyResult<u64> {
        self.set_goals(
            vec![(position, quaternion)],
            relative,
            mode,
            weights,
            escape,
        )
    }

    /// Sends one goal per chain: a list of (position, quaternion) pairs; ``mode``,
    /// ``weights`` and ``escape`` as for ``set_goal``. Returns the sequence number.
    #[pyo3(signature = (targets, relative = false, mode = None, weights = None, escape = None))]
    fn set_goals(
        &mut self,
        targets: Vec<(Vec<f64>, Vec<f64>)>,
        relative: bool,
        mode: Option<&str>,
        weights: Option<&Bound<'_, PyAny>>,
        escape: Option<bool>,
    ) -> PyResult<u64> {
        let mut t = Vec::with_capacity(targets.len());
        for (p, q) in &targets {
            let p = vec3(p, "position").map_err(GoalError::new_err)?;
            let q = quat(q).map_err(GoalError::new_err)?;
            t.push(if relative {
                ChainTarget::relative(p, q)
            } else {
                ChainTarget::absolute(p, q)
            });
        }
        let client = self.get()?;
        let mut options = GoalOptions {
            mode: self::mode(mode)?,
            weights: self::weights(client.robot_info(), weights)?,
            ..GoalOptions::default()
        };
        if let Some(on) = escape {
            options = options.with_escape(on);
        }
        client.set_goals(&t, options).map_err(py_err)
    }

    /// Tells the service the robot's measured configuration ``q`` (one value per joint, in
    /// the order of ``RobotInfo.joint_names``): the solver continues from it with its motion
    /// history forgotten and holds it until the next goal. Raises ConfigurationError (wrong
    /// length, not finite, outside a joint's limits; nothing is sent). Returns the sample's
    /// sequence number; the answering solution has ``resynced`` set.
    fn set_configuration(&mut self, q: Vec<f64>) -> PyResult<u64> {
        self.get()?.set_configuration(&q).map_err(py_err)
    }

    /// Waits up to ``timeout`` seconds for the solution answering goal ``seq``.
    #[pyo3(signature = (seq, timeout = 1.0))]
    fn wait_for_goal(&mut self, py: Python<'_>, seq: u64, timeout: f64) -> PyResult<Solution> {
        let t = self::timeout(timeout)?;
        let c = self.get()?;
        let s = py.detach(|| c.wait_for_goal(seq, t)).map_err(py_err)?;
        Ok(Solution::from_wire(&s))
    }

    /// Waits up to ``timeout`` seconds for the next solution.
    #[pyo3(signature = (timeout = 1.0))]
    fn wait_solution(&mut self, py: Python<'_>, timeout: f64) -> PyResult<Solution> {
        let t = self::timeout(timeout)?;
        let c = self.get()?;
        let s = py.detach(|| c.wait_solution(t)).map_err(py_err)?;
        Ok(Solution::from_wire(&s))
    }

    /// The newest solution received, or None.
    fn latest_solution(&mut self) -> PyResult<Option<Solution>> {
        Ok(self
            .get()?
            .latest_solution()
            .as_ref()
            .map(Solution::from_wire))
    }

    /// Adds (or replaces) a sphere obstacle. Returns the command's sequence number.
    #[pyo3(signature = (id, radius, position, quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn add_sphere(
        &mut self,
        id: u32,
        radius: f64,
        position: Vec<f64>,
        quaternion: Vec<f64>,
    ) -> PyResult<u64> {
        let p = obstacle_pose(&position, &quaternion)?;
        self.get()?.add_sphere(id, radius, p).map_err(py_err)
    }

    /// Adds (or replaces) a box obstacle with half extents (m).
    #[pyo3(signature = (id, half_extents, position, quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn add_box(
        &mut self,
        id: u32,
        half_extents: Vec<f64>,
        position: Vec<f64>,
        quaternion: Vec<f64>,
    ) -> PyResult<u64> {
        let h = vec3(&half_extents, "half_extents").map_err(ObstacleError::new_err)?;
        let p = obstacle_pose(&position, &quaternion)?;
        self.get()?.add_box(id, h, p).map_err(py_err)
    }

    /// Adds (or replaces) a capsule along its local z axis: core half length and radius (m).
    #[pyo3(signature = (id, half_length, radius, position, quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn add_capsule(
        &mut self,
        id: u32,
        half_length: f64,
        radius: f64,
        position: Vec<f64>,
        quaternion: Vec<f64>,
    ) -> PyResult<u64> {
        let p = obstacle_pose(&position, &quaternion)?;
        self.get()?
            .add_capsule(id, half_length, radius, p)
            .map_err(py_err)
    }

    /// Adds (or replaces) a cylinder along its local z axis, centred on `position`: half
    /// height (half its length) and radius (m).
    #[pyo3(signature = (id, half_height, radius, position, quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn add_cylinder(
        &mut self,
        id: u32,
        half_height: f64,
        radius: f64,
        position: Vec<f64>,
        quaternion: Vec<f64>,
    ) -> PyResult<u64> {
        let p = obstacle_pose(&position, &quaternion)?;
        self.get()?
            .add_cylinder(id, half_height, radius, p)
            .map_err(py_err)
    }

    /// Sets the clearance (m, >= 0) kept from obstacle `id` beyond its surface, for its
    /// current shape (sent again) and every later add of `id`; returns the number of the
    /// command sent again, or None if `id` was not added yet.
    fn set_padding(&mut self, id: u32, padding: f64) -> PyResult<Option<u64>> {
        self.get()?.set_padding(id, padding).map_err(py_err)
    }

    /// Adds (or replaces) a point-cloud obstacle from an (N, 3) float64 array (obstacle
    /// frame, m); the service turns it into a convex hull.
    #[pyo3(signature = (id, points, position = vec![0.0, 0.0, 0.0], quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn add_point_cloud(
        &mut self,
        py: Python<'_>,
        id: u32,
        points: &Bound<'_, PyAny>,
        position: Vec<f64>,
        quaternion: Vec<f64>,
    ) -> PyResult<u64> {
        let p = obstacle_pose(&position, &quaternion)?;
        let pts = points_array(points)?;
        let c = self.get()?;
        py.detach(|| c.add_point_cloud(id, &pts, p)).map_err(py_err)
    }

    /// Adds (or replaces) a triangle mesh: vertices an (N, 3) float64 array (obstacle frame,
    /// m), triangles an (M, 3) integer array of vertex indices. One conservative convex hull,
    /// or convex parts by decomposition when `decompose` is true.
    #[pyo3(signature = (id, vertices, triangles, position = vec![0.0, 0.0, 0.0], quaternion = vec![0.0, 0.0, 0.0, 1.0], decompose = false))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        id: u32,
        vertices: &Bound<'_, PyAny>,
        triangles: &Bound<'_, PyAny>,
        position: Vec<f64>,
        quaternion: Vec<f64>,
        decompose: bool,
    ) -> PyResult<u64> {
        let p = obstacle_pose(&position, &quaternion)?;
        let v = rows3::<f64>(vertices, "vertices", "float64")?;
        let t: Vec<[u32; 3]> = rows3::<i64>(triangles, "triangles", "int64")?
            .into_iter()
            .map(|t| {
                let index = |i: i64| u32::try_from(i).ok();
                match t.map(index) {
                    [Some(a), Some(b), Some(c)] => Ok([a, b, c]),
                    _ => Err(ObstacleError::new_err(format!(
                        "obstacle {id}: a triangle index is out of range"
                    ))),
                }
            })
            .collect::<PyResult<_>>()?;
        let c = self.get()?;
        py.detach(|| c.add_mesh(id, &v, &t, p, decompose))
            .map_err(py_err)
    }

    /// Allows these links (names as in ``robot_info().link_names``) to touch obstacle `id`:
    /// no clearance for them, full clearance for the others; returns the number of the
    /// command sent again, or None if `id` was not added yet.
    fn allow_touch(&mut self, id: u32, links: Vec<String>) -> PyResult<Option<u64>> {
        let names: Vec<&str> = links.iter().map(String::as_str).collect();
        self.get()?.allow_touch(id, &names).map_err(py_err)
    }

    /// Adds (or replaces) a scene cloud, a depth camera's whole cloud, from an (N, 3) float64
    /// array (obstacle frame, m; position and quaternion the camera's pose): the service
    /// segments it into convex parts (a slab for the table top, a hull per cluster of the
    /// rest) holding every point, and a new cloud with the same id replaces it whole. Each
    /// setting 0 takes the service's default: voxel (m, 0.01), cluster_tolerance (m, the
    /// voxel), plane_tolerance (m, 0.01), max_parts (32). Clouds the service refuses (one
    /// plane only, settings out of range) are counted in ``stats()["shapes_refused"]``.
    #[pyo3(signature = (id, points, position = vec![0.0, 0.0, 0.0], quaternion = vec![0.0, 0.0, 0.0, 1.0], voxel = 0.0, cluster_tolerance = 0.0, plane_tolerance = 0.0, max_parts = 0))]
    #[allow(clippy::too_many_arguments)]
    fn add_scene_cloud(
        &mut self,
        id: u32,
        points: &Bound<'_, PyAny>,
        position: Vec<f64>,
        quaternion: Vec<f64>,
        voxel: f64,
        cluster_tolerance: f64,
        plane_tolerance: f64,
        max_parts: u32,
        py: Python<'_>,
    ) -> PyResult<u64> {
        let settings = SceneCloudOptions {
            voxel_m: voxel,
            cluster_tolerance_m: cluster_tolerance,
            plane_tolerance_m: plane_tolerance,
            max_parts,
        };
        let p = obstacle_pose(&position, &quaternion)?;
        let pts = points_array(points)?;
        let c = self.get()?;
        py.detach(|| c.add_scene_cloud(id, &pts, p, &settings))
            .map_err(py_err)
    }

    /// Moves one obstacle.
    #[pyo3(signature = (id, position, quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn move_obstacle(&mut self, id: u32, position: Vec<f64>, quaternion: Vec<f64>) -> PyResult<()> {
        let p = obstacle_pose(&position, &quaternion)?;
        self.get()?.move_obstacle(id, p).map_err(py_err)
    }

    /// Moves many obstacles in one sample: a list of (id, position, quaternion).
    fn move_obstacles(&mut self, moves: Vec<(u32, Vec<f64>, Vec<f64>)>) -> PyResult<()> {
        let poses = moves
            .iter()
            .map(|(id, p, q)| Ok((*id, obstacle_pose(p, q)?)))
            .collect::<PyResult<Vec<_>>>()?;
        self.get()?.move_obstacles(&poses).map_err(py_err)
    }

    /// Removes an obstacle this client added.
    fn remove_obstacle(&mut self, id: u32) -> PyResult<u64> {
        self.get()?.remove_obstacle(id).map_err(py_err)
    }

    /// The service's latest statistics as a dict (counters, rate_hz, solve_ns percentiles).
    fn stats<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self
            .get()?
            .stats()
            .ok_or_else(|| DisconnectedError::new_err("no status received"))?
            .stats;
        let d = PyDict::new(py);
        d.set_item("cycles", s.cycles)?;
        d.set_item("solves", s.solves)?;
        d.set_item("overruns", s.overruns)?;
        d.set_item("cycles_skipped", s.cycles_skipped)?;
        d.set_item("goals_received", s.goals_received)?;
        d.set_item("goals_answered", s.goals_answered)?;
        d.set_item("goals_superseded", s.goals_superseded)?;
        d.set_item("goals_rejected", s.goals_rejected)?;
        d.set_item("poses_applied", s.poses_applied)?;
        d.set_item("poses_refused", s.poses_refused)?;
        d.set_item("shapes_applied", s.shapes_applied)?;
        d.set_item("shapes_refused", s.shapes_refused)?;
        d.set_item("last_refused_shape_seq", s.last_refused_shape_seq)?;
        d.set_item("last_refused_shape_reason", s.last_refused_shape_reason)?;
        d.set_item("last_hull_excess_m", s.last_hull_excess_m)?;
        d.set_item("last_shape_build_ns", s.last_shape_build_ns)?;
        d.set_item("solutions_published", s.solutions_published)?;
        d.set_item("rate_hz", s.rate_hz)?;
        d.set_item("solve_ns", s.solve_ns.to_vec())?;
        d.set_item("max_lateness_ns", s.max_lateness_ns)?;
        d.set_item("floored_self_pairs", s.floored_self_pairs)?;
        d.set_item("obstacles", s.obstacles)?;
        d.set_item("realtime", s.realtime != 0)?;
        d.set_item("escape_dead_ends", s.escape_dead_ends)?;
        d.set_item("escape_planned", s.escape_planned)?;
        d.set_item("escape_succeeded", s.escape_succeeded)?;
        d.set_item("escape_failed", s.escape_failed)?;
        d.set_item("escape_replans", s.escape_replans)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        match &self.inner {
            Some(c) => format!(
                "Client(instance={:?}, robot={:?})",
                c.instance(),
                c.robot_info().name
            ),
            None => "Client(closed)".into(),
        }
    }
}
