//! One live connection to a service process: its node and ports, whether that process still
//! runs (its process id on this host, or for a remote service its status heartbeat),
//! reopening everything when it restarted, and sending a shape command until the service has
//! taken it.

use std::time::{Duration, Instant};

use cik_schemas::{ServiceKind, ServiceName, ShapeCommand, Status, process_config};
use iceoryx2::prelude::*;

use crate::error::{ConnectError, ObstacleError};
use crate::ports::{Ports, S, new_node, service_name};

/// How long a shape command may wait for room in the service's queue.
pub const SHAPE_SEND_TIMEOUT: Duration = Duration::from_secs(2);

/// How long a remote service (one reached through `cik-tunnel`) may stay silent before it
/// counts as gone: the service publishes its status about once a second, so this is three
/// heartbeats missed (or a network stall that long).
pub const REMOTE_SILENCE: Duration = Duration::from_secs(3);

/// The environment variable that makes [`Client::connect`](crate::Client::connect) treat the
/// service as remote (any value but empty or `0`): for a program run unmodified on a host
/// whose `cik-tunnel` carries the service's topics.
pub const REMOTE_ENV: &str = "CIK_REMOTE";

/// How the liveness of the service is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Reach {
    /// On this host: its process id (`kill(pid, 0)`) and iceoryx2's node liveness.
    Local,
    /// Through a tunnel: a status heard within [`REMOTE_SILENCE`].
    Remote,
}

impl Reach {
    /// [`Reach::Remote`] when `$CIK_REMOTE` asks for it.
    pub(crate) fn from_env() -> Self {
        match std::env::var(REMOTE_ENV) {
            Ok(v) if !v.is_empty() && v != "0" => Self::Remote,
            _ => Self::Local,
        }
    }
}

/// The node and ports of one connection to the instance `name`.
pub(crate) struct Connection {
    /// The node the ports belong to (they live as long as it does).
    _node: Node<S>,
    name: ServiceName,
    pub(crate) ports: Ports,
    timeout: Duration,
    reach: Reach,
    /// The newest status received, and when it was published, in this host's time.
    status: Status,
    heard: Option<Instant>,
    /// The least (receipt time - publication time) seen, ns: the clocks' offset plus the
    /// quickest delivery. A status that waited in the queue shows its wait above it.
    least_offset_ns: i128,
    /// A remote service fell silent since this connection opened: it counts as gone until a
    /// reconnect (which sends every obstacle again, in case a command was lost with the link).
    lapsed: bool,
}

impl Connection {
    /// Connects to instance `name`, waiting up to `timeout` for its first samples; returns
    /// the connection with the service's first status.
    pub(crate) fn open(
        name: ServiceName,
        timeout: Duration,
        reach: Reach,
    ) -> Result<(Self, Status), ConnectError> {
        // The node first: its creation cleans what dead processes left.
        let node = new_node(process_config().map_err(ConnectError::Domain)?)?;
        let (ports, status) = Ports::open(&node, &name, timeout)?;
        let mut connection = Self {
            _node: node,
            name,
            ports,
            timeout,
            reach,
            status,
            heard: None,
            least_offset_ns: i128::MAX,
            lapsed: false,
        };
        connection.note_status(status);
        Ok((connection, status))
    }

    /// Opens the instance afresh (a new node cleans what a dead service left) and, if that
    /// succeeds, replaces this connection; returns the new service's first status.
    ///
    /// A remote service must also be alive: a new subscriber is handed the last status as
    /// history even when nothing has been heard since, so when it is the same service (same
    /// process id) the clocks' offset measured so far dates that status, and a silent service
    /// is not mistaken for a live one.
    pub(crate) fn reopen(&mut self) -> Option<Status> {
        let (mut fresh, status) = Self::open(self.name.clone(), self.timeout, self.reach).ok()?;
        if self.reach == Reach::Remote {
            if status.pid == self.status.pid {
                fresh.least_offset_ns = fresh.least_offset_ns.min(self.least_offset_ns);
                fresh.heard = None;
                fresh.note_status(status);
            }
            if !fresh.alive() {
                return None;
            }
        }
        *self = fresh;
        Some(status)
    }

    /// The newest status (receiving what has arrived).
    pub(crate) fn status(&mut self) -> Status {
        while let Ok(Some(s)) = self.ports.status.receive() {
            self.note_status(*s);
        }
        self.status
    }

    /// Takes `s` as the newest status. When it was published counts for the liveness, not
    /// when it was read: a status that waited in the queue while nobody looked (the service
    /// or the tunnel may have died since) is as old as its wait. The wait is measured against
    /// the quickest delivery seen, so the two hosts' clocks need not agree.
    fn note_status(&mut self, s: Status) {
        let now = Instant::now();
        let offset_ns = i128::from(cik_rt::monotonic_ns()) - i128::from(s.published_ns);
        self.least_offset_ns = self.least_offset_ns.min(offset_ns);
        let waited_ns = u64::try_from(offset_ns - self.least_offset_ns).unwrap_or(u64::MAX);
        // Too old to express as an Instant: never heard.
        let published = now.checked_sub(Duration::from_nanos(waited_ns));
        self.status = s;
        self.heard = self.heard.max(published);
    }

    /// Whether the service counts as running: for a local one, whether its process exists
    /// ([`Connection::process_alive`]); for a remote one, whether its status was heard within
    /// [`REMOTE_SILENCE`] (the process id names a process of another host), and has not
    /// fallen silent since the connection opened.
    pub(crate) fn alive(&mut self) -> bool {
        match self.reach {
            Reach::Local => self.process_alive(),
            Reach::Remote => {
                self.status();
                let fresh = self.heard.is_some_and(|t| t.elapsed() < REMOTE_SILENCE);
                self.lapsed = self.lapsed || !fresh;
                !self.lapsed
            }
        }
    }

    /// The instance.
    pub(crate) fn name(&self) -> &ServiceName {
        &self.name
    }

    /// Whether a new service process announced itself on the version topic.
    pub(crate) fn restarted(&mut self) -> bool {
        let mut restarted = false;
        while let Ok(Some(v)) = self.ports.version.receive() {
            if v.pid != self.ports.service_pid {
                restarted = true;
            }
        }
        restarted
    }

    /// Whether the service's process exists (one `kill(pid, 0)`, about a microsecond; it may
    /// be a zombie: see [`Connection::service_exists`]).
    pub(crate) fn process_alive(&self) -> bool {
        i32::try_from(self.ports.service_pid)
            .ok()
            .filter(|pid| *pid > 0)
            .is_some_and(cik_rt::process_alive)
    }

    /// Whether the service still exists: for a local one according to iceoryx2 (its node's
    /// liveness, which also tells a killed but not yet reaped process; reads iceoryx2's
    /// files: hundreds of microseconds), for a remote one [`Connection::alive`].
    pub(crate) fn service_exists(&mut self) -> bool {
        if self.reach == Reach::Remote {
            return self.alive();
        }
        let (Ok(name), Ok(config)) = (
            service_name(&self.name, ServiceKind::Version),
            process_config(),
        ) else {
            return false;
        };
        matches!(
            S::does_exist(&name, config, MessagingPattern::PublishSubscribe),
            Ok(true)
        )
    }

    /// Sends one shape command and wakes the service's shape worker. A command is state, so
    /// it is sent again until the worker's queue has taken it: a send reaches no queue while
    /// that queue is full, and also while the worker's side of a new connection is being set
    /// up. Gives up after [`SHAPE_SEND_TIMEOUT`].
    pub(crate) fn send_shape(
        &mut self,
        cmd: ShapeCommand,
        points: &[[f64; 3]],
    ) -> Result<(), ObstacleError> {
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
            if !self.alive() {
                return Err(ObstacleError::Disconnected);
            }
            if started.elapsed() >= SHAPE_SEND_TIMEOUT {
                return Err(ObstacleError::Busy(SHAPE_SEND_TIMEOUT));
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
}
