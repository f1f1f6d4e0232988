//! Errors of the tunnel, one enum per operation.

use std::time::Duration;

/// Why a side's iceoryx2 ports could not be opened.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PortsOpenError {
    /// `$CIK_DOMAIN` names no valid domain.
    #[error("${env}: {0}", env = cik_schemas::DOMAIN_ENV)]
    Domain(#[from] cik_schemas::DomainError),
    /// iceoryx2 refused the node.
    #[error("cannot create the iceoryx2 node: {0}")]
    Node(String),
    /// iceoryx2 refused a service or a port of it.
    #[error("cannot open `{service}` (does another process publish it in this domain?): {reason}")]
    Service {
        /// The topic or event.
        service: &'static str,
        /// iceoryx2's error.
        reason: String,
    },
}

/// Why a frame from the link was not published.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The frame names a topic this side does not publish (it flows the other way).
    #[error("`{topic}` does not flow this way")]
    WrongWay {
        /// The topic.
        topic: &'static str,
    },
    /// The frame carries another message type (another schema version at the far end).
    #[error("`{topic}`: expected {expected}, the far end sent {found}")]
    Type {
        /// The topic.
        topic: &'static str,
        /// Our type name.
        expected: &'static str,
        /// The frame's.
        found: String,
    },
    /// The frame's length is not the message's.
    #[error("`{topic}`: {found} bytes, expected {expected}")]
    Length {
        /// The topic.
        topic: &'static str,
        /// The message's size (for a shape command: its header's).
        expected: usize,
        /// The frame's.
        found: usize,
    },
    /// iceoryx2 refused the sample.
    #[error("`{topic}`: iceoryx2 refused the sample")]
    Refused {
        /// The topic.
        topic: &'static str,
    },
    /// The service's queue stayed full (or no service read it) for the whole timeout.
    #[error("`{topic}`: not taken within {waited:?}")]
    NotTaken {
        /// The topic.
        topic: &'static str,
        /// How long it was offered.
        waited: Duration,
    },
}

/// Why a tunnel could not start.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TunnelStartError {
    /// A side's ports.
    #[error(transparent)]
    Ports(#[from] PortsOpenError),
    /// A thread could not be started, or ended before it was ready.
    #[error("the {0} thread did not start")]
    Thread(&'static str),
}
