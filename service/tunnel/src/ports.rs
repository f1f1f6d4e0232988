//! The iceoryx2 side of a tunnel: the instance's services in this process's domain, opened or
//! created with the service's own settings ([`ServiceKind::qos`]), and the ports each side
//! reads ([`Reader`]) and writes ([`Writer`]). Every thread opens its own on its own node.

use std::fmt::Debug;
use std::time::{Duration, Instant};

use cik_schemas::{
    Goal, MAX_VIEW_VERTICES, ObstacleTransforms, RobotModelView, SceneView, SchemaVersionMsg,
    ServiceKind, ServiceName, ShapeCommand, Solution, Status, ViewFrame, wake,
};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use crate::error::{FrameError, PortsOpenError};
use crate::wire::{Plain, bytes_of, from_bytes, parse_slice_frame, slice_frame, type_tag};

type S = ipc::Service;
type Points = [[f64; 3]];

/// How long a shape command may wait for room in the service's queue (as a client's does).
pub const SHAPE_SEND_TIMEOUT: Duration = Duration::from_secs(2);

/// Reads what this side sends over the link.
pub trait Reader {
    /// Sleeps until a sample may have arrived, at most `timeout`.
    fn wait(&self, timeout: Duration);
    /// Hands every sample that arrived to `send` as (topic, type tag, bytes).
    fn drain(&mut self, send: &mut dyn FnMut(ServiceKind, &'static str, &[u8]));
}

/// Publishes what arrives from the link on this side.
pub trait Writer {
    /// Publishes one frame and raises its event.
    ///
    /// # Errors
    /// [`FrameError`] when the frame is not one this side publishes, is of another type or
    /// length, or iceoryx2 did not take it; nothing was published then.
    fn write(&mut self, kind: ServiceKind, tag: &str, bytes: &[u8]) -> Result<(), FrameError>;

    /// Connects subscribers that came since the last call, handing them the history they
    /// wait for (iceoryx2 does so on a publisher's next send, or here). Called often.
    fn refresh(&mut self) {}
}

/// Opens the services of one instance on one node.
struct Opener {
    node: Node<S>,
    name: ServiceName,
}

impl Opener {
    fn new(name: &ServiceName, domain: &Config) -> Result<Self, PortsOpenError> {
        let node = NodeBuilder::new()
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .config(domain)
            .create::<S>()
            .map_err(|e| PortsOpenError::Node(format!("{e:?}")))?;
        Ok(Self {
            node,
            name: name.clone(),
        })
    }

    fn builder(
        &self,
        kind: ServiceKind,
    ) -> Result<iceoryx2::service::builder::Builder<S>, PortsOpenError> {
        let topic = self.name.topic(kind);
        let name = topic
            .as_str()
            .try_into()
            .map_err(|e| err(kind)(format!("{e:?}")))?;
        Ok(self.node.service_builder(&name))
    }

    fn topic<T: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<publish_subscribe::PortFactory<S, T, ()>, PortsOpenError> {
        kind.configure_topic(self.builder(kind)?.publish_subscribe::<T>())
            .open_or_create()
            .map_err(debug_err(kind))
    }

    /// A topic of points with header `H` (the shape commands, the scene view).
    fn points<H: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<publish_subscribe::PortFactory<S, Points, H>, PortsOpenError> {
        kind.configure_topic(
            self.builder(kind)?
                .publish_subscribe::<Points>()
                .user_header::<H>(),
        )
        .open_or_create()
        .map_err(debug_err(kind))
    }

    fn event(&self, kind: ServiceKind) -> Result<event::PortFactory<S>, PortsOpenError> {
        kind.configure_event(self.builder(kind)?.event())
            .open_or_create()
            .map_err(debug_err(kind))
    }

    fn subscriber<T: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<Subscriber<S, T, ()>, PortsOpenError> {
        self.topic::<T>(kind)?
            .subscriber_builder()
            .create()
            .map_err(debug_err(kind))
    }

    fn publisher<T: Debug + ZeroCopySend>(
        &self,
        kind: ServiceKind,
    ) -> Result<Publisher<S, T, ()>, PortsOpenError> {
        self.topic::<T>(kind)?
            .publisher_builder()
            .create()
            .map_err(debug_err(kind))
    }

    fn listener(&self, kind: ServiceKind) -> Result<Listener<S>, PortsOpenError> {
        self.event(kind)?
            .listener_builder()
            .create()
            .map_err(debug_err(kind))
    }

    fn notifier(&self, kind: ServiceKind) -> Result<Notifier<S>, PortsOpenError> {
        self.event(kind)?
            .notifier_builder()
            .create()
            .map_err(debug_err(kind))
    }
}

fn err(kind: ServiceKind) -> impl FnOnce(String) -> PortsOpenError {
    move |reason| PortsOpenError::Service {
        service: kind.suffix(),
        reason,
    }
}

fn debug_err<E: Debug>(kind: ServiceKind) -> impl FnOnce(E) -> PortsOpenError {
    move |e| err(kind)(format!("{e:?}"))
}

/// [`FrameError::Type`] unless `tag` is `T`'s type name.
fn check_tag<T: Plain>(kind: ServiceKind, tag: &str) -> Result<(), FrameError> {
    let expected = type_tag::<T>();
    if tag == expected {
        return Ok(());
    }
    Err(FrameError::Type {
        topic: kind.suffix(),
        expected,
        found: tag.chars().take(64).collect(),
    })
}

/// Decodes a frame of `kind` as a `T`.
fn decode<T: Plain>(kind: ServiceKind, tag: &str, bytes: &[u8]) -> Result<T, FrameError> {
    check_tag::<T>(kind, tag)?;
    from_bytes(bytes).ok_or(FrameError::Length {
        topic: kind.suffix(),
        expected: size_of::<T>(),
        found: bytes.len(),
    })
}

/// Hands every sample waiting in `sub` to `send`.
fn drain_topic<T: Plain>(
    sub: &Subscriber<S, T, ()>,
    kind: ServiceKind,
    send: &mut dyn FnMut(ServiceKind, &'static str, &[u8]),
) {
    while let Ok(Some(sample)) = sub.receive() {
        send(kind, type_tag::<T>(), bytes_of(sample.payload()));
    }
}

/// Publishes `value`; [`FrameError::Refused`] if iceoryx2 would not.
fn publish<T: Plain>(
    publisher: &Publisher<S, T, ()>,
    kind: ServiceKind,
    value: T,
) -> Result<(), FrameError> {
    publisher
        .send_copy(value)
        .map(|_| ())
        .map_err(|_| FrameError::Refused {
            topic: kind.suffix(),
        })
}

/// The service's side reads the service's version, status and solutions, and what it
/// publishes for viewers (it is one of the service's
/// [`MAX_VIEWERS`](cik_schemas::MAX_VIEWERS)).
pub struct ServiceReader {
    _opener: Opener,
    version: Subscriber<S, SchemaVersionMsg, ()>,
    status: Subscriber<S, Status, ()>,
    solution: Subscriber<S, Solution, ()>,
    model: Subscriber<S, RobotModelView, ()>,
    frame: Subscriber<S, ViewFrame, ()>,
    scene: Subscriber<S, Points, SceneView>,
    solution_ready: Listener<S>,
    /// The newest version, robot model and view frame, sent again before every status: a
    /// client side that connects later learns them within a status period (the service
    /// publishes the first two once, a frame only after a solution; it sends its scene again
    /// every second itself).
    last_version: Option<SchemaVersionMsg>,
    last_model: Option<Box<RobotModelView>>,
    last_frame: Option<Box<ViewFrame>>,
}

impl Debug for ServiceReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ServiceReader")
    }
}

impl ServiceReader {
    /// Opens (or creates, before the service has) the instance's services in `domain` (see
    /// [`cik_schemas::domain_config`]).
    ///
    /// # Errors
    /// [`PortsOpenError`] if the domain, the node or a port is refused.
    pub fn open(name: &ServiceName, domain: &Config) -> Result<Self, PortsOpenError> {
        let o = Opener::new(name, domain)?;
        Ok(Self {
            version: o.subscriber(ServiceKind::Version)?,
            status: o.subscriber(ServiceKind::Status)?,
            solution: o.subscriber(ServiceKind::Solution)?,
            model: o.subscriber(ServiceKind::RobotModel)?,
            frame: o.subscriber(ServiceKind::ViewFrame)?,
            scene: o
                .points::<SceneView>(ServiceKind::SceneView)?
                .subscriber_builder()
                .create()
                .map_err(debug_err(ServiceKind::SceneView))?,
            solution_ready: o.listener(ServiceKind::SolutionReady)?,
            last_version: None,
            last_model: None,
            last_frame: None,
            _opener: o,
        })
    }
}

impl Reader for ServiceReader {
    fn wait(&self, timeout: Duration) {
        let _ = self.solution_ready.timed_wait(|_| {}, timeout);
    }

    fn drain(&mut self, send: &mut dyn FnMut(ServiceKind, &'static str, &[u8])) {
        // Solutions first: they are what a client waits for.
        drain_topic(&self.solution, ServiceKind::Solution, send);
        while let Ok(Some(v)) = self.version.receive() {
            self.last_version = Some(*v);
        }
        while let Ok(Some(m)) = self.model.receive() {
            let model = self.last_model.get_or_insert_with(Box::default);
            **model = *m;
            send(
                ServiceKind::RobotModel,
                type_tag::<RobotModelView>(),
                bytes_of(&**model),
            );
        }
        let mut newest = None;
        while let Ok(Some(f)) = self.frame.receive() {
            newest = Some(f);
        }
        if let Some(f) = newest {
            let frame = self.last_frame.get_or_insert_with(Box::default);
            **frame = *f;
            send(
                ServiceKind::ViewFrame,
                type_tag::<ViewFrame>(),
                bytes_of(&**frame),
            );
        }
        while let Ok(Some(scene)) = self.scene.receive() {
            let frame = slice_frame(scene.user_header(), scene.payload());
            send(ServiceKind::SceneView, type_tag::<SceneView>(), &frame);
        }
        while let Ok(Some(status)) = self.status.receive() {
            if let Some(v) = &self.last_version {
                send(
                    ServiceKind::Version,
                    type_tag::<SchemaVersionMsg>(),
                    bytes_of(v),
                );
            }
            if let Some(m) = &self.last_model {
                send(
                    ServiceKind::RobotModel,
                    type_tag::<RobotModelView>(),
                    bytes_of(&**m),
                );
            }
            if let Some(f) = &self.last_frame {
                send(
                    ServiceKind::ViewFrame,
                    type_tag::<ViewFrame>(),
                    bytes_of(&**f),
                );
            }
            send(
                ServiceKind::Status,
                type_tag::<Status>(),
                bytes_of(status.payload()),
            );
        }
    }
}

/// The service's side publishes clients' goals, transforms and shape commands into the
/// service and wakes it as a client would.
pub struct ServiceWriter {
    _opener: Opener,
    goal: Publisher<S, Goal, ()>,
    transforms: Publisher<S, ObstacleTransforms, ()>,
    shapes: Publisher<S, Points, ShapeCommand>,
    wake: Notifier<S>,
    shapes_ready: Notifier<S>,
}

impl Debug for ServiceWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ServiceWriter")
    }
}

impl ServiceWriter {
    /// Opens (or creates) the instance's services.
    ///
    /// # Errors
    /// [`PortsOpenError`] if the domain, the node or a port is refused.
    pub fn open(name: &ServiceName, domain: &Config) -> Result<Self, PortsOpenError> {
        let o = Opener::new(name, domain)?;
        let shapes = o
            .points::<ShapeCommand>(ServiceKind::ObstacleShapes)?
            .publisher_builder()
            .initial_max_slice_len(4096)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            // The service's queue never overwrites a shape command: a full queue delivers
            // nothing, and the command is sent again (`write_shape`).
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(debug_err(ServiceKind::ObstacleShapes))?;
        Ok(Self {
            goal: o.publisher(ServiceKind::Goal)?,
            transforms: o.publisher(ServiceKind::ObstacleTransforms)?,
            shapes,
            wake: o.notifier(ServiceKind::Wake)?,
            shapes_ready: o.notifier(ServiceKind::ShapesReady)?,
            _opener: o,
        })
    }

    /// Publishes a shape command until the service's shape worker has taken it, waking it
    /// each time; gives up after [`SHAPE_SEND_TIMEOUT`].
    fn write_shape(&mut self, header: ShapeCommand, points: &[[f64; 3]]) -> Result<(), FrameError> {
        let kind = ServiceKind::ObstacleShapes;
        let refused = || FrameError::Refused {
            topic: kind.suffix(),
        };
        let started = Instant::now();
        loop {
            let sample = self
                .shapes
                .loan_slice_uninit(points.len())
                .map_err(|_| refused())?;
            let mut sample = sample.write_from_slice(points);
            *sample.user_header_mut() = header;
            let delivered = sample.send().map_err(|_| refused())?;
            let _ = self.shapes_ready.notify();
            if delivered > 0 {
                return Ok(());
            }
            if started.elapsed() >= SHAPE_SEND_TIMEOUT {
                return Err(FrameError::NotTaken {
                    topic: kind.suffix(),
                    waited: SHAPE_SEND_TIMEOUT,
                });
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }
}

impl Writer for ServiceWriter {
    fn write(&mut self, kind: ServiceKind, tag: &str, bytes: &[u8]) -> Result<(), FrameError> {
        let event = match kind {
            ServiceKind::Goal => {
                publish(&self.goal, kind, decode::<Goal>(kind, tag, bytes)?)?;
                wake::GOAL
            }
            ServiceKind::ObstacleTransforms => {
                let t = decode::<ObstacleTransforms>(kind, tag, bytes)?;
                publish(&self.transforms, kind, t)?;
                wake::TRANSFORMS
            }
            ServiceKind::ObstacleShapes => {
                check_tag::<ShapeCommand>(kind, tag)?;
                let (header, points) = parse_slice_frame(bytes).ok_or(FrameError::Length {
                    topic: kind.suffix(),
                    expected: size_of::<ShapeCommand>(),
                    found: bytes.len(),
                })?;
                return self.write_shape(header, &points);
            }
            other => {
                return Err(FrameError::WrongWay {
                    topic: other.suffix(),
                });
            }
        };
        // A lost wake-up only delays the sample to the service's next cycle or timeout.
        let _ = self.wake.notify_with_custom_event_id(EventId::new(event));
        Ok(())
    }
}

/// A client's side reads its clients' goals, transforms and shape commands.
pub struct ClientReader {
    _opener: Opener,
    goal: Subscriber<S, Goal, ()>,
    transforms: Subscriber<S, ObstacleTransforms, ()>,
    shapes: Subscriber<S, Points, ShapeCommand>,
    wake: Listener<S>,
    shapes_ready: Listener<S>,
}

impl Debug for ClientReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ClientReader")
    }
}

impl ClientReader {
    /// Creates (or opens) the instance's services in this domain, with the service's
    /// settings, and the ports that read from them.
    ///
    /// # Errors
    /// [`PortsOpenError`] if the domain, the node or a port is refused.
    pub fn open(name: &ServiceName, domain: &Config) -> Result<Self, PortsOpenError> {
        let o = Opener::new(name, domain)?;
        let shapes = o
            .points::<ShapeCommand>(ServiceKind::ObstacleShapes)?
            .subscriber_builder()
            .create()
            .map_err(debug_err(ServiceKind::ObstacleShapes))?;
        Ok(Self {
            goal: o.subscriber(ServiceKind::Goal)?,
            transforms: o.subscriber(ServiceKind::ObstacleTransforms)?,
            shapes,
            wake: o.listener(ServiceKind::Wake)?,
            shapes_ready: o.listener(ServiceKind::ShapesReady)?,
            _opener: o,
        })
    }
}

impl Reader for ClientReader {
    fn wait(&self, timeout: Duration) {
        // Goals wake it at once; a shape command waits at most `timeout`.
        let _ = self.wake.timed_wait(|_| {}, timeout);
        let _ = self.shapes_ready.try_wait(|_| {});
    }

    fn drain(&mut self, send: &mut dyn FnMut(ServiceKind, &'static str, &[u8])) {
        drain_topic(&self.goal, ServiceKind::Goal, send);
        drain_topic(&self.transforms, ServiceKind::ObstacleTransforms, send);
        while let Ok(Some(sample)) = self.shapes.receive() {
            let frame = slice_frame(sample.user_header(), sample.payload());
            send(
                ServiceKind::ObstacleShapes,
                type_tag::<ShapeCommand>(),
                &frame,
            );
        }
    }
}

/// A client's side publishes the service's version, status, solutions and view topics,
/// standing in for the service there.
pub struct ClientWriter {
    _opener: Opener,
    version: Publisher<S, SchemaVersionMsg, ()>,
    status: Publisher<S, Status, ()>,
    solution: Publisher<S, Solution, ()>,
    model: Publisher<S, RobotModelView, ()>,
    frame: Publisher<S, ViewFrame, ()>,
    scene: Publisher<S, Points, SceneView>,
    solution_ready: Notifier<S>,
    /// The version, robot model and view frame published last: the same one (sent again
    /// with every status) is not published again.
    last_version: Option<SchemaVersionMsg>,
    last_model: Option<Box<RobotModelView>>,
    last_frame: Option<Box<ViewFrame>>,
}

impl Debug for ClientWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ClientWriter")
    }
}

impl ClientWriter {
    /// Creates (or opens) the instance's services in this domain, with the service's
    /// settings, and the ports that publish into them.
    ///
    /// # Errors
    /// [`PortsOpenError`] if the domain, the node or a port is refused (a service of the
    /// same instance runs in this domain, say).
    pub fn open(name: &ServiceName, domain: &Config) -> Result<Self, PortsOpenError> {
        let o = Opener::new(name, domain)?;
        Ok(Self {
            version: o.publisher(ServiceKind::Version)?,
            status: o.publisher(ServiceKind::Status)?,
            solution: o.publisher(ServiceKind::Solution)?,
            model: o.publisher(ServiceKind::RobotModel)?,
            frame: o.publisher(ServiceKind::ViewFrame)?,
            scene: o
                .points::<SceneView>(ServiceKind::SceneView)?
                .publisher_builder()
                .initial_max_slice_len(MAX_VIEW_VERTICES)
                .create()
                .map_err(debug_err(ServiceKind::SceneView))?,
            solution_ready: o.notifier(ServiceKind::SolutionReady)?,
            last_version: None,
            last_model: None,
            last_frame: None,
            _opener: o,
        })
    }
}

impl Writer for ClientWriter {
    fn write(&mut self, kind: ServiceKind, tag: &str, bytes: &[u8]) -> Result<(), FrameError> {
        match kind {
            ServiceKind::Version => {
                let v = decode::<SchemaVersionMsg>(kind, tag, bytes)?;
                if self.last_version != Some(v) {
                    publish(&self.version, kind, v)?;
                    self.last_version = Some(v);
                }
            }
            ServiceKind::Status => {
                publish(&self.status, kind, decode::<Status>(kind, tag, bytes)?)?;
            }
            ServiceKind::Solution => {
                publish(&self.solution, kind, decode::<Solution>(kind, tag, bytes)?)?;
                let _ = self.solution_ready.notify();
            }
            ServiceKind::RobotModel => {
                publish_changed(&self.model, &mut self.last_model, kind, tag, bytes)?;
            }
            ServiceKind::ViewFrame => {
                publish_changed(&self.frame, &mut self.last_frame, kind, tag, bytes)?;
            }
            ServiceKind::SceneView => self.write_scene(tag, bytes)?,
            other => {
                return Err(FrameError::WrongWay {
                    topic: other.suffix(),
                });
            }
        }
        Ok(())
    }

    fn refresh(&mut self) {
        // A client that connects waits for the version (published once) and the last status
        // and solution.
        let _ = self.version.update_connections();
        let _ = self.status.update_connections();
        let _ = self.solution.update_connections();
        let _ = self.model.update_connections();
        let _ = self.frame.update_connections();
        let _ = self.scene.update_connections();
    }
}

impl ClientWriter {
    /// Publishes a scene view (header and vertices); a scene with more vertices than the
    /// service's own publisher takes is refused.
    fn write_scene(&mut self, tag: &str, bytes: &[u8]) -> Result<(), FrameError> {
        let kind = ServiceKind::SceneView;
        check_tag::<SceneView>(kind, tag)?;
        let (header, points) = parse_slice_frame::<SceneView>(bytes).ok_or(FrameError::Length {
            topic: kind.suffix(),
            expected: size_of::<SceneView>(),
            found: bytes.len(),
        })?;
        let refused = || FrameError::Refused {
            topic: kind.suffix(),
        };
        if points.len() > MAX_VIEW_VERTICES {
            return Err(refused());
        }
        let sample = self
            .scene
            .loan_slice_uninit(points.len())
            .map_err(|_| refused())?;
        let mut sample = sample.write_from_slice(&points);
        *sample.user_header_mut() = header;
        sample.send().map(|_| ()).map_err(|_| refused())
    }
}

/// Publishes a message that is sent again periodically only when it differs from the one
/// published last (kept in `last`).
fn publish_changed<T: Plain + PartialEq + Default>(
    publisher: &Publisher<S, T, ()>,
    last: &mut Option<Box<T>>,
    kind: ServiceKind,
    tag: &str,
    bytes: &[u8],
) -> Result<(), FrameError> {
    let value = decode::<T>(kind, tag, bytes)?;
    if last.as_deref() == Some(&value) {
        return Ok(());
    }
    publish(publisher, kind, value)?;
    **last.get_or_insert_with(Box::default) = value;
    Ok(())
}
