//! Errors of the client, one enum per operation.

use std::path::PathBuf;
use std::process::ExitStatus;
use std::time::Duration;

/// Why [`Client::connect`](crate::Client::connect) failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ConnectError {
    /// The instance name is not valid.
    #[error("invalid instance name `{0}`: {rule}", rule = cik_schemas::ServiceNameError)]
    InvalidInstance(String),
    /// No service of that instance is running.
    #[error("no CollisionIK service `{0}` is running (start it with `cik-service --instance {0}`)")]
    ServiceAbsent(String),
    /// The service speaks another schema version.
    #[error(
        "schema version mismatch: this client speaks version {client}, service `{instance}` speaks version {service}"
    )]
    SchemaMismatch {
        /// The instance.
        instance: String,
        /// Our [`SCHEMA_VERSION`](cik_schemas::SCHEMA_VERSION).
        client: u32,
        /// The service's.
        service: u32,
    },
    /// The service exists but did not publish its description in time.
    #[error("service `{0}` did not answer in time")]
    Timeout(String),
    /// iceoryx2 refused a port (wrong types, capacity exhausted, ...).
    #[error("cannot open `{service}`: {reason}")]
    Port {
        /// The service name.
        service: String,
        /// iceoryx2's error.
        reason: String,
    },
}

/// Why a goal could not be sent.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GoalError {
    /// The goal has the wrong number of chains.
    #[error("the robot has {expected} chain(s), the goal has {found}")]
    ChainCount {
        /// Chains of the robot.
        expected: usize,
        /// Chains given.
        found: usize,
    },
    /// A chain goal is malformed.
    #[error(transparent)]
    Invalid(#[from] crate::GoalBuildError),
    /// A weight is negative or not finite.
    #[error("weight {index} is negative or not finite")]
    Weight {
        /// The term index.
        index: usize,
    },
    /// The service went away; the client reconnects on the next call.
    #[error("the service is gone")]
    Disconnected,
}

/// Why [`Client::set_configuration`](crate::Client::set_configuration) sent nothing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigurationError {
    /// Not one value per joint.
    #[error("the robot has {expected} joints, the configuration has {found} values")]
    Length {
        /// Joints of the robot.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A value is NaN or infinite.
    #[error("joint {joint}: the value is not finite")]
    NotFinite {
        /// The joint's name.
        joint: String,
    },
    /// A value is outside its joint's limits.
    #[error("joint {joint} is {value}, outside its limits [{lower}, {upper}]")]
    OutsideLimits {
        /// The joint's name.
        joint: String,
        /// The value given.
        value: f64,
        /// Lower limit (rad or m).
        lower: f64,
        /// Upper limit (rad or m).
        upper: f64,
    },
    /// The service went away; the client reconnects on the next call.
    #[error("the service is gone")]
    Disconnected,
}

/// Why an obstacle command could not be sent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ObstacleError {
    /// A size, pose or point is not finite, or a size not positive.
    #[error("obstacle {id}: {reason}")]
    Invalid {
        /// The obstacle.
        id: u32,
        /// What is wrong.
        reason: &'static str,
    },
    /// More poses in one call than a sample holds, or too many points.
    #[error("{found} items exceed the capacity of {capacity}")]
    Capacity {
        /// Items given.
        found: usize,
        /// The capacity.
        capacity: usize,
    },
    /// The id was never added by this client (for moves and removals).
    #[error("obstacle {0} is not known to this client")]
    UnknownId(u32),
    /// The service's shape queue stayed full for the whole send timeout (it builds hulls
    /// one after another); nothing was sent, try again.
    #[error("the service did not take the shape command within {0:?}")]
    Busy(Duration),
    /// The service went away; the client reconnects on the next call.
    #[error("the service is gone")]
    Disconnected,
    /// A link allowed to touch is not one of the robot's.
    #[error("obstacle {id}: {error}")]
    UnknownLink {
        /// The obstacle.
        id: u32,
        /// The name and the robot's links.
        error: LinkNameError,
    },
}

/// Why waiting for a solution failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum WaitError {
    /// Nothing arrived in time.
    #[error("no solution within the timeout")]
    Timeout,
    /// The service went away; the client reconnects on the next call.
    #[error("the service is gone")]
    Disconnected,
}

/// A weight was named after no objective term of the robot.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown objective term `{name}`: the terms are {}", .terms.join(", "))]
pub struct TermNameError {
    /// The name given.
    pub name: String,
    /// The robot's terms, in weight order.
    pub terms: Vec<String>,
}

/// A link was named that the robot does not have (or that lies beyond the 64 the status
/// names).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown link `{name}`: the robot's links are {}", .links.join(", "))]
pub struct LinkNameError {
    /// The name given.
    pub name: String,
    /// The robot's links, in mask order.
    pub links: Vec<String>,
}

/// Why [`ServiceProcess`](crate::ServiceProcess) could not start a service.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ServiceStartError {
    /// No `cik-service` binary was found.
    #[error(
        "cik-service not found (looked at {}); build it with `cargo build --release -p cik-service` or set CIK_SERVICE_BIN",
        paths(.looked_in)
    )]
    NotFound {
        /// Every place looked at, in order.
        looked_in: Vec<PathBuf>,
    },
    /// The instance name is not valid.
    #[error("invalid instance name `{0}`: {rule}", rule = cik_schemas::ServiceNameError)]
    InvalidInstance(String),
    /// The process could not be started.
    #[error("cannot start {}: {reason}", .exe.display())]
    Spawn {
        /// The binary.
        exe: PathBuf,
        /// The operating system's error.
        reason: String,
    },
    /// The service exited before it published its status.
    #[error("{} exited before it was ready ({status}); its last output:\n{output}", .exe.display())]
    Exited {
        /// The binary.
        exe: PathBuf,
        /// Its exit status.
        status: ExitStatus,
        /// The last lines it wrote (standard error and output), its error message among them.
        output: String,
    },
    /// The service published no status in time; it has been stopped.
    #[error("{} published no status within {waited:?}; its last output:\n{output}", .exe.display())]
    Timeout {
        /// The binary.
        exe: PathBuf,
        /// How long it was given.
        waited: Duration,
        /// The last lines it wrote.
        output: String,
    },
    /// iceoryx2 refused the port that watches the service's status.
    #[error("cannot watch the status of `{instance}`: {reason}")]
    Port {
        /// The instance.
        instance: String,
        /// iceoryx2's error.
        reason: String,
    },
}

fn paths(p: &[PathBuf]) -> String {
    let shown: Vec<String> = p.iter().map(|p| p.display().to_string()).collect();
    shown.join(", ")
}

/// Why stopping a [`ServiceProcess`](crate::ServiceProcess) failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ServiceStopError {
    /// The process was still running when the time was up (it keeps running).
    #[error("the service did not exit within {0:?}")]
    StillRunning(Duration),
    /// Waiting for the process failed.
    #[error("cannot wait for the service: {0}")]
    Wait(String),
}
