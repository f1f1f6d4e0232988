//! `cik-bench`: benchmarks of the CollisionIK engine and the paper's experiments; JSON out.

mod capsules;
mod cell;
mod chart;
mod cloud;
mod escape;
mod escape_service;
mod fk;
mod hull;
mod ipc;
mod jitter;
mod panoc;
mod paper;
mod path;
mod pick;
mod scene;
mod scene_cloud;
mod soak;
mod solve;
mod stats;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "cik-bench",
    version,
    about = "CollisionIK benchmarks and experiments"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// How tight the fitted link capsules of a URDF with meshes are.
    Capsules(capsules::CapsulesArgs),
    /// Pick problems in cluttered cells with and without the escape from dead ends, or the
    /// solve time beside a planning thread (`--load-s`).
    Escape(escape::EscapeArgs),
    /// Forward kinematics: time per call, or the poses of given configurations.
    Fk(fk::FkArgs),
    /// Build and simplify the convex hull of a point cloud.
    Hull(hull::HullArgs),
    /// How much this machine interrupts a spinning thread: the floor under latency tails.
    Jitter(jitter::JitterArgs),
    /// End-to-end latency through the real service over iceoryx2.
    Ipc(ipc::IpcArgs),
    /// The paper's experiments: tasks, robots, conditions and baselines; JSON and a report.
    Paper(paper::PaperArgs),
    /// Broad-phase cost as the obstacle count grows.
    Scene(scene::SceneArgs),
    /// Scene clouds: segmentation of synthetic depth-camera clouds of a table with objects.
    SceneCloud(scene_cloud::SceneCloudArgs),
    /// A long run of the real service: memory, overruns, latency and goal accounting.
    Soak(soak::SoakArgs),
    /// Solve along a goal path: time per solve and motion quality.
    Solve(solve::SolveArgs),
}

/// Where a robot given by name is looked for: `$CIK_ROBOTS_DIR`, `./robots`, then the
/// `robots/` folder of the source tree this binary was built from.
pub(crate) fn robot_search_path() -> cik_engine::RobotSearchPath {
    cik_engine::RobotSearchPath::from_env([
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots").into()
    ])
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Capsules(args) => capsules::run(&args),
        Command::Escape(args) => escape::run(&args),
        Command::Fk(args) => fk::run(&args),
        Command::Solve(args) => solve::run(&args),
        Command::Hull(args) => hull::run(&args),
        Command::Scene(args) => scene::run(&args),
        Command::SceneCloud(args) => scene_cloud::run(&args),
        Command::Ipc(args) => ipc::run(&args),
        Command::Jitter(args) => jitter::run(&args),
        Command::Soak(args) => soak::run(&args),
        Command::Paper(args) => paper::run(&args),
    }
}
