//! The service's iceoryx2 side: it creates every service of its instance with the QoS the
//! clients then accept, and holds the solver thread's ports.

use anyhow::Context;
use cik_schemas::{
    Goal, ObstacleTransforms, SchemaVersionMsg, ServiceKind, ServiceName, ShapeCommand, Solution,
    Status,
};
use iceoryx2::prelude::*;

/// Most clients publishing goals, transforms or shapes at once.
pub const MAX_CLIENTS: usize = 8;
/// Goal samples buffered between two cycles (more are detected as sequence gaps).
pub const GOAL_BUFFER: usize = 64;

type Pub<T> = iceoryx2::port::publisher::Publisher<ipc::Service, T, ()>;
type Sub<T> = iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()>;

/// Ports of the solver thread.
pub struct SolverPorts {
    pub version: Pub<SchemaVersionMsg>,
    pub goal: Sub<Goal>,
    pub transforms: Sub<ObstacleTransforms>,
    pub solution: Pub<Solution>,
    pub status: Pub<Status>,
    pub wake: iceoryx2::port::listener::Listener<ipc::Service>,
    pub solution_ready: iceoryx2::port::notifier::Notifier<ipc::Service>,
}

impl std::fmt::Debug for SolverPorts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SolverPorts")
    }
}

fn service_name(
    name: &ServiceName,
    kind: ServiceKind,
) -> anyhow::Result<iceoryx2::prelude::ServiceName> {
    let topic = name.topic(kind);
    topic
        .as_str()
        .try_into()
        .with_context(|| format!("service name {topic}"))
}

/// Quality of service of one publish-subscribe service, fixed by the service (its creator);
/// clients open it with whatever it says.
#[derive(Debug, Clone, Copy)]
struct Qos {
    history: usize,
    buffer: usize,
    publishers: usize,
    subscribers: usize,
}

/// Opens or creates the publish-subscribe service of `kind` with `qos`.
fn pubsub<T: std::fmt::Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    name: &ServiceName,
    kind: ServiceKind,
    qos: Qos,
) -> anyhow::Result<
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>,
> {
    node.service_builder(&service_name(name, kind)?)
        .publish_subscribe::<T>()
        .history_size(qos.history)
        .subscriber_max_buffer_size(qos.buffer)
        .max_publishers(qos.publishers)
        .max_subscribers(qos.subscribers)
        .max_nodes(4 * (MAX_CLIENTS + 4))
        .open_or_create()
        .with_context(|| format!("{} service", kind.suffix()))
}

impl SolverPorts {
    /// Creates (or re-opens, after a restart) every service of the instance.
    pub fn create(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let n = MAX_CLIENTS + 4;
        let many = 4 * n;
        let outgoing = |history, buffer| Qos {
            history,
            buffer,
            publishers: 1,
            subscribers: many,
        };
        let incoming = Qos {
            history: 0,
            buffer: GOAL_BUFFER,
            publishers: MAX_CLIENTS,
            subscribers: 2,
        };
        let version = pubsub::<SchemaVersionMsg>(node, name, ServiceKind::Version, outgoing(1, 1))?
            .publisher_builder()
            .create()
            .context("version publisher")?;
        let goal = pubsub::<Goal>(node, name, ServiceKind::Goal, incoming)?
            .subscriber_builder()
            .create()
            .context("goal subscriber")?;
        let transforms =
            pubsub::<ObstacleTransforms>(node, name, ServiceKind::ObstacleTransforms, incoming)?
                .subscriber_builder()
                .create()
                .context("obstacle-transforms subscriber")?;
        let solution = pubsub::<Solution>(node, name, ServiceKind::Solution, outgoing(1, 16))?
            .publisher_builder()
            .create()
            .context("solution publisher")?;
        let status = pubsub::<Status>(node, name, ServiceKind::Status, outgoing(1, 2))?
            .publisher_builder()
            .create()
            .context("status publisher")?;
        let wake = node
            .service_builder(&service_name(name, ServiceKind::Wake)?)
            .event()
            .max_notifiers(4 * n)
            .max_listeners(2)
            .max_nodes(4 * n)
            .open_or_create()
            .context("wake event")?
            .listener_builder()
            .create()
            .context("wake listener")?;
        let solution_ready = node
            .service_builder(&service_name(name, ServiceKind::SolutionReady)?)
            .event()
            .max_notifiers(2)
            .max_listeners(4 * n)
            .max_nodes(4 * n)
            .open_or_create()
            .context("solution-ready event")?
            .notifier_builder()
            .create()
            .context("solution-ready notifier")?;
        Ok(Self {
            version,
            goal,
            transforms,
            solution,
            status,
            wake,
            solution_ready,
        })
    }
}

/// Ports of the shape worker thread (its own node: iceoryx2 ports stay on their thread).
pub struct WorkerPorts {
    pub shapes: iceoryx2::port::subscriber::Subscriber<ipc::Service, [[f64; 3]], ShapeCommand>,
}

impl WorkerPorts {
    /// Opens (or creates) the shape service.
    pub fn create(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let n = MAX_CLIENTS + 4;
        let shapes = node
            .service_builder(&service_name(name, ServiceKind::ObstacleShapes)?)
            .publish_subscribe::<[[f64; 3]]>()
            .user_header::<ShapeCommand>()
            // Shape commands are state: a full queue makes publishers wait (see cik-client),
            // it never overwrites one.
            .enable_safe_overflow(false)
            .subscriber_max_buffer_size(16)
            .max_publishers(MAX_CLIENTS)
            .max_subscribers(2)
            .max_nodes(4 * n)
            .open_or_create()
            .context("obstacle-shapes service")?
            .subscriber_builder()
            .create()
            .context("obstacle-shapes subscriber")?;
        Ok(Self { shapes })
    }
}
