//! The `cavoid` binary: exit codes (0 ok / 1 property fails / 2 bad input), JSON output, the
//! default audit's files, and error messages that name the field.

use std::path::Path;
use std::process::Command;

fn cavoid() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cavoid"))
}

fn example_a_json() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string("scenarios/paper_example_a.json").unwrap())
        .unwrap()
}

fn write(dir: &Path, name: &str, v: &serde_json::Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn default_audit_writes_figures_and_summary_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let out = cavoid().current_dir(dir.path()).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("separation     holds"), "{stdout}");
    for f in [
        "summary.json",
        "trajectories.svg",
        "distances.svg",
        "lyapunov.svg",
    ] {
        let p = dir.path().join("cavoid-out").join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing"
        );
    }
    let doc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("cavoid-out/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(doc["summary"]["separation_holds"], true);
    assert!(doc["design_checks_f64"].as_array().unwrap().len() > 5);
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path().join("cavoid-out"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with('.')
        })
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn simulate_json_has_the_documented_keys() {
    let out = cavoid()
        .args([
            "simulate",
            "scenarios/paper_example_b.json",
            "--json",
            "--mode",
            "sampled",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "min_distance",
        "min_distance_pair",
        "min_distance_time",
        "r",
        "separation_holds",
        "max_input_ratio",
        "lyapunov_max_increase",
        "agent_steps_per_second",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["mode"], "sampled");
}

#[test]
fn simulate_writes_a_csv_trace() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("run.csv");
    let out = cavoid()
        .args(["simulate", "example-b", "--horizon", "1", "--trace"])
        .arg(&trace)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t,q1_1,q1_2,") && header.ends_with(",V,d1_2,d1_3,d2_3"),
        "{header}"
    );
    // 100 samples + the final state.
    assert_eq!(lines.count(), 101);
}

#[test]
fn a_collision_course_without_avoidance_budget_exits_1() {
    // Two fast agents head-on with a tiny input bound: the design cannot stop them.
    let mut v = example_a_json();
    v["agents"] = serde_json::json!([v["agents"][0].clone(), v["agents"][2].clone()]);
    for (k, (q, vel)) in [([-25.0, 0.0], [8.0, 0.0]), ([25.0, 0.0], [-8.0, 0.0])]
        .iter()
        .enumerate()
    {
        let a = &mut v["agents"][k];
        a["initial_position"] = serde_json::json!(q);
        a["initial_velocity"] = serde_json::json!(vel);
        a["mu"] = serde_json::json!(1.0);
        a.as_object_mut().unwrap().remove("mu_bar");
        a.as_object_mut().unwrap().remove("gamma");
    }
    v["simulation"]["horizon"] = serde_json::json!(10.0);
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "crash.json", &v);
    let out = cavoid().args(["simulate", &p, "--json"]).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["separation_holds"], false);
}

fn expect_bad_input(v: &serde_json::Value, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "bad.json", v);
    let out = cavoid().args(["simulate", &p]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "expected {needle:?} in {err:?}");
}

#[test]
fn bad_scenarios_exit_2_naming_field_and_constraint() {
    let base = example_a_json();
    let cases: Vec<(&str, serde_json::Value, &str)> = vec![
        (
            "sensing_error_bound",
            serde_json::json!(-0.1),
            "sensing_error_bound must be >= 0, got -0.1",
        ),
        (
            "avoidance_radius",
            serde_json::json!(25.0),
            "avoidance_radius must be < detection_radius (20), got 25",
        ),
        (
            "h",
            serde_json::json!(19.9),
            "h must be < detection_radius - sensing_error_bound (19.849999999999998), got 19.9",
        ),
        (
            "epsilon",
            serde_json::json!(1.0),
            "epsilon must be in [0, 1), got 1",
        ),
        (
            "dimension",
            serde_json::json!(3),
            "agents[0].objective.target must be a vector of length 3",
        ),
        (
            "agents",
            serde_json::json!([base["agents"][0].clone()]),
            "agents must be a list of at least 2 agents (N >= 2)",
        ),
    ];
    for (field, value, needle) in cases {
        let mut v = base.clone();
        v[field] = value;
        expect_bad_input(&v, needle);
    }
    let mut v = base.clone();
    v["agents"][2]["mu"] = serde_json::json!(0.0);
    expect_bad_input(&v, "agents[2].mu must be > 0, got 0");
    let mut v = base.clone();
    v["sensing"] = serde_json::json!({"model": "uniform_ball", "radius": 0.3});
    expect_bad_input(&v, "sensing.radius must be <= sensing_error_bound (0.15)");
    let mut v = base.clone();
    v["simulation"]["step"] = serde_json::json!(1e-90);
    expect_bad_input(
        &v,
        "simulation.horizon / simulation.step must be <= 1e9 steps",
    );
    let mut v = base.clone();
    v["agents"][0]["massa"] = serde_json::json!(1.0);
    expect_bad_input(&v, "unknown field `massa`");
    let mut v = base;
    v["detection_radius"] = serde_json::json!("20");
    expect_bad_input(&v, "invalid type");
}

#[test]
fn unreadable_or_malformed_input_exits_2() {
    let out = cavoid()
        .args(["simulate", "/nonexistent/scenario.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read scenario"));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.json");
    std::fs::write(&p, "{ not json").unwrap();
    let out = cavoid().arg("simulate").arg(&p).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = cavoid()
        .args(["simulate", "example-a", "--horizon", "-1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("simulation.horizon must be > 0, got -1"));
    let out = cavoid()
        .args(["simulate", "example-a", "--mode", "warp"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(2),
        "clap usage errors are bad input too"
    );
}

#[test]
fn embedded_scenarios_round_trip_through_the_cli() {
    let out = cavoid().args(["scenario", "example-a"]).output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        std::fs::read_to_string("scenarios/paper_example_a.json").unwrap()
    );
    let out = cavoid()
        .args(["check", "example-b", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["valid"], true);
}

#[test]
fn certify_json_reports_every_condition_and_fails_on_the_printed_example_a() {
    let out = cavoid()
        .args(["certify", "example-a", "--json", "--variant", "both"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "the printed design misses beta, (ii) and (iii)"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let conds = v["conditions"].as_array().unwrap();
    let ids: Vec<&str> = conds.iter().map(|c| c["id"].as_str().unwrap()).collect();
    for id in [
        "objective_gradient_bound",
        "lemma_4_1",
        "theorem_5_1_i",
        "theorem_5_1_ii",
        "theorem_5_1_iii",
        "input_bound",
        "initial_separation",
        "initial_speed",
        "theorem_5_1_i_tight",
        "h_above_r_plus_delta",
    ] {
        assert!(ids.contains(&id), "missing {id}");
    }
    for c in conds {
        assert!(["holds", "fails", "undecided"].contains(&c["verdict"].as_str().unwrap()));
        assert_eq!(c["margin"].as_array().unwrap().len(), 2);
        assert!(!c["claim"].as_str().unwrap().is_empty());
    }
    let beta_certs: Vec<_> = conds
        .iter()
        .filter(|c| c["id"] == "objective_gradient_bound")
        .collect();
    assert_eq!(beta_certs.len(), 4);
    assert!(beta_certs
        .iter()
        .all(|c| c["agent"].is_u64() && c["verdict"] == "fails"));
    let verdict = |id: &str| {
        conds.iter().find(|c| c["id"] == id).unwrap()["verdict"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(verdict("lemma_4_1"), "holds");
    assert_eq!(verdict("theorem_5_1_i"), "holds");
    assert_eq!(verdict("theorem_5_1_ii"), "fails");
    assert_eq!(verdict("theorem_5_1_iii"), "fails");
    assert_eq!(verdict("theorem_5_1_ii_tight"), "holds");
    // Example A: r + Delta = 3.82 < h = 10.19.
    assert_eq!(verdict("h_above_r_plus_delta"), "holds");
    let l = &v["lipschitz"];
    assert!(l["paper"][0].as_f64().unwrap() > l["tight"][1].as_f64().unwrap());
    assert_eq!(v["beta"].as_array().unwrap().len(), 4);
    assert!(
        v["beta"][0]["certified"][0].as_f64().unwrap() > v["beta"][0]["stated"].as_f64().unwrap()
    );
    assert!(!v["admissible_h"].as_array().unwrap().is_empty());
}

#[test]
fn design_writes_a_scenario_that_certify_accepts_and_that_keeps_separation() {
    let dir = tempfile::tempdir().unwrap();
    for variant in ["paper", "tight"] {
        let out_path = dir.path().join(format!("designed_{variant}.json"));
        let out = cavoid()
            .args([
                "design",
                "scenarios/design_spec_example_a.json",
                "--variant",
                variant,
                "--out",
            ])
            .arg(&out_path)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let cert = cavoid()
            .args(["certify", "--variant", variant])
            .arg(&out_path)
            .output()
            .unwrap();
        assert_eq!(
            cert.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&cert.stdout)
        );
        let sim = cavoid()
            .args(["simulate", "--json", "--mode", "continuous"])
            .arg(&out_path)
            .output()
            .unwrap();
        assert_eq!(sim.status.code(), Some(0));
    }
}

#[test]
fn design_reports_infeasible_specifications_with_exit_1() {
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("scenarios/design_spec_example_a.json").unwrap(),
    )
    .unwrap();
    // Delta almost as large as R leaves no room for r < h < R - Delta.
    v["sensing_error_bound"] = serde_json::json!(17.5);
    v["sensing"] = serde_json::json!({"model": "none"});
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "spec.json", &v);
    let out = cavoid().args(["design", &p]).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("no design satisfies"));
}

#[test]
fn falsify_finds_a_planted_defect_saves_it_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let corpus = dir.path().join("cx");
    let result = dir.path().join("result.json");
    let out = cavoid()
        .args([
            "falsify",
            "scenarios/planted/sampled_data.json",
            "--budget",
            "2000",
        ])
        .args(["--seed", "1", "--property", "separation", "--json"])
        .arg("--corpus")
        .arg(&corpus)
        .arg("--out")
        .arg(&result)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let o = &v["outcome"];
    for k in [
        "method",
        "simulations",
        "wall_seconds",
        "best",
        "found",
        "stopped_by",
    ] {
        assert!(o.get(k).is_some(), "missing {k}: {v}");
    }
    assert_eq!(o["stopped_by"], "violation");
    assert_eq!(v["stress"], "sampled_data");
    let saved = v["saved"].as_str().unwrap();
    let entry: cavoid::fuzzing::CorpusEntry =
        serde_json::from_str(&std::fs::read_to_string(saved).unwrap()).unwrap();
    let (_, vs) = cavoid::fuzzing::check(&entry.case).unwrap();
    assert_eq!(vs.first(), entry.violation.as_ref());
    // The --out file holds the same JSON. It is shard 0 of 1: merged alone it is the sweep;
    // merged with itself it is refused (each shard once), not doubled.
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&result).unwrap()).unwrap();
    assert_eq!(again["outcome"]["simulations"], o["simulations"]);
    let m = cavoid()
        .arg("merge")
        .arg(&result)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(m.status.code(), Some(1));
    let mv: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
    assert_eq!(mv["outcome"]["simulations"], o["simulations"]);
    assert_eq!(mv["complete"], true);
    let twice = cavoid()
        .arg("merge")
        .arg(&result)
        .arg(&result)
        .output()
        .unwrap();
    assert_eq!(twice.status.code(), Some(2));
    let err = String::from_utf8_lossy(&twice.stderr);
    assert!(err.contains("shard 0/1 is given twice"), "{err}");
}

#[test]
fn falsify_without_a_violation_exits_0_and_bad_flags_exit_2() {
    let out = cavoid()
        .args([
            "falsify",
            "example-b",
            "--budget",
            "8",
            "--horizon",
            "5",
            "--no-save",
        ])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("no confirmed violation"));
    for (args, needle) in [
        (vec!["--shard", "3/2"], "--shard must be i/N"),
        (vec!["--shard", "x"], "--shard must be i/N"),
        (vec!["--budget", "0"], "budget must be >= 1"),
        (vec!["--position-box=-1"], "position_box must be"),
        (vec!["--knots", "0"], "knots must be"),
        (vec!["--time-limit", "nan"], "time_limit must be"),
        (
            vec!["--threads", "0"],
            "--threads must be in 1..=1024, got 0",
        ),
    ] {
        let out = cavoid()
            .args(["falsify", "example-b", "--no-save"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let out = cavoid().args(["falsify", "no/such.json"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
