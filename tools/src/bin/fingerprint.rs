//! Bit-for-bit fingerprints of simulations: every scenario under `scenarios/` (both loops,
//! horizon capped at 60 s), small crowds in n = 1 and n = 4 (the kernels' runtime-dimension
//! paths) and every committed counterexample case (its own loop, and verdict-only as the oracle
//! runs it). One line per run: the name and an FNV-1a hash of every
//! recorded frame's bits plus the summary's numbers. Run before and after a refactoring that
//! must not change results, and `diff` the outputs:
//!
//! ```sh
//! cargo run --release -p cavoid-tools --bin fingerprint > before.txt
//! ```
//!
//! Each scenario run is also made without a recorder (`:summary`), and the line hashes the whole
//! JSON summary (every statistic, bit for bit, wall-clock figures left out). That run takes
//! other paths (no frames; in the continuous loop, windows without interaction that a recorder
//! on every sample would end at each sample), so it covers what the recorded runs do not.
use cavoid::scenario::{Mode, Scenario, System};
use cavoid::sim::{simulate_with, MemoryTrace, RunOptions};
use std::path::Path;

fn fnv(h: &mut u64, x: f64) {
    for b in x.to_bits().to_le_bytes() {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x100000001b3);
    }
}

fn run(name: &str, sys: &System, verdict_only: bool) {
    let mut trace = MemoryTrace::default();
    let res = simulate_with(
        sys,
        RunOptions {
            recorder: Some(&mut trace),
            record_every: 1,
            verdict_only,
            ..Default::default()
        },
    );
    let mut h = 0xcbf29ce484222325u64;
    for f in &trace.frames {
        fnv(&mut h, f.t);
        f.q.iter()
            .chain(&f.qd)
            .chain(&f.u)
            .for_each(|&x| fnv(&mut h, x));
        fnv(&mut h, f.lyapunov);
        f.pair_distances.iter().for_each(|&x| fnv(&mut h, x));
    }
    match res {
        Ok(s) => {
            fnv(&mut h, s.min_distance.unwrap_or(-1.0));
            fnv(&mut h, s.lyapunov_max_increase);
            fnv(&mut h, s.max_input_ratio);
            println!(
                "{name} {h:016x} frames={} steps={} rejected={}",
                trace.frames.len(),
                s.integrator.accepted_steps,
                s.integrator.rejected_steps
            );
        }
        Err(e) => println!("{name} {h:016x} error: {e}"),
    }
}

/// The run without a recorder: an FNV-1a hash of its JSON summary without the wall-clock fields.
fn run_summary(name: &str, sys: &System, verdict_only: bool) {
    let res = simulate_with(
        sys,
        RunOptions {
            verdict_only,
            ..Default::default()
        },
    );
    match res {
        Ok(s) => {
            let mut v = serde_json::to_value(&s).unwrap();
            if let Some(o) = v.as_object_mut() {
                o.retain(|k, _| !k.contains("second") && !k.contains("wall"));
            }
            let mut h = 0xcbf29ce484222325u64;
            for b in v.to_string().bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x100000001b3);
            }
            println!("{name}:summary {h:016x}");
        }
        Err(e) => println!("{name}:summary error: {e}"),
    }
}

fn main() {
    // The repository (this crate is its tools/).
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let mut files = Vec::new();
    for dir in ["scenarios", "scenarios/planted", "scenarios/planted/hard"] {
        let mut v: Vec<_> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        v.sort();
        files.extend(v);
    }
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        let Ok(sc) = Scenario::from_json(&text) else {
            continue;
        };
        for mode in [Mode::Sampled, Mode::Continuous] {
            let mut sc = sc.clone();
            sc.simulation.mode = mode;
            sc.simulation.horizon = sc.simulation.horizon.min(60.0);
            let Ok(sys) = sc.validate() else { continue };
            let name = format!("{}:{mode:?}", p.strip_prefix(root).unwrap().display());
            run(&name, &sys, false);
            run_summary(&name, &sys, false);
        }
    }
    // The runtime-dimension paths of the kernels (n other than 2 and 3): small crowds in n = 1
    // and n = 4, both loops, full and verdict-only.
    for n in [1, 4] {
        for mode in [Mode::Sampled, Mode::Continuous] {
            let mut sc = cavoid::generators::crowd(6, n, 3.0, 7);
            sc.simulation.mode = mode;
            sc.simulation.horizon = 5.0;
            let Ok(sys) = sc.validate() else {
                println!("crowd n = {n} {mode:?} invalid");
                continue;
            };
            let name = format!("crowd_6_n{n}:{mode:?}");
            run(&name, &sys, false);
            run(&format!("{name}:verdict"), &sys, true);
            run_summary(&name, &sys, false);
            run_summary(&format!("{name}:verdict"), &sys, true);
        }
    }
    let mut cx: Vec<_> = std::fs::read_dir(root.join("corpus/counterexamples"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    cx.sort();
    for p in &cx {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        let Some(case) = v.get("case") else { continue };
        let Ok(case) = serde_json::from_value::<cavoid::fuzzing::case::Case>(case.clone()) else {
            println!("{} undecodable", p.display());
            continue;
        };
        let Some(sys) = case.system() else { continue };
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        run(&name, &sys, false);
        run(&format!("{name}:verdict"), &sys, true);
        run_summary(&name, &sys, false);
        run_summary(&format!("{name}:verdict"), &sys, true);
    }
}
