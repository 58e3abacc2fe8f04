//! Throughput benchmarks (criterion).
//!
//! * `example_a_sampled`: the paper's Example A in sampled mode (T_s = 0.01 s, 120 s, uniform
//!   noise), throughput in agent-steps (noise generation included).
//! * `example_a_continuous/120s`: Example A in its own continuous loop (the paper's setting:
//!   adaptive RK with Filippov stick/slip, theta switches located, sensing errors resampled every
//!   T_s = 0.01 s), run to the horizon as the library's `simulate` runs it (no recorder, so
//!   windows without interaction are as long as they can be; the CLI records a frame every few
//!   samples and ends its windows there); throughput in agent-periods (horizon / T_s x N, the
//!   same count as the sampled group).
//! * `crowd_2d/N`: N agents in 2-D with about 10 neighbours within R, uniform-grid neighbour
//!   search, 100 sampled steps per iteration (setup included); throughput in steps (so "elem/s" = steps/s).
//!
//! * `example_a_sampled/reference_loop`: the minimal loop of `benches/reference_loop.rs` on the
//!   same scenario (the same ZOH step, noise, objective, avoidance and theta terms, nothing else);
//!   `tools/src/bin/sampled_throughput.rs` compares it with the CLI side by side.
//!
//! Run: `cargo bench --bench simulate`; medians are in target/criterion/*/new/estimates.json.

use cavoid::generators::crowd;
use cavoid::scenario::{Mode, Scenario};
use cavoid::sim::simulate;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

mod reference_loop;

fn example_a(c: &mut Criterion) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper_example_a.json"
    ))
    .unwrap();
    let mut s = Scenario::from_json(&text).unwrap();
    s.simulation.mode = Mode::Sampled;
    let sys = s.validate().unwrap();
    let mut g = c.benchmark_group("example_a_sampled");
    g.throughput(Throughput::Elements(sys.steps() * sys.n_agents() as u64));
    g.sample_size(30);
    g.bench_function("120s_dt0.01", |b| b.iter(|| simulate(&sys).unwrap()));
    g.bench_function("reference_loop", |b| b.iter(|| reference_loop::run(&sys)));
    g.finish();
}

fn example_a_continuous(c: &mut Criterion) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper_example_a.json"
    ))
    .unwrap();
    let mut s = Scenario::from_json(&text).unwrap();
    s.simulation.mode = Mode::Continuous;
    let sys = s.validate().unwrap();
    let mut g = c.benchmark_group("example_a_continuous");
    g.throughput(Throughput::Elements(sys.steps() * sys.n_agents() as u64));
    g.sample_size(10);
    g.bench_function("120s", |b| b.iter(|| simulate(&sys).unwrap()));
    g.finish();
}

fn crowd_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("crowd_2d");
    g.sample_size(10);
    for na in [100usize, 1_000, 10_000] {
        let mut s = crowd(na, 2, 10.0, 1);
        s.simulation.horizon = 1.0;
        let sys = s.validate().unwrap();
        g.throughput(Throughput::Elements(sys.steps()));
        g.bench_with_input(BenchmarkId::from_parameter(na), &sys, |b, sys| {
            b.iter(|| simulate(sys).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, example_a, example_a_continuous, crowd_scaling);
criterion_main!(benches);
