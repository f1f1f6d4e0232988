//! The client: one connection to a service instance, with its ports, goal numbering and
//! automatic reconnection when the service restarts.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use cik_rt::monotonic_ns;
use cik_schemas::{
    GoalFrame, MAX_CHAINS, MAX_CLOUD_POINTS, MAX_OBSTACLE_POSES, ModeMsg, ObstaclePose,
    ObstacleTransforms, PoseMsg, RobotInfo, SCHEMA_VERSION, SchemaVersionMsg, ServiceKind,
    ServiceName, ShapeCommand, ShapeKind, ShapeOp, Solution, Status, TERM_COUNT, wake,
};
use iceoryx2::prelude::*;

use crate::error::{ConnectError, GoalError, ObstacleError, WaitError};
use crate::goal::GoalBuilder;

type S = ipc_threadsafe::Service;

/// How long a shape command may wait for room in the service's queue.
pub const SHAPE_SEND_TIMEOUT: Duration = Duration::from_secs(2);
/// A chain goal: tip position (m) and quaternion `[x, y, z, w]`, in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainTarget {
    /// Position (m), or offset for [`GoalFrame::RelativeToStart`].
    pub position_m: [f64; 3],
    /// Orientation `[x, y, z, w]` (normalised by the client).
    pub quaternion_xyzw: [f64; 4],
    /// Frame of the two.
    pub frame: GoalFrame,
}

impl ChainTarget {
    /// An absolute target in the base frame.
    #[must_use]
    pub fn absolute(position_m: [f64; 3], quaternion_xyzw: [f64; 4]) -> Self {
        Self {
            position_m,
            quaternion_xyzw,
            frame: GoalFrame::Base,
        }
    }

    /// A target relative to the tip pose at the starting configuration.
    #[must_use]
    pub fn relative(offset_m: [f64; 3], quaternion_xyzw: [f64; 4]) -> Self {
        Self {
            position_m: offset_m,
            quaternion_xyzw,
            frame: GoalFrame::RelativeToStart,
        }
    }
}

/// Optional parts of a goal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GoalOptions {
    /// Switch the service's mode.
    pub mode: ModeMsg,
    /// Replace the service's weights (term order of [`cik_schemas::Goal::weights`]).
    pub weights: Option<[f64; TERM_COUNT]>,
}

/// The robot a service solves for.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// Robot name.
    pub name: String,
    /// Joint names in configuration order.
    pub joint_names: Vec<String>,
    /// Lower limits (rad or m).
    pub lower: Vec<f64>,
    /// Upper limits (rad or m).
    pub upper: Vec<f64>,
    /// Velocity limits (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// Starting configuration.
    pub start: Vec<f64>,
    /// Chains as (base link, tip link).
    pub chains: Vec<(String, String)>,
}

impl RobotDescription {
    fn from_wire(r: &RobotInfo) -> Self {
        let n = (r.dof as usize).min(r.lower.len());
        let c = (r.chain_count as usize).min(MAX_CHAINS);
        Self {
            name: r.name.as_str().to_string(),
            joint_names: r.joint_names[..n]
                .iter()
                .map(|s| s.as_str().to_string())
                .collect(),
            lower: r.lower[..n].to_vec(),
            upper: r.upper[..n].to_vec(),
            velocity: r.velocity[..n].to_vec(),
            start: r.start[..n].to_vec(),
            chains: r.chains[..c]
                .iter()
                .map(|ch| (ch.base.as_str().to_string(), ch.tip.as_str().to_string()))
                .collect(),
        }
    }

    /// Degrees of freedom.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }
}

/// The ports of one connection.
struct Ports {
    version: iceoryx2::port::subscriber::Subscriber<S, SchemaVersionMsg, ()>,
    goal: iceoryx2::port::publisher::Publisher<S, cik_schemas::Goal, ()>,
    transforms: iceoryx2::port::publisher::Publisher<S, ObstacleTransforms, ()>,
    shapes: iceoryx2::port::publisher::Publisher<S, [[f64; 3]], ShapeCommand>,
    solution: iceoryx2::port::subscriber::Subscriber<S, Solution, ()>,
    status: iceoryx2::port::subscriber::Subscriber<S, Status, ()>,
    wake: iceoryx2::port::notifier::Notifier<S>,
    /// Wakes the service's shape worker (never the solver).
    shapes_ready: iceoryx2::port::notifier::Notifier<S>,
    ready: iceoryx2::port::listener::Listener<S>,
    service_pid: u32,
}

fn port_err(service: &str) -> impl Fn(String) -> ConnectError + '_ {
    move |reason| ConnectError::Port {
        service: service.to_string(),
        reason,
    }
}

/// A connection to a CollisionIK service instance.
///
/// Ports are iceoryx2's thread-safe kind, so a `Client` is `Send + Sync`. When the service
/// restarts (a new process id in its version topic) or vanishes, the next call reconnects;
/// the goal numbering continues, so sequence numbers stay unique.
pub struct Client {
    node: Node<S>,
    name: ServiceName,
    ports: Ports,
    robot: RobotDescription,
    next_seq: u64,
    shape_seq: u64,
    transforms_seq: u64,
    latest: Option<Solution>,
    stats: Option<Status>,
    known_ids: BTreeSet<u32>,
    shapes: Vec<(ShapeCommand, Vec<[f64; 3]>)>,
    timeout: Duration,
    spin: Duration,
    client_id: u64,
    sent_ns: [(u64, u64); SENT_RING],
}

/// Send times remembered for `wait_for_goal` (the last this many goals).
const SENT_RING: usize = 64;

impl std::fmt::Debug for Client {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Client")
            .field("instance", &self.name.instance())
            .field("robot", &self.robot.name)
            .finish_non_exhaustive()
    }
}

fn service_name(
    name: &ServiceName,
    kind: ServiceKind,
) -> Result<iceoryx2::prelude::ServiceName, ConnectError> {
    let t = name.topic(kind);
    t.as_str()
        .try_into()
        .map_err(|_| ConnectError::InvalidInstance(name.instance().to_string()))
}

impl Ports {
    fn open(
        node: &Node<S>,
        name: &ServiceName,
        timeout: Duration,
    ) -> Result<(Self, Status), ConnectError> {
        let instance = name.instance().to_string();
        let svc = service_name(name, ServiceKind::Version)?;
        let version_service = match node.service_builder(&svc).publish_subscribe::<SchemaVersionMsg>().open() {
            Ok(s) => s,
            Err(iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError::DoesNotExist) => {
                return Err(ConnectError::ServiceAbsent(instance));
            }
            Err(e) => return Err(port_err("version")(format!("{e:?}"))),
        };
        let version = version_service
            .subscriber_builder()
            .create()
            .map_err(|e| port_err("version")(format!("{e:?}")))?;
        let deadline = Instant::now() + timeout;
        let v = loop {
            if let Ok(Some(s)) = version.receive() {
                break *s;
            }
            if Instant::now() >= deadline {
                return Err(ConnectError::Timeout(instance));
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        if v.version != SCHEMA_VERSION {
            return Err(ConnectError::SchemaMismatch {
                instance,
                client: SCHEMA_VERSION,
                service: v.version,
            });
        }
        macro_rules! open_pubsub {
            ($kind:expr, $ty:ty) => {{
                let n = service_name(name, $kind)?;
                node.service_builder(&n).publish_subscribe::<$ty>().open().map_err(|e| match e {
                    iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError::DoesNotExist => {
                        ConnectError::ServiceAbsent(instance.clone())
                    }
                    e => port_err($kind.suffix())(format!("{e:?}")),
                })?
            }};
        }
        let goal = open_pubsub!(ServiceKind::Goal, cik_schemas::Goal)
            .publisher_builder()
            .create()
            .map_err(|e| port_err("goal")(format!("{e:?}")))?;
        let transforms = open_pubsub!(ServiceKind::ObstacleTransforms, ObstacleTransforms)
            .publisher_builder()
            .create()
            .map_err(|e| port_err("obstacle-transforms")(format!("{e:?}")))?;
        let shapes_name = service_name(name, ServiceKind::ObstacleShapes)?;
        let shapes = node
            .service_builder(&shapes_name)
            .publish_subscribe::<[[f64; 3]]>()
            .user_header::<ShapeCommand>()
            .open()
            .map_err(|e| port_err("obstacle-shapes")(format!("{e:?}")))?
            .publisher_builder()
            .initial_max_slice_len(4096)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            // The service's queue never overwrites a shape command, and a send to a full
            // queue delivers nothing (no waiting inside iceoryx2): `send_shape` sends again
            // until the command is taken.
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(|e| port_err("obstacle-shapes")(format!("{e:?}")))?;
        let solution = open_pubsub!(ServiceKind::Solution, Solution)
            .subscriber_builder()
            .create()
            .map_err(|e| port_err("solution")(format!("{e:?}")))?;
        let status = open_pubsub!(ServiceKind::Status, Status)
            .subscriber_builder()
            .create()
            .map_err(|e| port_err("status")(format!("{e:?}")))?;
        // The event services: the client notifies `wake` and `shapes-ready` and listens on
        // `solution-ready`.
        let open_event = |kind: ServiceKind| {
            node.service_builder(&service_name(name, kind)?)
                .event()
                .open()
                .map_err(|e| port_err(kind.suffix())(format!("{e:?}")))
        };
        let notifier = |kind: ServiceKind| {
            open_event(kind)?
                .notifier_builder()
                .create()
                .map_err(|e| port_err(kind.suffix())(format!("{e:?}")))
        };
        let wake = notifier(ServiceKind::Wake)?;
        let shapes_ready = notifier(ServiceKind::ShapesReady)?;
        let ready = open_event(ServiceKind::SolutionReady)?
            .listener_builder()
            .create()
            .map_err(|e| port_err("solution-ready")(format!("{e:?}")))?;
        let first_status = loop {
            if let Ok(Some(s)) = status.receive() {
                break *s;
            }
            if Instant::now() >= deadline {
                return Err(ConnectError::Timeout(instance));
            }
            std::thread::sleep(Duration::from_millis(2));
        };
        Ok((
            Self {
                version,
                goal,
                transforms,
                shapes,
                solution,
                status,
                wake,
                shapes_ready,
                ready,
                service_pid: v.pid,
            },
            first_status,
        ))
    }
}

impl Client {
    /// Connects to the service instance `instance` (1 s to answer).
    ///
    /// # Errors
    /// [`ConnectError`]: absent service, schema mismatch, invalid name, no answer.
    pub fn connect(instance: &str) -> Result<Self, ConnectError> {
        Self::connect_with_timeout(instance, Duration::from_secs(1))
    }

    /// Connects, waiting up to `timeout` for the service to answer.
    ///
    /// # Errors
    /// As [`Client::connect`].
    pub fn connect_with_timeout(instance: &str, timeout: Duration) -> Result<Self, ConnectError> {
        set_log_level(LogLevel::Error);
        let name = ServiceName::new(instance)
            .map_err(|_| ConnectError::InvalidInstance(instance.to_string()))?;
        // The node is created first: its creation removes what dead processes left behind,
        // so a crashed service is not mistaken for a live one.
        let node = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<S>()
            .map_err(|e| ConnectError::Port {
                service: "node".into(),
                reason: format!("{e:?}"),
            })?;
        let (ports, status) = Ports::open(&node, &name, timeout)?;
        Ok(Self {
            node,
            name,
            robot: RobotDescription::from_wire(&status.robot),
            stats: Some(status),
            ports,
            next_seq: 1,
            shape_seq: 1,
            transforms_seq: 1,
            latest: None,
            known_ids: BTreeSet::new(),
            shapes: Vec::new(),
            timeout,
            spin: Duration::ZERO,
            client_id: new_client_id(),
            sent_ns: [(0, 0); SENT_RING],
        })
    }

    /// How long waits poll before sleeping on the solution-ready event (default zero: always
    /// sleep). Polling saves the event wake-up (tens of microseconds) at the price of a busy
    /// core while waiting.
    pub fn set_spin(&mut self, spin: Duration) {
        self.spin = spin;
    }

    /// This client's identifier, repeated in the solutions answering its goals.
    #[must_use]
    pub fn client_id(&self) -> u64 {
        self.client_id
    }

    /// The instance name.
    #[must_use]
    pub fn instance(&self) -> &str {
        self.name.instance()
    }

    /// The robot the service solves for.
    #[must_use]
    pub fn robot_info(&self) -> &RobotDescription {
        &self.robot
    }

    /// Whether the service we are connected to is still the one running; reconnects if it
    /// restarted or vanished (re-sending every obstacle this client added). Returns whether
    /// the connection is usable.
    pub fn ensure_connected(&mut self) -> bool {
        let restarted = self.service_restarted();
        // On every call (every goal): one `kill(pid, 0)` system call, about a microsecond. The
        // thorough check, which reads iceoryx2's files (hundreds of microseconds), runs only
        // when a wait times out (`service_exists`).
        if !restarted && self.service_process_alive() {
            return true;
        }
        self.reconnect()
    }

    /// Whether a new service process announced itself on the version topic.
    fn service_restarted(&mut self) -> bool {
        let mut restarted = false;
        while let Ok(Some(v)) = self.ports.version.receive() {
            if v.pid != self.ports.service_pid {
                restarted = true;
            }
        }
        restarted
    }

    /// Whether the service's process exists (it may be a zombie: see `service_exists`).
    fn service_process_alive(&self) -> bool {
        let Some(pid) = i32::try_from(self.ports.service_pid)
            .ok()
            .and_then(rustix::process::Pid::from_raw)
        else {
            return false;
        };
        match rustix::process::test_kill_process(pid) {
            Ok(()) => true,
            // It exists but belongs to someone else.
            Err(e) => e == rustix::io::Errno::PERM,
        }
    }

    /// Whether the service still exists according to iceoryx2 (its node's liveness, which
    /// also tells a killed but not yet reaped process); reconnects if not.
    fn service_exists(&mut self) -> bool {
        let name = match service_name(&self.name, ServiceKind::Version) {
            Ok(n) => n,
            Err(_) => return false,
        };
        let alive = matches!(
            S::does_exist(
                &name,
                Config::global_config(),
                MessagingPattern::PublishSubscribe
            ),
            Ok(true)
        );
        (alive && self.ensure_connected()) || self.reconnect()
    }

    fn reconnect(&mut self) -> bool {
        // A fresh node cleans what the dead service left, then the services are reopened.
        let Ok(node) = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<S>()
        else {
            return false;
        };
        match Ports::open(&node, &self.name, self.timeout) {
            Ok((ports, status)) => {
                self.node = node;
                self.ports = ports;
                self.robot = RobotDescription::from_wire(&status.robot);
                self.stats = Some(status);
                self.latest = None;
                let shapes = std::mem::take(&mut self.shapes);
                for (cmd, points) in &shapes {
                    let _ = self.send_shape(*cmd, points);
                }
                self.shapes = shapes;
                true
            }
            Err(_) => false,
        }
    }

    /// Sends a goal for every chain; returns its sequence number.
    ///
    /// # Errors
    /// [`GoalError`] for a malformed goal or a vanished service.
    pub fn set_goals(
        &mut self,
        targets: &[ChainTarget],
        options: GoalOptions,
    ) -> Result<u64, GoalError> {
        if targets.len() != self.robot.chains.len() {
            return Err(GoalError::ChainCount {
                expected: self.robot.chains.len(),
                found: targets.len(),
            });
        }
        let mut b = GoalBuilder::new();
        for (i, t) in targets.iter().enumerate() {
            b = b.chain_pose(i, t.position_m, t.quaternion_xyzw, t.frame)?;
        }
        let seq = self.next_seq;
        let sent_ns = monotonic_ns();
        let mut goal = b.build(seq, sent_ns);
        goal.client_id = self.client_id;
        goal.mode = options.mode as u32;
        if let Some(w) = options.weights {
            if let Some(index) = w.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(GoalError::Weight { index });
            }
            goal.weights = w;
            goal.has_weights = 1;
        }
        // A restart shows on the version topic (a receive, nanoseconds): reconnect before
        // sending. Whether the process still lives costs a system call: ask once the goal is
        // on its way, so that it is off the goal's critical path.
        if self.service_restarted() && !self.reconnect() {
            return Err(GoalError::Disconnected);
        }
        self.publish_goal(goal)?;
        if !self.service_process_alive() {
            if !self.reconnect() {
                return Err(GoalError::Disconnected);
            }
            self.publish_goal(goal)?;
        }
        self.sent_ns[(seq % SENT_RING as u64) as usize] = (seq, sent_ns);
        self.next_seq += 1;
        Ok(seq)
    }

    fn publish_goal(&mut self, goal: cik_schemas::Goal) -> Result<(), GoalError> {
        self.ports
            .goal
            .send_copy(goal)
            .map_err(|_| GoalError::Disconnected)?;
        let _ = self
            .ports
            .wake
            .notify_with_custom_event_id(EventId::new(wake::GOAL));
        Ok(())
    }

    /// Sends the goal of a single-chain robot; returns its sequence number.
    ///
    /// # Errors
    /// As [`Client::set_goals`].
    pub fn set_goal(&mut self, target: ChainTarget) -> Result<u64, GoalError> {
        self.set_goals(&[target], GoalOptions::default())
    }

    fn drain(&mut self) {
        while let Ok(Some(s)) = self.ports.solution.receive() {
            self.latest = Some(*s);
        }
    }

    /// The newest solution received so far, if any.
    pub fn latest_solution(&mut self) -> Option<Solution> {
        self.drain();
        self.latest
    }

    /// Waits for a solution newer than the last one returned.
    ///
    /// # Errors
    /// [`WaitError::Timeout`] or [`WaitError::Disconnected`].
    pub fn wait_solution(&mut self, timeout: Duration) -> Result<Solution, WaitError> {
        let before = self.latest.map(|s| s.cycle);
        self.wait_until(timeout, |s| Some(s.cycle) != before)
    }

    /// Waits for the solution answering goal `seq` (or a later goal of this client).
    ///
    /// # Errors
    /// [`WaitError::Timeout`] or [`WaitError::Disconnected`].
    ///
    /// With several clients sharing the service, the newest goal wins: when another client's
    /// goal, read after ours was sent, supersedes ours before it is solved, the solution
    /// answering that newer goal is returned instead (its `goal_client_id` tells).
    pub fn wait_for_goal(&mut self, seq: u64, timeout: Duration) -> Result<Solution, WaitError> {
        let me = self.client_id;
        let slot = self.sent_ns[(seq % SENT_RING as u64) as usize];
        let sent_ns = if slot.0 == seq { Some(slot.1) } else { None };
        self.wait_until(timeout, |s| {
            if s.goal_client_id == me {
                s.goal_seq >= seq
            } else {
                sent_ns.is_some_and(|t| s.goal_read_ns >= t)
            }
        })
    }

    fn wait_until(
        &mut self,
        timeout: Duration,
        done: impl Fn(&Solution) -> bool,
    ) -> Result<Solution, WaitError> {
        let started = Instant::now();
        let deadline = started + timeout;
        loop {
            while let Ok(Some(s)) = self.ports.solution.receive() {
                let s = *s;
                self.latest = Some(s);
                if done(&s) {
                    return Ok(s);
                }
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(if self.service_exists() {
                    WaitError::Timeout
                } else {
                    WaitError::Disconnected
                });
            }
            // Poll for the first `spin` of the wait (lowest latency, one core busy), then sleep
            // on the solution-ready event.
            if now - started < self.spin {
                std::hint::spin_loop();
                continue;
            }
            let slice = (deadline - now).min(Duration::from_millis(50));
            let _ = self.ports.ready.timed_wait(|_| {}, slice);
        }
    }

    /// The latest status (robot description and loop statistics).
    pub fn stats(&mut self) -> Option<Status> {
        while let Ok(Some(s)) = self.ports.status.receive() {
            self.stats = Some(*s);
        }
        self.stats
    }

    /// Sends one shape command and wakes the service's shape worker. A command is state, so
    /// it is sent again until the worker's queue has taken it: a send reaches no queue while
    /// that queue is full, and also while the worker's side of a new connection is being set
    /// up. Gives up after [`SHAPE_SEND_TIMEOUT`].
    fn send_shape(&mut self, cmd: ShapeCommand, points: &[[f64; 3]]) -> Result<(), ObstacleError> {
        let started = Instant::now();
        loop {
            let sample = self
                .ports
                .shapes
                .loan_slice_uninit(points.len())
                .map_err(|_| ObstacleError::Disconnected)?;
            let mut sample = sample.write_from_slice(points);
            *sample.user_header_mut() = cmd;
            let delivered = sample.send().map_err(|_| ObstacleError::Disconnected)?;
            let _ = self.ports.shapes_ready.notify();
            if delivered > 0 {
                return Ok(());
            }
            if !self.service_process_alive() {
                return Err(ObstacleError::Disconnected);
            }
            if started.elapsed() >= SHAPE_SEND_TIMEOUT {
                return Err(ObstacleError::Busy(SHAPE_SEND_TIMEOUT));
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }

    fn add_shape(
        &mut self,
        id: u32,
        kind: ShapeKind,
        size: [f64; 4],
        pose: PoseMsg,
        points: &[[f64; 3]],
    ) -> Result<u64, ObstacleError> {
        let pose = checked_pose(id, &pose)?;
        if points.len() > MAX_CLOUD_POINTS {
            return Err(ObstacleError::Capacity {
                found: points.len(),
                capacity: MAX_CLOUD_POINTS,
            });
        }
        let seq = self.shape_seq;
        let cmd = ShapeCommand {
            seq,
            op: ShapeOp::Replace as u32,
            id,
            kind: kind as u32,
            reserved: 0,
            size,
            pose,
        };
        if !self.ensure_connected() {
            return Err(ObstacleError::Disconnected);
        }
        self.send_shape(cmd, points)?;
        self.shape_seq += 1;
        self.known_ids.insert(id);
        self.shapes.retain(|(c, _)| c.id != id);
        self.shapes.push((cmd, points.to_vec()));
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

    /// Removes an obstacle this client added.
    ///
    /// # Errors
    /// [`ObstacleError::UnknownId`] or [`ObstacleError::Disconnected`].
    pub fn remove_obstacle(&mut self, id: u32) -> Result<u64, ObstacleError> {
        if !self.known_ids.contains(&id) {
            return Err(ObstacleError::UnknownId(id));
        }
        let seq = self.shape_seq;
        let cmd = ShapeCommand {
            seq,
            op: ShapeOp::Remove as u32,
            id,
            ..ShapeCommand::default()
        };
        if !self.ensure_connected() {
            return Err(ObstacleError::Disconnected);
        }
        self.send_shape(cmd, &[])?;
        self.shape_seq += 1;
        self.known_ids.remove(&id);
        self.shapes.retain(|(c, _)| c.id != id);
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
            if !self.known_ids.contains(id) {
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
        self.ports
            .transforms
            .send_copy(msg)
            .map_err(|_| ObstacleError::Disconnected)?;
        let _ = self
            .ports
            .wake
            .notify_with_custom_event_id(EventId::new(wake::TRANSFORMS));
        self.transforms_seq += 1;
        // Remember the pose for re-adding after a reconnect.
        for sent in msg.poses() {
            if let Some((c, _)) = self.shapes.iter_mut().find(|(c, _)| c.id == sent.id) {
                c.pose = sent.pose;
            }
        }
        Ok(())
    }
}

/// An identifier unique among the clients of a host: process id, a per-process counter and
/// the connect time.
fn new_client_id() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    (u64::from(std::process::id()) << 40) ^ (n << 32) ^ (monotonic_ns() & 0xFFFF_FFFF) | 1
}

/// An obstacle's pose, normalised, or the reason it is refused.
fn checked_pose(id: u32, p: &PoseMsg) -> Result<PoseMsg, ObstacleError> {
    p.normalized().map_err(|_| ObstacleError::Invalid {
        id,
        reason: "pose is not finite, beyond 1e6 m, or its quaternion is zero",
    })
}
