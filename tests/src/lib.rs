//! Shared helpers of the end-to-end tests: the robots, the real `cik-service` started through
//! `cik_client::ServiceProcess` on a unique instance name, a watchdog, and the output
//! invariants every test checks.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use cik_client::{RobotDescription, ServiceProcess, Solution};
use cik_engine::glam::DVec3;

/// The repository's `robots/` folder.
#[must_use]
pub fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

/// Names of every robot folder in `robots/`, sorted.
#[must_use]
pub fn robot_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(robots_dir())
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| e.path().join(cik_engine::CONFIG_FILE).is_file())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// A unique instance name for one test.
#[must_use]
pub fn unique_instance(tag: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "t{}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed),
        tag
    )
}

/// Starts the real `cik-service` with `args` on a fresh instance whose name carries `tag`
/// (the binary as [`ServiceProcess`] finds it: `$CIK_SERVICE_BIN`, which tests/run.sh sets,
/// else beside the test binaries, else on PATH); stopped when dropped.
///
/// # Panics
/// If it does not start; the message names the binary and holds the service's last words.
#[must_use]
pub fn start_service(tag: &str, args: &[&str]) -> ServiceProcess {
    start_service_as(&unique_instance(tag), args)
}

/// The `cik-service` binary, found as [`ServiceProcess`] finds it, for tests that run it
/// themselves (`--describe`, reading its log).
///
/// # Panics
/// If there is none; the message says where it looked.
#[must_use]
pub fn service_bin() -> PathBuf {
    cik_client::service_binary().unwrap_or_else(|e| panic!("{e}"))
}

/// [`start_service`] under a given instance name.
///
/// # Panics
/// As [`start_service`].
#[must_use]
pub fn start_service_as(instance: &str, args: &[&str]) -> ServiceProcess {
    ServiceProcess::builder()
        .instance(instance)
        .args(args)
        .start()
        .unwrap_or_else(|e| panic!("starting cik-service: {e}"))
}

/// Runs `f` on a thread and fails the test if it takes longer than `limit` (a watchdog for
/// tests that talk to another process).
///
/// # Panics
/// On timeout, or if `f` panics.
pub fn with_timeout<T: Send + 'static>(
    limit: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(limit) {
        Ok(v) => {
            let _ = handle.join();
            v
        }
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => match handle.join() {
            Err(p) => std::panic::resume_unwind(p),
            Ok(()) => panic!("test body ended without a result"),
        },
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
            panic!("test exceeded its {limit:?} watchdog")
        }
    }
}

/// Checks the output invariants: finite, within joint limits, and each joint step within
/// `v_max * dt_max` of the previous solution.
///
/// # Panics
/// On any violation, naming the joint.
pub fn check_solution(
    robot: &RobotDescription,
    prev: Option<&Solution>,
    s: &Solution,
    dt_max_s: f64,
) {
    let q = s.q();
    assert_eq!(q.len(), robot.dof(), "solution has {} joints", q.len());
    for (i, v) in q.iter().enumerate() {
        assert!(v.is_finite(), "joint {i} is not finite");
        assert!(
            *v >= robot.lower[i] - 1e-12 && *v <= robot.upper[i] + 1e-12,
            "joint {i} = {v} outside [{}, {}]",
            robot.lower[i],
            robot.upper[i]
        );
        if let Some(p) = prev {
            let step = (v - p.q()[i]).abs();
            let bound = robot.velocity[i] * dt_max_s * (s.cycle - p.cycle).max(1) as f64;
            assert!(
                step <= bound + 1e-9,
                "joint {i} stepped {step} rad, more than {bound}"
            );
        }
    }
}

/// Sweeps obstacle `id` (added by the caller at `from`) along +y in 800 steps of 1 mm, one
/// per solution (so a stall of this host holds the obstacle instead of making it jump),
/// checking every solution of a service at `rate_hz` and that none reports a penetration.
/// Returns the smallest `min_distance_m` seen.
///
/// # Panics
/// On a refused move, a missing solution, a violated invariant or a penetration.
pub fn sweep_along_y(
    client: &mut cik_client::Client,
    id: u32,
    from: [f64; 3],
    rate_hz: f64,
) -> f64 {
    let robot = client.robot_info().clone();
    let mut prev: Option<Solution> = None;
    let mut closest = f64::INFINITY;
    for k in 0..800 {
        let y = from[1] + 0.001 * f64::from(k);
        client.move_obstacle(id, at([from[0], y, from[2]])).unwrap();
        let s = client.wait_solution(Duration::from_secs(1)).unwrap();
        check_solution(&robot, prev.as_ref(), &s, 1.0 / rate_hz);
        if s.min_distance_m.is_finite() {
            closest = closest.min(s.min_distance_m);
        }
        assert!(
            s.min_distance_m >= 0.0,
            "penetration of {} m",
            s.min_distance_m
        );
        prev = Some(s);
    }
    closest
}

/// Polls the service's status until `done` holds of its loop statistics (statuses come about
/// once a second).
///
/// # Panics
/// If `done` does not hold within `timeout`.
pub fn wait_stats(
    client: &mut cik_client::Client,
    timeout: Duration,
    done: impl Fn(&cik_schemas::LoopStats) -> bool,
) -> cik_schemas::LoopStats {
    wait_status(client, timeout, |s| done(&s.stats)).stats
}

/// Polls the service's status until `done` holds (statuses come about once a second).
///
/// # Panics
/// If `done` does not hold within `timeout`.
pub fn wait_status(
    client: &mut cik_client::Client,
    timeout: Duration,
    done: impl Fn(&cik_client::Status) -> bool,
) -> cik_client::Status {
    let found = poll_until(timeout, Duration::from_millis(20), || client.stats(), done);
    found.unwrap_or_else(|last| {
        panic!(
            "status condition not met within {timeout:?}: {:?}",
            last.map(|s| s.stats)
        )
    })
}

/// Reads `read` every `every` until it returns a value for which `done` holds, and returns
/// it; `Err` with the last value read once `timeout` has passed.
///
/// # Errors
/// The last value read (if any) when `done` did not hold within `timeout`.
pub fn poll_until<T>(
    timeout: Duration,
    every: Duration,
    mut read: impl FnMut() -> Option<T>,
    done: impl Fn(&T) -> bool,
) -> Result<T, Option<T>> {
    let deadline = Instant::now() + timeout;
    loop {
        let value = read();
        if let Some(v) = value.as_ref()
            && done(v)
        {
            return Ok(value.expect("checked above"));
        }
        if Instant::now() >= deadline {
            return Err(value);
        }
        std::thread::sleep(every);
    }
}

/// A bare iceoryx2 node, for writing samples to the service directly (past the client's
/// checks, as a buggy or hostile peer would).
///
/// # Panics
/// If iceoryx2 cannot create a node.
#[must_use]
pub fn raw_node() -> iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service> {
    use iceoryx2::prelude::*;
    NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .expect("an iceoryx2 node")
}

/// The iceoryx2 service name of topic `kind` of `instance`.
///
/// # Panics
/// If `instance` is not a valid instance name.
#[must_use]
pub fn topic(instance: &str, kind: cik_schemas::ServiceKind) -> iceoryx2::prelude::ServiceName {
    let name = cik_schemas::ServiceName::new(instance).expect("a valid instance name");
    name.topic(kind)
        .as_str()
        .try_into()
        .expect("a valid service name")
}

/// A publisher of raw goal samples on the instance's goal topic (past the client's checks).
///
/// # Panics
/// If the goal service is not there or has no room for another publisher.
#[must_use]
pub fn goal_publisher(
    node: &iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    instance: &str,
) -> iceoryx2::port::publisher::Publisher<iceoryx2::prelude::ipc::Service, cik_schemas::Goal, ()> {
    node.service_builder(&topic(instance, cik_schemas::ServiceKind::Goal))
        .publish_subscribe::<cik_schemas::Goal>()
        .open()
        .expect("the goal service")
        .publisher_builder()
        .create()
        .expect("a goal publisher")
}

/// A publisher of raw shape commands (header `ShapeCommand`, slice of points, up to 64 to
/// start with) on the instance's obstacle-shapes topic, past the client's checks.
///
/// # Panics
/// If the shapes service is not there or has no room for another publisher.
#[must_use]
pub fn shape_publisher(
    node: &iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    instance: &str,
) -> iceoryx2::port::publisher::Publisher<
    iceoryx2::prelude::ipc::Service,
    [[f64; 3]],
    cik_schemas::ShapeCommand,
> {
    node.service_builder(&topic(instance, cik_schemas::ServiceKind::ObstacleShapes))
        .publish_subscribe::<[[f64; 3]]>()
        .user_header::<cik_schemas::ShapeCommand>()
        .open()
        .expect("the obstacle-shapes service")
        .publisher_builder()
        .initial_max_slice_len(64)
        .create()
        .expect("a shape publisher")
}

/// A notifier on the service's wake event.
///
/// # Panics
/// If the service's event does not exist.
#[must_use]
pub fn wake_notifier(
    node: &iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    instance: &str,
) -> iceoryx2::port::notifier::Notifier<iceoryx2::prelude::ipc::Service> {
    event_notifier(node, instance, cik_schemas::ServiceKind::Wake)
}

/// A notifier on the instance's event service `kind` (as a client would hold it).
///
/// # Panics
/// If the event service is not there.
#[must_use]
pub fn event_notifier(
    node: &iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    instance: &str,
    kind: cik_schemas::ServiceKind,
) -> iceoryx2::port::notifier::Notifier<iceoryx2::prelude::ipc::Service> {
    node.service_builder(&topic(instance, kind))
        .event()
        .open()
        .expect("the event service")
        .notifier_builder()
        .create()
        .expect("a notifier")
}

/// [`check_solution`] without a previous solution: finite and within the joint limits of the
/// robot `client` is connected to.
///
/// # Panics
/// On any violation.
pub fn check(client: &cik_client::Client, s: &Solution) {
    check_solution(client.robot_info(), None, s, 0.0);
}

/// Largest difference between two configurations, joint by joint (rad or m).
#[must_use]
pub fn max_joint_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The identity quaternion, `[x, y, z, w]`.
pub const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

/// A pose at `p` (m, base frame) without rotation.
#[must_use]
pub fn at(p: [f64; 3]) -> cik_client::PoseMsg {
    cik_client::PoseMsg {
        position_m: p,
        quaternion_xyzw: IDENTITY,
    }
}

/// Sends signal `sig` (e.g. `libc::SIGSTOP`) to the service's process.
///
/// # Panics
/// If the signal cannot be sent (the process is gone).
pub fn signal(service: &ServiceProcess, sig: i32) {
    let pid = i32::try_from(service.pid()).expect("pid fits");
    // SAFETY: kill() with a pid we spawned and a valid signal number has no memory effects.
    #[allow(unsafe_code)]
    let rc = unsafe { libc::kill(pid, sig) };
    assert_eq!(
        rc,
        0,
        "kill({pid}, {sig}): {}",
        std::io::Error::last_os_error()
    );
}

/// The `share/example-robot-data` folder of the example-robot-data package (PyPI: vendor URDFs
/// with collision meshes and SRDFs, e.g. `robots/ur_description/urdf/ur5_robot.urdf`), from
/// `$CIK_EXAMPLE_ROBOT_DATA` (tests/run.sh sets it after installing the package into its venv).
///
/// `None` when it is not set, so that `cargo test` on a machine without the package still runs
/// everything else; the caller then returns early and says so.
///
/// # Panics
/// When `$CIK_REQUIRE_EXAMPLE_ROBOT_DATA` is set (tests/run.sh sets it) and the folder is
/// missing: under the test command a test that needs the package never passes without it.
#[must_use]
pub fn example_robot_data() -> Option<PathBuf> {
    let dir = std::env::var_os("CIK_EXAMPLE_ROBOT_DATA").map(PathBuf::from);
    let found = dir.filter(|d| d.join("robots").is_dir());
    if found.is_none() {
        assert!(
            std::env::var_os("CIK_REQUIRE_EXAMPLE_ROBOT_DATA").is_none(),
            "example-robot-data is required ($CIK_REQUIRE_EXAMPLE_ROBOT_DATA) but \
             $CIK_EXAMPLE_ROBOT_DATA does not name its share/example-robot-data folder"
        );
        eprintln!(
            "example-robot-data not found ($CIK_EXAMPLE_ROBOT_DATA unset): this test checks \
             nothing here; tests/run.sh installs the package and runs it"
        );
    }
    found
}

/// A robot's link capsules as the engine builds them, placed by its own forward kinematics: the
/// independent check of the distances and tips the service reports.
pub struct ArmCapsules {
    solver: cik_engine::Solver,
    kin: cik_engine::Kinematics,
}

impl std::fmt::Debug for ArmCapsules {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ArmCapsules")
            .field("capsules", &self.solver.scene().capsules().len())
            .finish_non_exhaustive()
    }
}

impl ArmCapsules {
    /// The capsules of `robots/<name>`.
    ///
    /// # Panics
    /// If the robot does not load.
    #[must_use]
    pub fn of(name: &str) -> Self {
        let robot = cik_engine::Robot::from_dir(&robots_dir().join(name)).expect("the robot loads");
        let solver = cik_engine::Solver::for_robot(&robot, cik_engine::SolverSettings::default())
            .expect("a solver");
        let kin = cik_engine::Kinematics::new(solver.model());
        Self { solver, kin }
    }

    /// Each capsule's segment ends (base frame) and radius (m) at configuration `q`.
    ///
    /// # Panics
    /// If `q` does not have one value per joint.
    pub fn segments(&mut self, q: &[f64]) -> Vec<(DVec3, DVec3, f64)> {
        let model = self.solver.model();
        self.kin.update(model, q).expect("one value per joint");
        self.solver
            .scene()
            .capsules()
            .iter()
            .map(|c| {
                let (a, b) = c.world_segment(self.kin.link_pose(c.link));
                (a, b, c.radius_m)
            })
            .collect()
    }

    /// The first chain's tip position (m) at `q`.
    ///
    /// # Panics
    /// If `q` does not have one value per joint.
    pub fn tip_m(&mut self, q: &[f64]) -> DVec3 {
        let model = self.solver.model();
        self.kin.update(model, q).expect("one value per joint");
        self.kin.link_pose(model.chains()[0].tip).translation
    }

    /// Smallest distance (m) from a sphere at `centre` of `radius_m` to a link capsule at
    /// `q`; negative means overlap.
    pub fn sphere_distance_m(&mut self, q: &[f64], centre: DVec3, radius_m: f64) -> f64 {
        self.segments(q)
            .into_iter()
            .map(|(a, b, r)| {
                let (_, p) = cik_engine::closest_on_segment(a, b, centre);
                (p - centre).length() - r - radius_m
            })
            .fold(f64::INFINITY, f64::min)
    }
}
