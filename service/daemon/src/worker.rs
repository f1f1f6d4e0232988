//! The shape worker: receives obstacle shape commands, builds hulls and scene-cloud parts off
//! the solver thread, and hands finished scene changes to it through a bounded channel.

use std::sync::mpsc::{Receiver, SyncSender};
use std::time::Duration;

use cik_engine::{Obstacle, ObstacleId};
use cik_schemas::{ServiceName, ShapeOp, wake};
use iceoryx2::prelude::*;

use crate::convert::{ShapeBuilder, ShapeReject, build_obstacle};
use crate::ports::WorkerPorts;

/// Longest the worker sleeps without a shape command: it then frees the obstacles the solver
/// took out, looks for commands whose event was lost, and checks for dead clients.
const IDLE_WAKE: Duration = Duration::from_millis(100);

/// How often the worker checks whether a client holding ports has died.
const CLEANUP_PERIOD: Duration = Duration::from_secs(1);

/// Removes what crashed processes (a SIGKILLed client, say) left behind: their nodes, ports
/// and segments, so that their publisher and subscriber slots are free for new clients.
/// Reads iceoryx2's files: never on the solver thread.
pub fn clean_stale_resources() -> usize {
    let mut cleaned = 0;
    let _ = Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state
            && view.try_remove_stale_resources().is_ok()
        {
            cleaned += 1;
        }
        CallbackProgression::Continue
    });
    cleaned
}

/// A scene change ready to apply between two cycles.
#[derive(Debug)]
pub enum SceneChange {
    /// Add an obstacle (its id must be free).
    Add(Obstacle),
    /// Replace an obstacle (or add it).
    Replace(Obstacle),
    /// Remove an obstacle.
    Remove(ObstacleId),
}

/// The worker's answer to one shape command.
#[derive(Debug)]
pub struct ShapeResult {
    /// The command's sequence number.
    pub seq: u64,
    /// What to do, or why not.
    pub change: Result<SceneChange, ShapeReject>,
    /// Time spent building (ns).
    pub build_ns: u64,
    /// The built hull's excess over the exact hull (m, largest over parts; 0 if none).
    pub excess_m: f64,
}

/// Runs the worker until `stop` is set or the solver side hangs up. `garbage` receives
/// obstacles the solver thread took out of its scene, so that their memory is freed here and
/// not on the solver thread.
pub fn run(
    name: ServiceName,
    results: SyncSender<ShapeResult>,
    garbage: Receiver<Obstacle>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    solver_cpu: Option<usize>,
    link_count: usize,
) -> anyhow::Result<()> {
    if let Some(cpu) = solver_cpu
        && let Err(e) = cik_rt::avoid_cpu(cpu)
    {
        eprintln!("cik-service: cannot keep the shape worker off CPU {cpu} ({e})");
    }
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()?;
    let ports = WorkerPorts::create(&node, &name)?;
    let mut builder = ShapeBuilder::default();
    let mut last_cleanup = std::time::Instant::now();
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        // Woken by the clients' shapes-ready event, never by their goals: a wake-up takes the
        // core from whatever runs there (a spinning client, in busy-poll set-ups).
        if ports.shapes_ready.timed_wait(|_| {}, IDLE_WAKE).is_err() {
            // Interrupted by a signal (or a broken listener): do not spin on it.
            std::thread::sleep(Duration::from_millis(5));
        }
        while let Ok(old) = garbage.try_recv() {
            drop(old);
        }
        if last_cleanup.elapsed() >= CLEANUP_PERIOD {
            // Only when a port's owner died: the cleanup itself reads iceoryx2's files.
            if ports.port_owner_died() {
                clean_stale_resources();
            }
            last_cleanup = std::time::Instant::now();
        }
        loop {
            let sample = match ports.shapes.receive() {
                Ok(Some(sample)) => sample,
                Ok(None) => break,
                Err(e) => {
                    // E.g. the publisher's grown segment could not be mapped (out of memory):
                    // say so, the command never reaches the scene.
                    eprintln!("cik-service: a shape command could not be received: {e:?}");
                    break;
                }
            };
            let cmd = *sample.user_header();
            let started = std::time::Instant::now();
            let change = match ShapeOp::from_wire(cmd.op) {
                Some(ShapeOp::Remove) => Ok(SceneChange::Remove(cmd.id)),
                Some(ShapeOp::Add) => {
                    build_obstacle(&cmd, sample.payload(), &mut builder, link_count)
                        .map(SceneChange::Add)
                }
                Some(ShapeOp::Replace) => {
                    build_obstacle(&cmd, sample.payload(), &mut builder, link_count)
                        .map(SceneChange::Replace)
                }
                None => Err(ShapeReject::Kind),
            };
            drop(sample);
            let excess_m = match &change {
                Ok(SceneChange::Add(o) | SceneChange::Replace(o)) => o.shape.hull_excess_m(),
                _ => 0.0,
            };
            let build_ns = u64::try_from(started.elapsed().as_nanos()).unwrap_or(u64::MAX);
            if results
                .send(ShapeResult {
                    seq: cmd.seq,
                    change,
                    build_ns,
                    excess_m,
                })
                .is_err()
            {
                return Ok(());
            }
            // The solver loop sleeps on its wake event in event mode: the new shape is
            // applied, and solved against, now rather than at its next wake-up.
            let _ = ports
                .wake
                .notify_with_custom_event_id(EventId::new(wake::SHAPES));
        }
    }
    Ok(())
}
