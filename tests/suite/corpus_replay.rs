//! Replays every committed corpus file on stable Rust through the fuzz targets' own code path
//! (`cavoid::fuzzing`), and asserts its recorded verdict: seeds still pass, counterexamples still
//! violate, with the same case and the same violation, bit for bit.

use cavoid::fuzzing::{check, decode, targets, CorpusEntry, ExpectedVerdict, Target};
use std::path::Path;

fn files(dir: &str) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = match std::fs::read_dir(dir) {
        Ok(rd) => rd
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect(),
        Err(_) => vec![],
    };
    v.sort();
    v
}

#[test]
fn seed_corpora_still_pass() {
    let mut n = 0;
    for (dir, run) in [
        (
            "corpus/adversarial_noise",
            &(|d: &[u8]| {
                targets::closed_loop_law(cavoid::fuzzing::Target::AdversarialNoise, d, None)
            }) as &dyn Fn(&[u8]) -> Result<(), String>,
        ),
        ("corpus/adversarial_init", &|d: &[u8]| {
            targets::closed_loop_law(cavoid::fuzzing::Target::AdversarialInit, d, None)
        }),
        ("corpus/lipschitz", &targets::lipschitz),
        ("corpus/lyapunov_rate", &targets::lyapunov_rate),
        ("corpus/scenario_json", &targets::scenario_json),
    ] {
        for f in files(dir) {
            let data = std::fs::read(&f).unwrap();
            assert_eq!(run(&data), Ok(()), "{}", f.display());
            n += 1;
        }
    }
    assert!(n >= 20, "seed corpora missing ({n} files)");
}

#[test]
fn counterexamples_still_violate_bit_identically() {
    for f in files("corpus/counterexamples") {
        if f.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let entry: CorpusEntry =
            serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        let raw = std::fs::read(Path::new("corpus/counterexamples").join(&entry.input)).unwrap();
        let case = if entry.target == Target::Falsify {
            // Found by `cavoid falsify`: the raw file holds the candidate's cube coordinates; the
            // case itself is the JSON.
            assert_eq!(raw.len() % 8, 0, "{}", f.display());
            entry.case.clone()
        } else {
            decode(entry.target, &raw)
                .expect("the raw input still decodes")
                .with_controller(entry.case.scenario.controller.clone())
        };
        assert_eq!(
            serde_json::to_string(&case).unwrap(),
            serde_json::to_string(&entry.case).unwrap(),
            "{}: decoding changed",
            f.display()
        );
        let (_, violations) = check(&case).unwrap();
        match entry.expected {
            ExpectedVerdict::Violates => {
                let v = violations
                    .first()
                    .unwrap_or_else(|| panic!("{}: no longer violates", f.display()));
                assert_eq!(Some(v), entry.violation.as_ref(), "{}", f.display());
                assert_eq!(
                    v.value.to_bits(),
                    entry.violation.as_ref().unwrap().value.to_bits()
                );
            }
            ExpectedVerdict::Passes => assert!(violations.is_empty(), "{}", f.display()),
        }
    }
}

/// The planted-defect benchmark's findings are committed: one confirmed counterexample (at least)
/// per stress mode, recorded with the assumption it broke.
#[test]
fn every_stress_mode_has_a_committed_counterexample() {
    use cavoid::fuzzing::Stress;
    let mut seen = std::collections::BTreeSet::new();
    for f in files("corpus/counterexamples") {
        if f.extension().and_then(|e| e.to_str()) == Some("json") {
            let entry: CorpusEntry =
                serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
            assert_eq!(entry.stress, entry.case.stress, "{}", f.display());
            seen.insert(format!("{:?}", entry.stress));
        }
    }
    for st in Stress::BROKEN {
        assert!(
            seen.contains(&format!("{st:?}")),
            "no counterexample for {st:?}"
        );
    }
}
