//! Service names: every topic and event of one service instance lives under `cik/<instance>/`.

use core::fmt;

/// Declares [`ServiceKind`] from one list of kinds with their name suffixes, so that
/// [`ServiceKind::ALL`] and [`ServiceKind::suffix`] cannot leave a kind out.
macro_rules! service_kinds {
    ($($(#[doc = $doc:literal])+ $kind:ident => $suffix:literal,)+) => {
        /// The services of an instance.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum ServiceKind {
            $($(#[doc = $doc])+ $kind,)+
        }

        impl ServiceKind {
            /// Every kind, in declaration order.
            pub const ALL: [ServiceKind; [$(ServiceKind::$kind),+].len()] =
                [$(ServiceKind::$kind),+];

            /// The last component of the service name.
            #[must_use]
            pub const fn suffix(self) -> &'static str {
                match self {
                    $(Self::$kind => $suffix,)+
                }
            }
        }
    };
}

service_kinds! {
    /// Schema version (never changes layout), service -> clients.
    Version => "version",
    /// Goals, client -> service.
    Goal => "goal",
    /// Solutions, service -> clients.
    Solution => "solution",
    /// Obstacle transforms, client -> service.
    ObstacleTransforms => "obstacle-transforms",
    /// Obstacle shapes (add/replace/remove), client -> service.
    ObstacleShapes => "obstacle-shapes",
    /// Robot description and loop statistics, service -> clients.
    Status => "status",
    /// Event: a client published a goal or obstacle transforms for the solver, or the shape
    /// worker finished a shape.
    Wake => "wake",
    /// Event: the service published a solution.
    SolutionReady => "solution-ready",
    /// Event: a client published a shape command (wakes the service's shape worker).
    ShapesReady => "shapes-ready",
    /// The robot's collision model for viewers, service -> clients.
    RobotModel => "robot-model",
    /// The capsule links' poses and clearances for viewers, service -> clients.
    ViewFrame => "view-frame",
    /// The obstacles as modelled, for viewers, service -> clients.
    SceneView => "scene-view",
}

/// Event ids on the [`ServiceKind::Wake`] service.
pub mod wake {
    /// A goal was published.
    pub const GOAL: usize = 1;
    /// Obstacle transforms were published.
    pub const TRANSFORMS: usize = 2;
    /// The service's shape worker finished a shape command (sent by the service itself).
    pub const SHAPES: usize = 3;
}

/// An instance name is empty, too long, or has characters other than `[A-Za-z0-9_-]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("instance names are 1 to 64 characters of A-Z, a-z, 0-9, '_' and '-'")]
pub struct ServiceNameError;

/// A validated instance name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceName {
    instance: String,
}

impl ServiceName {
    /// Validates an instance name.
    ///
    /// # Errors
    /// [`ServiceNameError`] if it is empty, longer than 64 bytes or has other characters.
    pub fn new(instance: &str) -> Result<Self, ServiceNameError> {
        let ok = !instance.is_empty()
            && instance.len() <= 64
            && instance
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        if ok {
            Ok(Self {
                instance: instance.into(),
            })
        } else {
            Err(ServiceNameError)
        }
    }

    /// The instance name.
    #[must_use]
    pub fn instance(&self) -> &str {
        &self.instance
    }

    /// Full service name, e.g. `cik/ur5/goal`.
    #[must_use]
    pub fn topic(&self, kind: ServiceKind) -> String {
        format!("cik/{}/{}", self.instance, kind.suffix())
    }
}

impl fmt::Display for ServiceName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.instance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_namespaced_and_validated() {
        let n = ServiceName::new("ur5-a").unwrap();
        assert_eq!(n.topic(ServiceKind::Goal), "cik/ur5-a/goal");
        assert_eq!(ServiceName::new(""), Err(ServiceNameError));
        assert_eq!(ServiceName::new("a/b"), Err(ServiceNameError));
        assert_eq!(ServiceName::new(&"x".repeat(65)), Err(ServiceNameError));
    }

    #[test]
    fn every_kind_is_listed_once_with_its_own_suffix() {
        let suffixes: std::collections::BTreeSet<_> =
            ServiceKind::ALL.iter().map(|k| k.suffix()).collect();
        assert_eq!(suffixes.len(), ServiceKind::ALL.len());
        assert_eq!(ServiceKind::ALL[0], ServiceKind::Version);
    }
}
