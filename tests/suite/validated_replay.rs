//! `cavoid validate`: the corpus carries each counterexample's validated (interval) replay, the
//! proved ones are proved again, and the canaries are rejected: a threshold edited to lie just
//! below the least distance is not proved, a sensing error moved by one ulp is still proved, a
//! claim at a time when the pair is far apart is refuted.

use cavoid::fuzzing::{CorpusEntry, Violation};
use cavoid::validate::{validate, Options, Validation, Verdict};
use std::path::PathBuf;

fn entries() -> Vec<(PathBuf, CorpusEntry)> {
    let mut v: Vec<_> = std::fs::read_dir("corpus/counterexamples")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("json"))
        .collect();
    v.sort();
    v.into_iter()
        .map(|p| {
            let e = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            (p, e)
        })
        .collect()
}

fn entry(name: &str) -> CorpusEntry {
    entries()
        .into_iter()
        .find(|(p, _)| p.file_name().unwrap().to_str().unwrap() == name)
        .unwrap_or_else(|| panic!("{name} is committed"))
        .1
}

fn stored(e: &CorpusEntry) -> Validation {
    serde_json::from_value(e.validation.clone().expect("a validation")).unwrap()
}

fn run(e: &CorpusEntry, claim: &Violation) -> Validation {
    validate(&e.case.system().unwrap(), Some(claim), &Options::default()).unwrap()
}

#[test]
fn every_counterexample_carries_the_validation_of_its_violation() {
    let all = entries();
    assert!(all.len() >= 29);
    for (p, e) in &all {
        let v = stored(e);
        let claim = e.violation.as_ref().unwrap();
        assert_eq!(v.kind, claim.kind, "{}", p.display());
        assert_eq!(v.pair, claim.pair, "{}", p.display());
        assert_eq!(
            v.claimed_time.to_bits(),
            claim.time.to_bits(),
            "{}",
            p.display()
        );
        assert_eq!(
            v.threshold.to_bits(),
            claim.threshold.to_bits(),
            "{}",
            p.display()
        );
        if v.verdict == Verdict::Proved {
            let [lo, hi] = v.enclosure.unwrap();
            assert!(lo <= hi, "{}", p.display());
            match claim.kind {
                cavoid::fuzzing::ViolationKind::LyapunovIncrease => assert!(lo > 0.0),
                _ => assert!(hi < claim.threshold, "{}", p.display()),
            }
        } else {
            assert!(!v.reason.is_empty(), "{}: says why", p.display());
        }
    }
}

#[test]
fn proved_counterexamples_are_proved_again() {
    let mut n = 0;
    for (p, e) in entries() {
        if stored(&e).verdict != Verdict::Proved {
            continue;
        }
        let v = run(&e, e.violation.as_ref().unwrap());
        assert_eq!(v.verdict, Verdict::Proved, "{}: {}", p.display(), v.reason);
        n += 1;
    }
    assert!(n >= 15, "{n} proved counterexamples");
}

#[test]
fn every_sampled_counterexample_is_proved() {
    for (p, e) in entries() {
        if e.case.scenario.simulation.mode == cavoid::scenario::Mode::Sampled {
            assert_eq!(stored(&e).verdict, Verdict::Proved, "{}", p.display());
        }
    }
}

/// The claim's threshold edited to 1e-9 below the pair's least distance over the period (the
/// lower end of its enclosure): nothing lies below it, so it is refuted; 1e-9 above the upper
/// end it is proved. (The f64 run's closest approach, a Hermite interpolation between samples,
/// lies above the true least distance of the exponential intersample motion; the enclosure is
/// what the canary is set against.)
#[test]
fn a_threshold_just_below_the_least_distance_is_not_proved() {
    for name in [
        "planted-sampled_data-24af87dd5c9073a8.json",
        "falsify-bb46f1700ee15393.json",
        "falsify-0224fc4134a80c57.json",
    ] {
        let e = entry(name);
        let [lo, hi] = stored(&e).least_distance.expect("the least distance");
        assert!(
            hi - lo < 1e-5,
            "{name}: the least distance is enclosed tightly"
        );
        let mut claim = e.violation.clone().unwrap();
        claim.threshold = lo - 1e-9;
        let v = run(&e, &claim);
        assert_eq!(v.verdict, Verdict::Refuted, "{name}: {}", v.reason);
        claim.threshold = hi + 1e-9;
        assert_eq!(run(&e, &claim).verdict, Verdict::Proved, "{name}");
    }
    // Continuous loop: 1e-9 below the f64 value, inside the enclosure's width: not proved.
    let e = entry("planted-separation_below_r-78a09dbdf2947a23.json");
    let mut claim = e.violation.clone().unwrap();
    claim.threshold = claim.value - 1e-9;
    assert_ne!(run(&e, &claim).verdict, Verdict::Proved);
}

/// A sensing error (a knot of the sequence model) moved by one ulp: the f64 run changes in its
/// last bits, the collision's margin (0.27 m against r* = 2 m) does not, and it is still proved.
#[test]
fn a_sensing_error_one_ulp_away_is_still_proved() {
    let e = entry("falsify-0224fc4134a80c57.json");
    let mut case = e.case.clone();
    let text = serde_json::to_string(&case.scenario).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    // The error agent 2 makes about agent 4 (the colliding pair) in the first knot.
    let pairs = value["sensing"]["pairs"].as_array_mut().unwrap();
    let pair = pairs
        .iter_mut()
        .find(|p| p["i"] == 1 && p["j"] == 3)
        .expect("a knot sequence for the pair");
    let x = &mut pair["values"][0][0];
    let old = x.as_f64().unwrap();
    let bumped = f64::from_bits(old.to_bits() + 1);
    *x = serde_json::json!(bumped);
    case.scenario = cavoid::scenario::Scenario::from_json(&value.to_string()).unwrap();
    let sys = case.system().unwrap();
    let v = validate(&sys, e.violation.as_ref(), &Options::default()).unwrap();
    assert_eq!(v.verdict, Verdict::Proved, "{}", v.reason);
    assert_eq!(v.sensing.above_delta, 0, "every error within Delta");
}

/// A collision that only the f64 simulator sees: falsify-920740's collision (f64 least
/// distance 1.8263585 m at t = 8.0134 s, the simulator's cubic Hermite estimate between samples)
/// with r* set to 1.8263867 m, between that estimate and the exact least distance over the
/// period, [1.8264154006, 1.8264154016] m. The f64 run reports a collision; the validated
/// replay refutes it, and says that the f64 states at the samples were right.
#[test]
fn a_collision_only_the_f64_closest_approach_estimate_sees_is_refuted() {
    let e = entry("falsify-920740461040bc38.json");
    let mut case = e.case.clone();
    case.scenario.safe_distance = 1.8263867;
    let sys = case.system().unwrap();
    let s = cavoid::sim::simulate(&sys).unwrap();
    assert!(!s.collision_free, "the f64 run sees a collision");
    assert!(s.min_distance.unwrap() <= 1.8263867);
    let v = validate(&sys, None, &Options::default()).unwrap();
    assert_eq!(v.kind, cavoid::fuzzing::ViolationKind::Collision);
    assert_eq!(v.verdict, Verdict::Refuted, "{}", v.reason);
    assert!(v.diverged.is_none());
    assert!(
        v.reason.contains("estimate of the closest approach"),
        "{}",
        v.reason
    );
    assert!(v.least_distance.unwrap()[0] > 1.8263867);
}

/// A claim moved to t = 0 s, when the pair is farther apart than R: refuted, in both loops.
#[test]
fn a_claim_where_the_pair_is_far_apart_is_refuted() {
    for name in [
        "planted-sampled_data-24af87dd5c9073a8.json",
        "falsify-ddc8bb8f3f14c321.json",
    ] {
        let e = entry(name);
        let mut claim = e.violation.clone().unwrap();
        claim.time = 0.0;
        let v = run(&e, &claim);
        assert_eq!(v.verdict, Verdict::Refuted, "{name}: {}", v.reason);
    }
}

/// The three verdicts at the command line: exit 0 for a proved counterexample, 1 otherwise, 2
/// for a file that is no counterexample or scenario.
#[test]
fn validate_exit_codes() {
    let ok = super::support::cavoid()
        .args([
            "validate",
            "corpus/counterexamples/planted-sampled_data-24af87dd5c9073a8.json",
        ])
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0));
    let text = String::from_utf8(ok.stdout).unwrap();
    assert!(
        text.contains(": proved: Collision of agents 1 and 2"),
        "{text}"
    );
    let orca = super::support::cavoid()
        .args([
            "validate",
            "corpus/counterexamples/adversarial_init-orca-98331cb9d13d4267.json",
        ])
        .output()
        .unwrap();
    assert_eq!(orca.status.code(), Some(1));
    assert!(String::from_utf8(orca.stdout)
        .unwrap()
        .contains("undecided"));
    let bad = super::support::cavoid()
        .args(["validate", "Cargo.toml"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}
