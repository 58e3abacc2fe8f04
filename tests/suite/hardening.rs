//! Hostile but realistic input (issue "Hardening"): each class of defect has a test here that
//! failed before the fix. Shard merging, numbers the arithmetic cannot carry, the falsifier's
//! budget and time limit, output files, large scenarios and messages.

use cavoid::falsify::{
    self, merge, MergeError, Method, Options, Property, SearchSpace, SpaceOptions,
};
use cavoid::fuzzing::{Case, Stress, Target};
use cavoid::scenario::Scenario;
use std::path::Path;
use std::process::Command;

fn cavoid() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cavoid"))
}

fn example(name: &str) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/scenarios/paper_example_{name}.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap()
}

fn write(dir: &Path, name: &str, v: &serde_json::Value) -> String {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string(v).unwrap()).unwrap();
    p.to_string_lossy().into_owned()
}

fn case_of(v: &serde_json::Value) -> Case {
    Case {
        custom: Default::default(),
        target: Target::Falsify,
        stress: Stress::None,
        scenario: serde_json::from_value::<Scenario>(v.clone()).unwrap(),
    }
}

fn short_b() -> serde_json::Value {
    let mut b = example("b");
    b["simulation"]["horizon"] = serde_json::json!(4.0);
    b
}

fn shard(space: &SearchSpace, i: u64, n: u64, seed: u64, budget: u64) -> falsify::Outcome {
    falsify::falsify(
        space,
        &Options {
            method: Method::Random,
            property: Property::Separation,
            budget,
            seed,
            shard: (i, n),
            keep_going: true,
            ..Options::default()
        },
        &|_| {},
    )
    .unwrap()
}

// ------------------------------------------------------------------ 1. merge

/// `cavoid falsify` of one shard (random, budget 2, separation), its result at `out`.
fn falsify_shard(scenario: &str, shard: &str, seed: &str, out: &Path) -> std::path::PathBuf {
    let o = cavoid()
        .args(["falsify", scenario, "--method", "random", "--budget", "2"])
        .args(["--no-save", "--property", "separation", "--shard", shard])
        .args(["--seed", seed, "--out"])
        .arg(out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out.to_path_buf()
}

#[test]
fn merge_accepts_exactly_the_shards_of_one_sweep() {
    let space = SearchSpace::new(case_of(&short_b()), &SpaceOptions::default()).unwrap();
    let (s0, s1) = (shard(&space, 0, 2, 3, 3), shard(&space, 1, 2, 3, 3));
    let m = merge(&[s1.clone(), s0.clone()], false).unwrap();
    assert!(m.complete());
    assert_eq!(m.shards, vec![0, 1]);
    assert_eq!(m.outcome.simulations, s0.simulations + s1.simulations);
    assert_eq!(m.outcome.shard, (0, 1));
    // The same shard twice is not two shards.
    assert!(matches!(
        merge(&[s0.clone(), s0.clone()], false),
        Err(MergeError::Duplicate {
            shard: 0,
            of: 2,
            first: 1,
            second: 2
        })
    ));
    // A lone shard of two is incomplete; with `partial` it is merged and says so.
    assert!(matches!(
        merge(std::slice::from_ref(&s0), false),
        Err(MergeError::Incomplete { count: 1, .. })
    ));
    let p = merge(std::slice::from_ref(&s0), true).unwrap();
    assert!(!p.complete());
    assert_eq!(p.missing, vec![1]);
    assert_eq!(p.outcome.shard, (0, 2));
    // Another seed, budget, method, or scenario is another sweep.
    let other_seed = shard(&space, 1, 2, 4, 3);
    let e = merge(&[s0.clone(), other_seed], false).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Mismatch {
                index: 2,
                field: "seed",
                ..
            }
        ),
        "{e}"
    );
    let other_budget = shard(&space, 1, 2, 3, 4);
    let e = merge(&[s0.clone(), other_budget], false).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Mismatch {
                field: "budget",
                ..
            }
        ),
        "{e}"
    );
    let mut b = short_b();
    b["agents"][0]["mu"] = serde_json::json!(0.31);
    let other = SearchSpace::new(case_of(&b), &SpaceOptions::default()).unwrap();
    assert_ne!(other.fingerprint(), space.fingerprint());
    let e = merge(&[s0.clone(), shard(&other, 1, 2, 3, 3)], false).unwrap_err();
    assert!(e.to_string().contains("search-space fingerprint"), "{e}");
    let three = shard(&space, 1, 3, 3, 3);
    let e = merge(&[s0.clone(), three], false).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Mismatch {
                field: "shard count",
                ..
            }
        ),
        "{e}"
    );
    // Another method or property is another sweep too.
    let mut other_method = s1.clone();
    other_method.method = Method::Cmaes;
    let e = merge(&[s0.clone(), other_method], false).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Mismatch {
                field: "method",
                ..
            }
        ),
        "{e}"
    );
    let mut other_property = s1.clone();
    other_property.property = Property::InputBound;
    let e = merge(&[s0.clone(), other_property], false).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Mismatch {
                field: "property",
                ..
            }
        ),
        "{e}"
    );
    // A shard cut short by its time limit: the merged sweep says so (its budget was not spent),
    // whichever shard it was.
    for cut in [0, 1] {
        let (mut a, mut b) = (s0.clone(), s1.clone());
        a.stopped_by = falsify::Stop::Budget;
        b.stopped_by = falsify::Stop::Budget;
        if cut == 0 { &mut a } else { &mut b }.stopped_by = falsify::Stop::TimeLimit;
        let m = merge(&[a, b], false).unwrap();
        assert_eq!(
            m.outcome.stopped_by,
            falsify::Stop::TimeLimit,
            "shard {cut} cut short"
        );
    }
}

#[test]
fn merge_cli_refuses_foreign_shards_and_reports_partial_sets() {
    let dir = tempfile::tempdir().unwrap();
    let b = write(dir.path(), "b.json", &short_b());
    let run =
        |shard: &str, seed: &str, out: &str| falsify_shard(&b, shard, seed, &dir.path().join(out));
    let (a0, a1, c1) = (
        run("0/2", "1", "a0"),
        run("1/2", "1", "a1"),
        run("1/2", "2", "c1"),
    );
    let ok = cavoid()
        .arg("merge")
        .arg(&a0)
        .arg(&a1)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v["complete"], true);
    let o = &v["outcome"];
    let count = |k: &str| o[k].as_u64().unwrap();
    assert_eq!(count("simulations") + count("infeasible"), 4, "{v}");
    let bad = cavoid().arg("merge").arg(&a0).arg(&c1).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("its seed is 2, result 1's is 1"));
    let lone = cavoid().arg("merge").arg(&a0).output().unwrap();
    assert_eq!(lone.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&lone.stderr).contains("--partial"));
    let part = cavoid()
        .arg("merge")
        .arg(&a0)
        .arg("--partial")
        .output()
        .unwrap();
    assert_eq!(part.status.code(), Some(0));
    let text = String::from_utf8_lossy(&part.stdout);
    assert!(
        text.contains("PARTIAL: merged 1 of 2 shards; missing [1]"),
        "{text}"
    );
}

// ------------------------------------------------------------------ 2. numbers

fn expect_exit(args: &[&str], code: i32, needle: &str) {
    let out = cavoid().args(args).output().unwrap();
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(code), "{args:?}: {so} {se}");
    assert!(
        se.contains(needle) || so.contains(needle),
        "{args:?}: expected {needle:?} in {so} {se}"
    );
    for bad in ["NaN", "inf", "null"] {
        assert!(!so.contains(bad), "{args:?} printed {bad}: {so}");
    }
}

#[test]
fn numbers_the_arithmetic_cannot_carry_are_rejected_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    for (field, value) in [("detection_radius", 1e308), ("detection_radius", 1e200)] {
        let mut a = example("a");
        a[field] = serde_json::json!(value);
        let p = write(dir.path(), "r.json", &a);
        for cmd in ["simulate", "check", "falsify"] {
            expect_exit(
                &[cmd, &p, "--json"],
                2,
                "detection_radius must be at most 1e100 in magnitude",
            );
        }
    }
    let mut a = example("a");
    a["agents"][1]["initial_position"] = serde_json::json!([1e300, -1e300]);
    let p = write(dir.path(), "q.json", &a);
    expect_exit(
        &["simulate", &p],
        2,
        "agents[1].initial_position[0] must be at most 1e100",
    );
    let mut a = example("a");
    a["agents"][0]["dynamics"]["mass"] = serde_json::json!(1e-300);
    let p = write(dir.path(), "m.json", &a);
    expect_exit(
        &["simulate", &p],
        2,
        "agents[0].dynamics.mass must be at least 1e-100",
    );
}

#[test]
fn a_numerical_breakdown_has_its_own_exit_code_and_names_the_agent_1_based() {
    // Every number inside the limits, but m = 1e-100 without damping driven by
    // mu_bar alpha / sigma ~ 1e199: within one step the kinetic term of V leaves f64.
    // Not a property failure (1), not bad input (2): exit 3.
    let dir = tempfile::tempdir().unwrap();
    let mut a = example("a");
    a["simulation"]["mode"] = serde_json::json!("sampled");
    let ag = &mut a["agents"][2];
    for k in ["beta", "mu_bar", "gamma"] {
        ag.as_object_mut().unwrap().remove(k);
    }
    ag["dynamics"]["mass"] = serde_json::json!(1e-100);
    ag["dynamics"]["damping"] = serde_json::json!(0.0);
    ag["mu"] = serde_json::json!(1e100);
    ag["objective"]["alpha"] = serde_json::json!(1e100);
    ag["objective"]["sigma"] = serde_json::json!(1.0);
    let p = write(dir.path(), "x.json", &a);
    let out = cavoid().args(["simulate", &p, "--json"]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("numerical breakdown"), "{err}");
    assert!(err.contains("agent 3"), "{err}");
    assert!(out.stdout.is_empty());
    // The oracle does not call it a violation (no counterexample for the corpus).
    let case = case_of(&a);
    let (r, v) = cavoid::fuzzing::check(&case).unwrap();
    assert!(cavoid::fuzzing::oracle::breakdown(&r).is_some());
    assert!(v.is_empty());
}

#[test]
fn norms_are_scaled() {
    let close = |a: f64, b: f64| assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "{a} vs {b}");
    close(cavoid::vecops::dist(&[1e300, 0.0], &[-1e300, 0.0]), 2e300);
    close(cavoid::vecops::norm(&[3e-200, 4e-200]), 5e-200);
    close(
        cavoid::vecops::dist(&[1e200, 0.0], &[0.0, 1e200]),
        2f64.sqrt() * 1e200,
    );
}

// ------------------------------------------------------------------ 3. falsify budget, time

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

// ------------------------------------------------------------------ 4. output files

#[test]
fn outputs_follow_symlinks_write_through_devices_and_accept_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.json");
    std::fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let out = cavoid()
        .args([
            "falsify",
            "example-b",
            "--budget",
            "2",
            "--horizon",
            "3",
            "--no-save",
            "--out",
        ])
        .arg(&link)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&real).unwrap()).unwrap();
    assert!(v["outcome"]["simulations"].is_u64());
    // A device is written through, never replaced by a regular file.
    let out = cavoid()
        .args([
            "simulate",
            "example-b",
            "--horizon",
            "2",
            "--trace",
            "/dev/null",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
    if std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .is_ok()
    {
        let out = cavoid()
            .args([
                "simulate",
                "example-b",
                "--horizon",
                "2",
                "--trace",
                "/dev/full",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains("No space left on device"));
        assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
    }
    // `-` is standard output.
    let out = cavoid()
        .args(["simulate", "example-b", "--horizon", "2", "--trace", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("t,q1_1,q1_2"));
    assert!(!Path::new("-").exists());
    // A FIFO stays a FIFO and receives the trace.
    let fifo = dir.path().join("trace.fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap().len())
    };
    let out = cavoid()
        .args(["simulate", "example-b", "--horizon", "2", "--trace"])
        .arg(&fifo)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(reader.join().unwrap() > 1000);
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_bad_out_path_is_refused_before_the_search() {
    let t = std::time::Instant::now();
    let out = cavoid()
        .args([
            "falsify",
            "example-a",
            "--budget",
            "100000",
            "--out",
            "/nonexistent/dir/r.json",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write /nonexistent/dir/r.json"));
    // (Refused at once: a search of 100000 simulations would take hours.)
    assert!(t.elapsed().as_secs() < 60);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f");
    std::fs::write(&file, "").unwrap();
    let out = cavoid()
        .args(["falsify", "example-a", "--budget", "100000", "--corpus"])
        .arg(file.join("sub"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--corpus"));
}

#[test]
fn sigint_removes_the_temporary_trace() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("x.csv");
    let mut child = cavoid()
        .args([
            "simulate",
            "example-a",
            "--mode",
            "sampled",
            "--horizon",
            "1e6",
            "--trace",
        ])
        .arg(&trace)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the temporary file exists, then interrupt.
    let tmp = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .count()
    };
    let start = std::time::Instant::now();
    while tmp(dir.path()) == 0 && start.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert_eq!(
        tmp(dir.path()),
        1,
        "the trace is written to a temporary file"
    );
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    assert_eq!(tmp(dir.path()), 0, "temporary file left behind");
    assert!(!trace.exists());
}

// ------------------------------------------------------------------ 5. large scenarios

/// `n_agents` copies of Example A's first agent at the given positions (n = 2).
fn agents_at(positions: &[[f64; 2]]) -> serde_json::Value {
    let mut a = example("a");
    let proto = a["agents"][0].clone();
    a["agents"] = positions
        .iter()
        .map(|p| {
            let mut g = proto.clone();
            g["initial_position"] = serde_json::json!(p);
            g["initial_velocity"] = serde_json::json!([0.0, 0.0]);
            g
        })
        .collect();
    a
}

fn certified_separation(v: &serde_json::Value) -> (String, [f64; 2]) {
    let sys = serde_json::from_value::<Scenario>(v.clone())
        .unwrap()
        .validate()
        .unwrap();
    let rep = cavoid::certify::certify(&sys, cavoid_proofs::Variant::Paper);
    let j = serde_json::to_value(&rep).unwrap();
    let c = j["ledger"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["id"] == "initial_separation")
        .unwrap()
        .clone();
    let m = c["margin"].as_array().unwrap();
    (
        c["verdict"].as_str().unwrap().to_string(),
        [
            m[0].as_f64().unwrap_or(f64::INFINITY),
            m[1].as_f64().unwrap_or(f64::INFINITY),
        ],
    )
}

#[test]
fn certified_initial_separation_by_sweep_agrees_with_all_pairs_and_rejects_the_canary() {
    // R = 20. Exactly R apart holds; one ulp less is not certified (the canary: undecided, as
    // the enclosure of the distance is a few ulps wide); 1e-9 less fails.
    let r = 20.0f64;
    let (v, _) = certified_separation(&agents_at(&[[0.0, 0.0], [r, 0.0], [100.0, 100.0]]));
    assert_eq!(v, "holds");
    let below = f64::from_bits(r.to_bits() - 1);
    let (v, m) = certified_separation(&agents_at(&[[0.0, 0.0], [below, 0.0], [100.0, 100.0]]));
    assert_ne!(v, "holds", "{m:?}");
    let (v, m) = certified_separation(&agents_at(&[[0.0, 0.0], [r - 1e-9, 0.0], [100.0, 100.0]]));
    assert_eq!(v, "fails", "{m:?}");
    // Pairs the sweep prunes still get a finite enclosure (never null in the JSON).
    let (v, m) = certified_separation(&agents_at(&[[0.0, 0.0], [100.0, 0.0]]));
    assert_eq!(v, "holds");
    assert!(
        m.iter().all(|x| x.is_finite()) && m[0] <= 80.0 && 80.0 <= m[1],
        "{m:?}"
    );
    // The sweep's pruned pairs count too: two agents far apart along the sorted axis only.
    let (v, _) = certified_separation(&agents_at(&[[0.0, 0.0], [0.0, 19.0], [50.0, 0.0]]));
    assert_eq!(v, "fails");
    // Random clouds: the certified margin encloses the f64 all-pairs minimum - R.
    let mut s = 7u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for count in [3usize, 40, 300] {
        let pts: Vec<[f64; 2]> = (0..count).map(|_| [800.0 * rnd(), 300.0 * rnd()]).collect();
        let mut least = f64::INFINITY;
        for i in 0..count {
            for j in i + 1..count {
                least = least.min(cavoid::vecops::dist(&pts[i], &pts[j]));
            }
        }
        let (v, m) = certified_separation(&agents_at(&pts));
        let want = least - r;
        let tol = 1e-12 * want.abs() + 1e-12;
        assert!(
            m[0] <= want + tol && want <= m[1] + tol,
            "{count}: {m:?} vs {want}"
        );
        assert_eq!(
            v,
            if m[0] >= 0.0 {
                "holds"
            } else if m[1] < 0.0 {
                "fails"
            } else {
                "undecided"
            }
        );
    }
}

#[test]
fn agents_and_threads_have_enforced_limits() {
    let mut a = example("a");
    let proto = a["agents"][0].clone();
    a["agents"] = serde_json::Value::Array(vec![proto; cavoid::scenario::MAX_AGENTS + 1]);
    let s: Scenario = serde_json::from_value(a).unwrap();
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("agents must be a list of at most 1000000 agents"),
        "{e}"
    );
    let out = cavoid()
        .args([
            "falsify",
            "example-b",
            "--budget",
            "1",
            "--threads",
            "100000",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--threads must be in 1..=1024, got 100000")
    );
}

// ------------------------------------------------------------------ 6. messages

fn stderr_of(args: &[&str]) -> (Option<i32>, String) {
    let out = cavoid().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn json_errors_name_the_field_path_and_the_document_shape() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = example("a");
    a["agents"][2]["mu"] = serde_json::json!("x");
    let p = write(dir.path(), "m.json", &a);
    let (code, e) = stderr_of(&["check", &p]);
    assert_eq!(code, Some(2));
    assert!(
        e.contains("agents[2].mu: invalid type: string \"x\", expected f64"),
        "{e}"
    );
    let p = write(dir.path(), "arr.json", &serde_json::json!([1, 2]));
    for cmd in ["check", "falsify", "certify"] {
        let (code, e) = stderr_of(&[cmd, &p]);
        assert_eq!(code, Some(2));
        assert!(
            e.contains("must be a JSON object { ... }, got an array"),
            "{cmd}: {e}"
        );
    }
    // A UTF-8 byte-order mark (as some editors write) is not an error.
    let bom = dir.path().join("bom.json");
    std::fs::write(
        &bom,
        format!("\u{feff}{}", serde_json::to_string(&example("a")).unwrap()),
    )
    .unwrap();
    let (code, e) = stderr_of(&["check", bom.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{e}");
    // Unknown keys of a planted case are refused like those of a scenario.
    let mut c: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/scenarios/planted/theta_wrong_sign.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap();
    c["stres"] = serde_json::json!("none");
    let p = write(dir.path(), "case.json", &c);
    let (code, e) = stderr_of(&["falsify", &p, "--budget", "1"]);
    assert_eq!(code, Some(2));
    assert!(e.contains("unknown field `stres`"), "{e}");
}

#[test]
fn flag_errors_say_what_is_allowed() {
    let (code, e) = stderr_of(&["simulate", "example-a", "--seed", "-1"]);
    assert_eq!(code, Some(2));
    assert!(
        e.contains("a seed must be an integer in 0..=18446744073709551615, got -1"),
        "{e}"
    );
    assert!(!e.contains("-- -1"), "{e}");
    let (code, e) = stderr_of(&["corpus", "add", "x.bin", "--target", "planted"]);
    assert_eq!(code, Some(2));
    assert!(
        e.contains("planted:<stress mode>") && e.contains("planted:theta_wrong_sign"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let mut spec: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/scenarios/design_spec_example_a.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap();
    spec["epsilon"] = serde_json::json!(-0.5);
    let p = write(dir.path(), "spec.json", &spec);
    let (code, e) = stderr_of(&["design", &p]);
    assert_eq!(code, Some(2), "{e}");
    assert!(e.contains("epsilon must be in [0, 1), got -0.5"), "{e}");
}

// ------------------------------------------------------------------ found in review

#[test]
fn review_findings_stay_fixed() {
    let dir = tempfile::tempdir().unwrap();
    // A full disk behind stdout is an error, not a panic (exit 101).
    if std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .is_ok()
    {
        let out = cavoid()
            .args(["simulate", "example-b", "--horizon", "1", "--json"])
            .stdout(
                std::fs::OpenOptions::new()
                    .write(true)
                    .open("/dev/full")
                    .unwrap(),
            )
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(String::from_utf8_lossy(&out.stderr).contains("cannot write to standard output"));
    }
    // A time limit beyond what an Instant holds is no deadline, not a panic.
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
    // Box options beyond the magnitude limit are named as such.
    let (code, e) = stderr_of(&[
        "falsify",
        "example-b",
        "--speed",
        "1e101",
        "--budget",
        "1",
        "--no-save",
    ]);
    assert_eq!(code, Some(2));
    assert!(
        e.contains("speed must be a finite number in [0, 1e100]"),
        "{e}"
    );
    // A tiny nonzero Delta would make L_bar overflow.
    let mut a = example("a");
    a["sensing_error_bound"] = serde_json::json!(5e-324);
    let p = write(dir.path(), "tiny.json", &a);
    let (code, e) = stderr_of(&["check", &p]);
    assert_eq!(code, Some(2));
    assert!(
        e.contains("sensing_error_bound must be 0 or at least 1e-100"),
        "{e}"
    );
    // eps = 0 with Delta > 0: the bounds of (i) are undefined, said in words, never inf/null.
    let mut a = example("a");
    a["epsilon"] = serde_json::json!(0.0);
    let p = write(dir.path(), "eps0.json", &a);
    for args in [vec!["check", &p], vec!["check", &p, "--json"]] {
        let out = cavoid().args(&args).output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("undefined"), "{text}");
        assert!(
            !text.contains("null") && !text.contains("= inf") && !text.contains("NaN"),
            "{text}"
        );
    }
    // The output of a merge is not a shard.
    let b = write(dir.path(), "b.json", &short_b());
    let shard = |i: &str, out: &str| falsify_shard(&b, i, "0", &dir.path().join(out));
    let (s0, s1) = (shard("0/3", "s0.json"), shard("1/3", "s1.json"));
    let merged = cavoid()
        .arg("merge")
        .arg(&s0)
        .arg("--partial")
        .arg("--json")
        .output()
        .unwrap();
    let m = dir.path().join("m.json");
    std::fs::write(&m, &merged.stdout).unwrap();
    let out = cavoid()
        .arg("merge")
        .arg(&m)
        .arg(&s1)
        .arg("--partial")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is the output of `cavoid merge`"));
    // A search in which every simulation breaks down decides nothing: exit 3, not 0.
    let mut a = example("a");
    a["simulation"]["mode"] = serde_json::json!("sampled");
    a["simulation"]["horizon"] = serde_json::json!(2.0);
    for ag in a["agents"].as_array_mut().unwrap() {
        for k in ["beta", "mu_bar", "gamma"] {
            ag.as_object_mut().unwrap().remove(k);
        }
        ag["dynamics"]["mass"] = serde_json::json!(1e-100);
        ag["dynamics"]["damping"] = serde_json::json!(0.0);
        ag["mu"] = serde_json::json!(1e100);
        ag["objective"]["alpha"] = serde_json::json!(1e100);
        ag["objective"]["sigma"] = serde_json::json!(1.0);
    }
    let p = write(dir.path(), "broken.json", &a);
    let (code, e) = stderr_of(&[
        "falsify",
        &p,
        "--method",
        "random",
        "--budget",
        "4",
        "--no-save",
        "--min-separation",
        "0",
    ]);
    assert_eq!(code, Some(3), "{e}");
    assert!(e.contains("broke down numerically"), "{e}");
    // ... and so does a merge of such shards (the shards exit 3 and still write their result).
    let mut shards = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("broken-{k}.json"));
        let (code, e) = stderr_of(&[
            "falsify",
            &p,
            "--method",
            "random",
            "--budget",
            "2",
            "--no-save",
            "--min-separation",
            "0",
            "--shard",
            &format!("{k}/2"),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(3), "{e}");
        shards.push(out.to_string_lossy().into_owned());
    }
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    let (code, e) = stderr_of(&args);
    assert_eq!(code, Some(3), "{e}");
    assert!(e.contains("broke down numerically"), "{e}");
}

/// A knot sequence's values are checked with field names built only for the message (the fuzz
/// targets validate every decoded case): the same messages as before, naming pair, knot and
/// component.
#[test]
fn sequence_knot_errors_name_pair_knot_and_component() {
    let base = example("a");
    let delta = base["sensing_error_bound"].as_f64().unwrap();
    let with_values = |values: serde_json::Value| {
        let mut v = base.clone();
        v["sensing"] = serde_json::json!({
            "model": "sequence",
            "period": 1.0,
            "pairs": [
                {"i": 0, "j": 1, "values": [[0.0, 0.0]]},
                {"i": 1, "j": 0, "values": values}
            ]
        });
        serde_json::from_value::<Scenario>(v)
            .unwrap()
            .validate()
            .err()
            .map(|e| e.to_string())
    };
    assert_eq!(
        with_values(serde_json::json!([[0.0, 0.0], [0.5 * delta, 0.0]])),
        None
    );
    let e = with_values(serde_json::json!([[0.0, 0.0], [0.0]])).unwrap();
    assert!(
        e.contains("sensing.pairs[1].values[1]") && e.contains("length 1"),
        "{e}"
    );
    let e = with_values(serde_json::json!([[0.0, 1e300]])).unwrap();
    assert!(e.contains("sensing.pairs[1].values[0][1]"), "{e}");
    let e = with_values(serde_json::json!([[0.0, 0.0], [2.0 * delta, 0.0]])).unwrap();
    assert!(
        e.contains("|sensing.pairs[1].values[1]|") && e.contains("sensing_error_bound"),
        "{e}"
    );
}
