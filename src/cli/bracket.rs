//! `cavoid bracket`: one hypothesis between its certified bound and the first confirmed
//! separation violation ([`crate::bracket`]).

use super::falsify::{read_case, MethodArg, MAX_THREADS};
use super::report::bracket::print_bracket;
use super::{bad_input, output, Failure, VariantArg};
use crate::bracket::{self, Bracket, Hypothesis, Options};
use crate::falsify::Method;
use clap::Args;
use plotters::prelude::*;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BracketArgs {
    /// Scenario file (JSON), `example-a` / `example-b`, or a planted case / corpus entry.
    pub scenario: String,
    /// The hypothesis pushed: noise (k = |d| / Delta, under knots, farther and lyapunov_ascent),
    /// delay (samples), period (T of the zero-order hold [s]), alpha (multiple of every alpha_i),
    /// speed (initial speed / eta), separation (least initial separation / R), radius (r [m]),
    /// epsilon, gamma (multiple of every gamma_i).
    #[arg(long, value_parser = parse_hypothesis)]
    pub hypothesis: Hypothesis,
    /// Falsifier candidates per probed value (split evenly over its attacks).
    #[arg(long, default_value_t = 300)]
    pub budget: u64,
    /// Seed of every falsifier run, 0..=2^64-1 (the same for each value: common random numbers).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = super::parse_seed)]
    pub seed: u64,
    #[arg(long, value_enum, default_value = "cmaes")]
    pub method: MethodArg,
    /// Knots per ordered pair of the sensing-error search.
    #[arg(long, default_value_t = 3)]
    pub knots: usize,
    /// Probes of the falsified side's scan, 1..=40 (the distance from the certified value
    /// doubles per probe; going down, the distance to the limit halves).
    #[arg(long, default_value_t = 6)]
    pub scan: u32,
    /// Bisection probes of the falsified side at most, 0..=40.
    #[arg(long, default_value_t = 6)]
    pub refine: u32,
    /// Relative width at which the falsified side's bisection stops, in (0, 1).
    #[arg(long, default_value_t = 0.05)]
    pub tolerance: f64,
    /// Wall-clock limit per falsifier run [s] (a run cut short reports the simulations it
    /// completed, and the status says so).
    #[arg(long, value_name = "SECONDS", default_value_t = bracket::DEFAULT_TIME_LIMIT)]
    pub time_limit: f64,
    /// The certify route of the certified side.
    #[arg(long, value_enum, default_value = "both")]
    pub variant: VariantArg,
    /// Run shard i of N (0-based) of every falsifier run, on a fixed grid of values (the start
    /// and every scan value; no early stop, no bisection); combine the N `--out` files with
    /// `cavoid merge`.
    #[arg(long, value_name = "i/N")]
    pub shard: Option<String>,
    /// Worker threads, 1..=1024 (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override the simulated horizon [s].
    #[arg(long)]
    pub horizon: Option<f64>,
    /// Where the falsified side's counterexample is saved (replayed by cargo test).
    #[arg(long, default_value = "corpus/counterexamples")]
    pub corpus: PathBuf,
    /// Do not save the counterexample.
    #[arg(long)]
    pub no_save: bool,
    /// Write an SVG of the least separation robustness against the value, with the certified
    /// bound and the falsified value drawn.
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    /// Write the JSON result to this file (atomically) as well.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn parse_hypothesis(s: &str) -> Result<Hypothesis, String> {
    s.parse()
}

pub fn bracket_command(a: BracketArgs) -> Result<i32, Failure> {
    let (mut case, source) = read_case(&a.scenario)?;
    if let Some(h) = a.horizon {
        case.scenario.simulation.horizon = h;
    }
    if let Some(t) = a.threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return Err(bad_input(format!(
                "--threads must be in 1..={MAX_THREADS}, got {t}"
            )));
        }
    }
    if !(a.time_limit.is_finite() && a.time_limit > 0.0) {
        return Err(bad_input(format!(
            "--time-limit must be a finite number of seconds > 0, got {}",
            a.time_limit
        )));
    }
    for (flag, p) in [("--out", &a.out), ("--svg", &a.svg)] {
        let Some(p) = p else { continue };
        super::refuse_overwriting(p, flag, &[std::path::Path::new(&a.scenario)])?;
        output::check_writable(p)
            .map_err(|e| bad_input(format!("cannot write {}: {e}", p.display())))?;
    }
    if !a.no_save {
        crate::atomic::check_dir_writable(&a.corpus).map_err(|e| {
            bad_input(format!(
                "cannot write into {} (--corpus; or --no-save): {e}",
                a.corpus.display()
            ))
        })?;
    }
    let opts = Options {
        variant: Some(a.variant.variant()),
        budget: a.budget,
        seed: a.seed,
        method: match a.method {
            MethodArg::Random => Method::Random,
            MethodArg::Cmaes => Method::Cmaes,
            MethodArg::Local => Method::Local,
        },
        knots: a.knots,
        scan: a.scan,
        refine: a.refine,
        tolerance: a.tolerance,
        time_limit: Some(a.time_limit),
        shard: a
            .shard
            .as_deref()
            .map(super::falsify::parse_shard)
            .transpose()?
            .unwrap_or((0, 1)),
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} bracketing {elapsed_precise} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b
    });
    let progress = |m: &str| {
        if let Some(b) = &bar {
            b.set_message(m.to_string());
            b.tick();
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| bad_input(format!("cannot start threads: {e}")))?;
    let corpus = (!a.no_save).then_some(a.corpus.as_path());
    let b = pool
        .install(|| bracket::bracket(case, &source, a.hypothesis, &opts, corpus, &progress))
        .map_err(bad_input)?;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    // Nothing the bracket found is lost to a failed write: the whole result goes to standard
    // output as well, and the failures to standard error.
    let mut unwritten: Vec<String> = b.falsified.save_error.iter().cloned().collect();
    let json = serde_json::to_string_pretty(&b).expect("serializable") + "\n";
    if let Some(p) = &a.out {
        if let Err(e) = output::write_atomic(p, json.as_bytes()) {
            unwritten.push(format!("cannot write {}: {e}", p.display()));
        }
    }
    if let Some(p) = &a.svg {
        let svg = figure(&b).map_err(|e| bad_input(format!("figure: {e}")))?;
        if let Err(e) = output::write_atomic(p, svg.as_bytes()) {
            unwritten.push(format!("cannot write {}: {e}", p.display()));
        }
    }
    if a.json {
        print!("{json}");
    } else {
        print_bracket(&b);
        if !unwritten.is_empty() {
            println!("  the result, not written (what --out would hold):");
            print!("{json}");
        }
    }
    if !unwritten.is_empty() {
        let unsaved = b.falsified.unsaved.is_some();
        return Err(Failure {
            code: if unsaved {
                crate::error::EXIT_NOT_SAVED
            } else {
                crate::error::EXIT_BAD_INPUT
            },
            message: format!(
                "{}; {} printed on standard output",
                unwritten.join("; "),
                if unsaved {
                    "the counterexample (falsified.unsaved) is"
                } else {
                    "the result is"
                }
            ),
        });
    }
    Ok(if b.contradiction { 1 } else { 0 })
}

pub use crate::bracket::contradiction;

/// `cavoid merge` of bracket shards: the files' JSON values (already read).
pub fn merge_brackets(
    values: Vec<(PathBuf, serde_json::Value)>,
    json: bool,
) -> Result<i32, Failure> {
    let mut parts = Vec::with_capacity(values.len());
    for (f, v) in values {
        let b: Bracket = serde_json::from_value(v).map_err(|e| {
            bad_input(format!(
                "{}: not a `cavoid bracket --out` result of this version: {e}",
                f.display()
            ))
        })?;
        parts.push(b);
    }
    let b = bracket::merge(&parts).map_err(bad_input)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&b).expect("serializable")
        );
    } else {
        super::report::bracket::print_merged(&b);
    }
    Ok(if b.contradiction { 1 } else { 0 })
}

/// The least separation robustness found against the value, the certified bound and the
/// falsified value drawn (log scale for the value when the probes span more than 20x).
pub fn figure(b: &Bracket) -> Result<String, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let pts: Vec<(f64, f64, bool)> = b
        .probes
        .iter()
        .filter_map(|p| {
            p.least_robustness
                .map(|r| (p.value, r, p.violation.is_some()))
        })
        .collect();
    let mut xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
    xs.extend(b.certified.value);
    xs.extend(b.falsified.value);
    let positive = xs.iter().all(|&x| x > 0.0);
    let (lo, hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &x| {
            (a.min(x), c.max(x))
        });
    let log = positive && hi / lo > 20.0;
    let tx = |x: f64| if log { x.log10() } else { x };
    let (x0, x1) = if lo.is_finite() {
        let (a, c) = (tx(lo), tx(hi));
        let pad = ((c - a) * 0.05).max(1e-9 * a.abs().max(1.0));
        (a - pad, c + pad)
    } else {
        (0.0, 1.0)
    };
    let (ymin, ymax) = pts.iter().fold((0.0f64, 0.0f64), |(a, c), p| {
        (a.min(p.1), c.max(p.1.min(2.0)))
    });
    let (y0, y1) = (
        ymin - 0.05 * (ymax - ymin + 1e-3),
        ymax + 0.05 * (ymax - ymin + 1e-3),
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{}: {} (hypothesis {})",
                    b.scenario,
                    b.parameter,
                    b.hypothesis.name()
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        let xdesc = if log {
            format!("log10({})", b.parameter)
        } else {
            b.parameter.clone()
        };
        chart
            .configure_mesh()
            .x_desc(xdesc)
            .y_desc("least (min distance - r) / R")
            .draw()
            .map_err(|e| err(&e))?;
        let mut sorted = pts.clone();
        sorted.sort_by(|a, c| a.0.total_cmp(&c.0));
        chart
            .draw_series(LineSeries::new(
                sorted.iter().map(|p| (tx(p.0), p.1)),
                BLUE.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(sorted.iter().map(|p| {
                let c = if p.2 { RED } else { BLUE };
                Circle::new((tx(p.0), p.1), 4, c.filled())
            }))
            .map_err(|e| err(&e))?
            .label("probe (red: confirmed violation)")
            .legend(|(x, y)| Circle::new((x + 8, y), 4, BLUE.filled()));
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, 0.0), (x1, 0.0)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        if let Some(c) = b.certified.value {
            let style = ShapeStyle::from(&GREEN).stroke_width(3);
            chart
                .draw_series(LineSeries::new(vec![(tx(c), y0), (tx(c), y1)], style))
                .map_err(|e| err(&e))?
                .label(format!("certified bound {c}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
        if let Some(f) = b.falsified.value {
            let style = ShapeStyle::from(&RED).stroke_width(2);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(tx(f), y0), (tx(f), y1)],
                    8,
                    5,
                    style,
                ))
                .map_err(|e| err(&e))?
                .label(format!("first confirmed violation {f}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
