//! `cavoid bracket`: one hypothesis between its certified bound and the first confirmed
//! separation violation ([`crate::bracket`]).

use super::args::{parse_seed, MethodArg, VariantArg};
use super::exit::{bad_input, Failure};
use super::input::read_case;
use super::preflight::{check_corpus, check_output};
use super::report::bracket::print_bracket;
use super::{bracket_figure, output, sweep};
use crate::bracket::{self, Hypothesis, Options};
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;

pub use super::bracket_figure::figure;
pub use crate::bracket::contradiction;

#[derive(Args, Debug)]
pub struct BracketArgs {
    /// Scenario file (JSON), `example-a` / `example-b`, or a planted case / corpus entry.
    pub scenario: String,
    /// The hypothesis pushed: noise (k = |d| / Delta, under knots, farther and lyapunov_ascent),
    /// delay (samples), period (T of the zero-order hold in s), alpha (multiple of every alpha_i),
    /// speed (initial speed / eta), separation (least initial separation / R), radius (r in m),
    /// epsilon, gamma (multiple of every gamma_i).
    #[arg(long, value_parser = parse_hypothesis)]
    pub hypothesis: Hypothesis,
    /// Falsifier candidates per probed value (split evenly over its attacks).
    #[arg(long, default_value_t = 300)]
    pub budget: u64,
    /// Seed of every falsifier run, 0..=2^64-1 (the same for each value: common random numbers).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = parse_seed)]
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
    /// Wall-clock limit per falsifier run (s; a run cut short reports the simulations it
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
    /// Override the simulated horizon (s).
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

impl BracketArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let a = self;
        let (mut case, source) = read_case(&a.scenario)?;
        if let Some(h) = a.horizon {
            case.scenario.simulation.horizon = h;
        }
        sweep::check_threads(a.threads)?;
        if !(a.time_limit.is_finite() && a.time_limit > 0.0) {
            return Err(bad_input(format!(
                "--time-limit must be a finite number of seconds > 0, got {}",
                a.time_limit
            )));
        }
        for (flag, p) in [("--out", &a.out), ("--svg", &a.svg)] {
            let Some(p) = p else { continue };
            check_output(p, flag, &[std::path::Path::new(&a.scenario)])?;
        }
        if !a.no_save {
            check_corpus(&a.corpus)?;
        }
        let opts = Options {
            variant: Some(a.variant.variant()),
            budget: a.budget,
            seed: a.seed,
            method: a.method.method(),
            knots: a.knots,
            scan: a.scan,
            refine: a.refine,
            tolerance: a.tolerance,
            time_limit: Some(a.time_limit),
            shard: sweep::shard(a.shard.as_deref())?,
        };
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new_spinner();
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} bracketing {elapsed_precise} {msg}",
                )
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
        let pool = sweep::pool(a.threads)?;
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
            let svg = bracket_figure::figure(&b).map_err(|e| bad_input(format!("figure: {e}")))?;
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
        Ok(if b.contradiction || b.unproved_contradiction {
            1
        } else {
            0
        })
    }
}
