//! `ServiceProcess`: the client's launcher of the real `cik-service` for Python, a context
//! manager that starts the service, hands out clients and stops it on exit.

use std::path::PathBuf;

use cik_client::ServiceProcess as RustServiceProcess;
use pyo3::prelude::*;

use crate::client::Client;
use crate::convert::{duration, timeout as timeout_arg};
use crate::error::py_err;

/// A running ``cik-service`` child process on its own instance, stopped by ``stop()`` or on
/// leaving the ``with`` block (SIGTERM, then SIGKILL if it lingers):
/// ``with collisionik.ServiceProcess("ur5") as svc: c = svc.connect()``.
#[pyclass(module = "collisionik._native")]
pub(crate) struct ServiceProcess {
    inner: Option<RustServiceProcess>,
    instance: String,
    pid: u32,
}

#[pymethods]
impl ServiceProcess {
    /// Starts ``cik-service --instance <instance> --robot <robot> <args>`` and waits up to
    /// ``timeout`` seconds until its status sample names the child. ``instance`` defaults to
    /// a fresh name; ``exe`` to ``$CIK_SERVICE_BIN``, else ``cik-service`` beside the Python
    /// executable or in its parent folder, else on PATH.
    ///
    /// Raises ServiceStartError (with the service's last output) if it is not found, exits
    /// first or stays silent.
    #[new]
    #[pyo3(signature = (robot = "ur5", args = None, instance = None, exe = None, timeout = 30.0))]
    fn new(
        py: Python<'_>,
        robot: &str,
        args: Option<Vec<String>>,
        instance: Option<String>,
        exe: Option<PathBuf>,
        timeout: f64,
    ) -> PyResult<Self> {
        let mut builder = RustServiceProcess::builder()
            .args(["--robot", robot])
            .args(args.unwrap_or_default())
            .timeout(duration("timeout", timeout)?);
        if let Some(instance) = instance {
            builder = builder.instance(instance);
        }
        if let Some(exe) = exe {
            builder = builder.exe(exe);
        }
        let inner = py.detach(|| builder.start()).map_err(py_err)?;
        Ok(Self {
            instance: inner.instance().to_string(),
            pid: inner.pid(),
            inner: Some(inner),
        })
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&mut self, py: Python<'_>, _args: &Bound<'_, pyo3::types::PyTuple>) -> bool {
        self.stop(py);
        false
    }

    /// Stops the service (SIGTERM, then SIGKILL after a few seconds) and reaps it.
    fn stop(&mut self, py: Python<'_>) {
        if let Some(process) = self.inner.take() {
            py.detach(|| drop(process));
        }
    }

    /// A client connected to the service, waiting up to ``timeout`` seconds for it.
    #[pyo3(signature = (timeout = 5.0))]
    fn connect(&self, py: Python<'_>, timeout: f64) -> PyResult<Client> {
        Client::connect(py, &self.instance, timeout_arg(timeout)?)
    }

    /// The instance name: the service's topics are ``cik/<instance>/...``.
    #[getter]
    fn instance(&self) -> &str {
        &self.instance
    }

    /// The service's process id.
    #[getter]
    fn pid(&self) -> u32 {
        self.pid
    }

    /// Whether the service runs (not stopped, not exited).
    #[getter]
    fn is_running(&mut self) -> bool {
        self.inner
            .as_mut()
            .is_some_and(|p| matches!(p.try_wait(), Ok(None)))
    }

    /// The service's ``cik-service: ready ...`` line (what the system granted it), or None.
    #[getter]
    fn ready_line(&self, py: Python<'_>) -> Option<String> {
        let process = self.inner.as_ref()?;
        py.detach(|| process.ready_line())
    }

    fn __repr__(&self) -> String {
        format!(
            "ServiceProcess(instance={:?}, pid={}, running={})",
            self.instance,
            self.pid,
            self.inner.is_some()
        )
    }
}
