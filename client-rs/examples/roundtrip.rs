//! Round-trip latency from the Rust client: `set_goal` to the solution answering it, as JSON.
//! `cargo run --release -p cik-client --example roundtrip -- <instance> [count]`.

use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let instance = args.next().unwrap_or_else(|| "ur5".into());
    let count: usize = args.next().map_or(Ok(2000), |s| s.parse())?;
    let mut client = Client::connect(&instance)?;
    let mut us = Vec::with_capacity(count);
    for k in 0..count + 100 {
        let x = 0.02 * (k as f64 * 0.01).sin();
        let t0 = Instant::now();
        let seq = client.set_goal(ChainTarget::relative([x, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]))?;
        client.wait_for_goal(seq, Duration::from_secs(1))?;
        if k >= 100 {
            us.push(t0.elapsed().as_secs_f64() * 1e6);
        }
    }
    us.sort_by(f64::total_cmp);
    let at = |p: f64| us[((us.len() - 1) as f64 * p).round() as usize];
    println!(
        "{{\"client\": \"rust\", \"instance\": \"{instance}\", \"round_trips\": {}, \"p50_us\": {:.1}, \"p99_us\": {:.1}, \"max_us\": {:.1}}}",
        us.len(),
        at(0.5),
        at(0.99),
        us[us.len() - 1]
    );
    Ok(())
}
