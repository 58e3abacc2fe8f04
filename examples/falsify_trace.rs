//! Diagnostic: the best robustness of one search as it improves.
//! `cargo run --release --example falsify_trace -- <case.json> <method> <seed> [budget]`
use cavoid::falsify::{default_property, falsify, Method, Options, SearchSpace, SpaceOptions};
use cavoid::fuzzing::Case;
use std::cell::Cell;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 4 {
        eprintln!("usage: falsify_trace <case.json> <random|cmaes|local> <seed> [budget]");
        std::process::exit(2);
    }
    let case: Case = serde_json::from_str(&std::fs::read_to_string(&a[1]).unwrap()).unwrap();
    let method = match a[2].as_str() {
        "random" => Method::Random,
        "local" => Method::Local,
        _ => Method::Cmaes,
    };
    let seed: u64 = a[3].parse().unwrap();
    let budget: u64 = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(5000);
    let property = default_property(case.stress);
    let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
    let last = Cell::new(f64::INFINITY);
    let o = falsify(
        &space,
        &Options {
            method,
            property,
            budget,
            seed,
            ..Options::default()
        },
        &|p| {
            if p.best < last.get() {
                last.set(p.best);
                println!("{}\t{:.6e}", p.simulations, p.best);
            }
        },
    )
    .unwrap();
    println!(
        "found {:?} sims {}",
        o.found.as_ref().map(|f| f.simulations),
        o.simulations
    );
    if let Some(Ok(case)) = o.best.as_ref().map(|b| space.case(&b.x)) {
        let sys = case.system().unwrap();
        let mut tr = cavoid::sim::MemoryTrace::default();
        let s = cavoid::sim::simulate_with(
            &sys,
            cavoid::sim::RunOptions {
                recorder: Some(&mut tr),
                record_every: 1,
                progress: None,
            },
        )
        .unwrap();
        println!(
            "best: step change {:e} initial V {:e} allowance {:e}",
            s.lyapunov.max_step_change,
            s.lyapunov.initial,
            cavoid::fuzzing::oracle::lyapunov_allowance(&sys, &s)
        );
        let every = (tr.frames.len() / 40).max(1);
        let mut prev = f64::NAN;
        for (k, f) in tr.frames.iter().enumerate() {
            let dv = f.lyapunov - prev;
            prev = f.lyapunov;
            if k % every == 0 {
                let sp: f64 = f.qd.iter().map(|v| v * v).sum::<f64>().sqrt();
                println!(
                    "t {:.2} V {:.6e} dV {:.3e} |qd| {:.3e}",
                    f.t, f.lyapunov, dv, sp
                );
            }
        }
    }
}
