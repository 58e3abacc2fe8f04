//! The text report of `falsify` and `merge`: the search's outcome (simulations, least
//! robustness, the violation found) and, for a merge, which shards it holds.

use crate::falsify::{Merged, Outcome};

/// A search's outcome as text; `saved` is where its counterexample went.
pub(crate) fn print_outcome(source: &str, o: &Outcome, saved: Option<&std::path::Path>) {
    println!(
        "cavoid falsify: {source} ({:?}, seed {}, shard {}/{}, {} coordinates)",
        o.method, o.seed, o.shard.0, o.shard.1, o.dimension
    );
    println!(
        "  {} simulations ({} infeasible, {} unconfirmed candidates, {} restarts) in {:.2} s ({:.0} sims/s), stopped by {:?}",
        o.simulations,
        o.infeasible,
        o.unconfirmed,
        o.restarts,
        o.wall_seconds,
        o.simulations as f64 / o.wall_seconds.max(1e-9),
        o.stopped_by
    );
    if let Some(b) = &o.best {
        println!(
            "  least robustness {:.6e} (simulation {}): min distance {} m, min distance - r {} m, - r* {} m",
            b.score.robustness,
            b.simulation,
            b.score.min_distance.map_or("-".into(), |v| format!("{v:.6}")),
            b.score.separation.map_or("-".into(), |v| format!("{v:.6}")),
            b.score.collision.map_or("-".into(), |v| format!("{v:.6}")),
        );
    }
    match &o.found {
        Some(f) => {
            println!(
                "  FALSIFIED after {} simulations ({:.2} s): {:?} at t = {:.4} s, pair {}, agent {}, value {} vs threshold {}",
                f.simulations, f.seconds, f.violation.kind, f.violation.time,
                f.violation.pair.map_or("-".into(), |p| format!("{{{}, {}}}", p[0] + 1, p[1] + 1)),
                f.violation.agent.map_or("-".into(), |a| (a + 1).to_string()),
                f.violation.value, f.violation.threshold
            );
            match &f.validation {
                Some(v) => println!(
                    "  validated replay (interval arithmetic): {}{}",
                    v.verdict.as_str(),
                    match v.verdict {
                        crate::validate::Verdict::Proved => String::new(),
                        _ => format!(" ({})", v.reason),
                    }
                ),
                None => println!("  validated replay: not run (cavoid validate <saved file>)"),
            }
            if let Some(p) = saved {
                println!("  saved {} (replayed by cargo test)", p.display());
            }
        }
        None if o.simulations == 0 => {
            println!("  NOTHING CHECKED: no simulation completed (not a pass)")
        }
        None => println!("  no confirmed violation within the budget"),
    }
    if o.breakdowns > 0 {
        println!(
            "  {} of the {} simulations broke down numerically (no information, not counted as violations)",
            o.breakdowns, o.simulations
        );
    }
    for x in &o.others {
        println!(
            "  also seen, not searched for: {} candidate {:?} violation(s), first at simulation {}: {} (unconfirmed; they do not stop a {:?} search)",
            x.candidates, x.first.kind, x.simulation, x.first, o.property
        );
    }
}

/// The outcome of merged shards, and whether every shard is in it.
pub(crate) fn print_merged(source: &str, m: &Merged) {
    print_outcome(source, &m.outcome, None);
    if m.complete() {
        println!("  merged all {} shards", m.of);
    } else {
        let shown: Vec<String> = m.missing.iter().take(20).map(|i| i.to_string()).collect();
        let more = m.missing.len().saturating_sub(20);
        println!(
            "  PARTIAL: merged {} of {} shards; missing [{}]{} (the sweep is not complete)",
            m.shards.len(),
            m.of,
            shown.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        );
    }
}
