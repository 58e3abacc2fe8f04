//! `cavoid falsify`: search for a separation (or input-bound, or V-rate) violation by
//! minimizing robustness around a scenario, a planted case or a corpus entry.

use super::args::{parse_seed, MethodArg};
use super::exit::{bad_input, outcome_exit, Failure};
use super::input::read_case;
use super::preflight::{check_corpus, check_output};
use super::report::falsify::print_outcome;
use super::{output, sweep};
use crate::falsify::{self, NoiseChoice, Options, Property, SearchSpace, SpaceOptions};
use clap::{Args, ValueEnum};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PropertyArg {
    /// Lyapunov for stress modes that break V_dot <= 0, separation for the others, any in
    /// theorem mode.
    Auto,
    Any,
    Separation,
    InputBound,
    Lyapunov,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum NoiseArg {
    Auto,
    Knots,
    Scenario,
    Farther,
    LyapunovAscent,
}

#[derive(Args, Debug)]
pub struct FalsifyArgs {
    /// Scenario file (JSON), `example-a` / `example-b`, or a planted case / corpus entry (JSON
    /// with `stress` and `scenario`, e.g. scenarios/planted/*.json).
    pub scenario: String,
    #[arg(long, value_enum, default_value = "cmaes")]
    pub method: MethodArg,
    /// The requirement whose robustness guides the search and whose first confirmed violation
    /// stops it (separation includes collisions); candidate violations of the others are
    /// reported and do not stop it (see --stop-on-any). `any`: the least of the three.
    #[arg(long, value_enum, default_value = "auto")]
    pub property: PropertyArg,
    /// Number of candidates at most, simulated or not (a candidate outside the initial
    /// hypotheses counts but is not simulated; a box almost all outside them is refused).
    #[arg(long, default_value_t = 1000)]
    pub budget: u64,
    /// Seed of the search, 0..=2^64-1 (shards derive theirs from it).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: u64,
    /// Stop after this many seconds (checked between generations and inside each simulation).
    #[arg(long, value_name = "SECONDS")]
    pub time_limit: Option<f64>,
    /// Run shard i of N (0-based), e.g. `--shard 3/16` in a Slurm array; merge with `cavoid merge`.
    #[arg(long, value_name = "i/N")]
    pub shard: Option<String>,
    /// Worker threads, 1..=1024 (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Half-width of the initial-position box around the scenario's positions (m; default R/2).
    #[arg(long)]
    pub position_box: Option<f64>,
    /// Half-width of the target box (m; default R).
    #[arg(long)]
    pub target_box: Option<f64>,
    /// Radius of the initial-velocity ball (m/s; default per agent max(eta_i, |q_dot_i(0)|)).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Least initial separation (m; default min(R, the scenario's): the theorem's hypothesis).
    /// Random sampling rejects candidates below it; cmaes and local repair them (push the pairs
    /// apart inside the position box) and simulate the repair.
    #[arg(long)]
    pub min_separation: Option<f64>,
    /// Sensing errors searched: piecewise-constant knots in the Delta-ball (auto when Delta > 0),
    /// the scenario's own model, or a closed-loop adversary.
    #[arg(long, value_enum, default_value = "auto")]
    pub noise: NoiseArg,
    /// Knots per ordered pair for the sensing-error search.
    #[arg(long, default_value_t = 3)]
    pub knots: usize,
    /// Radius of the searched sensing errors (knots and adversaries) (m; default: Delta, the
    /// hypothesis; above it the cases exceed the bound on purpose).
    #[arg(long, value_name = "METRES")]
    pub noise_radius: Option<f64>,
    /// Override the simulated horizon (s).
    #[arg(long)]
    pub horizon: Option<f64>,
    /// Search on after the first confirmed violation (for the least robustness in the budget).
    #[arg(long)]
    pub keep_going: bool,
    /// Stop at a confirmed violation of any requirement, not only of --property.
    #[arg(long)]
    pub stop_on_any: bool,
    /// Where a confirmed violation is saved (the fuzz suite's counterexample format).
    #[arg(long, default_value = "corpus/counterexamples")]
    pub corpus: PathBuf,
    /// Do not save a confirmed violation.
    #[arg(long)]
    pub no_save: bool,
    /// Validate a confirmed violation in interval arithmetic before it is reported and saved
    /// (`cavoid validate`): auto = the sampled loop always, the continuous loop when its replay
    /// is about a second of work.
    #[arg(long, value_enum, default_value = "auto")]
    pub validate: falsify::ValidateWhen,
    /// Write the JSON result to this file (atomically) as well.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl FalsifyArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let a = self;
        let (mut case, source) = read_case(&a.scenario)?;
        if let Some(h) = a.horizon {
            case.scenario.simulation.horizon = h;
        }
        let shard = sweep::shard(a.shard.as_deref())?;
        sweep::check_threads(a.threads)?;
        let space = SearchSpace::new(
            case,
            &SpaceOptions {
                position_box: a.position_box,
                target_box: a.target_box,
                speed: a.speed,
                min_separation: a.min_separation,
                noise: match a.noise {
                    NoiseArg::Auto => NoiseChoice::Auto,
                    NoiseArg::Knots => NoiseChoice::Knots,
                    NoiseArg::Scenario => NoiseChoice::Scenario,
                    NoiseArg::Farther => NoiseChoice::Farther,
                    NoiseArg::LyapunovAscent => NoiseChoice::LyapunovAscent,
                },
                knots: a.knots,
                noise_radius: a.noise_radius,
            },
        )
        .map_err(|e| bad_input(format!("{source}: {e}")))?;
        // V (14) is the paper's law's claim; other laws are attacked on separation and input bound.
        let claims_lyapunov = space
            .base()
            .system()
            .is_none_or(|s| s.controller().claims_lyapunov());
        if matches!(a.property, PropertyArg::Lyapunov) && !claims_lyapunov {
            return Err(bad_input(format!(
                "--property lyapunov: the {} controller makes no claim about V (14); use separation, input-bound or any",
                space.base().scenario.controller.law_name()
            )));
        }
        let opts = Options {
            method: a.method.method(),
            property: match a.property {
                PropertyArg::Auto => match falsify::default_property(space.base().stress) {
                    Property::Lyapunov if !claims_lyapunov => Property::Separation,
                    p => p,
                },
                PropertyArg::Any => Property::Any,
                PropertyArg::Separation => Property::Separation,
                PropertyArg::InputBound => Property::InputBound,
                PropertyArg::Lyapunov => Property::Lyapunov,
            },
            budget: a.budget,
            seed: a.seed,
            time_limit: a.time_limit,
            shard,
            keep_going: a.keep_going,
            stop_on_any: a.stop_on_any,
        };
        // A long sweep's result must not be lost on a bad path: check where it goes first.
        if let Some(p) = &a.out {
            check_output(p, "--out", &[std::path::Path::new(&a.scenario)])?;
        }
        if !a.no_save {
            check_corpus(&a.corpus)?;
        }
        let show = std::io::stderr().is_terminal();
        let bar = show.then(|| {
            let b = indicatif::ProgressBar::new(a.budget);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} falsifying [{bar:30}] {pos}/{len} sims, {per_sec}, best rho {msg} {elapsed_precise}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        let progress = |p: &falsify::Progress| {
            if let Some(b) = &bar {
                b.set_position(p.simulations);
                b.set_message(format!("{:.4e}", p.best));
            }
        };
        let pool = sweep::pool(a.threads)?;
        let mut outcome = pool
            .install(|| falsify::falsify(&space, &opts, &progress))
            .map_err(bad_input)?;
        if let Some(f) = outcome.found.as_mut() {
            falsify::validate_found(f, a.validate);
        }
        if let Some(b) = &bar {
            b.finish_and_clear();
        }
        // The counterexample is the one result the run existed for: a failed write loses nothing
        // (the whole result goes to standard output, the failure to standard error).
        let mut unwritten = Vec::new();
        let mut unsaved = false;
        let saved = match (&outcome.found, a.no_save) {
            (Some(f), false) => match falsify::save(&a.corpus, f) {
                Ok(p) => Some(p),
                Err(e) => {
                    unwritten.push(format!(
                        "cannot save the counterexample into {}: {e}",
                        a.corpus.display()
                    ));
                    unsaved = true;
                    None
                }
            },
            _ => None,
        };
        let json = serde_json::json!({
            "scenario": source,
            "stress": space.base().stress,
            "outcome": outcome,
            "saved": saved,
        });
        if let Some(p) = &a.out {
            if let Err(e) = output::write_atomic(
                p,
                (serde_json::to_string_pretty(&json).expect("json") + "\n").as_bytes(),
            ) {
                unwritten.push(format!("cannot write {}: {e}", p.display()));
            }
        }
        if a.json {
            println!("{json}");
        } else {
            print_outcome(&source, &outcome, saved.as_deref());
            if !unwritten.is_empty() {
                println!("  the result, not written (what --out would hold):");
                println!("{}", serde_json::to_string_pretty(&json).expect("json"));
            }
        }
        if !unwritten.is_empty() {
            // 5 only when the counterexample itself is nowhere but on standard output (not saved
            // into the corpus: a --no-save run that found one keeps it only in --out).
            let lost = outcome.found.is_some() && (unsaved || a.no_save);
            return Err(Failure {
                code: if lost {
                    crate::error::EXIT_NOT_SAVED
                } else {
                    crate::error::EXIT_BAD_INPUT
                },
                message: format!(
                    "{}; {} printed on standard output",
                    unwritten.join("; "),
                    if lost {
                        "the counterexample is"
                    } else {
                        "the result is"
                    }
                ),
            });
        }
        outcome_exit(&outcome, "simulations")
    }
}
