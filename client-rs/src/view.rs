//! Reading what the service models, as a viewer does: the robot's collision capsules, the
//! capsule links' poses and clearances, and the obstacles as modelled (see
//! `cik_schemas::view`). Read-only: a `ViewSubscriber` sends nothing and the service does
//! the same work with or without one.

use std::time::{Duration, Instant};

use cik_schemas::{RobotModelView, SceneView, ServiceKind, ServiceName, ViewFrame, process_config};
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::error::ConnectError;
use crate::ports::{Opener, S, new_node, port_err};

/// The obstacles as modelled: the header and the convex parts' vertices it indexes.
#[derive(Debug, Clone)]
pub struct SceneSnapshot {
    /// Obstacles, parts and counts.
    pub header: SceneView,
    /// Hull vertices of the convex parts, obstacle frame (m).
    pub vertices: Vec<[f64; 3]>,
}

/// Subscriptions to an instance's view topics.
pub struct ViewSubscriber {
    _node: Node<S>,
    model: Subscriber<S, RobotModelView, ()>,
    frame: Subscriber<S, ViewFrame, ()>,
    scene: Subscriber<S, [[f64; 3]], SceneView>,
    robot: Option<RobotModelView>,
}

impl std::fmt::Debug for ViewSubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewSubscriber").finish_non_exhaustive()
    }
}

impl ViewSubscriber {
    /// Subscribes to the view topics of instance `instance` in this process's domain
    /// (`$CIK_DOMAIN`): a service there, or one elsewhere whose `cik-tunnel` serves them here.
    ///
    /// # Errors
    /// [`ConnectError`]: invalid name, no such service, or a port iceoryx2 refuses (the
    /// service allows [`MAX_VIEWERS`](crate::MAX_VIEWERS) viewers at once).
    pub fn connect(instance: &str) -> Result<Self, ConnectError> {
        let name = ServiceName::new(instance)
            .map_err(|_| ConnectError::InvalidInstance(instance.to_string()))?;
        let node = new_node(process_config().map_err(ConnectError::Domain)?)?;
        let open = Opener {
            node: &node,
            name: &name,
        };
        let model = open.subscriber::<RobotModelView>(ServiceKind::RobotModel)?;
        let frame = open.subscriber::<ViewFrame>(ServiceKind::ViewFrame)?;
        let kind = ServiceKind::SceneView;
        let scene = open
            .opened(
                kind,
                open.builder(kind)?
                    .publish_subscribe::<[[f64; 3]]>()
                    .user_header::<SceneView>()
                    .open(),
            )?
            .subscriber_builder()
            .create()
            .map_err(port_err(kind))?;
        Ok(Self {
            _node: node,
            model,
            frame,
            scene,
            robot: None,
        })
    }

    /// The robot's collision model, waiting up to `timeout` for the service to hand it over;
    /// `None` if it did not come in time.
    pub fn robot_model(&mut self, timeout: Duration) -> Option<&RobotModelView> {
        let deadline = Instant::now() + timeout;
        while self.robot.is_none() {
            if let Ok(Some(sample)) = self.model.receive() {
                self.robot = Some(*sample);
            } else if Instant::now() >= deadline {
                return None;
            } else {
                std::thread::sleep(Duration::from_millis(2));
            }
        }
        self.robot.as_ref()
    }

    /// The newest frame that came since the last call, if any.
    pub fn latest_frame(&mut self) -> Option<ViewFrame> {
        let mut latest = None;
        while let Ok(Some(sample)) = self.frame.receive() {
            latest = Some(*sample);
        }
        latest
    }

    /// The newest scene that came since the last call, if any.
    pub fn latest_scene(&mut self) -> Option<SceneSnapshot> {
        let mut latest = None;
        while let Ok(Some(sample)) = self.scene.receive() {
            latest = Some(sample);
        }
        latest.map(|sample| SceneSnapshot {
            header: *sample.user_header(),
            vertices: sample.payload().to_vec(),
        })
    }
}
