//! Profile helper: simulate a 10,000-agent 2-D crowd for 20 sampled steps.
//! `cargo run --release -p cavoid-tools --bin crowd_profile -- [agents] [horizon s]`
fn main() {
    let na: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let mut s = cavoid::generators::crowd(na, 2, 10.0, 1);
    s.simulation.horizon = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.2);
    let sys = s.validate().unwrap();
    let t = std::time::Instant::now();
    let sum = cavoid::sim::simulate(&sys).unwrap();
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{na} agents: {:.3} ms/step, min distance {:?}",
        dt * 1e3 / sys.steps() as f64,
        sum.min_distance
    );
}
