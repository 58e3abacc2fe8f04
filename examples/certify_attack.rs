//! Certify x falsify at scale: draw random physical specifications
//! ([`cavoid::attack::random_spec`]), synthesize a design for each (paper and tight variants,
//! `cavoid design`), keep the certified ones (all_hold) and attack each with the falsifier in
//! theorem mode ([`cavoid::attack::attack`], the runs of `cavoid certify --attack`). A confirmed
//! violation of a certified design is a contradiction; it is saved into corpus/counterexamples/
//! (replayed by `cargo test --test suite corpus_replay::`) and the example exits 1.
//!
//! ```text
//! cargo run --release --example certify_attack -- [specs] [budget per design] [horizon s] [seed]
//! ```
//! Defaults: 40 specs (80 designs drawn), budget 90 simulations per design, horizon 15 s, seed
//! 2024 (about 8 minutes on 2 cores; a stiff design, typically of the tight variant, can take
//! 20 s per attack at these settings and minutes at a 25 s horizon with budget 270). Specs are processed in parallel (rayon; each attack is parallel too); the figures
//! do not depend on the thread count.

use cavoid::attack::{attack, random_spec};
use cavoid_proofs::Variant;
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

#[derive(Default)]
struct Tally {
    drawn: u64,
    synthesized: u64,
    certified: u64,
    attacked: u64,
    delta_zero: u64,
    simulations: u64,
    contradictions: u64,
    least_separation: f64,
    lines: Vec<String>,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |k: usize, d: &str| args.get(k).cloned().unwrap_or_else(|| d.to_string());
    let specs: u64 = arg(0, "40").parse().expect("specs: an integer");
    let budget: u64 = arg(1, "90").parse().expect("budget: an integer");
    let horizon: f64 = arg(2, "15").parse().expect("horizon: seconds");
    let seed: u64 = arg(3, "2024").parse().expect("seed: an integer");
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus/counterexamples");
    let start = Instant::now();
    let done = AtomicU64::new(0);
    let per_spec: Vec<Tally> = (0..specs)
        .into_par_iter()
        .map(|k| {
            let spec = random_spec(seed, k, horizon);
            let mut t = Tally {
                least_separation: f64::INFINITY,
                ..Tally::default()
            };
            let mut seen: Vec<cavoid::scenario::Scenario> = Vec::new();
            for variant in [Variant::Paper, Variant::Tight] {
                t.drawn += 1;
                let Ok(syn) = cavoid::design::synthesize(&spec, variant) else {
                    continue;
                };
                t.synthesized += 1;
                if !syn.all_hold {
                    continue;
                }
                t.certified += 1;
                // With Delta = 0 both variants give the same design: attack it once.
                if seen.contains(&syn.scenario) {
                    continue;
                }
                seen.push(syn.scenario.clone());
                let seed_k = seed ^ (k << 1 | u64::from(variant == Variant::Tight));
                let rep =
                    attack(&syn.scenario, budget, seed_k, Some(&corpus)).expect("attack runs");
                t.attacked += 1;
                t.delta_zero += u64::from(spec.sensing_error_bound == 0.0);
                t.simulations += rep.simulations;
                t.contradictions += rep.contradictions;
                for r in &rep.runs {
                    if r.property == cavoid::falsify::Property::Separation {
                        if let Some(s) = r.least_robustness {
                            t.least_separation = t.least_separation.min(s);
                        }
                    }
                    if let Some(v) = &r.violation {
                        t.lines.push(format!(
                            "CONTRADICTION: spec {k} ({variant:?}, attack seed {seed_k}): {:?} at t = {:.4} s, value {} vs threshold {} ({:?}-guided, {:?} noise); saved {:?}; its case re-certifies: {:?}",
                            v.kind, v.time, v.value, v.threshold, r.property, r.noise, r.saved, r.case_certified
                        ));
                    }
                }
            }
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if n % 10 == 0 {
                eprintln!("{n} of {specs} specs done, {:.0} s", start.elapsed().as_secs_f64());
            }
            t
        })
        .collect();
    let mut all = Tally {
        least_separation: f64::INFINITY,
        ..Tally::default()
    };
    for t in per_spec {
        all.drawn += t.drawn;
        all.synthesized += t.synthesized;
        all.certified += t.certified;
        all.attacked += t.attacked;
        all.delta_zero += t.delta_zero;
        all.simulations += t.simulations;
        all.contradictions += t.contradictions;
        all.least_separation = all.least_separation.min(t.least_separation);
        all.lines.extend(t.lines);
    }
    for l in &all.lines {
        println!("{l}");
    }
    println!(
        "certify x falsify: {specs} specs x (paper, tight), budget {budget} simulations per design, horizon {horizon} s, seed {seed}"
    );
    println!("designs drawn         {}", all.drawn);
    println!("synthesized           {}", all.synthesized);
    println!("certified (all_hold)  {}", all.certified);
    println!(
        "attacked              {} ({} with Delta = 0; a Delta = 0 design, alike for both variants, once)",
        all.attacked, all.delta_zero
    );
    println!("simulations           {}", all.simulations);
    println!(
        "least separation rho  {:.6e} ((min distance - r) / R, separation-guided runs)",
        all.least_separation
    );
    println!("contradictions        {}", all.contradictions);
    println!(
        "wall time             {:.1} s",
        start.elapsed().as_secs_f64()
    );
    if all.contradictions > 0 {
        std::process::exit(1);
    }
}
