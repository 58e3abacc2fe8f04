//! The controller comparison of the guide (docs/src/controllers.md): the paper's law, ORCA and the CBF filter under the
//! same attacks, on the same scenarios.
//!
//! ```sh
//! cargo run --release --example compare_controllers -- --runs 10 --budget 20 \
//!     scenarios/paper_example_a.json scenarios/paper_example_b.json scenarios/compare/crowd_100.json
//! ```
//!
//! For each scenario and law (ORCA only in dimension 2) and each attack, `--runs` falsifier runs
//! (CMA-ES, seeds 1..=runs, property separation, `--budget` candidates and `--time-limit`
//! seconds each, initial conditions searched with the falsifier's default box: initial
//! separation >= min(R, the nominal's), speeds up to max(eta_i, |q_dot_i(0)|)): sensing errors
//! up to Delta as knots, the `farther` and the
//! `lyapunov_ascent` adversaries (when Delta > 0), and adversarial initial conditions under the
//! scenario's own sensing model. A run is falsified when it confirms a separation (or
//! collision) violation. Also the nominal run: the time at which every agent is within R/10 of
//! its target for the rest of the horizon, and max |u_i|/mu_i. `--law '<controller JSON>'`
//! (repeatable) replaces the three default laws; `{"margin": true}` inside a CBF object sets its
//! barrier radius to r + 2 Delta.
use cavoid::falsify::{falsify, NoiseChoice, Options, Property, SearchSpace, SpaceOptions};
use cavoid::fuzzing::Case;
use cavoid::scenario::{ControllerSpec, Scenario};
use cavoid::sim::{simulate_with, MemoryTrace, RunOptions};

fn arg(args: &[String], name: &str, default: f64) -> f64 {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map_or(default, |v| v.parse().expect("a number"))
}

fn law(name: &str) -> ControllerSpec {
    cavoid::fuzzing::targets::parse_controller(name).expect("a law")
}

/// Time from which every agent stays within `tol` of its target, and max |u|/mu.
fn nominal(scenario: &Scenario) -> (Option<f64>, f64, f64) {
    let sys = scenario.validate().expect("valid");
    let mut trace = MemoryTrace::default();
    let every = (sys.steps() / 2000).max(1);
    let s = simulate_with(
        &sys,
        RunOptions {
            recorder: Some(&mut trace),
            record_every: every,
            ..Default::default()
        },
    )
    .expect("the nominal run completes");
    let (n, tol) = (sys.n(), sys.regions().big_r / 10.0);
    let worst = |q: &[f64]| {
        sys.agents()
            .iter()
            .enumerate()
            .map(|(i, a)| cavoid::vecops::dist(&q[i * n..(i + 1) * n], &a.objective.target))
            .fold(0.0, f64::max)
    };
    let mut reach = None;
    for f in &trace.frames {
        if worst(&f.q) <= tol {
            reach.get_or_insert(f.t);
        } else {
            reach = None;
        }
    }
    let last = trace.frames.last().map_or(f64::NAN, |f| worst(&f.q));
    (reach, s.max_input_ratio, last)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs = arg(&args, "--runs", 10.0) as u64;
    let budget = arg(&args, "--budget", 20.0) as u64;
    let time_limit = arg(&args, "--time-limit", 30.0);
    let files: Vec<&String> = args
        .iter()
        .filter(|a| a.ends_with(".json") && !a.starts_with('{'))
        .collect();
    println!("| scenario | law | knots <= Delta | `farther` | `lyapunov_ascent` | initial conditions | smallest separation found (r) | all at targets (R/10) | max \\|u\\|/mu | seconds |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for file in files {
        let text = std::fs::read_to_string(file).expect("readable");
        let base = Scenario::from_json(&text).expect("a scenario");
        let custom: Vec<String> = args
            .windows(2)
            .filter(|w| w[0] == "--law")
            .map(|w| w[1].clone())
            .collect();
        let names: Vec<String> = if custom.is_empty() {
            vec!["paper".into(), "orca".into(), "cbf".into()]
        } else {
            custom
        };
        for name in &names {
            let mut value: serde_json::Value =
                serde_json::from_str(name).unwrap_or(serde_json::Value::String(name.clone()));
            let margin = value.get("margin") == Some(&serde_json::Value::Bool(true));
            let (spec, name) = if let (true, Some(obj)) = (margin, value.as_object_mut()) {
                let margin = base.avoidance_radius + 2.0 * base.sensing_error_bound;
                obj.remove("margin");
                obj.insert("radius".into(), margin.into());
                (
                    law(&serde_json::Value::Object(obj.clone()).to_string()),
                    format!("cbf, r_c = r + 2 Delta = {margin}"),
                )
            } else {
                (law(name), name.to_string())
            };
            if spec.law_name() == "orca" && base.dimension != 2 {
                continue;
            }
            let start = std::time::Instant::now();
            let mut scenario = base.clone();
            scenario.controller = spec;
            let mut cells = Vec::new();
            let mut least = f64::INFINITY;
            for noise in [
                NoiseChoice::Knots,
                NoiseChoice::Farther,
                NoiseChoice::LyapunovAscent,
                NoiseChoice::Scenario,
            ] {
                if noise != NoiseChoice::Scenario && base.sensing_error_bound == 0.0 {
                    cells.push("n/a (Delta = 0)".to_string());
                    continue;
                }
                if noise == NoiseChoice::Knots && base.agents.len() > 10 {
                    // N(N-1) knot sequences: too many coordinates for a full-covariance CMA-ES.
                    cells.push("n/a (N > 10)".to_string());
                    continue;
                }
                // Initial separation >= min(R, the nominal's), speeds <= eta (the defaults).
                let opts = SpaceOptions {
                    noise,
                    ..SpaceOptions::default()
                };
                let space = match SearchSpace::new(Case::of_scenario(scenario.clone()), &opts) {
                    Ok(s) => s,
                    Err(e) => {
                        cells.push(format!("n/a ({e})"));
                        continue;
                    }
                };
                let mut found = 0;
                for seed in 1..=runs {
                    let o = Options {
                        property: Property::Separation,
                        budget,
                        seed,
                        time_limit: Some(time_limit),
                        ..Options::default()
                    };
                    let out = falsify(&space, &o, &|_| {}).expect("a search");
                    found += u64::from(out.found.is_some());
                    if let Some(d) = out.best.and_then(|b| b.score.min_distance) {
                        least = least.min(d);
                    }
                }
                cells.push(format!("{found}/{runs}"));
            }
            let (reach, ratio, last) = nominal(&scenario);
            println!(
                "| {} | {name} | {} | {:.3} m ({}) | {} | {ratio:.3} | {:.0} |",
                base.name,
                cells.join(" | "),
                least,
                base.avoidance_radius,
                reach.map_or(
                    format!("not within the horizon (worst {last:.2} m)"),
                    |t| format!("{t:.1} s")
                ),
                start.elapsed().as_secs_f64()
            );
        }
    }
}
