//! Python bindings of the CollisionIK client: converts types and errors, nothing else.
//!
//! Exports, all in one place (see `_native.pyi`): `Client`, `Solution`, `RobotInfo`, `Pacer`,
//! `Tick`, `SCHEMA_VERSION`, `MAX_CHAINS`, `topic`, and the exceptions `CikError`, `ConnectError`,
//! `ServiceAbsentError`, `SchemaMismatchError`, `GoalError`, `ObstacleError`,
//! `WaitTimeoutError`, `DisconnectedError`.

use std::time::Duration;

use cik_client::{
    ChainTarget, Client as RustClient, ConnectError as RConnect, GoalError as RGoal, GoalOptions,
    ModeMsg, ObstacleError as RObstacle, Pacer as RustPacer, PoseMsg, ServiceKind, ServiceName,
    WaitError as RWait,
};
use numpy::{PyArray1, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pyo3::create_exception!(
    _native,
    CikError,
    PyException,
    "Base class of every CollisionIK client error."
);
pyo3::create_exception!(
    _native,
    ConnectError,
    CikError,
    "The service could not be connected to."
);
pyo3::create_exception!(
    _native,
    ServiceAbsentError,
    ConnectError,
    "No service of that instance is running."
);
pyo3::create_exception!(
    _native,
    SchemaMismatchError,
    ConnectError,
    "The service speaks another schema version."
);
pyo3::create_exception!(
    _native,
    GoalError,
    CikError,
    "A goal was malformed (wrong chain count, not finite, zero quaternion, bad weight)."
);
pyo3::create_exception!(
    _native,
    ObstacleError,
    CikError,
    "An obstacle command was malformed or named an unknown obstacle."
);
pyo3::create_exception!(
    _native,
    WaitTimeoutError,
    CikError,
    "No solution arrived within the timeout."
);
pyo3::create_exception!(
    _native,
    DisconnectedError,
    CikError,
    "The service went away (the client reconnects on the next call)."
);

fn connect_err(e: &RConnect) -> PyErr {
    match e {
        RConnect::ServiceAbsent(_) => ServiceAbsentError::new_err(e.to_string()),
        RConnect::SchemaMismatch { .. } => SchemaMismatchError::new_err(e.to_string()),
        _ => ConnectError::new_err(e.to_string()),
    }
}

fn goal_err(e: &RGoal) -> PyErr {
    match e {
        RGoal::Disconnected => DisconnectedError::new_err(e.to_string()),
        _ => GoalError::new_err(e.to_string()),
    }
}

fn obstacle_err(e: &RObstacle) -> PyErr {
    match e {
        RObstacle::Disconnected => DisconnectedError::new_err(e.to_string()),
        _ => ObstacleError::new_err(e.to_string()),
    }
}

fn wait_err(e: &RWait) -> PyErr {
    match e {
        RWait::Timeout => WaitTimeoutError::new_err(e.to_string()),
        RWait::Disconnected => DisconnectedError::new_err(e.to_string()),
    }
}

fn vec3(v: &[f64], what: &str) -> PyResult<[f64; 3]> {
    <[f64; 3]>::try_from(v)
        .map_err(|_| PyValueError::new_err(format!("{what} must have 3 values, got {}", v.len())))
}

fn quat(v: &[f64]) -> PyResult<[f64; 4]> {
    <[f64; 4]>::try_from(v).map_err(|_| {
        PyValueError::new_err(format!(
            "quaternion must have 4 values (x, y, z, w), got {}",
            v.len()
        ))
    })
}

fn pose(position: Vec<f64>, quaternion: Vec<f64>) -> PyResult<PoseMsg> {
    Ok(PoseMsg {
        position_m: vec3(&position, "position")?,
        quaternion_xyzw: quat(&quaternion)?,
    })
}

fn timeout(seconds: f64) -> PyResult<Duration> {
    duration("timeout", seconds)
}

/// The argument `name` of `seconds` as a duration; ValueError unless finite and non-negative.
fn duration(name: &str, seconds: f64) -> PyResult<Duration> {
    Duration::try_from_secs_f64(seconds).map_err(|_| {
        PyValueError::new_err(format!(
            "{name} must be a non-negative number of seconds, got {seconds}"
        ))
    })
}

/// One solution of the service: joint positions answering a goal.
#[pyclass(frozen, module = "collisionik._native")]
#[derive(Debug, Clone)]
struct Solution {
    q: Vec<f64>,
    /// Sequence number of the goal this answers.
    #[pyo3(get)]
    goal_seq: u64,
    /// Solver cycle that produced it.
    #[pyo3(get)]
    cycle: u64,
    /// Time spent in the solver (s).
    #[pyo3(get)]
    solve_time_s: f64,
    /// Status bits (see the ``converged``, ``goal_rejected``, ... properties).
    #[pyo3(get)]
    flags: u32,
    /// Smallest link-obstacle distance within the 1 m margin (m); ``inf`` if none.
    #[pyo3(get)]
    min_distance_m: f64,
    /// Largest tip position error (m).
    #[pyo3(get)]
    position_error_m: f64,
    /// Largest tip rotation error (rad).
    #[pyo3(get)]
    rotation_error_rad: f64,
    /// Optimizer iterations.
    #[pyo3(get)]
    iterations: u32,
}

impl Solution {
    fn from_wire(s: &cik_client::Solution) -> Self {
        Self {
            q: s.q().to_vec(),
            goal_seq: s.goal_seq,
            cycle: s.cycle,
            solve_time_s: s.solve_time_ns as f64 * 1e-9,
            flags: s.flags.0,
            min_distance_m: s.min_distance_m,
            position_error_m: s.position_error_m,
            rotation_error_rad: s.rotation_error_rad,
            iterations: s.iterations,
        }
    }

    fn has(&self, bit: u32) -> bool {
        self.flags & bit != 0
    }
}

#[pymethods]
impl Solution {
    /// Joint positions (rad or m) in the robot's joint order, as a float64 array.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q)
    }

    /// The optimizer met its tolerance.
    #[getter]
    fn converged(&self) -> bool {
        self.has(cik_client::SolutionFlags::CONVERGED)
    }

    /// The goal was rejected and the previous goal kept.
    #[getter]
    fn goal_rejected(&self) -> bool {
        self.has(cik_client::SolutionFlags::GOAL_REJECTED)
    }

    /// A link is within 5 cm of an obstacle.
    #[getter]
    fn near_collision(&self) -> bool {
        self.has(cik_client::SolutionFlags::NEAR_COLLISION)
    }

    /// No new goal arrived since the previous solution.
    #[getter]
    fn stale_goal(&self) -> bool {
        self.has(cik_client::SolutionFlags::STALE_GOAL)
    }

    /// The goal is out of reach (best effort).
    #[getter]
    fn out_of_reach(&self) -> bool {
        self.has(cik_client::SolutionFlags::OUT_OF_REACH)
    }

    fn __repr__(&self) -> String {
        format!(
            "Solution(goal_seq={}, q={:?}, solve_time_s={:.6}, min_distance_m={:.4}, flags={:#x})",
            self.goal_seq, self.q, self.solve_time_s, self.min_distance_m, self.flags
        )
    }
}

/// The robot a service solves for.
#[pyclass(frozen, module = "collisionik._native")]
#[derive(Debug, Clone)]
struct RobotInfo {
    /// Robot name.
    #[pyo3(get)]
    name: String,
    /// Joint names in configuration order.
    #[pyo3(get)]
    joint_names: Vec<String>,
    /// Chains as (base link, tip link).
    #[pyo3(get)]
    chains: Vec<(String, String)>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    start: Vec<f64>,
}

#[pymethods]
impl RobotInfo {
    /// Degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Lower joint limits (rad or m).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.lower)
    }

    /// Upper joint limits (rad or m).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.upper)
    }

    /// Velocity limits (rad/s or m/s).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.velocity)
    }

    /// Starting configuration.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.start)
    }

    fn __repr__(&self) -> String {
        format!(
            "RobotInfo(name={:?}, dof={}, chains={:?})",
            self.name,
            self.joint_names.len(),
            self.chains
        )
    }
}

/// A connection to a CollisionIK service instance. Use as a context manager:
/// ``with collisionik.Client("ur5") as c: ...``.
#[pyclass(module = "collisionik._native")]
struct Client {
    inner: Option<RustClient>,
}

impl Client {
    fn get(&mut self) -> PyResult<&mut RustClient> {
        self.inner
            .as_mut()
            .ok_or_else(|| DisconnectedError::new_err("the client is closed"))
    }
}

fn mode_of(mode: Option<&str>) -> PyResult<ModeMsg> {
    mode.map_or(Ok(ModeMsg::Keep), |m| {
        m.parse::<ModeMsg>()
            .map_err(|e| GoalError::new_err(e.to_string()))
    })
}

#[pymethods]
impl Client {
    /// Connects to the service instance ``instance``, waiting up to ``timeout`` seconds.
    ///
    /// Raises ServiceAbsentError if no such service runs, SchemaMismatchError if it speaks
    /// another schema version, ConnectError otherwise.
    #[new]
    #[pyo3(signature = (instance, timeout = 1.0))]
    fn new(py: Python<'_>, instance: &str, timeout: f64) -> PyResult<Self> {
        let t = self::timeout(timeout)?;
        let inner = py
            .detach(|| RustClient::connect_with_timeout(instance, t))
            .map_err(|e| connect_err(&e))?;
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

    /// The robot: joint names, limits, chains, starting configuration.
    fn robot_info(&mut self) -> PyResult<RobotInfo> {
        let r = self.get()?.robot_info().clone();
        Ok(RobotInfo {
            name: r.name,
            joint_names: r.joint_names,
            chains: r.chains,
            lower: r.lower,
            upper: r.upper,
            velocity: r.velocity,
            start: r.start,
        })
    }

    /// Sends the goal of chain 0 of a single-chain robot: ``position`` (m, 3 values) and
    /// ``quaternion`` (x, y, z, w), absolute in the base frame or ``relative`` to the start
    /// pose. ``mode`` ("cik", "cik3", "cika", "rik") and ``weights`` (9 values) optionally
    /// change the service's objective. Returns the goal's sequence number.
    #[pyo3(signature = (position, quaternion = vec![0.0, 0.0, 0.0, 1.0], relative = false, mode = None, weights = None))]
    fn set_goal(
        &mut self,
        position: Vec<f64>,
        quaternion: Vec<f64>,
        relative: bool,
        mode: Option<&str>,
        weights: Option<Vec<f64>>,
    ) -> PyResult<u64> {
        self.set_goals(vec![(position, quaternion)], relative, mode, weights)
    }

    /// Sends one goal per chain: a list of (position, quaternion) pairs. Returns the
    /// sequence number.
    #[pyo3(signature = (targets, relative = false, mode = None, weights = None))]
    fn set_goals(
        &mut self,
        targets: Vec<(Vec<f64>, Vec<f64>)>,
        relative: bool,
        mode: Option<&str>,
        weights: Option<Vec<f64>>,
    ) -> PyResult<u64> {
        let mut t = Vec::with_capacity(targets.len());
        for (p, q) in &targets {
            let (p, q) = (
                vec3(p, "position").map_err(|e| GoalError::new_err(e.to_string()))?,
                quat(q).map_err(|e| GoalError::new_err(e.to_string()))?,
            );
            t.push(if relative {
                ChainTarget::relative(p, q)
            } else {
                ChainTarget::absolute(p, q)
            });
        }
        let weights = match weights {
            Some(w) => Some(<[f64; 9]>::try_from(w.as_slice()).map_err(|_| {
                GoalError::new_err(format!("weights must have 9 values, got {}", w.len()))
            })?),
            None => None,
        };
        let options = GoalOptions {
            mode: mode_of(mode)?,
            weights,
        };
        self.get()?.set_goals(&t, options).map_err(|e| goal_err(&e))
    }

    /// Waits up to ``timeout`` seconds for the solution answering goal ``seq``.
    #[pyo3(signature = (seq, timeout = 1.0))]
    fn wait_for_goal(&mut self, py: Python<'_>, seq: u64, timeout: f64) -> PyResult<Solution> {
        let t = self::timeout(timeout)?;
        let c = self.get()?;
        let s = py
            .detach(|| c.wait_for_goal(seq, t))
            .map_err(|e| wait_err(&e))?;
        Ok(Solution::from_wire(&s))
    }

    /// Waits up to ``timeout`` seconds for the next solution.
    #[pyo3(signature = (timeout = 1.0))]
    fn wait_solution(&mut self, py: Python<'_>, timeout: f64) -> PyResult<Solution> {
        let t = self::timeout(timeout)?;
        let c = self.get()?;
        let s = py.detach(|| c.wait_solution(t)).map_err(|e| wait_err(&e))?;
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
        let p = pose(position, quaternion).map_err(|e| ObstacleError::new_err(e.to_string()))?;
        self.get()?
            .add_sphere(id, radius, p)
            .map_err(|e| obstacle_err(&e))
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
        let h = vec3(&half_extents, "half_extents")
            .map_err(|e| ObstacleError::new_err(e.to_string()))?;
        let p = pose(position, quaternion).map_err(|e| ObstacleError::new_err(e.to_string()))?;
        self.get()?.add_box(id, h, p).map_err(|e| obstacle_err(&e))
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
        let p = pose(position, quaternion).map_err(|e| ObstacleError::new_err(e.to_string()))?;
        self.get()?
            .add_capsule(id, half_length, radius, p)
            .map_err(|e| obstacle_err(&e))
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
        let p = pose(position, quaternion).map_err(|e| ObstacleError::new_err(e.to_string()))?;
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
        py.detach(|| c.add_point_cloud(id, &pts, p))
            .map_err(|e| obstacle_err(&e))
    }

    /// Moves one obstacle.
    #[pyo3(signature = (id, position, quaternion = vec![0.0, 0.0, 0.0, 1.0]))]
    fn move_obstacle(&mut self, id: u32, position: Vec<f64>, quaternion: Vec<f64>) -> PyResult<()> {
        let p = pose(position, quaternion).map_err(|e| ObstacleError::new_err(e.to_string()))?;
        self.get()?
            .move_obstacle(id, p)
            .map_err(|e| obstacle_err(&e))
    }

    /// Moves many obstacles in one sample: a list of (id, position, quaternion).
    fn move_obstacles(&mut self, moves: Vec<(u32, Vec<f64>, Vec<f64>)>) -> PyResult<()> {
        let mut poses = Vec::with_capacity(moves.len());
        for (id, p, q) in moves {
            poses.push((
                id,
                pose(p, q).map_err(|e| ObstacleError::new_err(e.to_string()))?,
            ));
        }
        self.get()?
            .move_obstacles(&poses)
            .map_err(|e| obstacle_err(&e))
    }

    /// Removes an obstacle this client added.
    fn remove_obstacle(&mut self, id: u32) -> PyResult<u64> {
        self.get()?
            .remove_obstacle(id)
            .map_err(|e| obstacle_err(&e))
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

/// A controller's periodic loop on a grid of CLOCK_MONOTONIC: slot ``k`` is at
/// ``k / rate_hz + offset_s``. A slot that has passed when ``sleep`` or ``spin`` is called is
/// skipped and counted, never served late. ``cik-bench jitter --period-us P --window-us W``
/// tells which offset keeps the loop clear of the machine's periodic gaps (the kernel tick).
#[pyclass(module = "collisionik._native")]
struct Pacer {
    inner: RustPacer,
}

/// One turn of a ``Pacer``.
#[pyclass(frozen, module = "collisionik._native")]
#[derive(Debug, Clone, Copy)]
struct Tick {
    /// The slot this turn is for (CLOCK_MONOTONIC, ns).
    #[pyo3(get)]
    slot_ns: u64,
    /// How long after the slot control came back (ns).
    #[pyo3(get)]
    late_ns: u64,
    /// Slots skipped just before this one because the loop was behind them.
    #[pyo3(get)]
    skipped: u64,
}

impl From<cik_client::Tick> for Tick {
    fn from(t: cik_client::Tick) -> Self {
        Self {
            slot_ns: t.slot_ns,
            late_ns: t.late_ns,
            skipped: t.skipped,
        }
    }
}

#[pymethods]
impl Tick {
    fn __repr__(&self) -> String {
        format!(
            "Tick(slot_ns={}, late_ns={}, skipped={})",
            self.slot_ns, self.late_ns, self.skipped
        )
    }
}

#[pymethods]
impl Pacer {
    /// A loop at ``rate_hz``, ``offset_s`` past every multiple of its period.
    ///
    /// Raises ValueError for a rate outside 0.001-100000 Hz or an offset outside the period.
    #[new]
    #[pyo3(signature = (rate_hz, offset_s = 0.0))]
    fn new(rate_hz: f64, offset_s: f64) -> PyResult<Self> {
        let offset = duration("offset_s", offset_s)?;
        let inner =
            RustPacer::new(rate_hz, offset).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { inner })
    }

    /// Sleeps (without the GIL) until the next slot; ends late by the timer slack and a
    /// wake-up.
    fn sleep(&mut self, py: Python<'_>) -> Tick {
        let p = &mut self.inner;
        py.detach(|| p.sleep()).into()
    }

    /// Spins (without the GIL) until the next slot: on time, one core busy.
    fn spin(&mut self, py: Python<'_>) -> Tick {
        let p = &mut self.inner;
        py.detach(|| p.spin()).into()
    }

    /// The period (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.inner.period().as_secs_f64()
    }

    /// The offset into every period (s).
    #[getter]
    fn offset_s(&self) -> f64 {
        self.inner.offset().as_secs_f64()
    }

    /// Slots skipped so far.
    #[getter]
    fn skipped_total(&self) -> u64 {
        self.inner.skipped_total()
    }

    fn __repr__(&self) -> String {
        format!(
            "Pacer(period_s={}, offset_s={})",
            self.period_s(),
            self.offset_s()
        )
    }
}

/// Full iceoryx2 service name of one topic of a service instance, e.g. ``cik/ur5/goal``.
#[pyfunction]
fn topic(instance: &str, kind: &str) -> PyResult<String> {
    let name = ServiceName::new(instance).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let kind = match kind {
        "goal" => ServiceKind::Goal,
        "solution" => ServiceKind::Solution,
        "obstacle-transforms" => ServiceKind::ObstacleTransforms,
        "obstacle-shapes" => ServiceKind::ObstacleShapes,
        "status" => ServiceKind::Status,
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown topic kind {other:?} (goal, solution, obstacle-transforms, obstacle-shapes, status)"
            )));
        }
    };
    Ok(name.topic(kind))
}

/// The private native module of the `collisionik` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SCHEMA_VERSION", cik_client::SCHEMA_VERSION)?;
    m.add("MAX_CHAINS", cik_client::MAX_CHAINS)?;
    m.add_function(wrap_pyfunction!(topic, m)?)?;
    m.add_class::<Client>()?;
    m.add_class::<Solution>()?;
    m.add_class::<RobotInfo>()?;
    m.add_class::<Pacer>()?;
    m.add_class::<Tick>()?;
    m.add("CikError", py.get_type::<CikError>())?;
    m.add("ConnectError", py.get_type::<ConnectError>())?;
    m.add("ServiceAbsentError", py.get_type::<ServiceAbsentError>())?;
    m.add("SchemaMismatchError", py.get_type::<SchemaMismatchError>())?;
    m.add("GoalError", py.get_type::<GoalError>())?;
    m.add("ObstacleError", py.get_type::<ObstacleError>())?;
    m.add("WaitTimeoutError", py.get_type::<WaitTimeoutError>())?;
    m.add("DisconnectedError", py.get_type::<DisconnectedError>())?;
    Ok(())
}
