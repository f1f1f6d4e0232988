//! The iceoryx2 ports of one connection to a service instance: opening every topic and event
//! of the instance with one error mapping, and waiting for a topic's first sample.

use std::fmt::Debug;
use std::time::{Duration, Instant};

use cik_schemas::{
    Goal, ObstacleTransforms, SCHEMA_VERSION, SchemaVersionMsg, ServiceKind, ServiceName,
    ShapeCommand, Solution, Status,
};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use crate::error::ConnectError;

/// The iceoryx2 service type of every port of the client: the thread-safe kind.
pub(crate) type S = ipc_threadsafe::Service;

/// The ports of one connection.
#[derive(Debug)]
pub(crate) struct Ports {
    pub(crate) version: Subscriber<S, SchemaVersionMsg, ()>,
    pub(crate) goal: Publisher<S, Goal, ()>,
    pub(crate) transforms: Publisher<S, ObstacleTransforms, ()>,
    pub(crate) shapes: Publisher<S, [[f64; 3]], ShapeCommand>,
    pub(crate) solution: Subscriber<S, Solution, ()>,
    pub(crate) status: Subscriber<S, Status, ()>,
    pub(crate) wake: Notifier<S>,
    /// Wakes the service's shape worker (never the solver).
    pub(crate) shapes_ready: Notifier<S>,
    pub(crate) ready: Listener<S>,
    /// The process id the service announced on its version topic.
    pub(crate) service_pid: u32,
}

impl Ports {
    /// Opens every port of instance `name`; returns them with the service's first status.
    ///
    /// Once the version topic has shown a live service, a `DoesNotExist` of one of its other
    /// services is transient (iceoryx2 can report one while another process cleans up after
    /// a dead node, iceoryx2 #1578): the ports are opened again until the deadline instead of
    /// calling the service absent.
    pub(crate) fn open(
        node: &Node<S>,
        name: &ServiceName,
        timeout: Duration,
    ) -> Result<(Self, Status), ConnectError> {
        let deadline = Instant::now() + timeout;
        loop {
            let mut live = false;
            match Self::open_once(node, name, deadline, &mut live) {
                Err(ConnectError::ServiceAbsent(_)) if live && Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(10));
                }
                opened => return opened,
            }
        }
    }

    /// One attempt of [`Ports::open`]; sets `live` once the service's version was read.
    fn open_once(
        node: &Node<S>,
        name: &ServiceName,
        deadline: Instant,
        live: &mut bool,
    ) -> Result<(Self, Status), ConnectError> {
        let open = Opener { node, name };
        let timed_out = || ConnectError::Timeout(name.instance().to_string());
        let version = open.subscriber::<SchemaVersionMsg>(ServiceKind::Version)?;
        let v = receive_until(&version, deadline, |_| true).ok_or_else(timed_out)?;
        if v.version != SCHEMA_VERSION {
            return Err(ConnectError::SchemaMismatch {
                instance: name.instance().to_string(),
                client: SCHEMA_VERSION,
                service: v.version,
            });
        }
        *live = true;
        let goal = open.publisher::<Goal>(ServiceKind::Goal)?;
        let transforms = open.publisher::<ObstacleTransforms>(ServiceKind::ObstacleTransforms)?;
        let shapes_kind = ServiceKind::ObstacleShapes;
        let shapes_service = open.builder(shapes_kind)?;
        let shapes = open
            .opened(
                shapes_kind,
                shapes_service
                    .publish_subscribe::<[[f64; 3]]>()
                    .user_header::<ShapeCommand>()
                    .open(),
            )?
            .publisher_builder()
            .initial_max_slice_len(4096)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            // The service's queue never overwrites a shape command, and a send to a full
            // queue delivers nothing (no waiting inside iceoryx2): `send_shape` sends again
            // until the command is taken.
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(port_err(shapes_kind))?;
        let solution = open.subscriber::<Solution>(ServiceKind::Solution)?;
        let status = open.subscriber::<Status>(ServiceKind::Status)?;
        // The client notifies `wake` and `shapes-ready` and listens on `solution-ready`.
        let wake = open.notifier(ServiceKind::Wake)?;
        let shapes_ready = open.notifier(ServiceKind::ShapesReady)?;
        let ready = open
            .event(ServiceKind::SolutionReady)?
            .listener_builder()
            .create()
            .map_err(port_err(ServiceKind::SolutionReady))?;
        let first_status = receive_until(&status, deadline, |_| true).ok_or_else(timed_out)?;
        let ports = Self {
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
        };
        Ok((ports, first_status))
    }
}

/// Opens the services of one instance, each failure mapped to a [`ConnectError`] the same
/// way: a service that does not exist means the instance is absent.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Opener<'a> {
    pub(crate) node: &'a Node<S>,
    pub(crate) name: &'a ServiceName,
}

impl Opener<'_> {
    /// The builder of the service of `kind`.
    pub(crate) fn builder(
        &self,
        kind: ServiceKind,
    ) -> Result<iceoryx2::service::builder::Builder<S>, ConnectError> {
        Ok(self.node.service_builder(&service_name(self.name, kind)?))
    }

    /// The outcome of opening the publish-subscribe service of `kind`.
    pub(crate) fn opened<F>(
        &self,
        kind: ServiceKind,
        opened: Result<F, PublishSubscribeOpenError>,
    ) -> Result<F, ConnectError> {
        opened.map_err(|e| match e {
            PublishSubscribeOpenError::DoesNotExist => {
                ConnectError::ServiceAbsent(self.name.instance().to_string())
            }
            e => port_err(kind)(e),
        })
    }

    /// Opens the publish-subscribe service of `kind` with payload `T`.
    fn pubsub<T: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<publish_subscribe::PortFactory<S, T, ()>, ConnectError> {
        self.opened(kind, self.builder(kind)?.publish_subscribe::<T>().open())
    }

    /// A publisher on the publish-subscribe service of `kind`.
    fn publisher<T: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<Publisher<S, T, ()>, ConnectError> {
        self.pubsub::<T>(kind)?
            .publisher_builder()
            .create()
            .map_err(port_err(kind))
    }

    /// A subscriber on the publish-subscribe service of `kind`.
    pub(crate) fn subscriber<T: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<Subscriber<S, T, ()>, ConnectError> {
        self.pubsub::<T>(kind)?
            .subscriber_builder()
            .create()
            .map_err(port_err(kind))
    }

    /// Opens the event service of `kind`.
    fn event(&self, kind: ServiceKind) -> Result<event::PortFactory<S>, ConnectError> {
        self.builder(kind)?.event().open().map_err(|e| match e {
            iceoryx2::service::builder::event::EventOpenError::DoesNotExist => {
                ConnectError::ServiceAbsent(self.name.instance().to_string())
            }
            e => port_err(kind)(e),
        })
    }

    /// A notifier on the event service of `kind`.
    fn notifier(&self, kind: ServiceKind) -> Result<Notifier<S>, ConnectError> {
        self.event(kind)?
            .notifier_builder()
            .create()
            .map_err(port_err(kind))
    }
}

/// iceoryx2's name of the service of `kind` of instance `name`.
pub(crate) fn service_name(
    name: &ServiceName,
    kind: ServiceKind,
) -> Result<iceoryx2::prelude::ServiceName, ConnectError> {
    name.topic(kind)
        .as_str()
        .try_into()
        .map_err(|_| ConnectError::InvalidInstance(name.instance().to_string()))
}

/// Maps iceoryx2's refusal of a port of `kind` to [`ConnectError::Port`].
pub(crate) fn port_err<E: Debug>(kind: ServiceKind) -> impl FnOnce(E) -> ConnectError {
    move |e| ConnectError::Port {
        service: kind.suffix().to_string(),
        reason: format!("{e:?}"),
    }
}

/// Publishes `sample` and wakes the solver with `event` (see [`cik_schemas::wake`]); `false`
/// if the publisher refused (the service is gone).
pub(crate) fn publish_and_wake<T: Copy + Debug + ZeroCopySend>(
    publisher: &Publisher<S, T, ()>,
    wake: &Notifier<S>,
    sample: T,
    event: usize,
) -> bool {
    if publisher.send_copy(sample).is_err() {
        return false;
    }
    // A lost wake-up only delays the sample to the service's next cycle or timeout.
    let _ = wake.notify_with_custom_event_id(EventId::new(event));
    true
}

/// Receives from `sub` until a sample satisfies `accept`, polling every 2 ms; `None` once
/// `deadline` has passed.
pub(crate) fn receive_until<T: Copy + Debug + ZeroCopySend>(
    sub: &Subscriber<S, T, ()>,
    deadline: Instant,
    mut accept: impl FnMut(&T) -> bool,
) -> Option<T> {
    loop {
        while let Ok(Some(sample)) = sub.receive() {
            if accept(&sample) {
                return Some(*sample);
            }
        }
        if Instant::now() >= deadline {
            return None;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// A node of this client's kind: iceoryx2's own signal handling off (the application owns
/// SIGINT and SIGTERM). Creating it removes what dead processes left behind, so that a
/// crashed service is not mistaken for a live one.
/// `config` is the domain's (see [`cik_schemas::domain_config`]).
pub(crate) fn new_node(config: &Config) -> Result<Node<S>, ConnectError> {
    NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .config(config)
        .create::<S>()
        .map_err(|e| ConnectError::Port {
            service: "node".into(),
            reason: format!("{e:?}"),
        })
}
