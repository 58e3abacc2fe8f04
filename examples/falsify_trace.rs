//! Diagnostic: the best robustness of one search as it improves.
//! `cargo run --release --example falsify_trace -- <case.json> <method> <seed> [budget]`
use cavoid::falsify::{default_property, falsify, Method, Options, SearchSpace, SpaceOptions};
use cavoid::fuzzing::Case;
use std::cell::Cell;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let usage = "usage: falsify_trace <case.json> <random|cmaes|local> <seed> [budget]";
    let fail = |msg: String| -> ! {
        eprintln!("falsify_trace: {msg}\n{usage}");
        std::process::exit(2)
    };
    if a.len() < 4 {
        fail("missing arguments".into());
    }
    let case: Case = std::fs::read_to_string(&a[1])
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        .unwrap_or_else(|e| fail(format!("{}: {e}", a[1])));
    let method = match a[2].as_str() {
        "random" => Method::Random,
        "cmaes" => Method::Cmaes,
        "local" => Method::Local,
        m => fail(format!("method must be random, cmaes or local, got {m:?}")),
    };
    let seed: u64 = a[3]
        .parse()
        .unwrap_or_else(|_| fail(format!("seed must be an unsigned integer, got {:?}", a[3])));
    let budget: u64 = match a.get(4) {
        None => 5000,
        Some(b) => b
            .parse()
            .unwrap_or_else(|_| fail(format!("budget must be an unsigned integer, got {b:?}"))),
    };
    let property = default_property(case.stress);
    let space = SearchSpace::new(case, &SpaceOptions::default())
        .unwrap_or_else(|e| fail(format!("{}: {e}", a[1])));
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
    .unwrap_or_else(|e| fail(e.to_string()));
    println!(
        "found {:?} sims {}",
        o.found.as_ref().map(|f| f.simulations),
        o.simulations
    );
    // The best run's V, if it is a valid system the simulator completes (a best candidate that
    // made the simulator give up or go non-finite has no trace to show).
    let best = o.best.as_ref().and_then(|b| space.case(&b.x).ok());
    if let Some(sys) = best.and_then(|c| c.system()) {
        let mut tr = cavoid::sim::MemoryTrace::default();
        let run = cavoid::sim::simulate_with(
            &sys,
            cavoid::sim::RunOptions {
                recorder: Some(&mut tr),
                record_every: 1,
                progress: None,
                verdict_only: false,
                deadline: None,
            },
        );
        let s = match run {
            Ok(s) => s,
            Err(e) => {
                println!("best: the simulator stopped: {e}");
                return;
            }
        };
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
