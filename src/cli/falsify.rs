//! `cavoid falsify` and `cavoid merge`.

use super::report::falsify::print_outcome;
use super::{bad_input, output, read_scenario, Failure};
use crate::falsify::{
    self, Method, NoiseChoice, Options, Outcome, Property, SearchSpace, SpaceOptions,
};
use crate::fuzzing::{Case, CorpusEntry, Stress, Target};
use clap::{Args, ValueEnum};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum MethodArg {
    /// Uniform random sampling of the box (the baseline).
    Random,
    /// CMA-ES with IPOP restarts; a linear surrogate of the runs so far picks which half of its
    /// proposals to simulate; for separation each start also tries the candidates whose pairs
    /// would come closest at their initial velocities.
    Cmaes,
    /// (1+lambda) evolution strategy around the best of a random batch.
    Local,
}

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
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = super::parse_seed)]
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
    /// Half-width of the initial-position box around the scenario's positions [m] (default R/2).
    #[arg(long)]
    pub position_box: Option<f64>,
    /// Half-width of the target box [m] (default R).
    #[arg(long)]
    pub target_box: Option<f64>,
    /// Radius of the initial-velocity ball [m/s] (default per agent max(eta_i, |q_dot_i(0)|)).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Least initial separation [m] (default min(R, the scenario's): the theorem's hypothesis).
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
    /// Radius of the searched sensing errors (knots and adversaries) [m] (default: Delta, the
    /// hypothesis; above it the cases exceed the bound on purpose).
    #[arg(long, value_name = "METRES")]
    pub noise_radius: Option<f64>,
    /// Override the simulated horizon [s].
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
    /// Write the JSON result to this file (atomically) as well.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// A scenario, a planted case, or a corpus entry, as a case to search around.
pub(crate) fn read_case(arg: &str) -> Result<(Case, String), Failure> {
    if !std::path::Path::new(arg).is_file() {
        let (s, src) = read_scenario(arg)?;
        return Ok((
            Case {
                custom: Default::default(),
                target: Target::Falsify,
                stress: Stress::None,
                scenario: s,
            },
            src,
        ));
    }
    let text = std::fs::read_to_string(arg)
        .map_err(|e| bad_input(format!("cannot read scenario {arg}: {e}")))?;
    let value: serde_json::Value =
        crate::scenario::from_json_object(&text, "a scenario, planted case or corpus entry")
            .map_err(|e| bad_input(format!("{arg}: JSON: {e}")))?;
    fn with_path<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> Result<T, String> {
        serde_path_to_error::deserialize(v).map_err(crate::scenario::path_message)
    }
    let case = if value.get("case").is_some() {
        with_path(value)
            .map(|e: CorpusEntry| e.case)
            .map_err(|e| bad_input(format!("{arg}: corpus entry: {e}")))?
    } else if value.get("stress").is_some() {
        with_path::<Case>(value).map_err(|e| bad_input(format!("{arg}: case: {e}")))?
    } else {
        let (s, _) = read_scenario(arg)?;
        Case {
            custom: Default::default(),
            target: Target::Falsify,
            stress: Stress::None,
            scenario: s,
        }
    };
    Ok((case, arg.to_string()))
}

/// Most worker threads (`--threads`).
pub const MAX_THREADS: usize = 1024;

pub(crate) fn parse_shard(s: &str) -> Result<(u64, u64), Failure> {
    let err = || bad_input(format!("--shard must be i/N with 0 <= i < N, got {s}"));
    let (a, b) = s.split_once('/').ok_or_else(err)?;
    let (i, n) = (
        a.trim().parse::<u64>().map_err(|_| err())?,
        b.trim().parse::<u64>().map_err(|_| err())?,
    );
    if n == 0 || i >= n {
        return Err(err());
    }
    if n > falsify::MAX_SHARDS {
        return Err(bad_input(format!(
            "--shard N must be <= {}, got {n}",
            falsify::MAX_SHARDS
        )));
    }
    Ok((i, n))
}

pub fn falsify_command(a: FalsifyArgs) -> Result<i32, Failure> {
    let (mut case, source) = read_case(&a.scenario)?;
    if let Some(h) = a.horizon {
        case.scenario.simulation.horizon = h;
    }
    let shard = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .unwrap_or((0, 1));
    if let Some(t) = a.threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return Err(bad_input(format!(
                "--threads must be in 1..={MAX_THREADS}, got {t}"
            )));
        }
    }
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
        .is_none_or(|s| s.controller.claims_lyapunov());
    if matches!(a.property, PropertyArg::Lyapunov) && !claims_lyapunov {
        return Err(bad_input(format!(
            "--property lyapunov: the {} controller makes no claim about V (14); use separation, input-bound or any",
            space.base().scenario.controller.law_name()
        )));
    }
    let opts = Options {
        method: match a.method {
            MethodArg::Random => Method::Random,
            MethodArg::Cmaes => Method::Cmaes,
            MethodArg::Local => Method::Local,
        },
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
        super::refuse_overwriting(p, "--out", &[std::path::Path::new(&a.scenario)])?;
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| bad_input(format!("cannot start threads: {e}")))?;
    let outcome = pool
        .install(|| falsify::falsify(&space, &opts, &progress))
        .map_err(bad_input)?;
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

/// The exit code of a falsification's (or a merge's) outcome: 1 with a confirmed violation;
/// 3 when every simulation broke down; 4 when none completed (nothing was checked: not a pass);
/// else 0.
fn outcome_exit(o: &Outcome, what: &str) -> Result<i32, Failure> {
    if o.found.is_some() {
        return Ok(crate::error::EXIT_FAILS);
    }
    if o.simulations == 0 {
        return Err(Failure {
            code: crate::error::EXIT_NOTHING_CHECKED,
            message: format!(
                "no simulation completed{}: nothing was checked, which is not a pass (raise --time-limit or --budget)",
                o.time_limit
                    .map(|t| format!(" within the time limit of {} s", crate::scenario::num(t)))
                    .unwrap_or_default()
            ),
        });
    }
    if o.breakdowns == o.simulations {
        return Err(Failure {
            code: crate::error::EXIT_BREAKDOWN,
            message: format!(
                "every one of the {} {what} broke down numerically (the magnitudes of this scenario overflow f64): nothing was searched",
                o.simulations
            ),
        });
    }
    Ok(crate::error::EXIT_OK)
}

/// `cavoid merge`: combine the JSON results of the shards of one sweep.
pub fn merge_command(files: &[PathBuf], partial: bool, json: bool) -> Result<i32, Failure> {
    if files.is_empty() {
        return Err(bad_input("merge needs at least one result file"));
    }
    let mut values = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f)
            .map_err(|e| bad_input(format!("cannot read {}: {e}", f.display())))?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| bad_input(format!("{}: JSON: {e}", f.display())))?;
        values.push((f.clone(), v));
    }
    // Shards of `cavoid bracket --shard i/N`.
    if values.iter().all(|(_, v)| v.get("hypothesis").is_some()) {
        return super::bracket::merge_brackets(values, json);
    }
    let mut parts = Vec::new();
    let mut source = String::new();
    for (f, v) in values {
        let f = &f;
        if v.get("shards").is_some() || v.get("complete").is_some() {
            return Err(bad_input(format!(
                "{} is the output of `cavoid merge`, not a shard's result: merge the shards' own `falsify --out` files",
                f.display()
            )));
        }
        if parts.is_empty() {
            source = v["scenario"].as_str().unwrap_or_default().to_string();
        }
        let o: Outcome = serde_json::from_value(v["outcome"].clone()).map_err(|e| {
            bad_input(format!(
                "{}: not a `cavoid falsify --out` result of this version: {e}",
                f.display()
            ))
        })?;
        parts.push(o);
    }
    let m = falsify::merge(&parts, partial).map_err(|e| bad_input(e.to_string()))?;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "scenario": source,
                "outcome": m.outcome,
                "shards": m.shards,
                "of": m.of,
                "complete": m.complete(),
                "missing": m.missing,
            })
        );
    } else {
        super::report::falsify::print_merged(&source, &m);
    }
    outcome_exit(&m.outcome, "simulations of the merged shards")
}
