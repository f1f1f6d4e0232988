//! `Client`: a connection to a service instance for Python, converting arguments and errors
//! and releasing the GIL while it waits.

use std::time::Duration;

use cik_client::{ChainTarget, Client as RustClient, GoalOptions, PoseMsg};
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

/// An obstacle's pose from Python's arguments; ObstacleError if malformed.
fn obstacle_pose(position: &[f64], quaternion: &[f64]) -> PyResult<PoseMsg> {
    pose(position, quaternion).map_err(ObstacleError::new_err)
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
    /// ``RobotInfo.default_weights``. Returns the goal's sequence number.
    #[pyo3(signature = (position, quaternion = vec![0.0, 0.0, 0.0, 1.0], relative = false, mode = None, weights = None))]
    fn set_goal(
        &mut self,
        position: Vec<f64>,
        quaternion: Vec<f64>,
        relative: bool,
        mode: Option<&str>,
        weights: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<u64> {
        self.set_goals(vec![(position, quaternion)], relative, mode, weights)
    }

    /// Sends one goal per chain: a list of (position, quaternion) pairs; ``mode`` and
    /// ``weights`` as for ``set_goal``. Returns the sequence number.
    #[pyo3(signature = (targets, relative = false, mode = None, weights = None))]
    fn set_goals(
        &mut self,
        targets: Vec<(Vec<f64>, Vec<f64>)>,
        relative: bool,
        mode: Option<&str>,
        weights: Option<&Bound<'_, PyAny>>,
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
        let options = GoalOptions {
            mode: self::mode(mode)?,
            weights: self::weights(client.robot_info(), weights)?,
        };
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
        let arr: PyReadonlyArrayDyn<'_, f64> = points.extract().map_err(|_| {
            ObstacleError::new_err("points must be a float64 array of shape (N, 3)")
        })?;
        if arr.ndim() != 2 || arr.shape()[1] != 3 {
            return Err(ObstacleError::new_err(format!(
                "points must have shape (N, 3), got {:?}",
                arr.shape()
            )));
        }
        let arr2: PyReadonlyArray2<'_, f64> = points.extract()?;
        let view = arr2.as_array();
        let pts: Vec<[f64; 3]> = view
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect();
        let c = self.get()?;
        py.detach(|| c.add_point_cloud(id, &pts, p)).map_err(py_err)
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
        d.set_item("last_shape_build_ns", s.last_shape_build_ns)?;
        d.set_item("solutions_published", s.solutions_published)?;
        d.set_item("rate_hz", s.rate_hz)?;
        d.set_item("solve_ns", s.solve_ns.to_vec())?;
        d.set_item("max_lateness_ns", s.max_lateness_ns)?;
        d.set_item("floored_self_pairs", s.floored_self_pairs)?;
        d.set_item("obstacles", s.obstacles)?;
        d.set_item("realtime", s.realtime != 0)?;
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
