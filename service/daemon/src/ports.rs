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

impl SolverPorts {
    /// Creates (or re-opens, after a restart) every service of the instance.
    pub fn create(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let n = MAX_CLIENTS + 4;
        let version = node
            .service_builder(&service_name(name, ServiceKind::Version)?)
            .publish_subscribe::<SchemaVersionMsg>()
            .history_size(1)
            .subscriber_max_buffer_size(1)
            .max_publishers(1)
            .max_subscribers(4 * n)
            .max_nodes(4 * n)
            .open_or_create()
            .context("version service")?
            .publisher_builder()
            .create()
            .context("version publisher")?;
        let goal = node
            .service_builder(&service_name(name, ServiceKind::Goal)?)
            .publish_subscribe::<Goal>()
            .subscriber_max_buffer_size(GOAL_BUFFER)
            .max_publishers(MAX_CLIENTS)
            .max_subscribers(2)
            .max_nodes(4 * n)
            .open_or_create()
            .context("goal service")?
            .subscriber_builder()
            .create()
            .context("goal subscriber")?;
        let transforms = node
            .service_builder(&service_name(name, ServiceKind::ObstacleTransforms)?)
            .publish_subscribe::<ObstacleTransforms>()
            .subscriber_max_buffer_size(GOAL_BUFFER)
            .max_publishers(MAX_CLIENTS)
            .max_subscribers(2)
            .max_nodes(4 * n)
            .open_or_create()
            .context("obstacle-transforms service")?
            .subscriber_builder()
            .create()
            .context("obstacle-transforms subscriber")?;
        let solution = node
            .service_builder(&service_name(name, ServiceKind::Solution)?)
            .publish_subscribe::<Solution>()
            .history_size(1)
            .subscriber_max_buffer_size(16)
            .max_publishers(1)
            .max_subscribers(4 * n)
            .max_nodes(4 * n)
            .open_or_create()
            .context("solution service")?
            .publisher_builder()
            .create()
            .context("solution publisher")?;
        let status = node
            .service_builder(&service_name(name, ServiceKind::Status)?)
            .publish_subscribe::<Status>()
            .history_size(1)
            .subscriber_max_buffer_size(2)
            .max_publishers(1)
            .max_subscribers(4 * n)
            .max_nodes(4 * n)
            .open_or_create()
            .context("status service")?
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
