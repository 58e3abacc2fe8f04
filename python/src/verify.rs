//! `certify`, `falsify`, `bracket` and `validate`: the command-line tool's subcommands as
//! functions. Each takes the subcommand's options as keyword arguments (the same names with
//! `_` for `-`, the same defaults, except that nothing is saved unless `corpus` names a
//! directory) and returns the JSON text `--json` prints, from the same library calls.

use crate::scenario::Scenario;
use crate::{bad_input, interruptible};
use cavoid::falsify as fz;
use cavoid_proofs::Variant;
use fz::{sweep, Method, NoiseChoice, Property, SearchSpace, SpaceOptions, ValidateWhen};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A string option as one of the values of a snake_case enum (through its serde names).
fn choice<T: serde::de::DeserializeOwned>(
    name: &str,
    value: &str,
    allowed: &[&str],
) -> PyResult<T> {
    if !allowed.contains(&value) {
        return Err(bad_input(format!(
            "{name} must be one of {}, got {value:?}",
            allowed.join(", ")
        )));
    }
    serde_json::from_value(serde_json::Value::String(value.into()))
        .map_err(|e| bad_input(format!("{name}: {e}")))
}

fn variant(v: &str) -> PyResult<Variant> {
    match v {
        "paper" => Ok(Variant::Paper),
        "tight" => Ok(Variant::Tight),
        "both" => Ok(Variant::Both),
        other => Err(bad_input(format!(
            "variant must be one of paper, tight, both, got {other:?}"
        ))),
    }
}

fn method(m: &str) -> PyResult<Method> {
    choice("method", m, &["random", "cmaes", "local"])
}

/// A directory a result is saved into: it must be writable (checked before a long run).
fn corpus_dir(corpus: Option<PathBuf>) -> PyResult<Option<PathBuf>> {
    if let Some(d) = &corpus {
        cavoid::atomic::check_dir_writable(d)
            .map_err(|e| bad_input(format!("cannot write into {} (corpus): {e}", d.display())))?;
    }
    Ok(corpus)
}

fn shard(s: Option<&str>) -> PyResult<(u64, u64)> {
    match s {
        Some(s) => sweep::parse_shard(s).map_err(bad_input),
        None => Ok((0, 1)),
    }
}

/// The hypothesis ledger of Theorem 5.1 (`cavoid certify --json`); with `attack`, the
/// falsifier's attack on a certified design under `"attack"` (`certify --attack BUDGET`).
#[pyfunction]
#[pyo3(signature = (scenario, *, variant="paper", attack=None, seed=0, corpus=None))]
pub fn certify(
    py: Python<'_>,
    scenario: &Scenario,
    variant: &str,
    attack: Option<u64>,
    seed: u64,
    corpus: Option<PathBuf>,
) -> PyResult<String> {
    let variant = self::variant(variant)?;
    if attack == Some(0) {
        return Err(bad_input("attack must be >= 1 simulation, got 0"));
    }
    let corpus = corpus_dir(corpus)?;
    let sys = scenario.case.system_or_why().map_err(bad_input)?;
    let case = scenario.case.clone();
    interruptible::run(py, move || {
        let rep = cavoid::certify::certify(&sys, variant);
        let Some(budget) = attack else {
            return Ok::<String, String>(serde_json::to_string(&rep).expect("serializable"));
        };
        let report = if rep.all_hold {
            Some(
                cavoid::attack::attack(&case.scenario, budget, seed, corpus.as_deref())
                    .map_err(|e| e.to_string())?,
            )
        } else {
            None
        };
        let mut v = serde_json::to_value(&rep).expect("serializable");
        v["attack"] = serde_json::to_value(&report).expect("serializable");
        Ok(v.to_string())
    })?
    .map_err(bad_input)
}

/// Robustness-guided falsification (`cavoid falsify --json`): `{"scenario", "stress",
/// "outcome", "saved"}`, and `"save_error"` when the counterexample could not be saved.
#[pyfunction]
#[pyo3(signature = (
    scenario, *, method="cmaes", property="auto", budget=1000, seed=0, time_limit=None,
    shard=None, threads=None, position_box=None, target_box=None, speed=None,
    min_separation=None, noise="auto", knots=3, noise_radius=None, horizon=None,
    keep_going=false, stop_on_any=false, corpus=None, validate="auto"
))]
#[allow(clippy::too_many_arguments)]
pub fn falsify(
    py: Python<'_>,
    scenario: &Scenario,
    method: &str,
    property: &str,
    budget: u64,
    seed: u64,
    time_limit: Option<f64>,
    shard: Option<&str>,
    threads: Option<usize>,
    position_box: Option<f64>,
    target_box: Option<f64>,
    speed: Option<f64>,
    min_separation: Option<f64>,
    noise: &str,
    knots: usize,
    noise_radius: Option<f64>,
    horizon: Option<f64>,
    keep_going: bool,
    stop_on_any: bool,
    corpus: Option<PathBuf>,
    validate: &str,
) -> PyResult<String> {
    let mut case = scenario.case.clone();
    if let Some(h) = horizon {
        case.scenario.simulation.horizon = h;
    }
    let shard = self::shard(shard)?;
    sweep::check_threads(threads).map_err(bad_input)?;
    let noise: NoiseChoice = choice(
        "noise",
        noise,
        &["auto", "knots", "scenario", "farther", "lyapunov_ascent"],
    )?;
    let when: ValidateWhen = choice("validate", validate, &["auto", "always", "never"])?;
    let method = self::method(method)?;
    let space = SearchSpace::new(
        case,
        &SpaceOptions {
            position_box,
            target_box,
            speed,
            min_separation,
            noise,
            knots,
            noise_radius,
        },
    )
    .map_err(|e| bad_input(format!("{}: {e}", scenario.source)))?;
    // As the command-line tool: V (14) is the paper's law's claim; other laws are attacked on
    // separation and input bound.
    let claims_lyapunov = space
        .base()
        .system()
        .is_none_or(|s| s.controller().claims_lyapunov());
    let property = match property {
        "auto" => match fz::default_property(space.base().stress) {
            Property::Lyapunov if !claims_lyapunov => Property::Separation,
            p => p,
        },
        "lyapunov" if !claims_lyapunov => {
            return Err(bad_input(format!(
                "property lyapunov: the {} controller makes no claim about V (14); use separation, input_bound or any",
                space.base().scenario.controller.law_name()
            )))
        }
        p => choice(
            "property",
            p,
            &["auto", "any", "separation", "input_bound", "lyapunov"],
        )?,
    };
    let opts = fz::Options {
        method,
        property,
        budget,
        seed,
        time_limit,
        shard,
        keep_going,
        stop_on_any,
    };
    let corpus = corpus_dir(corpus)?;
    let pool = sweep::pool(threads).map_err(bad_input)?;
    let source = scenario.source.clone();
    interruptible::run(py, move || {
        let mut outcome = pool
            .install(|| fz::falsify(&space, &opts, &|_| {}))
            .map_err(|e| e.to_string())?;
        if let Some(f) = outcome.found.as_mut() {
            fz::validate_found(f, when);
        }
        let (saved, save_error) = match (&outcome.found, &corpus) {
            (Some(f), Some(dir)) => match fz::save(dir, f) {
                Ok(p) => (Some(p), None),
                Err(e) => (
                    None,
                    Some(format!(
                        "cannot save the counterexample into {}: {e}",
                        dir.display()
                    )),
                ),
            },
            _ => (None, None),
        };
        let mut json = serde_json::json!({
            "scenario": source,
            "stress": space.base().stress,
            "outcome": outcome,
            "saved": saved,
        });
        if let Some(e) = save_error {
            json["save_error"] = e.into();
        }
        Ok::<String, String>(json.to_string())
    })?
    .map_err(bad_input)
}

/// One hypothesis between its certified bound and the first confirmed separation violation
/// (`cavoid bracket --json`).
#[pyfunction]
#[pyo3(signature = (
    scenario, *, hypothesis, budget=300, seed=0, method="cmaes", knots=3, scan=6, refine=6,
    tolerance=0.05, time_limit=cavoid::bracket::DEFAULT_TIME_LIMIT, variant="both", shard=None,
    threads=None, horizon=None, corpus=None
))]
#[allow(clippy::too_many_arguments)]
pub fn bracket(
    py: Python<'_>,
    scenario: &Scenario,
    hypothesis: &str,
    budget: u64,
    seed: u64,
    method: &str,
    knots: usize,
    scan: u32,
    refine: u32,
    tolerance: f64,
    time_limit: f64,
    variant: &str,
    shard: Option<&str>,
    threads: Option<usize>,
    horizon: Option<f64>,
    corpus: Option<PathBuf>,
) -> PyResult<String> {
    let h: cavoid::bracket::Hypothesis = hypothesis
        .parse()
        .map_err(|e: String| bad_input(format!("hypothesis: {e}")))?;
    let mut case = scenario.case.clone();
    if let Some(hz) = horizon {
        case.scenario.simulation.horizon = hz;
    }
    sweep::check_threads(threads).map_err(bad_input)?;
    if !(time_limit.is_finite() && time_limit > 0.0) {
        return Err(bad_input(format!(
            "time_limit must be a finite number of seconds > 0, got {time_limit}"
        )));
    }
    let opts = cavoid::bracket::Options {
        variant: Some(self::variant(variant)?),
        budget,
        seed,
        method: self::method(method)?,
        knots,
        scan,
        refine,
        tolerance,
        time_limit: Some(time_limit),
        shard: self::shard(shard)?,
    };
    let corpus = corpus_dir(corpus)?;
    let pool = sweep::pool(threads).map_err(bad_input)?;
    let source = scenario.source.clone();
    interruptible::run(py, move || {
        pool.install(|| {
            cavoid::bracket::bracket(case, &source, h, &opts, corpus.as_deref(), &|_| {})
        })
        .map(|b| serde_json::to_string(&b).expect("serializable"))
        .map_err(|e| e.to_string())
    })?
    .map_err(bad_input)
}

/// Replay a counterexample in interval arithmetic (`cavoid validate FILE --json`, one record):
/// `{"file", "validation"}` or `{"file", "error"}`. A corpus entry's recorded violation is
/// validated; for any other scenario, the most severe violation of an f64 run.
#[pyfunction]
#[pyo3(signature = (scenario, *, max_width=1.0, step=None, enclosures=false))]
pub fn validate(
    py: Python<'_>,
    scenario: &Scenario,
    max_width: f64,
    step: Option<f64>,
    enclosures: bool,
) -> PyResult<String> {
    if !(max_width.is_finite() && max_width > 0.0) {
        return Err(bad_input(format!(
            "max_width must be finite and > 0, got {max_width}"
        )));
    }
    if let Some(h) = step {
        if !(h.is_finite() && h > 0.0) {
            return Err(bad_input(format!("step must be finite and > 0, got {h}")));
        }
    }
    let sys = scenario.case.system_or_why().map_err(bad_input)?;
    let claim = scenario.claim.clone();
    let file = scenario.source.clone();
    let opts = cavoid::validate::Options {
        max_width,
        step,
        record: enclosures,
    };
    interruptible::run(py, move || {
        let r = cavoid::validate::validate(&sys, claim.as_ref(), &opts);
        match r {
            Ok(v) => serde_json::json!({ "file": file, "validation": v }),
            Err(e) => serde_json::json!({ "file": file, "error": e.to_string() }),
        }
        .to_string()
    })
}
