//! `cik-service`: the CollisionIK solver process. This first piece loads a robot and reports
//! its model and the forward kinematics of its starting configuration.

use cik_engine::{Kinematics, Robot};
use clap::Parser;

/// The CollisionIK real-time solver process.
#[derive(Debug, Parser)]
#[command(name = "cik-service", version)]
struct Args {
    /// Robot name (searched in ./robots and the source tree) or path to a robot folder.
    #[arg(long, default_value = "ur5")]
    robot: String,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let robot = Robot::load(&args.robot)?;
    let model = &robot.model;
    println!(
        "robot {} ({}): {} dof, {} links, {} chain(s), schema v{}",
        robot.config.name,
        robot.dir.display(),
        model.dof(),
        model.links().len(),
        model.chains().len(),
        cik_schemas::SCHEMA_VERSION
    );
    println!(
        "{:<24} {:>10} {:>10} {:>10} {:>10}",
        "joint", "lower", "upper", "vmax", "start"
    );
    for (joint, q0) in model.joints().iter().zip(&robot.config.start) {
        println!(
            "{:<24} {:>10.4} {:>10.4} {:>10.4} {:>10.4}",
            joint.name, joint.lower, joint.upper, joint.velocity_limit, q0
        );
    }
    let mut kin = Kinematics::new(model);
    kin.update(model, &robot.config.start)?;
    println!("forward kinematics at the starting configuration (base frame):");
    for chain in model.chains() {
        for &link in &chain.links {
            let pose = kin.link_pose(link);
            let p = pose.translation;
            let q = pose.quaternion();
            println!(
                "  {:<28} p = [{:>8.4} {:>8.4} {:>8.4}] m  q(xyzw) = [{:>7.4} {:>7.4} {:>7.4} {:>7.4}]",
                model.links()[link].name,
                p.x,
                p.y,
                p.z,
                q.x,
                q.y,
                q.z,
                q.w
            );
        }
    }
    Ok(())
}
