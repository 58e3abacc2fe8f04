//! `cavoid bracket`: the certified side is a bisection on certify verdicts whose boundary is
//! tight (the value just beyond it is refused), the falsified side's counterexample replays bit
//! for bit, and hypotheses that do not apply are refused with a clear error.

use cavoid::bracket::{bracket, Bracket, Hypothesis, Options};
use cavoid::fuzzing::{check, Case, CorpusEntry, Stress, Target};
use cavoid::scenario::Scenario;
use std::process::Command;

fn case(file: &str) -> Case {
    let text = std::fs::read_to_string(file).unwrap();
    Case {
        custom: Default::default(),
        target: Target::Falsify,
        stress: Stress::None,
        scenario: Scenario::from_json(&text).unwrap(),
    }
}

fn quick() -> Options {
    Options {
        budget: 30,
        scan: 3,
        refine: 1,
        time_limit: Some(5.0),
        ..Options::default()
    }
}

fn run(file: &str, h: Hypothesis, opts: &Options, corpus: Option<&std::path::Path>) -> Bracket {
    bracket(case(file), file, h, opts, corpus, &|_| {}).unwrap()
}

const PAPER: &str = "scenarios/designed_example_a_paper.json";

/// The sensing bound |d| <= Delta is certified for k = 1 exactly: the bisection ends at 1 and
/// the nearest value beyond it (within 1e-6) is refused, for the sensing bound.
#[test]
fn noise_is_certified_up_to_delta_and_not_one_step_beyond() {
    let b = run(
        PAPER,
        Hypothesis::Noise,
        &Options {
            budget: 30,
            scan: 1,
            refine: 0,
            ..quick()
        },
        None,
    );
    assert_eq!(b.certified.value, Some(1.0));
    let beyond = b.certified.first_not.as_ref().unwrap();
    assert!(!beyond.holds && beyond.value > 1.0 && beyond.value - 1.0 <= 1e-6);
    assert!(
        beyond.not_holding.iter().any(|id| id == "sensing_bound"),
        "{:?}",
        beyond.not_holding
    );
}

/// The alpha budget (iii): the certified value holds and a canary just above it (relative
/// 1e-6) fails (iii); past it the falsifier finds a confirmed collision whose counterexample,
/// saved in the corpus format, replays with the same violation bit for bit.
#[test]
fn alpha_bracket_is_tight_below_and_replays_above() {
    let dir = tempfile::tempdir().unwrap();
    let b = run(PAPER, Hypothesis::Alpha, &quick(), Some(dir.path()));
    let c = b.certified.value.expect("the designed file certifies");
    assert!(c >= 1.0, "the file's own alpha is certified: {c}");
    let beyond = b.certified.first_not.as_ref().unwrap();
    assert!(!beyond.holds && beyond.value > c && (beyond.value - c) / c <= 1e-6);
    assert!(beyond.not_holding.iter().any(|id| id == "theorem_5_1_iii"));
    // Every verdict at or below the certified value held, every one above failed.
    for p in &b.certified.probes {
        assert_eq!(p.holds, p.value <= c, "{p:?}");
    }
    let f = b
        .falsified
        .value
        .expect("a collision well above the budget");
    assert!(f > c);
    assert!(!b.contradiction && !cavoid::bracket::contradiction(&b));
    let saved = b.falsified.saved.as_ref().unwrap();
    let entry: CorpusEntry =
        serde_json::from_str(&std::fs::read_to_string(saved).unwrap()).unwrap();
    assert_eq!(entry.stress, Stress::AlphaAboveBudget);
    let (_, violations) = check(&entry.case).unwrap();
    let v = violations.first().unwrap();
    assert_eq!(Some(v), entry.violation.as_ref());
    assert_eq!(Some(v), b.falsified.violation.as_ref());
    assert_eq!(
        v.value.to_bits(),
        entry.violation.as_ref().unwrap().value.to_bits()
    );
}

/// The sampled loop is not covered: the period's certified side is the continuous loop alone,
/// and the first sampled period is refused for the loop hypothesis.
#[test]
fn period_certified_side_is_the_continuous_loop() {
    let b = run(
        PAPER,
        Hypothesis::Period,
        &Options {
            budget: 3,
            scan: 1,
            refine: 0,
            ..quick()
        },
        None,
    );
    assert_eq!(b.certified.value, Some(0.0));
    let first = b.certified.first_not.as_ref().unwrap();
    assert!(first.not_holding.iter().any(|id| id == "continuous_loop"));
    assert!(b.certified.note.as_ref().unwrap().contains("SAMPLED_DATA"));
}

/// A design the theorem does not cover has no certified side (the printed Example A fails
/// law (4) and (iii)); the falsified side is still searched from the file's value.
#[test]
fn uncertified_file_has_no_certified_side() {
    let b = run(
        "scenarios/paper_example_a.json",
        Hypothesis::Speed,
        &Options {
            budget: 3,
            scan: 1,
            refine: 0,
            ..quick()
        },
        None,
    );
    assert_eq!(b.certified.value, None);
    assert!(b.ratio.is_none());
    assert_eq!(b.probes.first().map(|p| p.value), Some(1.0));
}

/// The least initial separation is never pushed to r or below (the violation would be the
/// initial state itself).
#[test]
fn separation_stays_above_r() {
    let b = run(
        PAPER,
        Hypothesis::Separation,
        &Options {
            budget: 3,
            scan: 4,
            refine: 0,
            ..quick()
        },
        None,
    );
    let sc: Scenario = Scenario::from_json(&std::fs::read_to_string(PAPER).unwrap()).unwrap();
    let floor = sc.avoidance_radius / sc.detection_radius;
    assert!(b.probes.iter().all(|p| p.value > floor), "{:?}", b.probes);
    assert_eq!(b.certified.value, Some(b.certified.value.unwrap().max(1.0)));
}

#[test]
fn inapplicable_hypotheses_and_bad_options_are_refused() {
    let e = bracket(
        case("scenarios/paper_example_b.json"),
        "b",
        Hypothesis::Noise,
        &quick(),
        None,
        &|_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("noise") && e.contains("sensing_error_bound is 0"),
        "{e}"
    );
    let e = bracket(
        case(PAPER),
        "a",
        Hypothesis::Alpha,
        &Options {
            budget: 0,
            ..quick()
        },
        None,
        &|_| {},
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "budget must be >= 1, got 0");
    let e = bracket(
        case(PAPER),
        "a",
        Hypothesis::Alpha,
        &Options {
            tolerance: f64::NAN,
            ..quick()
        },
        None,
        &|_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("tolerance must be in (0, 1)"), "{e}");
    let e = bracket(
        case(PAPER),
        "a",
        Hypothesis::Alpha,
        &Options {
            knots: 0,
            ..quick()
        },
        None,
        &|_| {},
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "knots must be in 1..=64, got 0");
}

#[test]
fn cli_names_the_hypotheses_and_exits_2_on_bad_input() {
    let out = Command::new(env!("CARGO_BIN_EXE_cavoid"))
        .args(["bracket", "example-a", "--hypothesis", "wind"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("noise, delay, period, alpha, speed, separation, radius, epsilon, gamma"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_cavoid"))
        .args(["bracket", "example-b", "--hypothesis", "noise", "--no-save"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sensing_error_bound is 0"), "{err}");
}

/// The JSON, the SVG and the text agree with the library's result.
#[test]
fn cli_writes_json_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let (json, svg) = (dir.path().join("b.json"), dir.path().join("b.svg"));
    let out = Command::new(env!("CARGO_BIN_EXE_cavoid"))
        .args([
            "bracket",
            PAPER,
            "--hypothesis",
            "gamma",
            "--budget",
            "6",
            "--scan",
            "2",
            "--refine",
            "0",
            "--no-save",
            "--json",
            "--out",
        ])
        .arg(&json)
        .arg("--svg")
        .arg(&svg)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(printed, saved);
    assert_eq!(printed["hypothesis"], "gamma");
    assert!(printed["certified"]["value"].as_f64().unwrap() < 1.0);
    let figure = std::fs::read_to_string(&svg).unwrap();
    assert!(figure.starts_with("<svg") && figure.contains("certified bound"));
}

/// Shards probe one fixed grid; their merge adds up the simulations per value, reads the sides
/// off the merged grid, and refuses a shard given twice or a missing one.
#[test]
fn shards_merge_into_one_bracket() {
    let opts = |i| Options {
        method: cavoid::falsify::Method::Random,
        budget: 12,
        scan: 3,
        shard: (i, 2),
        ..quick()
    };
    let parts: Vec<Bracket> = (0..2)
        .map(|i| run(PAPER, Hypothesis::Alpha, &opts(i), None))
        .collect();
    // A fixed grid: the start and every scan value, whatever was found.
    for b in &parts {
        assert_eq!(b.probes.len(), 4);
        assert_eq!(b.certified, parts[0].certified);
    }
    let m = cavoid::bracket::merge(&parts).unwrap();
    assert_eq!(m.options.shard, (0, 2));
    for (k, p) in m.probes.iter().enumerate() {
        assert_eq!(
            p.simulations,
            parts[0].probes[k].simulations + parts[1].probes[k].simulations
        );
    }
    let first_violation = m
        .probes
        .iter()
        .find(|p| p.violation.is_some())
        .map(|p| p.value);
    assert_eq!(m.falsified.value, first_violation);
    let e = cavoid::bracket::merge(&[parts[0].clone(), parts[0].clone()]).unwrap_err();
    assert!(e.contains("given twice"), "{e}");
    let e = cavoid::bracket::merge(&parts[..1]).unwrap_err();
    assert!(e.contains("missing"), "{e}");
}
