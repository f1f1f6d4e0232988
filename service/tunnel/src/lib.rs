//! cik-tunnel: carries one CollisionIK instance's topics between two iceoryx2 domains (two
//! hosts, or two sets of processes on one host) over a network link, so that a client far
//! from the service uses it as if it were next to it.
//!
//! A tunnel runs on each side. On the service's side ([`Side::Service`]) it reads the
//! service's version, status and solutions and publishes what clients send; on a client's
//! side ([`Side::Client`]) it stands in for the service: it creates the instance's services
//! with the service's own settings, publishes what the service sent and reads what clients
//! send. Which topic goes which way is declared once ([`FROM_SERVICE`], [`TO_SERVICE`]); the
//! events never cross, each side raises them itself ([`LOCAL_EVENTS`]). Messages cross as
//! their bytes, tagged with their versioned type name ([`wire`]).
//!
//! This library holds the iceoryx2 half and is built by default; the `cik-tunnel` binary,
//! built with the `tunnel` feature, puts it on Zenoh.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod error;
mod ports;
mod relay;
mod side;
pub mod wire;

pub use error::{FrameError, PortsOpenError, TunnelStartError};
pub use ports::{
    ClientReader, ClientWriter, Reader, SHAPE_SEND_TIMEOUT, ServiceReader, ServiceWriter, Writer,
};
pub use relay::{Frame, Link, Tunnel};
pub use side::{FROM_SERVICE, LOCAL_EVENTS, Side, TO_SERVICE, key};
