//! Large scenarios, criterion (figures: benches/results/*-large-scenarios.md):
//!
//! * `large/certify/N`: `cavoid certify`'s ledger for a 2-D crowd of N agents with one objective
//!   shape (each distinct (alpha, sigma, delta) is certified once; the initial separation by an
//!   interval sweep instead of all pairs).
//! * `large/check/N`: `cavoid check`'s f64 conditions (closest pair by a sweep).
//! * `large/closest_pair/N`: the sweep alone on the crowd's initial positions.
//!
//! Run: `cargo bench --bench large`.

use cavoid::generators::crowd;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn large(c: &mut Criterion) {
    let mut g = c.benchmark_group("large");
    g.sample_size(10);
    for &na in &[1_000usize, 10_000] {
        let sys = crowd(na, 2, 6.0, 1).validate().unwrap();
        g.bench_with_input(BenchmarkId::new("certify", na), &sys, |b, sys| {
            b.iter(|| cavoid::certify::certify(sys, cavoid_proofs::Variant::Paper))
        });
        g.bench_with_input(BenchmarkId::new("check", na), &sys, |b, sys| {
            b.iter(|| cavoid::check::numeric_checks(sys))
        });
    }
    for &na in &[10_000usize, 1_000_000] {
        let s = crowd(na, 2, 6.0, 1);
        let q: Vec<Vec<f64>> = s
            .agents
            .iter()
            .map(|a| a.initial_position.clone())
            .collect();
        g.bench_with_input(BenchmarkId::new("closest_pair", na), &q, |b, q| {
            b.iter(|| cavoid::sim::neighbors::closest_pair(q.len(), |i| &q[i]))
        });
    }
    g.finish();
}

criterion_group!(benches, large);
criterion_main!(benches);
