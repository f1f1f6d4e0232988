//! The client: one connection to a service instance with its goal numbering, its view of
//! the robot and the service's status, and automatic reconnection when the service restarts.
//! Goals and waits are in `round_trip.rs`, obstacles in `obstacle.rs`.

use std::time::Duration;

use cik_schemas::{ServiceName, Solution, Status};
use iceoryx2::prelude::{LogLevel, set_log_level};

use crate::connection::{Connection, Reach};
use crate::error::ConnectError;
use crate::robot::RobotDescription;
use crate::shape_cache::ShapeCache;
use cik_rt::monotonic_ns;

/// Send times remembered for `wait_for_goal` (the last this many goals).
pub(crate) const SENT_RING: usize = 64;

/// A connection to a CollisionIK service instance.
///
/// Ports are iceoryx2's thread-safe kind, so a `Client` is `Send + Sync`. When the service
/// restarts (a new process id in its version topic) or vanishes, the next call reconnects;
/// the goal numbering continues, so sequence numbers stay unique.
pub struct Client {
    pub(crate) connection: Connection,
    robot: RobotDescription,
    pub(crate) next_seq: u64,
    pub(crate) shape_seq: u64,
    pub(crate) transforms_seq: u64,
    pub(crate) latest: Option<Solution>,
    pub(crate) shapes: ShapeCache,
    pub(crate) spin: Duration,
    client_id: u64,
    /// `(seq, sent_ns)` of the last [`SENT_RING`] goals, at `seq % SENT_RING`.
    pub(crate) sent_ns: [(u64, u64); SENT_RING],
}

impl std::fmt::Debug for Client {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Client")
            .field("instance", &self.instance())
            .field("robot", &self.robot.name)
            .finish_non_exhaustive()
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

    /// Connects, waiting up to `timeout` for the service to answer. With `$CIK_REMOTE` set
    /// (see [`REMOTE_ENV`](crate::REMOTE_ENV)) the service is taken as remote, as by
    /// [`Client::connect_remote_with_timeout`].
    ///
    /// # Errors
    /// As [`Client::connect`].
    pub fn connect_with_timeout(instance: &str, timeout: Duration) -> Result<Self, ConnectError> {
        Self::open(instance, timeout, Reach::from_env())
    }

    /// Connects to the instance `instance` served in this process's domain by `cik-tunnel`
    /// from another host or domain (1 s to answer). The service's liveness is then its
    /// status heartbeat: when nothing is heard from it for
    /// [`REMOTE_SILENCE`](crate::REMOTE_SILENCE) (the tunnel or the service died, or the
    /// link broke), calls fail with their `Disconnected` error instead of waiting, and the
    /// client reconnects once the status flows again.
    ///
    /// # Errors
    /// As [`Client::connect`].
    pub fn connect_remote(instance: &str) -> Result<Self, ConnectError> {
        Self::connect_remote_with_timeout(instance, Duration::from_secs(1))
    }

    /// [`Client::connect_remote`], waiting up to `timeout` for the service to answer.
    ///
    /// # Errors
    /// As [`Client::connect`].
    pub fn connect_remote_with_timeout(
        instance: &str,
        timeout: Duration,
    ) -> Result<Self, ConnectError> {
        Self::open(instance, timeout, Reach::Remote)
    }

    fn open(instance: &str, timeout: Duration, reach: Reach) -> Result<Self, ConnectError> {
        set_log_level(LogLevel::Error);
        let name = ServiceName::new(instance)
            .map_err(|_| ConnectError::InvalidInstance(instance.to_string()))?;
        let (connection, status) = Connection::open(name, timeout, reach)?;
        Ok(Self {
            connection,
            robot: RobotDescription::from_wire(&status.robot),
            next_seq: 1,
            shape_seq: 1,
            transforms_seq: 1,
            latest: None,
            shapes: ShapeCache::default(),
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
        self.connection.name().instance()
    }

    /// The robot the service solves for.
    #[must_use]
    pub fn robot_info(&self) -> &RobotDescription {
        &self.robot
    }

    /// The latest status (robot description and loop statistics).
    pub fn stats(&mut self) -> Option<Status> {
        Some(self.connection.status())
    }

    /// Whether the service we are connected to is still the one running; reconnects if it
    /// restarted or vanished (re-sending every obstacle this client added). Returns whether
    /// the connection is usable.
    pub fn ensure_connected(&mut self) -> bool {
        let restarted = self.connection.restarted();
        // On every call (every goal): one `kill(pid, 0)` system call, about a microsecond (or
        // a receive on the status topic, for a remote service). The thorough check, which
        // reads iceoryx2's files (hundreds of microseconds), runs only when a wait times out
        // (`service_exists`).
        if !restarted && self.connection.alive() {
            return true;
        }
        self.reconnect()
    }

    /// Whether the service still exists according to iceoryx2 (which also tells a killed but
    /// not yet reaped process); reconnects if not.
    pub(crate) fn service_exists(&mut self) -> bool {
        (self.connection.service_exists() && self.ensure_connected()) || self.reconnect()
    }

    /// Opens the instance afresh and sends every obstacle again; whether that worked.
    pub(crate) fn reconnect(&mut self) -> bool {
        let Some(status) = self.connection.reopen() else {
            return false;
        };
        self.robot = RobotDescription::from_wire(&status.robot);
        self.latest = None;
        self.shapes.replay(&mut self.connection);
        true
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
