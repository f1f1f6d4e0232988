//! Client library of the CollisionIK service: connect to an instance, send goals and obstacles,
//! receive solutions and statistics, over iceoryx2 shared memory; and start the real service
//! as a child process for tests, demos and benchmarks.
//!
//! ```no_run
//! use std::time::Duration;
//! use cik_client::{ChainTarget, Client};
//!
//! let mut client = Client::connect("ur5")?;
//! let seq = client.set_goal(ChainTarget::relative([0.05, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]))?;
//! let solution = client.wait_for_goal(seq, Duration::from_millis(100))?;
//! println!("q = {:?}", solution.q());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod child_output;
mod client;
mod configuration;
mod connection;
mod error;
mod goal;
mod obstacle;
mod ports;
mod robot;
mod round_trip;
mod service_process;
mod shape_cache;
mod tunnel_process;
mod view;

pub use cik_rt::{Pacer, PacerError, Tick, monotonic_ns};
pub use cik_schemas::{
    CapsuleView, DOMAIN_ENV, DomainError, GoalEscape, GoalFrame, GoalKind, MAX_CHAINS, MAX_LINKS,
    MAX_OBSTACLE_POSES, MAX_TERMS, MAX_VIEWERS, ModeMsg, PartView, PoseMsg, RobotModelView,
    SCHEMA_VERSION, SceneView, ServiceKind, ServiceName, ServiceNameError, ShapeKind, ShapeRefusal,
    Solution, SolutionFlags, Status, ViewFrame, process_domain,
};
pub use client::Client;
pub use connection::{REMOTE_ENV, REMOTE_SILENCE, SHAPE_SEND_TIMEOUT};
pub use error::{
    ConfigurationError, ConnectError, GoalError, LinkNameError, ObstacleError, ServiceStartError,
    ServiceStopError, TermNameError, TunnelProcessError, WaitError,
};
pub use goal::{ChainTarget, GoalBuildError, GoalBuilder, GoalOptions};
pub use obstacle::SceneCloudOptions;
pub use robot::RobotDescription;
pub use service_process::{
    DEFAULT_START_TIMEOUT, SERVICE_BIN_ENV, ServiceProcess, ServiceProcessBuilder, service_binary,
};
pub use tunnel_process::{TUNNEL_BIN_ENV, TunnelProcess, free_loopback_port, tunnel_binary};
pub use view::{SceneSnapshot, ViewSubscriber};
