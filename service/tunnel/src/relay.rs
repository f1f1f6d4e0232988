//! A running tunnel: two threads, one reading this side's topics and handing them to the
//! link, one publishing what the link delivers, each with its own iceoryx2 node.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use cik_schemas::{ServiceKind, ServiceName};
use iceoryx2::prelude::Config;

use crate::error::{FrameError, PortsOpenError, TunnelStartError};
use crate::ports::{ClientReader, ClientWriter, Reader, ServiceReader, ServiceWriter, Writer};
use crate::side::Side;

/// The longest a reader sleeps between looks at its topics: the delay of a status or a shape
/// command (goals and solutions wake it at once).
const READ_POLL: Duration = Duration::from_millis(5);

/// Frames from the link waiting to be published (the link blocks when they are this many).
const INBOX: usize = 1024;

/// The longest a writer waits for a frame before it hands new subscribers their history.
const WRITE_POLL: Duration = Duration::from_millis(10);

/// Carries frames to the far side: the network half of a tunnel (Zenoh in `cik-tunnel`).
pub trait Link: Send + Sync + 'static {
    /// Sends one frame: topic `kind`, message type `tag`, the message's bytes. Delivery is
    /// the link's business (a frame the far side cannot be reached for is dropped).
    fn send(&self, kind: ServiceKind, tag: &'static str, bytes: &[u8]);
}

/// A frame the link received, for [`Tunnel::inbox`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// The topic.
    pub kind: ServiceKind,
    /// The message's type name, as the far side tagged it.
    pub tag: String,
    /// The message's bytes.
    pub bytes: Vec<u8>,
}

/// One side of a tunnel, relaying between this domain's iceoryx2 services of one instance
/// and a [`Link`]. Stopped when dropped.
#[derive(Debug)]
pub struct Tunnel {
    stop: Arc<AtomicBool>,
    inbox: SyncSender<Frame>,
    threads: Vec<JoinHandle<()>>,
}

impl Tunnel {
    /// Opens this side's ports for instance `name` in `domain` (this process's:
    /// [`cik_schemas::process_config`]) and starts
    /// relaying: what this side [sends](Side::sends) goes to `link`, what arrives in
    /// [`Tunnel::inbox`] is published here.
    ///
    /// # Errors
    /// [`TunnelStartError`] if a port is refused (another process publishes a topic of the
    /// instance that this side publishes) or a thread did not start.
    pub fn start(
        side: Side,
        name: &ServiceName,
        domain: &Config,
        link: Arc<dyn Link>,
    ) -> Result<Self, TunnelStartError> {
        match side {
            Side::Service => {
                Self::start_with(name, domain, link, ServiceReader::open, ServiceWriter::open)
            }
            Side::Client => {
                Self::start_with(name, domain, link, ClientReader::open, ClientWriter::open)
            }
        }
    }

    fn start_with<R: Reader + 'static, W: Writer + 'static>(
        name: &ServiceName,
        domain: &Config,
        link: Arc<dyn Link>,
        open_reader: fn(&ServiceName, &Config) -> Result<R, PortsOpenError>,
        open_writer: fn(&ServiceName, &Config) -> Result<W, PortsOpenError>,
    ) -> Result<Self, TunnelStartError> {
        let (inbox, frames) = sync_channel::<Frame>(INBOX);
        let mut tunnel = Self {
            stop: Arc::new(AtomicBool::new(false)),
            inbox,
            threads: Vec::new(),
        };
        let (n, d, stop) = (name.clone(), domain.clone(), Arc::clone(&tunnel.stop));
        tunnel.threads.push(spawn(
            "reader",
            move || open_reader(&n, &d),
            move |mut r| read(&mut r, &*link, &stop),
        )?);
        let (n, d, stop) = (name.clone(), domain.clone(), Arc::clone(&tunnel.stop));
        // On an error the reader started above is stopped as `tunnel` drops.
        tunnel.threads.push(spawn(
            "writer",
            move || open_writer(&n, &d),
            move |mut w| write(&mut w, &frames, &stop),
        )?);
        Ok(tunnel)
    }

    /// Where the link delivers the frames it receives (a clone per receiving callback).
    #[must_use]
    pub fn inbox(&self) -> SyncSender<Frame> {
        self.inbox.clone()
    }
}

impl Drop for Tunnel {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// Starts thread `what`: it opens its ports with `open` (they stay on it), reports whether
/// that worked, then runs `run`.
fn spawn<P, O, G>(what: &'static str, open: O, run: G) -> Result<JoinHandle<()>, TunnelStartError>
where
    O: FnOnce() -> Result<P, PortsOpenError> + Send + 'static,
    G: FnOnce(P) + Send + 'static,
{
    let (ready_tx, ready_rx) = sync_channel(1);
    let handle = std::thread::Builder::new()
        .name(format!("cik-tunnel-{what}"))
        .spawn(move || match open() {
            Ok(ports) => {
                let _ = ready_tx.send(Ok(()));
                run(ports);
            }
            Err(e) => {
                let _ = ready_tx.send(Err(e));
            }
        })
        .map_err(|_| TunnelStartError::Thread(what))?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(handle),
        Ok(Err(e)) => Err(e.into()),
        Err(_) => Err(TunnelStartError::Thread(what)),
    }
}

/// The reader's loop: this side's samples to the link until `stop`.
fn read(reader: &mut impl Reader, link: &dyn Link, stop: &AtomicBool) {
    while !stop.load(Ordering::Relaxed) {
        reader.wait(READ_POLL);
        reader.drain(&mut |kind, tag, bytes| link.send(kind, tag, bytes));
    }
}

/// The writer's loop: the link's frames published here until `stop`; a refused frame is
/// reported (at most once a second, with the count) and the loop goes on.
fn write(writer: &mut impl Writer, frames: &Receiver<Frame>, stop: &AtomicBool) {
    let mut refused = Refusals::default();
    while !stop.load(Ordering::Relaxed) {
        writer.refresh();
        match frames.recv_timeout(WRITE_POLL) {
            Ok(f) => {
                if let Err(e) = writer.write(f.kind, &f.tag, &f.bytes) {
                    refused.note(&e);
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return,
        }
    }
}

/// Refused frames, reported at most once a second.
#[derive(Debug, Default)]
struct Refusals {
    count: u64,
    reported: Option<Instant>,
}

impl Refusals {
    fn note(&mut self, e: &FrameError) {
        self.count += 1;
        if self
            .reported
            .is_none_or(|t| t.elapsed() >= Duration::from_secs(1))
        {
            eprintln!(
                "cik-tunnel: frame not published ({} so far): {e}",
                self.count
            );
            self.reported = Some(Instant::now());
        }
    }
}
