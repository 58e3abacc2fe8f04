//! The falsifier's budget and time limit: every candidate counts against the budget, a box
//! outside the hypotheses is refused, the time limit cuts simulations and their confirmation
//! short, and a limit too large for a deadline is none.

use crate::support::{case_of, example, expect_exit, short_b, stderr_of, write};
use cavoid::falsify::{self, Method, Options, SearchSpace, SpaceOptions};

#[test]
fn every_candidate_counts_and_a_box_outside_the_hypotheses_is_refused() {
    // Least separation 1e3 m in a box of half-width 1 m: no candidate is feasible.
    let space = SearchSpace::new(
        case_of(&short_b()),
        &SpaceOptions {
            min_separation: Some(1e3),
            position_box: Some(1.0),
            ..SpaceOptions::default()
        },
    )
    .unwrap();
    let e = falsify::falsify(
        &space,
        &Options {
            method: Method::Random,
            budget: 5,
            ..Options::default()
        },
        &|_| {},
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            falsify::FalsifyError::MostlyInfeasible {
                infeasible: 5,
                candidates: 5,
                ..
            }
        ),
        "{e}"
    );
    // A feasible box: simulations + infeasible == budget, never more.
    let space = SearchSpace::new(case_of(&short_b()), &SpaceOptions::default()).unwrap();
    for method in [Method::Random, Method::Local, Method::Cmaes] {
        let o = falsify::falsify(
            &space,
            &Options {
                method,
                budget: 7,
                keep_going: true,
                ..Options::default()
            },
            &|_| {},
        )
        .unwrap();
        assert_eq!(o.simulations + o.infeasible, 7, "{method:?}");
    }
}

#[test]
fn the_time_limit_cuts_a_long_simulation_short() {
    // One simulation of this scenario takes far longer than the 0.5 s limit.
    let mut a = example("a");
    a["simulation"]["horizon"] = serde_json::json!(1e6);
    let space = SearchSpace::new(case_of(&a), &SpaceOptions::default()).unwrap();
    let t = std::time::Instant::now();
    let o = falsify::falsify(
        &space,
        &Options {
            method: Method::Random,
            budget: 2,
            time_limit: Some(0.5),
            ..Options::default()
        },
        &|_| {},
    )
    .unwrap();
    let took = t.elapsed().as_secs_f64();
    assert_eq!(o.stopped_by, falsify::Stop::TimeLimit);
    assert_eq!(o.simulations, 0, "a simulation cut short is not accounted");
    assert!(took < 30.0, "took {took} s");
}

/// The confirming re-simulation (tolerance / 1000) keeps the falsifier's deadline too: past it
/// a candidate is not confirmed (counted as unconfirmed) instead of running on.
#[test]
fn the_time_limit_holds_for_the_confirming_re_simulation() {
    // A committed counterexample (confirmed when it was saved).
    let name = std::fs::read_dir("corpus/counterexamples")
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            let f = p.file_name().unwrap().to_string_lossy().into_owned();
            f.starts_with("planted-separation_below_r-") && f.ends_with(".json")
        })
        .expect("the separation_below_r counterexample is committed");
    let entry: cavoid::fuzzing::CorpusEntry =
        serde_json::from_str(&std::fs::read_to_string(name).unwrap()).unwrap();
    let case = entry.case;
    let (_, _, found) = cavoid::fuzzing::oracle::run(&case).expect("the case validates");
    let v = found.first().expect("the counterexample violates");
    assert!(cavoid::fuzzing::oracle::confirm_until(&case, v, None).is_some());
    let past = std::time::Instant::now();
    assert!(cavoid::fuzzing::oracle::confirm_until(&case, v, Some(past)).is_none());
}

#[test]
fn a_delay_longer_than_the_horizon_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = example("a");
    a["sensing"] = serde_json::json!({"model": "delay", "samples": 1_000_000});
    let p = write(dir.path(), "d.json", &a);
    expect_exit(
        &["simulate", &p],
        2,
        "sensing.samples must be <= the number of steps of the horizon (12000",
    );
}

/// A time limit beyond what an Instant holds is no deadline, not a panic.
#[test]
fn a_time_limit_beyond_what_an_instant_holds_is_no_deadline() {
    let (code, e) = stderr_of(&[
        "falsify",
        "example-b",
        "--time-limit",
        "1e20",
        "--budget",
        "2",
        "--horizon",
        "2",
        "--no-save",
    ]);
    assert_eq!(code, Some(0), "{e}");
}
