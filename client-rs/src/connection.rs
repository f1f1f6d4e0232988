//! One live connection to a service process: its node and ports, whether that process still
//! runs, reopening everything when it restarted, and sending a shape command until the
//! service has taken it.

use std::time::{Duration, Instant};

use cik_schemas::{ServiceKind, ServiceName, ShapeCommand, Status};
use iceoryx2::prelude::*;

use crate::error::{ConnectError, ObstacleError};
use crate::ports::{Ports, S, new_node, service_name};

/// How long a shape command may wait for room in the service's queue.
pub const SHAPE_SEND_TIMEOUT: Duration = Duration::from_secs(2);

/// The node and ports of one connection to the instance `name`.
pub(crate) struct Connection {
    /// The node the ports belong to (they live as long as it does).
    _node: Node<S>,
    name: ServiceName,
    pub(crate) ports: Ports,
    timeout: Duration,
}

impl Connection {
    /// Connects to instance `name`, waiting up to `timeout` for its first samples; returns
    /// the connection with the service's first status.
    pub(crate) fn open(
        name: ServiceName,
        timeout: Duration,
    ) -> Result<(Self, Status), ConnectError> {
        // The node first: its creation cleans what dead processes left.
        let node = new_node()?;
        let (ports, status) = Ports::open(&node, &name, timeout)?;
        let connection = Self {
            _node: node,
            name,
            ports,
            timeout,
        };
        Ok((connection, status))
    }

    /// Opens the instance afresh (a new node cleans what a dead service left) and, if that
    /// succeeds, replaces this connection; returns the new service's first status.
    pub(crate) fn reopen(&mut self) -> Option<Status> {
        let (fresh, status) = Self::open(self.name.clone(), self.timeout).ok()?;
        *self = fresh;
        Some(status)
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

    /// Whether the service still exists according to iceoryx2 (its node's liveness, which
    /// also tells a killed but not yet reaped process). Reads iceoryx2's files: hundreds of
    /// microseconds.
    pub(crate) fn service_exists(&self) -> bool {
        let Ok(name) = service_name(&self.name, ServiceKind::Version) else {
            return false;
        };
        matches!(
            S::does_exist(
                &name,
                Config::global_config(),
                MessagingPattern::PublishSubscribe
            ),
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
            if !self.process_alive() {
                return Err(ObstacleError::Disconnected);
            }
            if started.elapsed() >= SHAPE_SEND_TIMEOUT {
                return Err(ObstacleError::Busy(SHAPE_SEND_TIMEOUT));
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
}
