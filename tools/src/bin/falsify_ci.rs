//! The benchmark's ratios with their uncertainty: for each instance in benchmark TSVs (rows of
//! `falsify_bench`), random's median simulations over CMA-ES's (a run that did not
//! falsify counts as its budget, as in falsify_bench) and a 95% percentile-bootstrap interval
//! ([`cavoid::falsify::stats::ratio_of_medians`], 20,000 resamples, fixed seed).
//! `cargo run --release -p cavoid-tools --bin falsify_ci -- benches/results/2026-12-14-falsify-planted.tsv [more.tsv ...]`
//! Rows of several files for the same instance and method are pooled.
use cavoid::falsify::stats::{median, ratio_of_medians};
use std::collections::BTreeMap;

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    let fail = |msg: String| -> ! {
        eprintln!("falsify_ci: {msg}\nusage: falsify_ci <bench.tsv> [more.tsv ...]");
        std::process::exit(2)
    };
    if files.is_empty() {
        fail("no TSV given".into());
    }
    // (instance, method) -> (simulations, falsified)
    let mut rows: BTreeMap<(String, String), Vec<(f64, bool)>> = BTreeMap::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| fail(format!("{f}: {e}")));
        for (k, line) in text.lines().enumerate().skip(1) {
            let c: Vec<&str> = line.split('\t').collect();
            let parsed = (c.len() >= 6)
                .then(|| {
                    Some((
                        c[3].parse::<f64>().ok()?,
                        c[4].parse::<u8>().ok()?,
                        c[5].parse::<f64>().ok()?,
                    ))
                })
                .flatten();
            let Some((budget, found, sims)) = parsed else {
                fail(format!("{f}:{}: not a falsify_bench row: {line:?}", k + 1))
            };
            // A run that did not falsify counts as its budget, as in falsify_bench.
            let sims = if found == 1 { sims } else { budget };
            rows.entry((c[0].to_string(), c[1].to_string()))
                .or_default()
                .push((sims, found == 1));
        }
    }
    println!("| instance | random: falsified, median sims | CMA-ES: falsified, median sims | random / CMA-ES | 95% interval |");
    println!("|---|---|---|---|---|");
    // The keys are sorted, so each instance's rows are adjacent.
    let mut instances: Vec<&String> = rows.keys().map(|k| &k.0).collect();
    instances.dedup();
    for name in instances {
        let (Some(r), Some(c)) = (
            rows.get(&(name.clone(), "Random".into())),
            rows.get(&(name.clone(), "Cmaes".into())),
        ) else {
            continue;
        };
        let sims = |v: &[(f64, bool)]| v.iter().map(|x| x.0).collect::<Vec<f64>>();
        let cell = |v: &[(f64, bool)]| {
            format!(
                "{}/{}: {:.0}",
                v.iter().filter(|x| x.1).count(),
                v.len(),
                median(&sims(v))
            )
        };
        let ci = ratio_of_medians(&sims(r), &sims(c), 0.95, 20_000, 1);
        let (ratio, interval) = match ci {
            Some(i) => (
                format!("{:.1}x", i.ratio),
                format!("{:.1}x - {:.1}x", i.lower, i.upper),
            ),
            None => ("-".into(), "-".into()),
        };
        println!(
            "| `{name}` | {} | {} | {ratio} | {interval} |",
            cell(r),
            cell(c)
        );
    }
}
