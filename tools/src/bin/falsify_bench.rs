//! The falsification benchmark (ARCH-COMP style): on each planted-defect scenario
//! (scenarios/planted/*.json), for each method, runs with seeds 1..=RUNS: how many falsified, and
//! the median simulations and seconds to the first confirmed violation (over the runs that
//! falsified). Then the least robustness each method reaches on the paper's examples and on the
//! designs `cavoid design` certifies (--keep-going over the whole budget).
//!
//! `cargo run --release -p cavoid-tools --bin falsify_bench -- [budget] [runs] [robustness budget]`
//! (defaults 5000, 10, 500; random sampling gets 10x the budget on the hard instances, so that its
//! median is measured, not cut off; the ratio of the medians comes with a 95% percentile-bootstrap
//! interval, [`cavoid::falsify::stats`]). Writes one row per run to target/falsify-bench.tsv and
//! prints Markdown tables; a run worth keeping is committed as
//! `benches/results/<date>-falsify-planted.{tsv,md}` (the TSV, and the tables with the command,
//! machine and commit), next to the earlier ones.
//! For a partial run (while tuning, or more seeds): `FALSIFY_BENCH_ONLY=hard/` keeps the
//! instances whose name contains one of its comma-separated words, `FALSIFY_BENCH_METHODS=cmaes,local`
//! the methods, `FALSIFY_BENCH_SEED0=101` starts the seeds there (seeds SEED0..SEED0+RUNS-1); the
//! TSV then goes to target/falsify-bench-partial.tsv and the robustness table is skipped.
use cavoid::falsify::stats::{median, ratio_of_medians};
use cavoid::falsify::{
    default_property, falsify, Method, Options, Property, SearchSpace, SpaceOptions,
};
use cavoid::fuzzing::{Case, Stress, Target};
use std::io::Write;

/// Random sampling's budget on the hard instances, as a multiple of the others'.
const RANDOM_HARD_FACTOR: u64 = 10;

/// "Rx (lo-hi)": random's median over CMA-ES's with its 95% bootstrap interval.
fn ratio_cell(random: &[f64], cmaes: &[f64]) -> String {
    match ratio_of_medians(random, cmaes, 0.95, 20_000, 1) {
        Some(i) => format!("{:.1}x ({:.1}-{:.1}x)", i.ratio, i.lower, i.upper),
        None => "-".into(),
    }
}

fn main() {
    let arg = |k: usize, d: u64| {
        std::env::args()
            .nth(k)
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let (budget, runs, rob_budget) = (arg(1, 5000), arg(2, 10), arg(3, 500));
    // The repository (this crate is its tools/).
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap();
    let only = std::env::var("FALSIFY_BENCH_ONLY").ok();
    let pick = std::env::var("FALSIFY_BENCH_METHODS").ok();
    let methods: Vec<Method> = [Method::Random, Method::Cmaes, Method::Local]
        .into_iter()
        .filter(|m| {
            pick.as_ref().is_none_or(|p| {
                p.split(',')
                    .any(|w| w.eq_ignore_ascii_case(&format!("{m:?}")))
            })
        })
        .collect();
    let seed0: u64 = match std::env::var("FALSIFY_BENCH_SEED0") {
        Ok(v) => v.parse().unwrap_or_else(|_| {
            eprintln!("FALSIFY_BENCH_SEED0 must be an unsigned integer, got {v:?}");
            std::process::exit(2)
        }),
        Err(_) => 1,
    };
    if seed0.checked_add(runs).is_none() {
        eprintln!("FALSIFY_BENCH_SEED0 + runs must fit in 64 bits, got {seed0} + {runs}");
        std::process::exit(2)
    }
    let partial = only.is_some() || pick.is_some() || seed0 != 1;
    let tsv_path = if partial {
        root.join("target/falsify-bench-partial.tsv")
    } else {
        root.join("target/falsify-bench.tsv")
    };
    std::fs::create_dir_all(tsv_path.parent().unwrap()).unwrap();
    let mut tsv = std::fs::File::create(&tsv_path).unwrap();
    writeln!(
        tsv,
        "scenario\tmethod\tseed\tbudget\tfound\tsimulations\tseconds\tkind"
    )
    .unwrap();
    let mut planted = Vec::new();
    for sub in ["scenarios/planted", "scenarios/planted/hard"] {
        let mut v: Vec<_> = std::fs::read_dir(root.join(sub))
            .map(|rd| {
                rd.map(|e| e.unwrap().path())
                    .filter(|p| p.extension().is_some_and(|e| e == "json"))
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        planted.extend(v);
    }
    if partial {
        // The columns of the methods that run (and the ratio when random and CMA-ES both do).
        let names: Vec<String> = methods
            .iter()
            .map(|m| format!("{m:?}: falsified, median sims / s"))
            .collect();
        let both = methods.contains(&Method::Random) && methods.contains(&Method::Cmaes);
        println!(
            "| planted defect | requirement | coords | {} |{}",
            names.join(" | "),
            if both {
                " random / CMA-ES (median sims, 95% bootstrap interval) |"
            } else {
                ""
            }
        );
        println!(
            "|---|---|---|{}",
            "---|".repeat(methods.len() + both as usize)
        );
    } else {
        println!("| planted defect | requirement | coords | random: falsified, median sims / s | CMA-ES | local | random / CMA-ES (median sims, 95% bootstrap interval) |");
        println!("|---|---|---|---|---|---|---|");
    }
    for p in &planted {
        let case: Case = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let hard = p.parent().is_some_and(|d| d.ends_with("hard"));
        let name = if hard { format!("hard/{stem}") } else { stem };
        if only
            .as_ref()
            .is_some_and(|o| !o.split(',').any(|w| !w.is_empty() && name.contains(w)))
        {
            continue;
        }
        // The requirement of each instance (as in ARCH-COMP, stated per instance).
        let property = default_property(case.stress);
        let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
        let mut cells = Vec::new();
        let mut runs_all: Vec<Vec<f64>> = Vec::new();
        for &m in &methods {
            // On the hard instances random sampling gets 10x the budget, so that its median is
            // observed rather than cut off at the budget (the ratio would otherwise be a bound).
            let budget = if hard && m == Method::Random {
                RANDOM_HARD_FACTOR * budget
            } else {
                budget
            };
            let (mut sims, mut secs, mut found) = (vec![], vec![], 0);
            for seed in seed0..seed0 + runs {
                let o = falsify(
                    &space,
                    &Options {
                        method: m,
                        property,
                        budget,
                        seed,
                        ..Options::default()
                    },
                    &|_| {},
                )
                .unwrap();
                let kind = o
                    .found
                    .as_ref()
                    .map_or("-".into(), |f| format!("{:?}", f.violation.kind));
                if let Some(f) = &o.found {
                    found += 1;
                    sims.push(f.simulations as f64);
                    secs.push(f.seconds);
                }
                writeln!(
                    tsv,
                    "{name}\t{m:?}\t{seed}\t{budget}\t{}\t{}\t{:.3}\t{kind}",
                    o.found.is_some() as u8,
                    o.found.as_ref().map_or(o.simulations, |f| f.simulations),
                    o.found.as_ref().map_or(o.wall_seconds, |f| f.seconds)
                )
                .unwrap();
            }
            // Runs that did not falsify count as the whole budget in the ratio's median.
            let mut all = sims.clone();
            all.extend(std::iter::repeat_n(budget as f64, (runs - found) as usize));
            runs_all.push(all);
            let of = if m == Method::Random && hard {
                format!(" (budget {budget})")
            } else {
                String::new()
            };
            cells.push(if found == 0 {
                format!("0/{runs}{of}")
            } else {
                format!(
                    "{found}/{runs}: {:.0} / {:.2} s{of}",
                    median(&sims),
                    median(&secs)
                )
            });
        }
        if partial {
            let ratio = match (
                methods.iter().position(|&m| m == Method::Random),
                methods.iter().position(|&m| m == Method::Cmaes),
            ) {
                (Some(r), Some(c)) => format!(" {} |", ratio_cell(&runs_all[r], &runs_all[c])),
                _ => String::new(),
            };
            println!(
                "| `{name}` | {property:?} | {} | {} |{ratio}",
                space.dim(),
                cells.join(" | ")
            );
            continue;
        }
        println!(
            "| `{name}` | {property:?} | {} | {} | {} | {} | {} |",
            space.dim(),
            cells[0],
            cells[1],
            cells[2],
            ratio_cell(&runs_all[0], &runs_all[1])
        );
    }
    if partial {
        return;
    }
    // Least robustness on the paper's examples and on certified designs.
    println!("\n| scenario | method | least rho (normalized) | least min distance - r [m] | min distance [m] | r [m] | violation |");
    println!("|---|---|---|---|---|---|---|");
    for f in [
        "scenarios/paper_example_a.json",
        "scenarios/paper_example_b.json",
        "scenarios/designed_example_a_paper.json",
        "scenarios/designed_example_a_tight.json",
    ] {
        let sc =
            cavoid::scenario::Scenario::from_json(&std::fs::read_to_string(root.join(f)).unwrap())
                .unwrap();
        let r = sc.avoidance_radius;
        let case = Case {
            custom: Default::default(),
            target: Target::Falsify,
            stress: Stress::None,
            scenario: sc,
        };
        let space = SearchSpace::new(case, &SpaceOptions::default()).unwrap();
        for m in [Method::Random, Method::Cmaes] {
            let o = falsify(
                &space,
                &Options {
                    method: m,
                    property: Property::Separation,
                    budget: rob_budget,
                    seed: 1,
                    keep_going: true,
                    ..Options::default()
                },
                &|_| {},
            )
            .unwrap();
            let b = o.best.unwrap();
            println!(
                "| {f} | {m:?} | {:.4e} | {} | {} | {r} | {} |",
                b.score.robustness,
                b.score.separation.map_or("-".into(), |v| format!("{v:.4}")),
                b.score
                    .min_distance
                    .map_or("-".into(), |v| format!("{v:.4}")),
                o.found.map_or("none".into(), |f| format!(
                    "{:?} after {}",
                    f.violation.kind, f.simulations
                ))
            );
        }
    }
}
