//! `cik-tunnel`: one side of a tunnel that carries a CollisionIK instance's topics over Zenoh
//! between two iceoryx2 domains (another host, or another `$CIK_DOMAIN` on this one).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use cik_schemas::{ServiceKind, ServiceName};
use cik_tunnel::{Frame, Link, Side, Tunnel, key};
use clap::Parser;
use iceoryx2::prelude::*;
use zenoh::Wait;
use zenoh::pubsub::Publisher;
use zenoh::qos::{CongestionControl, Priority};

/// Where the service's side listens unless told otherwise: this host only.
const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

/// Carries one CollisionIK instance's topics over Zenoh between two iceoryx2 domains.
///
/// On the service's host (in its domain): `cik-tunnel --instance NAME --listen
/// [tcp/127.0.0.1:7447]`. On a client's host: `cik-tunnel --instance NAME --connect
/// tcp/HOST:PORT`; clients there then connect to NAME as to a local service (with
/// `CIK_REMOTE=1`, or `Client::connect_remote`, so that they judge its liveness by its status
/// heartbeat). The version, status, solutions and view topics (robot model, view frames, scene
/// view) cross from the service to the clients; goals, obstacle transforms and shape commands
/// (with their points) from the clients to the service; the events stay local, each side
/// raises them itself.
#[derive(Debug, Parser)]
#[command(
    name = "cik-tunnel",
    version,
    after_help = "Environment: CIK_DOMAIN names this process's iceoryx2 domain (the one the \
                  service or the clients run in; unset: the default one)."
)]
struct Args {
    /// The instance whose topics cross (`cik/<instance>/...`).
    #[arg(long)]
    instance: String,
    /// The service's side: listen for client sides on this Zenoh endpoint.
    #[arg(
        long,
        value_name = "ENDPOINT",
        num_args = 0..=1,
        default_missing_value = DEFAULT_LISTEN,
        required_unless_present = "connect",
        conflicts_with = "connect"
    )]
    listen: Option<String>,
    /// A client's side: connect to the service's side at this Zenoh endpoint (retried until
    /// it answers, and again whenever the link breaks).
    #[arg(long, value_name = "ENDPOINT")]
    connect: Option<String>,
    /// A Zenoh configuration file (JSON5) for TLS, authentication or access control; the
    /// endpoint flags above take precedence over its `listen` and `connect` sections.
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<PathBuf>,
}

/// The Zenoh half of the tunnel: one publisher per topic this side sends.
struct ZenohLink {
    publishers: Vec<(ServiceKind, Publisher<'static>)>,
}

impl Link for ZenohLink {
    fn send(&self, kind: ServiceKind, tag: &'static str, bytes: &[u8]) {
        if let Some((_, p)) = self.publishers.iter().find(|(k, _)| *k == kind) {
            // A put fails only when the session has closed; the tunnel is stopping then.
            let _ = p.put(bytes.to_vec()).attachment(tag).wait();
        }
    }
}

fn zenoh_config(args: &Args) -> anyhow::Result<zenoh::Config> {
    let mut config = match &args.zenoh_config {
        Some(path) => zenoh::Config::from_file(path)
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("reading {}", path.display()))?,
        None => zenoh::Config::default(),
    };
    let mut set = |key: &str, value: &str| {
        config
            .insert_json5(key, value)
            .map_err(|e| anyhow::anyhow!("zenoh configuration `{key}`: {e}"))
    };
    set("mode", r#""peer""#)?;
    // The far side is named, never searched for: no multicast, no gossip.
    set("scouting/multicast/enabled", "false")?;
    set("scouting/gossip/enabled", "false")?;
    match (&args.listen, &args.connect) {
        (Some(listen), _) => {
            set("listen/endpoints", &json5_list(listen))?;
            set("connect/endpoints", "[]")?;
        }
        (None, Some(connect)) => {
            set("listen/endpoints", "[]")?;
            set("connect/endpoints", &json5_list(connect))?;
            // Start without the far side and keep trying in the background (Zenoh's peer
            // default: no connect timeout), quickly, whenever it is gone.
            set("connect/exit_on_failure", "false")?;
            set(
                "connect/retry",
                r#"{ "period_init_ms": 100, "period_max_ms": 1000, "period_increase_factor": 2 }"#,
            )?;
        }
        (None, None) => anyhow::bail!("give --listen or --connect"),
    }
    Ok(config)
}

/// `["endpoint"]` as JSON5, the endpoint's quotes and backslashes escaped.
fn json5_list(endpoint: &str) -> String {
    let escaped = endpoint.replace('\\', "\\\\").replace('"', "\\\"");
    format!("[\"{escaped}\"]")
}

/// How each topic goes on the bus: what a client waits for first, not batched; shape
/// commands and the status never dropped under congestion; the view topics last, dropped
/// under congestion (a viewer misses a frame, the next one or the next second's resend
/// replaces it).
fn qos(kind: ServiceKind) -> (Priority, CongestionControl) {
    match kind {
        ServiceKind::Goal | ServiceKind::Solution | ServiceKind::ObstacleTransforms => {
            (Priority::InteractiveHigh, CongestionControl::Block)
        }
        ServiceKind::RobotModel | ServiceKind::ViewFrame | ServiceKind::SceneView => {
            (Priority::DataLow, CongestionControl::Drop)
        }
        _ => (Priority::Data, CongestionControl::Block),
    }
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    set_log_level(LogLevel::Error);
    let name = ServiceName::new(&args.instance).context("invalid --instance")?;
    let side = if args.listen.is_some() {
        Side::Service
    } else {
        Side::Client
    };
    // A node of its own that owns SIGINT/SIGTERM: the tunnel stops cleanly on either.
    let signals = NodeBuilder::new()
        .config(cik_schemas::process_config()?)
        .create::<ipc::Service>()
        .context("creating the iceoryx2 node")?;
    let session = zenoh::open(zenoh_config(&args)?)
        .wait()
        .map_err(|e| anyhow::anyhow!("{e}"))
        .context("opening the Zenoh session")?;
    let mut publishers = Vec::new();
    for &kind in side.sends() {
        let (priority, congestion) = qos(kind);
        let p = session
            .declare_publisher(key(&name, kind))
            .priority(priority)
            .congestion_control(congestion)
            .express(true)
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("declaring the publisher of {}", kind.suffix()))?;
        publishers.push((kind, p));
    }
    let domain = cik_schemas::process_config()?;
    let tunnel = Tunnel::start(side, &name, domain, Arc::new(ZenohLink { publishers }))?;
    let mut subscribers = Vec::new();
    for &kind in side.receives() {
        let inbox = tunnel.inbox();
        let s = session
            .declare_subscriber(key(&name, kind))
            .callback(move |sample| {
                let tag = sample
                    .attachment()
                    .and_then(|a| a.try_to_string().ok())
                    .map(|t| t.into_owned())
                    .unwrap_or_default();
                let bytes = sample.payload().to_bytes().into_owned();
                // Blocks while the writer is this far behind: the link slows down instead of
                // losing frames.
                let _ = inbox.send(Frame { kind, tag, bytes });
            })
            .wait()
            .map_err(|e| anyhow::anyhow!("{e}"))
            .with_context(|| format!("declaring the subscriber of {}", kind.suffix()))?;
        subscribers.push(s);
    }
    println!(
        "cik-tunnel: ready: instance {name}, {} side, {} {}, domain {}",
        match side {
            Side::Service => "service",
            Side::Client => "client",
        },
        if side == Side::Service {
            "listening on"
        } else {
            "connecting to"
        },
        args.listen
            .as_deref()
            .or(args.connect.as_deref())
            .unwrap_or(""),
        cik_schemas::process_domain().unwrap_or_else(|| "default".into()),
    );
    while signals.wait(Duration::from_millis(200)).is_ok() {}
    drop(subscribers);
    drop(tunnel);
    let _ = session.close().wait();
    Ok(())
}
