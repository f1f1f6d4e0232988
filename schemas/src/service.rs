//! Service names: every topic and event of one service instance lives under `cik/<instance>/`.

use core::fmt;

/// The services of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServiceKind {
    /// Schema version (never changes layout), service -> clients.
    Version,
    /// Goals, client -> service.
    Goal,
    /// Solutions, service -> clients.
    Solution,
    /// Obstacle transforms, client -> service.
    ObstacleTransforms,
    /// Obstacle shapes (add/replace/remove), client -> service.
    ObstacleShapes,
    /// Robot description and loop statistics, service -> clients.
    Status,
    /// Event: a client published a goal or obstacle transforms for the solver.
    Wake,
    /// Event: the service published a solution.
    SolutionReady,
    /// Event: a client published a shape command (wakes the service's shape worker).
    ShapesReady,
}

impl ServiceKind {
    /// The last component of the service name.
    #[must_use]
    pub const fn suffix(self) -> &'static str {
        match self {
            Self::Version => "version",
            Self::Goal => "goal",
            Self::Solution => "solution",
            Self::ObstacleTransforms => "obstacle-transforms",
            Self::ObstacleShapes => "obstacle-shapes",
            Self::Status => "status",
            Self::Wake => "wake",
            Self::SolutionReady => "solution-ready",
            Self::ShapesReady => "shapes-ready",
        }
    }
}

/// Event ids on the [`ServiceKind::Wake`] service.
pub mod wake {
    /// A goal was published.
    pub const GOAL: usize = 1;
    /// Obstacle transforms were published.
    pub const TRANSFORMS: usize = 2;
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
}
