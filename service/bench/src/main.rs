//! `cik-bench`: benchmarks of the CollisionIK engine and the paper's experiments; JSON out.

mod fk;
mod path;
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
    /// Forward kinematics: time per call, or the poses of given configurations.
    Fk(fk::FkArgs),
    /// Solve along a goal path: time per solve and motion quality.
    Solve(solve::SolveArgs),
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::Fk(args) => fk::run(&args),
        Command::Solve(args) => solve::run(&args),
    }
}
