//! [`ServiceProcess`]: the one launcher of the real `cik-service` binary, for tests, demos and
//! benchmarks. It finds the binary, starts it on an instance name, takes it as ready once the
//! instance's status sample carries the child's process id, keeps reading the child's output
//! and stops the child when dropped.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use cik_schemas::{DOMAIN_ENV, ServiceKind, ServiceName, Status, domain_config, process_config};
use iceoryx2::prelude::{Config, LogLevel, set_log_level};

use crate::child_output::{Output, Stream, read};
use crate::client::Client;
use crate::error::{ConnectError, ServiceStartError, ServiceStopError};
use crate::ports::{Opener, new_node, receive_until};

/// The environment variable naming the `cik-service` binary.
pub const SERVICE_BIN_ENV: &str = "CIK_SERVICE_BIN";
/// The binary's file name.
const SERVICE_BIN: &str = "cik-service";
/// How long [`ServiceProcessBuilder::start`] waits for the status by default.
pub const DEFAULT_START_TIMEOUT: Duration = Duration::from_secs(30);
/// How long [`ServiceProcess::connect`] gives the (running) service to answer.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// How long a drop waits after SIGTERM before it sends SIGKILL.
const STOP_GRACE: Duration = Duration::from_secs(5);
/// How long [`ServiceProcess::ready_line`] waits for a line not printed yet, and a failed
/// start for the child's last output.
const OUTPUT_WAIT: Duration = Duration::from_secs(5);

/// A running `cik-service` child process, stopped when dropped (SIGTERM, then SIGKILL if it
/// has not exited within a few seconds).
///
/// ```no_run
/// use cik_client::ServiceProcess;
///
/// let service = ServiceProcess::builder().args(["--robot", "ur5"]).start()?;
/// let mut client = service.connect()?;
/// println!("{} solves for {}", service.instance(), client.robot_info().name);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct ServiceProcess {
    child: Child,
    exe: PathBuf,
    instance: String,
    output: Arc<Output>,
}

/// How to start a [`ServiceProcess`]: which binary, which instance, which arguments.
#[derive(Debug, Clone)]
pub struct ServiceProcessBuilder {
    exe: Option<PathBuf>,
    instance: Option<String>,
    args: Vec<OsString>,
    timeout: Duration,
    domain: Option<String>,
}

impl ServiceProcess {
    /// A builder: the binary found as [`ServiceProcessBuilder::exe`] says, a fresh instance
    /// name, no arguments, [`DEFAULT_START_TIMEOUT`].
    #[must_use]
    pub fn builder() -> ServiceProcessBuilder {
        ServiceProcessBuilder {
            exe: None,
            instance: None,
            args: Vec::new(),
            timeout: DEFAULT_START_TIMEOUT,
            domain: None,
        }
    }

    /// Connects a client to the service.
    ///
    /// # Errors
    /// [`ConnectError`] if the service went away.
    pub fn connect(&self) -> Result<Client, ConnectError> {
        Client::connect_with_timeout(&self.instance, CONNECT_TIMEOUT)
    }

    /// The instance name: the service's topics are `cik/<instance>/...`.
    #[must_use]
    pub fn instance(&self) -> &str {
        &self.instance
    }

    /// The child's process id.
    #[must_use]
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The binary that runs.
    #[must_use]
    pub fn exe(&self) -> &Path {
        &self.exe
    }

    /// The service's `cik-service: ready ...` line (what the operating system granted it:
    /// pinning, SCHED_FIFO, locked memory, CPU latency), as information. The service prints
    /// it just after its first status; this waits a few seconds for it if need be, and is
    /// `None` if the service printed none.
    #[must_use]
    pub fn ready_line(&self) -> Option<String> {
        self.output.ready_line(OUTPUT_WAIT)
    }

    /// The exit status, if the child has exited.
    ///
    /// # Errors
    /// [`ServiceStopError::Wait`] if the operating system cannot tell.
    pub fn try_wait(&mut self) -> Result<Option<ExitStatus>, ServiceStopError> {
        self.child
            .try_wait()
            .map_err(|e| ServiceStopError::Wait(e.to_string()))
    }

    /// Sends SIGTERM (the service's orderly stop) and waits up to `timeout` for the exit.
    ///
    /// # Errors
    /// [`ServiceStopError::StillRunning`] if it has not exited by then.
    pub fn terminate(&mut self, timeout: Duration) -> Result<ExitStatus, ServiceStopError> {
        if let Some(status) = self.try_wait()? {
            return Ok(status);
        }
        cik_rt::terminate(&self.child);
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.try_wait()? {
                return Ok(status);
            }
            if Instant::now() >= deadline {
                return Err(ServiceStopError::StillRunning(timeout));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Kills the service with SIGKILL (no clean-up at all) and reaps it.
    ///
    /// # Errors
    /// [`ServiceStopError::Wait`] if it cannot be reaped.
    pub fn kill(&mut self) -> Result<ExitStatus, ServiceStopError> {
        // An error only means that it has exited already; the wait tells.
        let _ = self.child.kill();
        self.child
            .wait()
            .map_err(|e| ServiceStopError::Wait(e.to_string()))
    }

    /// Waits until the instance's status carries the child's pid.
    fn wait_ready(
        &mut self,
        name: &ServiceName,
        domain: &Config,
        timeout: Duration,
    ) -> Result<(), ServiceStartError> {
        let node = new_node(domain).map_err(|e| ServiceStartError::Port {
            instance: self.instance.clone(),
            reason: e.to_string(),
        })?;
        let open = Opener { node: &node, name };
        let pid = self.pid();
        let deadline = Instant::now() + timeout;
        let mut status = None;
        loop {
            if let Some(exit) = self.child.try_wait().ok().flatten() {
                // Its last words are on their way through the pipes.
                self.output.wait_closed(OUTPUT_WAIT);
                return Err(ServiceStartError::Exited {
                    exe: self.exe.clone(),
                    status: exit,
                    output: self.output.text(),
                });
            }
            // The status service exists once the child has created it; until then (and while
            // it is being set up) opening it fails, and is tried again.
            if status.is_none() {
                status = open.subscriber::<Status>(ServiceKind::Status).ok();
            }
            let slice = (Instant::now() + Duration::from_millis(20)).min(deadline);
            match &status {
                Some(sub) => {
                    if receive_until(sub, slice, |s| s.pid == pid).is_some() {
                        return Ok(());
                    }
                }
                None => std::thread::sleep(slice.saturating_duration_since(Instant::now())),
            }
            if Instant::now() >= deadline {
                return Err(ServiceStartError::Timeout {
                    exe: self.exe.clone(),
                    waited: timeout,
                    output: self.output.text(),
                });
            }
        }
    }
}

impl Drop for ServiceProcess {
    fn drop(&mut self) {
        if self.terminate(STOP_GRACE).is_err() {
            let _ = self.kill();
        }
    }
}

impl ServiceProcessBuilder {
    /// The binary to run. Without it: `$CIK_SERVICE_BIN`, else `cik-service` next to the
    /// current executable or in its parent folder (cargo puts tests and examples one level
    /// below the binaries), else the first on `PATH`.
    #[must_use]
    pub fn exe(mut self, path: impl Into<PathBuf>) -> Self {
        self.exe = Some(path.into());
        self
    }

    /// The instance name (default: a fresh one, unique on this host).
    #[must_use]
    pub fn instance(mut self, name: impl Into<String>) -> Self {
        self.instance = Some(name.into());
        self
    }

    /// One more argument for the service, e.g. `--robot`, `ur5`, `--rate-hz`, `1000`.
    #[must_use]
    pub fn arg(mut self, arg: impl AsRef<OsStr>) -> Self {
        self.args.push(arg.as_ref().to_owned());
        self
    }

    /// More arguments for the service.
    #[must_use]
    pub fn args<A: AsRef<OsStr>>(mut self, args: impl IntoIterator<Item = A>) -> Self {
        self.args
            .extend(args.into_iter().map(|a| a.as_ref().to_owned()));
        self
    }

    /// Runs the service in iceoryx2 domain `domain` (its `$CIK_DOMAIN`; see
    /// [`cik_schemas::domain_config`]) instead of this process's: nothing of it is then
    /// reachable from here but through `cik-tunnel`, so [`ServiceProcess::connect`] does not
    /// find it. The launcher still watches its status there to know when it is ready.
    #[must_use]
    pub fn domain(mut self, domain: impl Into<String>) -> Self {
        self.domain = Some(domain.into());
        self
    }

    /// How long the service may take to publish its status.
    #[must_use]
    pub fn timeout(mut self, timeout: Duration) -> Self {
        self.timeout = timeout;
        self
    }

    /// Starts `<exe> --instance <instance> <args>` and waits until the instance's status
    /// sample carries the child's process id (not for a line of its output).
    ///
    /// # Errors
    /// [`ServiceStartError`]: no binary, a bad instance name, a child that cannot start, exits
    /// first (its exit status and last output, its error message among them, in the error)
    /// or publishes no status in time (then it is stopped).
    pub fn start(self) -> Result<ServiceProcess, ServiceStartError> {
        set_log_level(LogLevel::Error);
        let exe = locate(self.exe)?;
        let instance = self.instance.unwrap_or_else(fresh_instance);
        let name = ServiceName::new(&instance)
            .map_err(|_| ServiceStartError::InvalidInstance(instance.clone()))?;
        let domain = match &self.domain {
            Some(d) => domain_config(Some(d)),
            None => process_config().cloned(),
        }
        .map_err(ServiceStartError::Domain)?;
        let spawn_err = |e: std::io::Error| ServiceStartError::Spawn {
            exe: exe.clone(),
            reason: e.to_string(),
        };
        let mut command = Command::new(&exe);
        if let Some(d) = &self.domain {
            command.env(DOMAIN_ENV, d);
        }
        let mut child = command
            .arg("--instance")
            .arg(&instance)
            .args(&self.args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(spawn_err)?;
        let output = Arc::new(Output::default());
        let readers = [
            child
                .stdout
                .take()
                .map(|s| read(s, Stream::Stdout, &output)),
            child
                .stderr
                .take()
                .map(|s| read(s, Stream::Stderr, &output)),
        ];
        let mut process = ServiceProcess {
            child,
            exe: exe.clone(),
            instance,
            output,
        };
        // A reader that could not start: the process is stopped as `process` drops.
        for reader in readers.into_iter().flatten() {
            reader.map_err(spawn_err)?;
        }
        process.wait_ready(&name, &domain, self.timeout)?;
        Ok(process)
    }
}

/// The `cik-service` binary a [`ServiceProcess`] without an explicit one would run:
/// `$CIK_SERVICE_BIN`, else beside the current executable or in its parent folder, else on
/// `PATH`. For callers that run the binary themselves (e.g. `--describe`).
///
/// # Errors
/// [`ServiceStartError::NotFound`] listing where it looked.
pub fn service_binary() -> Result<PathBuf, ServiceStartError> {
    locate(None)
}

/// The binary: `explicit`, else `$CIK_SERVICE_BIN`, else beside the current executable or in
/// its parent folder, else on `PATH`.
fn locate(explicit: Option<PathBuf>) -> Result<PathBuf, ServiceStartError> {
    locate_binary(explicit, SERVICE_BIN_ENV, SERVICE_BIN)
        .map_err(|looked_in| ServiceStartError::NotFound { looked_in })
}

/// The binary `name`: `explicit`, else `$env`, else beside the running executable or one
/// folder up, else on PATH; every place looked at if none is executable.
pub(crate) fn locate_binary(
    explicit: Option<PathBuf>,
    env: &str,
    name: &str,
) -> Result<PathBuf, Vec<PathBuf>> {
    let from_env = std::env::var_os(env).filter(|v| !v.is_empty());
    let candidates: Vec<PathBuf> = match explicit.or(from_env.map(PathBuf::from)) {
        Some(p) => vec![p],
        None => {
            let exe = std::env::current_exe().ok();
            let beside = exe.as_deref().and_then(Path::parent);
            let path = std::env::var_os("PATH").unwrap_or_default();
            beside
                .into_iter()
                .chain(beside.and_then(Path::parent))
                .map(Path::to_path_buf)
                .chain(std::env::split_paths(&path))
                .map(|dir| dir.join(name))
                .collect()
        }
    };
    candidates
        .iter()
        .find(|p| is_executable(p))
        .cloned()
        .ok_or(candidates)
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

/// An instance name no other launcher of this host uses: the process id and a counter.
fn fresh_instance() -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "svc-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stand-ins for the service: shell scripts, by name. All are written before the first
    /// is run: a script written while another thread forks can be held open by that child
    /// and refuse to run ("text file busy").
    fn script(name: &str) -> PathBuf {
        use std::os::unix::fs::PermissionsExt;
        static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
        let dir = DIR.get_or_init(|| {
            let dir = std::env::temp_dir().join(format!("cik-launcher-{}", std::process::id()));
            for (name, body) in [
                ("liar", "echo 'cik-service: ready: fake'; exec sleep 60"),
                (
                    "quitter",
                    "echo 'Error: no robot named nowhere' >&2; exit 3",
                ),
                ("never", "exit 0"),
            ] {
                std::fs::create_dir_all(dir.join(name)).unwrap();
                let path = dir.join(name).join(SERVICE_BIN);
                std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
                std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
            }
            dir
        });
        dir.join(name).join(SERVICE_BIN)
    }

    #[test]
    fn a_ready_line_without_a_status_is_not_ready() {
        // It says it is ready but publishes nothing: the launcher gives up when the time is
        // up, and stops it.
        let exe = script("liar");
        let err = ServiceProcess::builder()
            .exe(&exe)
            .timeout(Duration::from_millis(300))
            .start()
            .unwrap_err();
        match err {
            ServiceStartError::Timeout { output, .. } => {
                assert!(output.contains("ready: fake"), "{output}");
            }
            e => panic!("expected a timeout, got {e}"),
        }
    }

    #[test]
    fn a_child_that_exits_first_is_reported_with_its_status_and_last_words() {
        let exe = script("quitter");
        let err = ServiceProcess::builder()
            .exe(&exe)
            .args(["--robot", "nowhere"])
            .start()
            .unwrap_err();
        match &err {
            ServiceStartError::Exited { status, output, .. } => {
                assert_eq!(status.code(), Some(3));
                assert!(output.contains("no robot named nowhere"), "{output}");
            }
            e => panic!("expected an early exit, got {e}"),
        }
        assert!(err.to_string().contains("no robot named nowhere"), "{err}");
    }

    #[test]
    fn a_missing_binary_names_where_it_was_looked_for() {
        let missing = std::env::temp_dir()
            .join("no-such-dir-cik")
            .join("cik-service");
        let err = ServiceProcess::builder().exe(&missing).start().unwrap_err();
        assert_eq!(
            err,
            ServiceStartError::NotFound {
                looked_in: vec![missing.clone()]
            }
        );
        assert!(err.to_string().contains(&missing.display().to_string()));
    }

    #[test]
    fn a_bad_instance_name_is_refused_before_anything_starts() {
        let exe = script("never");
        let err = ServiceProcess::builder()
            .exe(&exe)
            .instance("a/b")
            .start()
            .unwrap_err();
        assert_eq!(err, ServiceStartError::InvalidInstance("a/b".into()));
    }
}
