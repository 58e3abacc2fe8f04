//! `cavoid certify` never says "holds" where Theorem 5.1 does not apply: one test per class of
//! false certificate, through the CLI as a user runs it. Each of these is a case a certifier
//! without the hypothesis ledger gets wrong (run them against another binary with
//! `CAVOID_BIN=/path/to/cavoid cargo test --test suite certify_classes::`).

use std::path::Path;
use std::process::Command;

fn cavoid() -> Command {
    Command::new(
        std::env::var("CAVOID_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_cavoid").into()),
    )
}

fn designed() -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string("scenarios/designed_example_a_paper.json").unwrap(),
    )
    .unwrap()
}

fn write(dir: &Path, name: &str, v: &serde_json::Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p.to_string_lossy().into_owned()
}

/// Exit code and JSON report of `cavoid certify FILE --json --variant paper`.
fn certify(v: &serde_json::Value) -> (Option<i32>, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "s.json", v);
    let out = cavoid()
        .args(["certify", &p, "--json", "--variant", "paper"])
        .output()
        .unwrap();
    let code = out.status.code();
    assert_ne!(
        code,
        Some(101),
        "panic: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rep = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (code, rep)
}

fn verdicts(rep: &serde_json::Value, id: &str) -> Vec<String> {
    rep["conditions"]
        .as_array()
        .map(|cs| {
            cs.iter()
                .filter(|c| c["id"] == id)
                .map(|c| c["verdict"].as_str().unwrap().to_string())
                .collect()
        })
        .unwrap_or_default()
}

fn not_certified(v: &serde_json::Value, what: &str) -> serde_json::Value {
    let (code, rep) = certify(v);
    assert_eq!(code, Some(1), "{what}: certify must exit 1");
    assert_eq!(rep["all_hold"], false, "{what}");
    rep
}

#[test]
fn the_designed_base_case_is_certified() {
    let (code, rep) = certify(&designed());
    assert_eq!(code, Some(0), "{:?}", rep["not_holding"]);
    assert_eq!(rep["all_hold"], true);
}

/// Class 1: the proof needs gamma_i / mu_bar_i >= (N - 1) Delta L; gamma = 0 used to pass.
#[test]
fn class_1_gamma_zero_is_not_certified() {
    let mut v = designed();
    for a in v["agents"].as_array_mut().unwrap() {
        a["gamma"] = serde_json::json!(0.0);
    }
    let rep = not_certified(&v, "gamma = 0");
    assert!(verdicts(&rep, "theta_dominance")
        .iter()
        .all(|s| s == "fails"));
}

/// Class 1: a stated mu_bar above law (4)'s value is not law (4).
#[test]
fn class_1_stated_mu_bar_above_law_4_is_not_certified() {
    let mut v = designed();
    let m = v["agents"][0]["mu_bar"].as_f64().unwrap();
    v["agents"][0]["mu_bar"] = serde_json::json!(m * (1.0 + 1e-9));
    let rep = not_certified(&v, "mu_bar above (4)");
    assert_eq!(verdicts(&rep, "mu_bar_law_4")[0], "fails");
}

/// Class 1: the printed Example A states gamma_1 = 4.71 < eps mu_bar_1 = 4.7136.
#[test]
fn class_1_printed_example_a_gamma_fails_theta_dominance() {
    let out = cavoid()
        .args(["certify", "example-a", "--json", "--variant", "paper"])
        .output()
        .unwrap();
    let rep: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = verdicts(&rep, "theta_dominance");
    assert_eq!(t.len(), 4);
    assert_eq!(t[0], "fails", "gamma_1 = 4.71 / 29.46 < 3 * 0.15 * L");
}

/// Class 4: the scenario's own sensing model must keep |d| <= Delta.
#[test]
fn class_4_sensing_errors_of_33_delta_are_not_certified() {
    let mut v = designed();
    v["sensing"] =
        serde_json::json!({"model": "uniform_ball", "radius": 4.95, "allow_exceeding_bound": true});
    let rep = not_certified(&v, "33 Delta");
    assert_eq!(verdicts(&rep, "sensing_bound"), ["fails"]);
}

/// A bias vector of length exactly 0.15, the file's Delta: 0.15 = m 2^-55 with the integer m
/// divisible by 5, and (3 m/5, 4 m/5) 2^-55 has length m 2^-55 (every step exact in f64).
fn bias_of_length_delta() -> [f64; 2] {
    let s = 2f64.powi(55);
    let m = 0.15 * s;
    assert!(m.fract() == 0.0 && m % 5.0 == 0.0);
    [3.0 * (m / 5.0) / s, 4.0 * (m / 5.0) / s]
}

fn with_bias(v: &serde_json::Value, b: [f64; 2]) -> serde_json::Value {
    let mut v = v.clone();
    v["sensing"] = serde_json::json!({"model": "bias", "vector": b, "allow_exceeding_bound": true});
    v
}

/// Section II's |d_ij| <= Delta at its limit: a bias of length exactly Delta is covered (decided
/// exactly from the f64 data, not by an enclosure of the square root); one ulp longer is not,
/// one ulp shorter is.
#[test]
fn class_4_a_bias_of_length_exactly_delta_is_certified_and_one_ulp_longer_is_not() {
    let b = bias_of_length_delta();
    let (code, rep) = certify(&with_bias(&designed(), b));
    assert_eq!(code, Some(0), "{:?}", rep["not_holding"]);
    assert_eq!(verdicts(&rep, "sensing_bound"), ["holds"]);
    let up = f64::from_bits(b[1].to_bits() + 1);
    let rep = not_certified(
        &with_bias(&designed(), [b[0], up]),
        "bias 1 ulp above Delta",
    );
    assert_eq!(verdicts(&rep, "sensing_bound"), ["fails"]);
    let down = f64::from_bits(b[1].to_bits() - 1);
    let (code, rep) = certify(&with_bias(&designed(), [b[0], down]));
    assert_eq!(code, Some(0), "{:?}", rep["not_holding"]);
    assert_eq!(verdicts(&rep, "sensing_bound"), ["holds"]);
}

/// |q_dot_i(0)| <= eta_i at its limit: agent 4 with q_dot_4(0) = (-1.5, -2) and eta_4 = 2.5 (a
/// 3-4-5 triangle, so |q_dot_4(0)| = eta_4 exactly) is covered; eta_4 one ulp smaller is not,
/// one ulp larger is.
#[test]
fn an_initial_speed_equal_to_eta_is_certified_and_one_ulp_above_eta_is_not() {
    let at = |eta: f64| {
        let mut v = designed();
        v["agents"][3]["eta"] = serde_json::json!(eta);
        v["agents"][3]["initial_velocity"] = serde_json::json!([-1.5, -2.0]);
        v
    };
    let speed = |rep: &serde_json::Value| verdicts(rep, "initial_speed")[3].clone();
    let (code, rep) = certify(&at(2.5));
    assert_eq!(code, Some(0), "{:?}", rep["not_holding"]);
    assert_eq!(speed(&rep), "holds");
    let rep = not_certified(
        &at(f64::from_bits(2.5f64.to_bits() - 1)),
        "eta 1 ulp below |q_dot|",
    );
    assert_eq!(speed(&rep), "fails");
    let (code, rep) = certify(&at(f64::from_bits(2.5f64.to_bits() + 1)));
    assert_eq!(code, Some(0), "{:?}", rep["not_holding"]);
    assert_eq!(speed(&rep), "holds");
}

/// Class 4: a measurement delay has no a-priori bound: undecided, never holds.
#[test]
fn class_4_a_500_sample_delay_is_not_certified() {
    let mut v = designed();
    v["sensing"] = serde_json::json!({"model": "delay", "samples": 500});
    let rep = not_certified(&v, "delay");
    assert_eq!(verdicts(&rep, "sensing_bound"), ["undecided"]);
}

/// Class 4: the theorem is continuous-time; a sampled loop is not covered.
#[test]
fn class_4_a_sampled_loop_is_not_certified() {
    let mut v = designed();
    v["simulation"]["mode"] = serde_json::json!("sampled");
    let rep = not_certified(&v, "sampled");
    assert_eq!(verdicts(&rep, "continuous_loop"), ["fails"]);
    assert_eq!(
        rep["design_holds"], true,
        "the design itself is still certified"
    );
    assert_eq!(rep["scenario_holds"], false);
}

/// Class 5: every validated scenario gets a verdict per condition, never a panic.
#[test]
fn class_5_undefined_formulas_give_verdicts_not_panics() {
    for (what, v) in class_5_scenarios() {
        let (code, rep) = certify(&v);
        assert!(code == Some(0) || code == Some(1), "{what}: exit {code:?}");
        let cs = rep["conditions"]
            .as_array()
            .unwrap_or_else(|| panic!("{what}: no report"));
        assert!(cs.len() > 20, "{what}");
        if what != "R = 1e15" {
            assert_eq!(rep["all_hold"], false, "{what}");
        }
    }
}

/// Class 6: an infinite or undefined bound is never `null` in the JSON.
#[test]
fn class_6_no_null_bounds_in_json() {
    let planted: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("scenarios/planted/eps_zero_with_noise.json").unwrap(),
    )
    .unwrap();
    let (_, rep) = certify(&planted["scenario"]);
    for c in rep["conditions"].as_array().unwrap() {
        for m in c["margin"].as_array().unwrap() {
            assert!(!m.is_null(), "{}: null margin", c["id"]);
        }
    }
    // Numbers that may be infinite or undefined are strings ("inf", "-inf", "undefined"),
    // never null; `null` is left only for absent optional values (e.g. a printed h-bound
    // that does not exist).
    for key in [
        "conditions",
        "lipschitz",
        "smallest_r",
        "beta",
        "admissible_h",
    ] {
        let text = rep[key].to_string();
        assert!(!text.contains("null"), "null in {key}: {text}");
    }
}

/// Class 6: the paper's intermediate derivation steps are reported, not part of the verdict: a
/// design for n = 3 can be certified although the printed maximizer step is false for n = 3.
#[test]
fn class_6_derivation_steps_do_not_decide_an_n_3_certificate() {
    let mut spec: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("scenarios/design_spec_example_a.json").unwrap(),
    )
    .unwrap();
    spec["dimension"] = serde_json::json!(3);
    for a in spec["agents"].as_array_mut().unwrap() {
        a["target"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!(0.0));
        a["initial_position"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!(0.0));
    }
    let dir = tempfile::tempdir().unwrap();
    let sp = write(dir.path(), "spec.json", &spec);
    let out_path = dir.path().join("designed3.json");
    let out = cavoid()
        .args(["design", &sp, "--variant", "paper", "--out"])
        .arg(&out_path)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    let (code, rep) = certify(&v);
    assert_eq!(code, Some(0), "{:?}", rep["not_holding"]);
    let steps = rep["derivation_steps"].as_array().unwrap();
    let m = steps
        .iter()
        .find(|c| c["id"] == "lemma_4_1_step_maximizer")
        .unwrap();
    assert_eq!(m["verdict"], "fails", "the printed step is false for n = 3");
}

/// The class-5 inputs of `certify`, as scenarios (eps = 0 with noise, h < r - Delta, the design
/// lifted to n = 3, R = 1e15, the smallest accepted Delta).
fn class_5_scenarios() -> Vec<(&'static str, serde_json::Value)> {
    let planted: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("scenarios/planted/eps_zero_with_noise.json").unwrap(),
    )
    .unwrap();
    let mut h_below = designed();
    h_below["h"] = serde_json::json!(1.5);
    let mut n3 = designed();
    n3["dimension"] = serde_json::json!(3);
    for a in n3["agents"].as_array_mut().unwrap() {
        for k in ["initial_position", "initial_velocity"] {
            a[k].as_array_mut().unwrap().push(serde_json::json!(0.0));
        }
        a["objective"]["target"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!(0.0));
    }
    let mut huge_r = designed();
    huge_r["detection_radius"] = serde_json::json!(1e15);
    let mut tiny_delta = designed();
    tiny_delta["sensing_error_bound"] = serde_json::json!(1e-100);
    vec![
        ("eps = 0 with Delta > 0", planted["scenario"].clone()),
        ("h < r - Delta", h_below),
        ("Example A design lifted to n = 3", n3),
        ("R = 1e15", huge_r),
        ("Delta = 1e-100", tiny_delta),
    ]
}

/// Class 5 through `audit` (which simulates, then writes the ledger to certificate.json): a
/// verdict per condition, never a panic.
#[test]
fn class_5_audit_gives_verdicts_not_panics() {
    for (what, v) in class_5_scenarios() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(dir.path(), "s.json", &v);
        let out_dir = dir.path().join("out");
        let out = cavoid()
            .args(["audit", &p, "--horizon", "2", "--out"])
            .arg(&out_dir)
            .output()
            .unwrap();
        let code = out.status.code();
        assert!(
            matches!(code, Some(0 | 1 | 3)),
            "{what}: exit {code:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        if code == Some(3) {
            continue; // a numerical breakdown of the simulation, reported as such
        }
        let cert: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out_dir.join("certificate.json")).unwrap(),
        )
        .unwrap();
        let ledger = cert["ledger"].as_array().unwrap();
        assert!(ledger.len() > 20, "{what}");
        for c in ledger {
            assert!(
                ["holds", "fails", "undecided"].contains(&c["verdict"].as_str().unwrap()),
                "{what}: {c}"
            );
        }
    }
}

/// Class 5 through `design`: specifications whose formulas are undefined somewhere (R = 1e15,
/// the smallest accepted Delta, n = 3) get a design or "no design", never a panic.
#[test]
fn class_5_design_gives_an_answer_not_a_panic() {
    let base: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("scenarios/design_spec_example_a.json").unwrap(),
    )
    .unwrap();
    let mut huge_r = base.clone();
    huge_r["detection_radius"] = serde_json::json!(1e15);
    let mut tiny_delta = base.clone();
    tiny_delta["sensing_error_bound"] = serde_json::json!(1e-100);
    let mut n3 = base.clone();
    n3["dimension"] = serde_json::json!(3);
    for a in n3["agents"].as_array_mut().unwrap() {
        for k in ["target", "initial_position"] {
            a[k].as_array_mut().unwrap().push(serde_json::json!(0.0));
        }
    }
    for (what, spec) in [
        ("R = 1e15", huge_r),
        ("Delta = 1e-100", tiny_delta),
        ("n = 3", n3),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let sp = write(dir.path(), "spec.json", &spec);
        for variant in ["paper", "tight", "both"] {
            let out = cavoid()
                .args(["design", &sp, "--variant", variant])
                .output()
                .unwrap();
            assert!(
                matches!(out.status.code(), Some(0 | 1)),
                "{what} ({variant}): exit {:?}: {}",
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

/// `certify --json` lists the ledger as the guide describes it (docs/src/ledger.md): per entry an id, a paper
/// reference, a claim, a verdict and a two-sided margin; `about` says what a certificate covers.
#[test]
fn certify_json_lists_the_ledger_with_references_and_says_what_it_is_about() {
    let (_, rep) = certify(&designed());
    assert!(
        rep["about"].as_str().is_some_and(|s| s.contains("design")),
        "about: {}",
        rep["about"]
    );
    let ledger = rep["ledger"].as_array().unwrap();
    assert!(ledger.len() > 20);
    let mut ids = std::collections::BTreeSet::new();
    for c in ledger {
        for key in ["id", "paper_ref", "claim"] {
            assert!(
                c[key].as_str().is_some_and(|s| !s.trim().is_empty()),
                "{key} missing or empty: {c}"
            );
        }
        assert_eq!(c["role"], "hypothesis", "{c}");
        assert!(
            ["design", "scenario"].contains(&c["scope"].as_str().unwrap()),
            "{c}"
        );
        assert_eq!(c["verdict"], "holds", "{c}");
        assert_eq!(c["margin"].as_array().map(|m| m.len()), Some(2), "{c}");
        ids.insert(c["id"].as_str().unwrap().to_string());
    }
    // The hypotheses these classes are about are in it, by name.
    for id in [
        "theta_dominance",
        "mu_bar_law_4",
        "gamma_law_4",
        "sensing_bound",
        "continuous_loop",
        "input_bound",
        "lemma_4_1_domain",
        "property_2_2",
        "theorem_5_1_i",
        "theorem_5_1_ii",
        "theorem_5_1_iii",
        "h_above_r_plus_delta",
    ] {
        assert!(ids.contains(id), "{id} not in the ledger");
    }
    for c in rep["derivation_steps"].as_array().unwrap() {
        assert_eq!(c["role"], "derivation_step", "{c}");
    }
}

/// `certify --attack`: a certified design is attacked (report under "attack", exit 0 when no
/// contradiction), an uncertified one is not (exit 1, "attack": null), and a budget of 0 is bad
/// input (exit 2) before any work.
#[test]
fn certify_attack_attacks_only_a_certified_design() {
    let dir = tempfile::tempdir().unwrap();
    let corpus = dir.path().join("corpus");
    std::fs::create_dir(&corpus).unwrap();
    let run = |v: &serde_json::Value, budget: &str| {
        let p = write(dir.path(), "s.json", v);
        let out = cavoid()
            .args([
                "certify", &p, "--json", "--attack", budget, "--seed", "3", "--corpus",
            ])
            .arg(&corpus)
            .output()
            .unwrap();
        let rep = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
        (
            out.status.code(),
            rep,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let mut short = designed();
    short["simulation"]["horizon"] = serde_json::json!(5.0);
    let (code, rep, err) = run(&short, "9");
    assert_eq!(code, Some(0), "{err}");
    let a = &rep["attack"];
    assert_eq!(a["contradictions"], 0, "{a}");
    assert_eq!(
        a["runs"].as_array().unwrap().len(),
        9,
        "9 runs: 3 properties x 3 noises"
    );
    assert!(a["simulations"].as_u64().unwrap() >= 9);

    let mut gamma0 = short.clone();
    for ag in gamma0["agents"].as_array_mut().unwrap() {
        ag["gamma"] = serde_json::json!(0.0);
    }
    let (code, rep, err) = run(&gamma0, "9");
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(rep["all_hold"], false);
    assert!(
        rep["attack"].is_null(),
        "an uncertified design is not attacked"
    );

    let (code, _, err) = run(&short, "0");
    assert_eq!(code, Some(2));
    assert!(err.contains("--attack must be >= 1"), "{err}");
    // Refused before any work: before the scenario is even read.
    let out = cavoid()
        .args(["certify", "/nonexistent/s.json", "--attack", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--attack must be >= 1"));
    assert_eq!(
        std::fs::read_dir(&corpus).unwrap().count(),
        0,
        "nothing saved"
    );
}

/// The hypotheses of [`cavoid::hypothesis::Hypothesis`] and the ledger `certify` writes name the
/// same entries. The ledger's ids are strings in `cavoid-proofs` (which cannot depend on
/// `cavoid`), so a renamed id on either side fails here.
mod ledger_ids {
    use cavoid::fuzzing::Case;
    use cavoid::hypothesis::{Hypothesis, Stress};
    use cavoid::scenario::Scenario;
    use cavoid_proofs::theorem::CertifyReport;
    use std::collections::BTreeSet;

    /// Every committed scenario and planted case under `scenarios/`, as cases (design
    /// specifications are not scenarios).
    fn committed() -> Vec<(String, Case)> {
        let mut out = Vec::new();
        let mut dirs = vec![std::path::PathBuf::from("scenarios")];
        while let Some(d) = dirs.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    dirs.push(p);
                    continue;
                }
                if p.extension().is_none_or(|x| x != "json") {
                    continue;
                }
                let name = p.display().to_string();
                let text = std::fs::read_to_string(&p).unwrap();
                if let Ok(case) = serde_json::from_str::<Case>(&text) {
                    out.push((name, case));
                } else if let Ok(s) = Scenario::from_json(&text) {
                    out.push((name, Case::of_scenario(s)));
                } else if let Err(e) = serde_json::from_str::<cavoid::design::DesignSpec>(&text) {
                    panic!("{name} is neither a scenario, a case nor a design specification: {e}");
                }
            }
        }
        out.sort_by(|a, b| a.0.cmp(&b.0));
        out
    }

    /// Each committed case with the ledger of its system (the planted defect applied), both
    /// routes; computed once for the tests below.
    fn certified() -> &'static [(String, Case, CertifyReport)] {
        static REPORTS: std::sync::OnceLock<Vec<(String, Case, CertifyReport)>> =
            std::sync::OnceLock::new();
        REPORTS.get_or_init(|| {
            committed()
                .into_iter()
                .map(|(name, case)| {
                    let sys = case
                        .system()
                        .unwrap_or_else(|| panic!("{name} does not validate"));
                    let rep = cavoid::certify::certify(&sys, cavoid_proofs::Variant::Both);
                    (name, case, rep)
                })
                .collect()
        })
    }

    #[test]
    fn the_ledger_ids_of_the_committed_scenarios_are_those_of_the_hypothesis_type() {
        let mut written = BTreeSet::new();
        for (name, _, rep) in certified() {
            for c in &rep.ledger {
                assert!(
                    Hypothesis::of_ledger_id(&c.id).next().is_some(),
                    "{name}: the ledger id {} belongs to no cavoid::hypothesis::Hypothesis",
                    c.id
                );
                written.insert(c.id.clone());
            }
        }
        let known: BTreeSet<String> = Hypothesis::ALL
            .iter()
            .flat_map(|h| h.ledger_ids())
            .map(|id| id.to_string())
            .collect();
        let unwritten: Vec<&String> = known.difference(&written).collect();
        assert!(
            unwritten.is_empty(),
            "ids of cavoid::hypothesis that certify writes for no committed scenario: {unwritten:?}"
        );
    }

    /// A planted case breaks the hypothesis its stress mode names: some entry that states it
    /// does not hold (fails or is undecided). One planted case per stress mode is committed.
    #[test]
    fn each_planted_case_leaves_an_entry_of_the_hypothesis_its_stress_breaks_unproved() {
        let mut stresses: Vec<Stress> = Vec::new();
        for (name, case, rep) in certified() {
            let Some(h) = case.stress.hypothesis() else {
                continue;
            };
            assert!(
                rep.not_holding
                    .iter()
                    .any(|id| h.ledger_ids().contains(&id.as_str())),
                "{name}: {:?} breaks {h:?} ({:?}), but the entries not holding are {:?}",
                case.stress,
                h.ledger_ids(),
                rep.not_holding
            );
            if !stresses.contains(&case.stress) {
                stresses.push(case.stress);
            }
        }
        assert_eq!(stresses.len(), Stress::BROKEN.len(), "{stresses:?}");
    }
}
