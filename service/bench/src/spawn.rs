//! Starting the real `cik-service` for a benchmark and connecting a client to it.

use std::io::{BufRead as _, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use cik_client::Client;

/// A running service, stopped by SIGTERM when dropped.
#[derive(Debug)]
pub struct Service {
    pub child: Child,
    pub instance: String,
    /// Its `ready` line (what the OS granted: pinning, SCHED_FIFO, mlock, CPU latency), once
    /// printed.
    ready: std::sync::mpsc::Receiver<String>,
}

impl Service {
    /// Starts `exe` (default: `cik-service` next to this binary) on a fresh instance name.
    pub fn start(exe: Option<&PathBuf>, tag: &str, args: &[&str]) -> anyhow::Result<Self> {
        let exe = match exe {
            Some(p) => p.clone(),
            None => std::env::current_exe()?.with_file_name("cik-service"),
        };
        let instance = format!("bench-{tag}-{}", std::process::id());
        let mut child = Command::new(&exe)
            .args(["--instance", &instance])
            .args(args)
            .stdout(Stdio::piped())
            .spawn()
            .with_context(|| format!("starting {}", exe.display()))?;
        let (tx, ready) = std::sync::mpsc::channel();
        if let Some(out) = child.stdout.take() {
            // Reads to the end, so that the service never blocks on a full pipe.
            std::thread::spawn(move || {
                for line in BufReader::new(out).lines().map_while(Result::ok) {
                    if line.starts_with("cik-service: ready") {
                        let _ = tx.send(line);
                    }
                }
            });
        }
        Ok(Self {
            child,
            instance,
            ready,
        })
    }

    /// The service's `ready` line, if it has printed it (it has once a client connected).
    pub fn ready_line(&self) -> Option<String> {
        self.ready.recv_timeout(Duration::from_secs(1)).ok()
    }

    /// Connects, retrying while the service comes up (at most 20 s).
    pub fn connect(&self) -> anyhow::Result<Client> {
        let started = Instant::now();
        loop {
            match Client::connect(&self.instance) {
                Ok(c) => return Ok(c),
                Err(_) if started.elapsed() < Duration::from_secs(20) => {
                    std::thread::sleep(Duration::from_millis(50));
                }
                Err(e) => bail!("the service did not come up: {e}"),
            }
        }
    }

    /// The service's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }
}

impl Drop for Service {
    fn drop(&mut self) {
        cik_rt::terminate(&self.child);
        let _ = self.child.wait();
    }
}
