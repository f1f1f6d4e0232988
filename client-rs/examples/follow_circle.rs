//! Drives the end effector of a running service around a 10 cm circle for 5 s, one goal per
//! slot of a 200 Hz `Pacer`, and prints the tracking error and the slots missed. Start the service first: `cargo run --release -p cik-service -- --robot ur5`,
//! then `cargo run --release -p cik-client --example follow_circle -- ur5`.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, Pacer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let instance = std::env::args().nth(1).unwrap_or_else(|| "ur5".into());
    let mut client = Client::connect(&instance)?;
    println!(
        "connected to {instance}: {:?}",
        client.robot_info().joint_names
    );
    let mut pacer = Pacer::new(200.0, Duration::ZERO)?;
    let started = Instant::now();
    let mut worst = 0.0f64;
    let mut n = 0u32;
    while started.elapsed() < Duration::from_secs(5) {
        pacer.sleep();
        let t = started.elapsed().as_secs_f64();
        let a = std::f64::consts::TAU * t / 2.5;
        let offset = [0.0, 0.1 * a.cos() - 0.1, 0.1 * a.sin()];
        let seq = client.set_goal(ChainTarget::relative(offset, [0.0, 0.0, 0.0, 1.0]))?;
        let solution = client.wait_for_goal(seq, Duration::from_millis(100))?;
        if t > 1.0 {
            worst = worst.max(solution.position_error_m);
        }
        n += 1;
        if n.is_multiple_of(100) {
            println!(
                "t {t:5.2} s  q {:?}  position error {:.2} mm",
                solution.q(),
                1e3 * solution.position_error_m
            );
        }
    }
    println!(
        "{n} goals, worst position error after the first second {:.2} mm, {} slots missed",
        1e3 * worst,
        pacer.skipped_total()
    );
    Ok(())
}
