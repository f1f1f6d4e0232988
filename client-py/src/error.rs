//! The Python exception classes, declared once with their docs and bases, and the mapping of
//! every Rust error of the client onto them.

use cik_client::{
    ConfigurationError as RConfiguration, ConnectError as RConnect, GoalError as RGoal,
    ObstacleError as RObstacle, ServiceStartError as RStart, TermNameError, WaitError as RWait,
};
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

/// Declares the exception classes (`create_exception!`) and [`add_exceptions`], which
/// registers every one of them, from one list.
macro_rules! exceptions {
    ($($name:ident($base:ty): $doc:literal;)+) => {
        $(pyo3::create_exception!(_native, $name, $base, $doc);)+

        /// Adds every exception class to the module.
        pub(crate) fn add_exceptions(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $(m.add(stringify!($name), m.py().get_type::<$name>())?;)+
            Ok(())
        }
    };
}

exceptions! {
    CikError(PyException): "Base class of every CollisionIK client error.";
    ConnectError(CikError): "The service could not be connected to.";
    ServiceAbsentError(ConnectError): "No service of that instance is running.";
    SchemaMismatchError(ConnectError): "The service speaks another schema version.";
    GoalError(CikError):
        "A goal was malformed (wrong chain count, not finite, zero quaternion, bad weight).";
    ConfigurationError(CikError):
        "A configuration was refused before sending: wrong length, not finite, or outside a joint's limits.";
    ObstacleError(CikError): "An obstacle command was malformed or named an unknown obstacle.";
    WaitTimeoutError(CikError): "No solution arrived within the timeout.";
    DisconnectedError(CikError): "The service went away (the client reconnects on the next call).";
    ServiceStartError(CikError):
        "The service process could not be started, or exited or stayed silent before it was ready.";
}

/// A Rust error of the client as the Python exception of its kind.
pub(crate) trait ToPyErr {
    /// The exception, with the error's message.
    fn to_py_err(&self) -> PyErr;
}

/// `e` as its Python exception (for `map_err`).
pub(crate) fn py_err(e: impl ToPyErr) -> PyErr {
    e.to_py_err()
}

/// DisconnectedError if the service is `gone`, else the operation's own exception.
fn gone_or(gone: bool, e: &impl ToString, own: impl FnOnce(String) -> PyErr) -> PyErr {
    if gone {
        DisconnectedError::new_err(e.to_string())
    } else {
        own(e.to_string())
    }
}

impl ToPyErr for RConnect {
    fn to_py_err(&self) -> PyErr {
        match self {
            Self::ServiceAbsent(_) => ServiceAbsentError::new_err(self.to_string()),
            Self::SchemaMismatch { .. } => SchemaMismatchError::new_err(self.to_string()),
            _ => ConnectError::new_err(self.to_string()),
        }
    }
}

impl ToPyErr for RGoal {
    fn to_py_err(&self) -> PyErr {
        gone_or(matches!(self, Self::Disconnected), self, GoalError::new_err)
    }
}

impl ToPyErr for RConfiguration {
    fn to_py_err(&self) -> PyErr {
        gone_or(
            matches!(self, Self::Disconnected),
            self,
            ConfigurationError::new_err,
        )
    }
}

impl ToPyErr for TermNameError {
    fn to_py_err(&self) -> PyErr {
        GoalError::new_err(self.to_string())
    }
}

impl ToPyErr for RObstacle {
    fn to_py_err(&self) -> PyErr {
        gone_or(
            matches!(self, Self::Disconnected),
            self,
            ObstacleError::new_err,
        )
    }
}

impl ToPyErr for RWait {
    fn to_py_err(&self) -> PyErr {
        match self {
            Self::Timeout => WaitTimeoutError::new_err(self.to_string()),
            Self::Disconnected => DisconnectedError::new_err(self.to_string()),
        }
    }
}

impl ToPyErr for RStart {
    fn to_py_err(&self) -> PyErr {
        ServiceStartError::new_err(self.to_string())
    }
}
