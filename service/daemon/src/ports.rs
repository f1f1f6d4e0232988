//! The service's iceoryx2 side: it creates every service of its instance with the QoS the
//! clients then accept, and holds the solver thread's ports.

use anyhow::Context;
use cik_schemas::{
    Goal, MAX_VIEW_VERTICES, ObstacleTransforms, RobotModelView, SceneView, SchemaVersionMsg,
    ServiceKind, ServiceName, ShapeCommand, Solution, Status, ViewFrame,
};
use iceoryx2::prelude::*;

pub use cik_schemas::MAX_CLIENTS;

type Pub<T> = iceoryx2::port::publisher::Publisher<ipc::Service, T, ()>;
type Sub<T> = iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()>;

/// The solver thread's publishers for viewers (see `view.rs`).
pub struct ViewPorts {
    pub model: Pub<RobotModelView>,
    pub frame: Pub<ViewFrame>,
    pub scene: iceoryx2::port::publisher::Publisher<ipc::Service, [[f64; 3]], SceneView>,
}

impl ViewPorts {
    /// The solver thread's view publishers in the instance's services.
    pub fn create(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let services = Services::open(node, name)?;
        Ok(Self {
            model: services
                .model
                .publisher_builder()
                .create()
                .context("robot-model publisher")?,
            frame: services
                .frame
                .publisher_builder()
                .create()
                .context("view-frame publisher")?,
            scene: services
                .scene
                .publisher_builder()
                .initial_max_slice_len(MAX_VIEW_VERTICES)
                .create()
                .context("scene-view publisher")?,
        })
    }
}

impl std::fmt::Debug for ViewPorts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ViewPorts")
    }
}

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

/// Opens or creates the publish-subscribe service of `kind` with its settings
/// ([`ServiceKind::qos`]).
fn pubsub<T: std::fmt::Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    name: &ServiceName,
    kind: ServiceKind,
) -> anyhow::Result<PubSubFactory<T>> {
    kind.configure_topic(
        node.service_builder(&service_name(name, kind)?)
            .publish_subscribe::<T>(),
    )
    .open_or_create()
    .with_context(|| format!("{} service", kind.suffix()))
}

type PubSubFactory<T, H = ()> =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, H>;
type EventFactory = iceoryx2::service::port_factory::event::PortFactory<ipc::Service>;

/// Every service of one instance, opened (or created) with the settings the service fixes.
/// Each thread opens them on its own node.
struct Services {
    version: PubSubFactory<SchemaVersionMsg>,
    goal: PubSubFactory<Goal>,
    transforms: PubSubFactory<ObstacleTransforms>,
    shapes: PubSubFactory<[[f64; 3]], ShapeCommand>,
    solution: PubSubFactory<Solution>,
    status: PubSubFactory<Status>,
    model: PubSubFactory<RobotModelView>,
    frame: PubSubFactory<ViewFrame>,
    scene: PubSubFactory<[[f64; 3]], SceneView>,
    wake: EventFactory,
    solution_ready: EventFactory,
    shapes_ready: EventFactory,
}

/// Opens or creates the event service of `kind` with its settings ([`ServiceKind::qos`]).
fn event(
    node: &Node<ipc::Service>,
    name: &ServiceName,
    kind: ServiceKind,
) -> anyhow::Result<EventFactory> {
    kind.configure_event(node.service_builder(&service_name(name, kind)?).event())
        .open_or_create()
        .with_context(|| format!("{} event", kind.suffix()))
}

impl Services {
    fn open(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let shapes_kind = ServiceKind::ObstacleShapes;
        let shapes = shapes_kind
            .configure_topic(
                node.service_builder(&service_name(name, shapes_kind)?)
                    .publish_subscribe::<[[f64; 3]]>()
                    .user_header::<ShapeCommand>(),
            )
            .open_or_create()
            .context("obstacle-shapes service")?;
        let scene_kind = ServiceKind::SceneView;
        let scene = scene_kind
            .configure_topic(
                node.service_builder(&service_name(name, scene_kind)?)
                    .publish_subscribe::<[[f64; 3]]>()
                    .user_header::<SceneView>(),
            )
            .open_or_create()
            .context("scene-view service")?;
        Ok(Self {
            version: pubsub(node, name, ServiceKind::Version)?,
            goal: pubsub(node, name, ServiceKind::Goal)?,
            transforms: pubsub(node, name, ServiceKind::ObstacleTransforms)?,
            shapes,
            solution: pubsub(node, name, ServiceKind::Solution)?,
            status: pubsub(node, name, ServiceKind::Status)?,
            model: pubsub(node, name, ServiceKind::RobotModel)?,
            frame: pubsub(node, name, ServiceKind::ViewFrame)?,
            scene,
            wake: event(node, name, ServiceKind::Wake)?,
            solution_ready: event(node, name, ServiceKind::SolutionReady)?,
            shapes_ready: event(node, name, ServiceKind::ShapesReady)?,
        })
    }

    /// Calls `f` with the process id of every port's owner, from shared memory alone (the id
    /// is part of the node id): no file is read.
    fn for_each_owner(&self, mut f: impl FnMut(i32)) {
        let mut owner = |id: &iceoryx2::identifiers::UniqueNodeId| {
            if let Ok(pid) = id.pid::<ipc::Service>() {
                f(pid.value());
            }
        };
        fn pubsub_owners<T, H>(
            factory: &PubSubFactory<T, H>,
            owner: &mut impl FnMut(&iceoryx2::identifiers::UniqueNodeId),
        ) where
            T: std::fmt::Debug + IceoryxSend + ?Sized,
            H: std::fmt::Debug + ZeroCopySend,
        {
            let config = factory.dynamic_config();
            config.list_publishers(|p| {
                owner(&p.node_id);
                CallbackProgression::Continue
            });
            config.list_subscribers(|s| {
                owner(&s.node_id);
                CallbackProgression::Continue
            });
        }
        pubsub_owners(&self.version, &mut owner);
        pubsub_owners(&self.goal, &mut owner);
        pubsub_owners(&self.transforms, &mut owner);
        pubsub_owners(&self.shapes, &mut owner);
        pubsub_owners(&self.solution, &mut owner);
        pubsub_owners(&self.status, &mut owner);
        pubsub_owners(&self.model, &mut owner);
        pubsub_owners(&self.frame, &mut owner);
        pubsub_owners(&self.scene, &mut owner);
        for factory in [&self.wake, &self.solution_ready, &self.shapes_ready] {
            let config = factory.dynamic_config();
            config.list_notifiers(|n| {
                owner(&n.node_id);
                CallbackProgression::Continue
            });
            config.list_listeners(|l| {
                owner(&l.node_id);
                CallbackProgression::Continue
            });
        }
    }
}

impl SolverPorts {
    /// Creates (or re-opens, after a restart) every service of the instance.
    pub fn create(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let services = Services::open(node, name)?;
        Ok(Self {
            version: services
                .version
                .publisher_builder()
                .create()
                .context("version publisher")?,
            goal: services
                .goal
                .subscriber_builder()
                .create()
                .context("goal subscriber")?,
            transforms: services
                .transforms
                .subscriber_builder()
                .create()
                .context("obstacle-transforms subscriber")?,
            solution: services
                .solution
                .publisher_builder()
                .create()
                .context("solution publisher")?,
            status: services
                .status
                .publisher_builder()
                .create()
                .context("status publisher")?,
            wake: services
                .wake
                .listener_builder()
                .create()
                .context("wake listener")?,
            solution_ready: services
                .solution_ready
                .notifier_builder()
                .create()
                .context("solution-ready notifier")?,
        })
    }
}

/// Ports of the shape worker thread (its own node: iceoryx2 ports stay on their thread), and
/// the instance's services, to see who holds ports in them.
pub struct WorkerPorts {
    pub shapes: iceoryx2::port::subscriber::Subscriber<ipc::Service, [[f64; 3]], ShapeCommand>,
    pub shapes_ready: iceoryx2::port::listener::Listener<ipc::Service>,
    /// Wakes the solver loop when a shape is ready for it.
    pub wake: iceoryx2::port::notifier::Notifier<ipc::Service>,
    services: Services,
}

impl std::fmt::Debug for WorkerPorts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("WorkerPorts")
    }
}

impl WorkerPorts {
    /// Opens (or creates) the instance's services and the worker's ports in them.
    pub fn create(node: &Node<ipc::Service>, name: &ServiceName) -> anyhow::Result<Self> {
        let services = Services::open(node, name)?;
        Ok(Self {
            shapes: services
                .shapes
                .subscriber_builder()
                .create()
                .context("obstacle-shapes subscriber")?,
            shapes_ready: services
                .shapes_ready
                .listener_builder()
                .create()
                .context("shapes-ready listener")?,
            wake: services
                .wake
                .notifier_builder()
                .create()
                .context("wake notifier")?,
            services,
        })
    }

    /// Whether a process that holds a port in one of the instance's services has died (a
    /// SIGKILLed client): the test costs a few shared-memory reads and one `kill(pid, 0)` per
    /// port, so it can run every second without reading iceoryx2's files or taking the core
    /// from a spinning client for long.
    pub fn port_owner_died(&self) -> bool {
        let mut dead = false;
        self.services.for_each_owner(|pid| {
            dead = dead || !cik_rt::process_alive(pid);
        });
        dead
    }
}
