//! The text report of `bracket`: the certified and the falsified side of one hypothesis, the
//! ratio, and the probes as a table.

use crate::bracket::{Bracket, Direction};

/// The relations of the certified side and of the falsified side to the value.
fn cmp_word(d: Direction) -> (&'static str, &'static str) {
    match d {
        Direction::Up => ("<=", ">="),
        Direction::Down => (">=", "<="),
    }
}

/// A bracket as text.
pub(crate) fn print_bracket(b: &Bracket) {
    let name = b.hypothesis.name();
    let (le, ge) = cmp_word(b.direction);
    println!(
        "cavoid bracket: {}, hypothesis {name} ({}; harsher {}), file's value {}",
        b.scenario,
        b.parameter,
        match b.direction {
            Direction::Up => "up",
            Direction::Down => "down",
        },
        b.nominal
    );
    match b.certified.value {
        Some(v) => {
            print!("  certified   {name} {le} {v}");
            if let Some(f) = &b.certified.first_not {
                print!(
                    "   (at {} not certified: {})",
                    f.value,
                    f.not_holding.join(", ")
                );
            }
            println!();
        }
        None => println!(
            "  certified   none: the file's design is not certified ({})",
            b.certified
                .first_not
                .as_ref()
                .map(|f| f.not_holding.join(", "))
                .unwrap_or_default()
        ),
    }
    if let Some(n) = &b.certified.note {
        println!("              {n}");
    }
    match (b.falsified.value, &b.falsified.violation) {
        (Some(v), Some(viol)) => {
            println!("  falsified   {name} {ge} {v}   ({viol})");
            if let Some(v) = &b.falsified.validation {
                println!("              validated replay: {}", v.verdict.as_str());
            }
            if let Some(p) = &b.falsified.saved {
                println!(
                    "              saved {} (replayed by cargo test)",
                    p.display()
                );
            }
        }
        _ => println!("  falsified   none found"),
    }
    println!("  status      {}", b.falsified.status);
    match b.ratio {
        Some(r) => println!("  ratio       {r:.4}"),
        None => println!("  ratio       -"),
    }
    if b.contradiction {
        println!("  CONTRADICTION: a confirmed violation on the certified side, proved by the validated replay (the certificate is wrong)");
    }
    if b.unproved_contradiction {
        println!("  UNPROVED: a confirmed f64 violation on the certified side that the validated replay does not prove (not a counterexample to Theorem 5.1 unless proved; the simulator or the certificate is wrong)");
    }
    println!(
        "  {} simulations in {:.1} s; per value {} candidates, seed {}, {:?}",
        b.falsified.simulations, b.wall_seconds, b.options.budget, b.options.seed, b.options.method
    );
    println!(
        "  {:>14}  {:>7}  {:>16}  violation",
        "value", "sims", "least rho"
    );
    let mut ps: Vec<_> = b.probes.iter().collect();
    ps.sort_by(|x, y| x.value.total_cmp(&y.value));
    for p in ps {
        println!(
            "  {:>14}  {:>7}  {:>16}  {}",
            if p.value == 0.0 || p.value.abs() >= 1e-3 {
                format!("{:.6}", p.value)
            } else {
                format!("{:.4e}", p.value)
            },
            p.simulations,
            p.least_robustness
                .map_or("-".into(), |r| format!("{r:.6e}")),
            p.violation.as_ref().map_or("-".into(), |v| format!(
                "{:?} at t = {:.3} s",
                v.kind, v.time
            ))
        );
    }
}

/// A bracket merged from its shards as text, and whether the shard that found the
/// counterexample could not save it.
pub(crate) fn print_merged(b: &Bracket) {
    print_bracket(b);
    println!("  merged all {} shards", b.options.shard.1);
    if let Some(e) = &b.falsified.save_error {
        println!("  the shard that found the counterexample could not save it ({e}): it is in falsified.unsaved (--json)");
    }
}
