//! The two sides of a link and the topics that cross it: one declaration of which topic goes
//! which way, from which the ports of each side and the keys on the bus follow.

use cik_schemas::ServiceKind;

/// Where a tunnel runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// In the service's domain: it reads what the service publishes and publishes what
    /// clients elsewhere send.
    Service,
    /// In a client's domain: it stands in for the service there, so that an unmodified
    /// client works.
    Client,
}

/// The topics the service publishes: they cross from the service's side to every client
/// side. With them the view topics, so that a viewer on a client's side (`cik-view`,
/// `ViewSubscriber`) watches the arm from there.
pub const FROM_SERVICE: &[ServiceKind] = &[
    ServiceKind::Version,
    ServiceKind::Status,
    ServiceKind::Solution,
    ServiceKind::RobotModel,
    ServiceKind::ViewFrame,
    ServiceKind::SceneView,
];

/// The topics clients publish: they cross from a client side to the service's side.
pub const TO_SERVICE: &[ServiceKind] = &[
    ServiceKind::Goal,
    ServiceKind::ObstacleTransforms,
    ServiceKind::ObstacleShapes,
];

/// The events: they never cross. Each side raises them itself for the samples it publishes
/// (the wake ids after a goal or transforms, shapes-ready after a shape command,
/// solution-ready after a solution), so that the far side's processes wake as they would
/// next to each other.
pub const LOCAL_EVENTS: &[ServiceKind] = &[
    ServiceKind::Wake,
    ServiceKind::ShapesReady,
    ServiceKind::SolutionReady,
];

impl Side {
    /// The topics this side reads locally and sends over the link.
    #[must_use]
    pub const fn sends(self) -> &'static [ServiceKind] {
        match self {
            Self::Service => FROM_SERVICE,
            Self::Client => TO_SERVICE,
        }
    }

    /// The topics this side receives from the link and publishes locally.
    #[must_use]
    pub const fn receives(self) -> &'static [ServiceKind] {
        match self {
            Self::Service => TO_SERVICE,
            Self::Client => FROM_SERVICE,
        }
    }
}

/// The key on the bus of topic `kind` of `instance`: `cik/<instance>/<topic>`, the iceoryx2
/// service name itself.
#[must_use]
pub fn key(instance: &cik_schemas::ServiceName, kind: ServiceKind) -> String {
    instance.topic(kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_service_crosses_one_way_or_stays_local() {
        for kind in ServiceKind::ALL {
            let ways = [
                FROM_SERVICE.contains(&kind),
                TO_SERVICE.contains(&kind),
                LOCAL_EVENTS.contains(&kind),
            ];
            assert_eq!(ways.iter().filter(|w| **w).count(), 1, "{kind:?}");
            assert_eq!(
                LOCAL_EVENTS.contains(&kind),
                matches!(kind.qos(), cik_schemas::Qos::Event(_)),
                "{kind:?}"
            );
        }
        assert_eq!(Side::Service.sends(), Side::Client.receives());
        assert_eq!(Side::Client.sends(), Side::Service.receives());
    }
}
