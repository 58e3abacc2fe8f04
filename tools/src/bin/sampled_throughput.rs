//! `cavoid simulate` in sampled mode on Example A (1200 s horizon) against the minimal reference
//! loop of `benches/reference_loop.rs`, side by side in one run: each is run `reps` times,
//! alternating, and the medians of agent-steps/s are compared. The CLI figure is its whole
//! process (start, parse, validate, simulate, summary, exit) from the wall clock; its own
//! `agent_steps_per_second` (the simulation alone) is printed too. Also the library's
//! `simulate` in-process (no CLI), to separate the two.
//!
//! ```text
//! cargo build --release && taskset -c 1 cargo run --release -p cavoid-tools --bin sampled_throughput -- [reps]
//! ```
//!
//! Pin it to one core: unpinned, this 2-vCPU VM runs the child process on the other vCPU and
//! its simulation slows by ~25% against the same binary started from a shell.
#[path = "../../../benches/reference_loop.rs"]
mod reference_loop;

use cavoid::scenario::{Mode, Scenario};
use std::process::Command;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    // The repository (this crate is its tools/).
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let file = format!("{root}/scenarios/paper_example_a.json");
    let mut s = Scenario::from_json(&std::fs::read_to_string(&file).unwrap()).unwrap();
    s.simulation.mode = Mode::Sampled;
    s.simulation.horizon = 1200.0;
    let sys = s.validate().unwrap();
    let agent_steps = (sys.steps() * sys.n_agents() as u64) as f64;
    let bin =
        std::env::var("CAVOID_BIN").unwrap_or_else(|_| format!("{root}/target/release/cavoid"));
    let (mut cli, mut cli_sim, mut lib, mut reference) = (vec![], vec![], vec![], vec![]);
    for _ in 0..reps {
        let t = Instant::now();
        let out = Command::new(&bin)
            .args([
                "simulate",
                &file,
                "--mode",
                "sampled",
                "--horizon",
                "1200",
                "--json",
            ])
            .output()
            .expect("the cavoid binary runs (cargo build --release first)");
        cli.push(agent_steps / t.elapsed().as_secs_f64());
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
        cli_sim.push(v["agent_steps_per_second"].as_f64().unwrap());
        let t = Instant::now();
        std::hint::black_box(cavoid::sim::simulate(&sys).unwrap());
        lib.push(agent_steps / t.elapsed().as_secs_f64());
        let t = Instant::now();
        std::hint::black_box(reference_loop::run(&sys));
        reference.push(agent_steps / t.elapsed().as_secs_f64());
    }
    let best = |v: &Vec<f64>| v.iter().cloned().fold(0.0, f64::max);
    println!(
        "best of {reps}: reference {:.3e}, simulate {:.3e} ({:.2}x), CLI {:.3e} ({:.2}x)",
        best(&reference),
        best(&lib),
        best(&lib) / best(&reference),
        best(&cli),
        best(&cli) / best(&reference)
    );
    let (c, cs, l, r) = (median(cli), median(cli_sim), median(lib), median(reference));
    println!(
        "Example A, sampled, 1200 s, T_s = {} s: {} agent-steps per run, {reps} runs each, medians",
        sys.step(),
        agent_steps
    );
    println!("  reference loop          {:.3e} agent-steps/s", r);
    println!(
        "  cavoid::sim::simulate   {:.3e} agent-steps/s  ({:.2}x the reference)",
        l,
        l / r
    );
    println!("  cavoid simulate (CLI)   {:.3e} agent-steps/s  ({:.2}x the reference; its own simulation figure {:.3e})", c, c / r, cs);
}
