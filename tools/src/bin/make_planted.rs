//! Regenerates scenarios/planted/<stress>.json: one planted-defect case per stress mode for
//! `cavoid falsify` and its benchmark. For each mode, the first case the `planted` fuzz target's
//! decoder yields (from a fixed byte stream) with at least 3 agents and a horizon of at least 5 s
//! whose *nominal* run is clean, and for which a reference search (CMA-ES and random sampling,
//! 1000 simulations each, seed 999, which the benchmark does not use) confirms a violation in its
//! box: a known-broken design that still has to be searched.
//!
//! With `hard`: scenarios/planted/hard/<stress>.json, cases where uniform random sampling finds
//! nothing in 500 simulations (seed 999) but CMA-ES finds a violation within 4000 (seed 999):
//! instances whose violation set is small (the benchmark's hard ones). Modes without such a case
//! among the first 40 candidates are skipped.
//!
//! `cargo run --release -p cavoid-tools --bin make_planted [hard [mode ...]]`
use cavoid::falsify::{
    default_property, falsify, Method, Options, Property, SearchSpace, SpaceOptions,
};
use cavoid::fuzzing::{check, decode, Stress, Target};
use cavoid::sensing::PairRng;
use rand::RngCore;

fn main() {
    let hard = std::env::args().nth(1).as_deref() == Some("hard");
    // The repository (this crate is its tools/).
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let dir = root.join(if hard {
        "scenarios/planted/hard"
    } else {
        "scenarios/planted"
    });
    std::fs::create_dir_all(&dir).unwrap();
    // Optional further arguments: only these modes.
    let only: Vec<String> = std::env::args().skip(2).collect();
    for st in Stress::BROKEN {
        let target = Target::Planted(st);
        let name = target.stem().replacen("planted-", "", 1);
        if !only.is_empty() && !only.contains(&name) {
            continue;
        }
        let mut chosen = None;
        let mut tried = 0;
        for k in 0..20_000u64 {
            if hard && tried >= 40 {
                break;
            }
            let mut rng = PairRng::new(2026, k, 0, 0);
            let mut data = vec![0u8; 2048];
            rng.fill_bytes(&mut data);
            let Some(case) = decode(target, &data) else {
                continue;
            };
            if case.scenario.agents.len() < 3 || case.scenario.simulation.horizon < 5.0 {
                continue;
            }
            let (_, v) = check(&case).unwrap();
            if !v.is_empty() {
                continue;
            }
            let space = SearchSpace::new(case.clone(), &SpaceOptions::default()).unwrap();
            let search = |m: Method, budget: u64, property: Property| {
                falsify(
                    &space,
                    &Options {
                        method: m,
                        property,
                        budget,
                        seed: 999,
                        ..Options::default()
                    },
                    &|_| {},
                )
                .unwrap()
            };
            if hard {
                tried += 1;
                // Hard: random sampling ran its 500 simulations (not cut short by candidates
                // outside the hypotheses) and found nothing.
                let r = search(Method::Random, 500, default_property(st));
                if r.found.is_some() || r.simulations < 500 {
                    continue;
                }
                if let Some(found) = search(Method::Cmaes, 4000, default_property(st))
                    .found
                    .map(|f| (f.simulations, f.violation.kind))
                {
                    println!(
                        "{name} (hard): input {k}, {} agents, n = {}, reference: {found:?}",
                        case.scenario.agents.len(),
                        case.scenario.dimension
                    );
                    chosen = Some(case);
                    break;
                }
                continue;
            }
            // The easy cases were selected guided by every property (the default).
            let known = [Method::Cmaes, Method::Random].iter().find_map(|&m| {
                search(m, 1000, Options::default().property)
                    .found
                    .map(|f| (m, f.simulations, f.violation.kind))
            });
            if let Some(k2) = known {
                println!(
                    "{name}: input {k}, {} agents, n = {}, reference: {k2:?}",
                    case.scenario.agents.len(),
                    case.scenario.dimension
                );
                chosen = Some(case);
                break;
            }
        }
        let Some(mut case) = chosen else {
            if hard {
                println!("{name} (hard): none among the first 40 candidates");
                continue;
            }
            panic!("no planted case for {name}");
        };
        case.scenario.name = format!("planted_{name}");
        case.scenario.description = format!(
            "Planted defect `{name}` (one assumption of Theorem 5.1 broken on purpose); generated by examples/make_planted.rs from the planted fuzz target's decoder. The nominal run is clean; violations exist in the falsification box."
        );
        let text = serde_json::to_string_pretty(&case).unwrap() + "\n";
        std::fs::write(dir.join(format!("{name}.json")), text).unwrap();
    }
}
