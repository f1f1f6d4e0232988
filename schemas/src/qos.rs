//! The quality of service of every service of an instance: fixed by whoever creates it (the
//! service, or `cik-tunnel` in a client's domain, so that its clients meet the same queues)
//! and accepted as it is by everyone who opens it.

use core::fmt::Debug;

use iceoryx2::prelude::{IceoryxSend, ZeroCopySend};
use iceoryx2::service::Service;
use iceoryx2::service::builder::{event, publish_subscribe};

use crate::capacity::MAX_VIEWERS;
use crate::service::ServiceKind;

/// Most clients publishing goals, transforms or shapes into one instance at once.
pub const MAX_CLIENTS: usize = 8;

/// Goal and transform samples buffered between two cycles (more are detected as sequence
/// gaps).
pub const GOAL_BUFFER: usize = 64;

/// Most nodes (and readers of one topic) per service of an instance.
pub const MAX_NODES: usize = 4 * (MAX_CLIENTS + 4);

/// The settings of a publish-subscribe service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicQos {
    /// Samples a new subscriber receives from before it connected.
    pub history: usize,
    /// Samples each subscriber buffers.
    pub buffer: usize,
    /// Most publishers.
    pub publishers: usize,
    /// Most subscribers.
    pub subscribers: usize,
    /// Whether a full subscriber buffer drops its oldest sample (else the publisher is told
    /// it delivered nothing).
    pub safe_overflow: bool,
}

/// The settings of an event service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventQos {
    /// Most notifiers.
    pub notifiers: usize,
    /// Most listeners.
    pub listeners: usize,
}

/// The settings of one service of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Qos {
    /// A publish-subscribe service.
    Topic(TopicQos),
    /// An event service.
    Event(EventQos),
}

/// The service publishes, every client reads: the latest `history` samples wait for a new one.
const fn outgoing(history: usize, buffer: usize) -> Qos {
    Qos::Topic(TopicQos {
        history,
        buffer,
        publishers: 1,
        subscribers: MAX_NODES,
        safe_overflow: true,
    })
}

/// Clients publish, the service reads.
const INCOMING: Qos = Qos::Topic(TopicQos {
    history: 0,
    buffer: GOAL_BUFFER,
    publishers: MAX_CLIENTS,
    subscribers: 2,
    safe_overflow: true,
});

impl ServiceKind {
    /// The settings of this service.
    #[must_use]
    pub const fn qos(self) -> Qos {
        match self {
            Self::Version => outgoing(1, 1),
            Self::Goal | Self::ObstacleTransforms => INCOMING,
            // Shape commands are state: a full queue makes publishers wait (see cik-client),
            // it never overwrites one.
            Self::ObstacleShapes => Qos::Topic(TopicQos {
                history: 0,
                buffer: 16,
                publishers: MAX_CLIENTS,
                subscribers: 2,
                safe_overflow: false,
            }),
            Self::Solution => outgoing(1, 16),
            Self::Status => outgoing(1, 2),
            // For viewers: the newest only, a few readers (a scene may be large).
            Self::RobotModel | Self::ViewFrame | Self::SceneView => Qos::Topic(TopicQos {
                history: 1,
                buffer: 1,
                publishers: 1,
                subscribers: MAX_VIEWERS,
                safe_overflow: true,
            }),
            // Clients (and the shape worker) wake the service; the service wakes clients.
            Self::Wake | Self::ShapesReady => Qos::Event(EventQos {
                notifiers: MAX_NODES,
                listeners: 2,
            }),
            Self::SolutionReady => Qos::Event(EventQos {
                notifiers: 2,
                listeners: MAX_NODES,
            }),
        }
    }

    /// The settings of this publish-subscribe service.
    ///
    /// # Panics
    /// If this is an event service (a programming error: the kinds are fixed).
    #[must_use]
    pub const fn topic_qos(self) -> TopicQos {
        match self.qos() {
            Qos::Topic(q) => q,
            Qos::Event(_) => panic!("an event service has no topic settings"),
        }
    }

    /// The settings of this event service.
    ///
    /// # Panics
    /// If this is a publish-subscribe service (a programming error: the kinds are fixed).
    #[must_use]
    pub const fn event_qos(self) -> EventQos {
        match self.qos() {
            Qos::Event(q) => q,
            Qos::Topic(_) => panic!("a publish-subscribe service has no event settings"),
        }
    }

    /// `builder` with this topic's settings, for `open_or_create`.
    ///
    /// # Panics
    /// As [`ServiceKind::topic_qos`].
    pub fn configure_topic<P, H, S>(
        self,
        builder: publish_subscribe::Builder<P, H, S>,
    ) -> publish_subscribe::Builder<P, H, S>
    where
        P: Debug + IceoryxSend + ?Sized,
        H: Debug + ZeroCopySend,
        S: Service,
    {
        let q = self.topic_qos();
        builder
            .history_size(q.history)
            .subscriber_max_buffer_size(q.buffer)
            .enable_safe_overflow(q.safe_overflow)
            .max_publishers(q.publishers)
            .max_subscribers(q.subscribers)
            .max_nodes(MAX_NODES)
    }

    /// `builder` with this event's settings, for `open_or_create`.
    ///
    /// # Panics
    /// As [`ServiceKind::event_qos`].
    pub fn configure_event<S: Service>(self, builder: event::Builder<S>) -> event::Builder<S> {
        let q = self.event_qos();
        builder
            .max_notifiers(q.notifiers)
            .max_listeners(q.listeners)
            .max_nodes(MAX_NODES)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_has_settings_of_its_pattern() {
        let events = [
            ServiceKind::Wake,
            ServiceKind::SolutionReady,
            ServiceKind::ShapesReady,
        ];
        for kind in ServiceKind::ALL {
            assert_eq!(
                matches!(kind.qos(), Qos::Event(_)),
                events.contains(&kind),
                "{kind:?}"
            );
        }
        assert!(!ServiceKind::ObstacleShapes.topic_qos().safe_overflow);
        assert_eq!(ServiceKind::Goal.topic_qos().publishers, MAX_CLIENTS);
        assert_eq!(ServiceKind::SceneView.topic_qos().subscribers, MAX_VIEWERS);
    }
}
