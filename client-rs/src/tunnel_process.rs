//! [`TunnelProcess`]: starts one side of a `cik-tunnel` (built with cik-tunnel's `tunnel`
//! feature) as a child process in a chosen iceoryx2 domain, for tests, demos and benchmarks
//! that reach a service in another domain; stops it when dropped.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use cik_schemas::{DOMAIN_ENV, ServiceName};

use crate::client::Client;
use crate::error::{ConnectError, ServiceStopError, TunnelProcessError};
use crate::service_process::locate_binary;

/// The environment variable naming the `cik-tunnel` binary.
pub const TUNNEL_BIN_ENV: &str = "CIK_TUNNEL_BIN";
const TUNNEL_BIN: &str = "cik-tunnel";
/// How long one connection attempt waits for the first samples.
const CONNECT_SLICE: Duration = Duration::from_secs(2);

/// A running `cik-tunnel`, stopped (SIGTERM, then SIGKILL after 5 s) when dropped.
#[derive(Debug)]
pub struct TunnelProcess {
    child: Child,
    exe: PathBuf,
    instance: String,
}

impl TunnelProcess {
    /// Starts the service's side of a tunnel for `instance`: in domain `domain` (`None`: this
    /// process's), listening on Zenoh endpoint `listen` (e.g. `tcp/127.0.0.1:7447`).
    ///
    /// # Errors
    /// [`TunnelProcessError`] if the binary is not found or does not start.
    pub fn service_side(
        instance: &str,
        domain: Option<&str>,
        listen: &str,
    ) -> Result<Self, TunnelProcessError> {
        Self::start(instance, domain, "--listen", listen)
    }

    /// Starts a client's side of a tunnel for `instance`: in domain `domain` (`None`: this
    /// process's), connecting to the service's side at `connect`. Clients in that domain
    /// then reach the instance with [`Client::connect_remote`](crate::Client::connect_remote).
    ///
    /// # Errors
    /// [`TunnelProcessError`] if the binary is not found or does not start.
    pub fn client_side(
        instance: &str,
        domain: Option<&str>,
        connect: &str,
    ) -> Result<Self, TunnelProcessError> {
        Self::start(instance, domain, "--connect", connect)
    }

    fn start(
        instance: &str,
        domain: Option<&str>,
        flag: &str,
        endpoint: &str,
    ) -> Result<Self, TunnelProcessError> {
        ServiceName::new(instance)
            .map_err(|_| TunnelProcessError::InvalidInstance(instance.to_string()))?;
        let exe = tunnel_binary()?;
        let mut command = Command::new(&exe);
        if let Some(d) = domain {
            cik_schemas::domain_config(Some(d)).map_err(TunnelProcessError::Domain)?;
            command.env(DOMAIN_ENV, d);
        }
        let child = command
            .args(["--instance", instance, flag, endpoint])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| TunnelProcessError::Spawn {
                exe: exe.clone(),
                reason: e.to_string(),
            })?;
        Ok(Self {
            child,
            exe,
            instance: instance.to_string(),
        })
    }

    /// Connects a client of this process's domain to the instance through this tunnel (a
    /// client's side in this domain), as [`Client::connect_remote`] does, trying again while
    /// the tunnel sets up its services or waits for the link and the service's first status,
    /// for up to `timeout`.
    ///
    /// # Errors
    /// The last [`ConnectError`] when `timeout` has passed, or at once one that trying again
    /// cannot mend (a schema mismatch, an invalid name or domain).
    pub fn connect(&self, timeout: Duration) -> Result<Client, ConnectError> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match Client::connect_remote_with_timeout(&self.instance, left.min(CONNECT_SLICE)) {
                Err(ConnectError::ServiceAbsent(_) | ConnectError::Timeout(_))
                    if Instant::now() < deadline =>
                {
                    std::thread::sleep(Duration::from_millis(20));
                }
                done => return done,
            }
        }
    }

    /// The child's process id.
    #[must_use]
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The binary it runs.
    #[must_use]
    pub fn exe(&self) -> &Path {
        &self.exe
    }

    /// Kills it (SIGKILL: no clean-up, as a crash) and reaps it.
    ///
    /// # Errors
    /// [`ServiceStopError::Wait`] if waiting for it failed.
    pub fn kill(&mut self) -> Result<ExitStatus, ServiceStopError> {
        // An error only means that it has exited already; the wait tells.
        let _ = self.child.kill();
        self.child
            .wait()
            .map_err(|e| ServiceStopError::Wait(e.to_string()))
    }

    /// Asks it to stop (SIGTERM) and waits up to `timeout`.
    ///
    /// # Errors
    /// [`ServiceStopError::StillRunning`] if it has not exited by then.
    pub fn terminate(&mut self, timeout: Duration) -> Result<ExitStatus, ServiceStopError> {
        let wait = |c: &mut Child| {
            c.try_wait()
                .map_err(|e| ServiceStopError::Wait(e.to_string()))
        };
        if let Some(status) = wait(&mut self.child)? {
            return Ok(status);
        }
        cik_rt::terminate(&self.child);
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = wait(&mut self.child)? {
                return Ok(status);
            }
            if Instant::now() >= deadline {
                return Err(ServiceStopError::StillRunning(timeout));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for TunnelProcess {
    fn drop(&mut self) {
        if self.terminate(Duration::from_secs(5)).is_err() {
            let _ = self.kill();
        }
    }
}

/// The `cik-tunnel` binary: `$CIK_TUNNEL_BIN`, else beside the current executable or in its
/// parent folder, else on `PATH`.
///
/// # Errors
/// [`TunnelProcessError::NotFound`] listing where it looked.
pub fn tunnel_binary() -> Result<PathBuf, TunnelProcessError> {
    locate_binary(None, TUNNEL_BIN_ENV, TUNNEL_BIN)
        .map_err(|looked_in| TunnelProcessError::NotFound { looked_in })
}

/// A free TCP port on the loopback interface for a tunnel's endpoint (the system's choice;
/// another process could take it before the tunnel binds it, which it then reports).
///
/// # Errors
/// The operating system's, if no port can be bound.
pub fn free_loopback_port() -> std::io::Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port())
}
