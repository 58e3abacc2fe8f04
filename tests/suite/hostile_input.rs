//! Hostile input: edited result files, files that ask for more memory than a machine has, laws
//! stiffer than the integrator can follow, runs that check nothing, results a full disk would
//! lose, and messages that must name the field. Each test names what it guards: no crash, no
//! unbounded run or allocation, no pass without a check, no lost result, the field named.

use cavoid::scenario::Scenario;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cavoid() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cavoid"))
}

fn example(name: &str) -> Value {
    let path = format!(
        "{}/scenarios/paper_example_{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    p
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out: Output = cavoid().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `args` exits with `code` and says `needle` (on stderr or stdout).
fn expect(args: &[&str], code: i32, needle: &str) -> (String, String) {
    let (c, so, se) = run(args);
    assert_eq!(c, Some(code), "{args:?}\nstdout: {so}\nstderr: {se}");
    assert!(
        se.contains(needle) || so.contains(needle),
        "{args:?}: expected {needle:?}\nstdout: {so}\nstderr: {se}"
    );
    (so, se)
}

fn validation_error(v: &Value) -> String {
    let text = serde_json::to_string(v).unwrap();
    match Scenario::from_json(&text).and_then(|s| s.validate()) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => e.to_string(),
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

// ------------------------------------------------------------------ edited result files

/// Two shards of a small falsify sweep, written with `--out`.
fn falsify_shards(dir: &Path) -> [Value; 2] {
    [0, 1].map(|i| {
        let out = dir.join(format!("shard{i}.json"));
        let (c, _, se) = run(&[
            "falsify",
            "example-a",
            "--method",
            "random",
            "--budget",
            "3",
            "--horizon",
            "2",
            "--no-save",
            "--shard",
            &format!("{i}/2"),
            "--out",
            s(&out),
        ]);
        assert_eq!(c, Some(0), "{se}");
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
    })
}

#[test]
fn merge_bounds_shard_counts_and_indices_read_from_files_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let [a, b] = falsify_shards(dir.path());
    let second = write(dir.path(), "b.json", &b);
    for (count, needle) in [
        (
            json!(u64::MAX),
            "shard count must be in 1..=1000000, got 18446744073709551615",
        ),
        (json!(1_000_000_000_000_000u64), "got 1000000000000000"),
    ] {
        let mut e = a.clone();
        e["outcome"]["shard"] = json!([0, count]);
        let f = write(dir.path(), "edited.json", &e);
        expect(&["merge", s(&f), s(&second)], 2, needle);
        expect(&["merge", "--partial", s(&f)], 2, needle);
    }
    let mut e = a.clone();
    e["outcome"]["shard"] = json!([3, 2]);
    let f = write(dir.path(), "edited.json", &e);
    expect(
        &["merge", s(&f), s(&second)],
        2,
        "shard index must be < the shard count 2, got 3 (shard 3/2)",
    );
    // Counts a search cannot produce: more candidates than the budget.
    let mut e = a.clone();
    e["outcome"]["simulations"] = json!(u64::MAX);
    let f = write(dir.path(), "edited.json", &e);
    expect(
        &["merge", s(&f), s(&second)],
        2,
        "simulations + infeasible must be <= the budget",
    );
}

#[test]
fn merged_counts_that_overflow_64_bits_are_refused_not_wrapped() {
    let dir = tempfile::tempdir().unwrap();
    let parts = falsify_shards(dir.path());
    let files: Vec<PathBuf> = parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut e = p.clone();
            e["outcome"]["budget"] = json!(u64::MAX);
            e["outcome"]["simulations"] = json!(1u64 << 63);
            write(dir.path(), &format!("big{i}.json"), &e)
        })
        .collect();
    expect(
        &["merge", s(&files[0]), s(&files[1])],
        2,
        "the shards' simulations add up to more than 18446744073709551615",
    );
}

#[test]
fn bracket_merge_bounds_the_shard_count_read_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let shards: Vec<Value> = (0..2)
        .map(|i| {
            let out = dir.path().join(format!("b{i}.json"));
            let (c, _, se) = run(&[
                "bracket",
                "example-a",
                "--hypothesis",
                "noise",
                "--budget",
                "2",
                "--scan",
                "2",
                "--refine",
                "0",
                "--horizon",
                "2",
                "--no-save",
                "--shard",
                &format!("{i}/2"),
                "--out",
                s(&out),
            ]);
            assert_eq!(c, Some(0), "{se}");
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap()
        })
        .collect();
    let second = write(dir.path(), "second.json", &shards[1]);
    for (shard, needle) in [
        (
            json!([0, u64::MAX]),
            "options.shard's count must be <= 1000000",
        ),
        (json!([0, 1_000_000_000_000_000u64]), "got 1000000000000000"),
        (
            json!([3, 2]),
            "options.shard's index must be < its count 2, got 3",
        ),
    ] {
        let mut e = shards[0].clone();
        e["options"]["shard"] = shard;
        let f = write(dir.path(), "edited.json", &e);
        expect(&["merge", s(&f), s(&second)], 2, needle);
    }
}

// ------------------------------------------------------------------ memory a file asks for

#[test]
fn a_delay_history_beyond_the_sensing_table_limit_is_refused_with_what_it_would_need() {
    // 8 agents in n = 7: (1e6 + 1) 8 7 = 5.6e7 numbers, above the 5e7 of MAX_SENSING_NUMBERS.
    let mut v = crowd_in_7(8);
    v["simulation"]["horizon"] = json!(20000.0);
    v["sensing"] = json!({"model": "delay", "samples": 1_000_000});
    assert_eq!(
        validation_error(&v),
        "sensing.samples must be such that the delay's history (samples + 1) N n = (1000000 + 1) * 8 * 7 fits in 5.000e7 numbers, 400.0 MB (it would need 5.600e7 numbers, 448.0 MB), got 1000000"
    );
    // Just within the limit it validates (the other side of the bound).
    v["sensing"]["samples"] = json!(892_856); // (892856 + 1) 56 = 49999992
    Scenario::from_json(&v.to_string())
        .unwrap()
        .validate()
        .unwrap();
    v["sensing"]["samples"] = json!(892_857); // 50000048
    assert!(validation_error(&v).starts_with("sensing.samples must be such that"));
}

/// `n` agents in dimension 7 (where the grid does not serve and the search is all-pairs).
fn crowd_in_7(n: usize) -> Value {
    let mut v = example("a");
    let agent = v["agents"][0].clone();
    v["dimension"] = json!(7);
    v["sensing"] = json!({"model": "none"});
    v["simulation"] = json!({"mode": "sampled", "horizon": 0.02, "step": 0.01});
    v["agents"] = Value::Array(
        (0..n)
            .map(|i| {
                let mut a = agent.clone();
                let x = 100.0 * i as f64;
                a["initial_position"] = json!([x, 0, 0, 0, 0, 0, 0]);
                a["initial_velocity"] = json!([0, 0, 0, 0, 0, 0, 0]);
                a["objective"]["target"] = json!([x, 50, 0, 0, 0, 0, 0]);
                a
            })
            .collect(),
    );
    v
}

#[test]
fn the_all_pairs_search_is_bounded_in_agents_and_the_grid_in_dimension() {
    let e = validation_error(&crowd_in_7(4097));
    assert!(
        e.starts_with("agents must be at most 4096 agents with the all-pairs neighbour search")
            && e.contains("the grid serves dimension <= 6, this scenario has 7"),
        "{e}"
    );
    let mut v = crowd_in_7(4);
    v["simulation"]["neighbor_search"] = json!("grid");
    let e = validation_error(&v);
    assert!(
        e.starts_with(
            "simulation.neighbor_search must be \"auto\" or \"all_pairs\" for dimension 7"
        ),
        "{e}"
    );
}

/// 6400 agents packed within R of each other (2.05e7 pairs, above the 2e7 of
/// MAX_NEIGHBOUR_PAIRS): the grid's neighbour lists stop growing there and the run ends as one
/// that cannot be carried, instead of asking for N^2 memory.
#[test]
fn a_crowd_packed_beyond_the_neighbour_list_limit_ends_the_run_instead_of_the_memory() {
    let mut v = example("a");
    let agent = v["agents"][0].clone();
    v["sensing"] = json!({"model": "none"});
    v["simulation"] = json!({"mode": "sampled", "horizon": 0.05, "step": 0.01});
    v["agents"] = Value::Array(
        (0..6400)
            .map(|i| {
                let mut a = agent.clone();
                let (x, y) = ((i % 80) as f64 * 0.1, (i / 80) as f64 * 0.1);
                a["initial_position"] = json!([x, y]);
                a["initial_velocity"] = json!([0.0, 0.0]);
                a
            })
            .collect(),
    );
    let sys = Scenario::from_json(&v.to_string())
        .unwrap()
        .validate()
        .unwrap();
    match cavoid::sim::simulate(&sys) {
        Err(e @ cavoid::error::SimError::Crowded { time }) => {
            assert!(e.is_breakdown());
            assert_eq!(time, 0.0);
            assert!(e.to_string().contains("more than 20000000 pairs"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn per_pair_tables_above_2016_rows_are_summarized_unless_asked_for() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "crowd.json", &crowd_in_7(70)); // 2415 pairs
    let (c, so, se) = run(&["simulate", s(&f), "--json"]);
    assert_eq!(c, Some(0), "{se}");
    let v: Value = serde_json::from_str(&so).unwrap();
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 2016);
    assert_eq!(v["pairs_omitted"], json!(2415 - 2016));
    // Closest first, and the closest pair of the run is the first row.
    let d: Vec<f64> = pairs
        .iter()
        .map(|p| p["min_distance"].as_f64().unwrap())
        .collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(d[0], v["min_distance"].as_f64().unwrap());
    let (c, so, _) = run(&["simulate", s(&f), "--json", "--every-pair"]);
    assert_eq!(c, Some(0));
    let v: Value = serde_json::from_str(&so).unwrap();
    assert_eq!(v["pairs"].as_array().unwrap().len(), 2415);
    assert!(v.get("pairs_omitted").is_none());
    let (_, text, _) = run(&["simulate", s(&f)]);
    assert!(text.contains("the 2016 closest of 2415 pairs"), "{text}");
}

// ------------------------------------------------------------------ runaways

#[test]
fn laws_stiffer_than_the_continuous_loop_can_follow_are_refused_with_the_stiffness() {
    let mut v = example("a");
    v["controller"] = json!({"law": "orca", "tracking_time": 1e-9});
    let e = validation_error(&v);
    assert!(e.starts_with("controller.tracking_time must be such that the tracking rate 1 / tracking_time x simulation.step <= 1e3 in mode \"continuous\""), "{e}");
    assert!(e.ends_with("got 1e-9"), "{e}");
    for (k1, k0, field) in [(1e6, 1e6, "k1"), (1.0, 1e12, "k0")] {
        v["controller"] = json!({"law": "cbf", "k1": k1, "k0": k0});
        let e = validation_error(&v);
        assert!(e.starts_with(&format!("controller.{field} must be such that the barrier's fastest rate max(k1, sqrt(k0)) x simulation.step <= 1e3")), "{e}");
        assert!(!e.contains("default derived"), "{e}");
    }
    // At the limit, and in the sampled loop (which holds the input), they are accepted.
    v["controller"] = json!({"law": "cbf", "k1": 1e5, "k0": 1.0});
    Scenario::from_json(&v.to_string())
        .unwrap()
        .validate()
        .unwrap();
    v["controller"] = json!({"law": "cbf", "k1": 1e6, "k0": 1e6});
    v["simulation"]["mode"] = json!("sampled");
    Scenario::from_json(&v.to_string())
        .unwrap()
        .validate()
        .unwrap();
}

#[test]
fn an_inertia_varying_faster_than_the_scenario_scale_allows_is_refused() {
    let mut v = example("a");
    for a in v["agents"].as_array_mut().unwrap() {
        a["dynamics"] = json!({"model": "added_mass_field", "mass": 1.5, "added_mass": 0.5, "wavenumber": 1e10, "damping": 0.1});
    }
    let e = validation_error(&v);
    assert!(
        e.starts_with(
            "agents[0].dynamics.wavenumber must be such that |wavenumber| L <= 1e4, with L = 90 m"
        ),
        "{e}"
    );
    v["agents"][0]["dynamics"]["wavenumber"] = json!(0.5);
    v["agents"][1]["dynamics"]["wavenumber"] = json!(-1e10);
    assert!(validation_error(&v).starts_with("agents[1].dynamics.wavenumber"));
    // The extent does not depend on where the origin is: the same geometry 1e5 m away.
    for a in v["agents"].as_array_mut().unwrap() {
        a["dynamics"]["wavenumber"] = json!(0.5);
        for key in ["initial_position"] {
            let x = a[key][0].as_f64().unwrap();
            a[key][0] = json!(x + 1e5);
        }
        let x = a["objective"]["target"][0].as_f64().unwrap();
        a["objective"]["target"][0] = json!(x + 1e5);
    }
    Scenario::from_json(&v.to_string())
        .unwrap()
        .validate()
        .unwrap();
}

/// A law the validation cannot see through (a custom one: u = -K q_dot with K = 1e9, within
/// the bound near rest) makes the continuous loop's step collapse; the run ends with a numerical
/// breakdown that says where it stopped, after a bounded number of trial steps.
#[test]
fn an_integrator_that_cannot_make_progress_ends_the_run_as_a_breakdown() {
    use cavoid::controller::{AgentView, Controller, Neighbours, Output};
    #[derive(Debug)]
    struct Stiff;
    impl Controller for Stiff {
        fn name(&self) -> &str {
            "stiff"
        }
        fn input(&self, me: &AgentView<'_>, _: &Neighbours<'_>, u: &mut [f64]) -> Output {
            for (x, v) in u.iter_mut().zip(me.qd) {
                *x = -1e9 * v;
            }
            cavoid::controller::saturate(u, me.agent.gains.mu);
            Output::default()
        }
    }
    let mut v = example("a");
    v["simulation"]["horizon"] = json!(1.0);
    let sys = Scenario::from_json(&v.to_string())
        .unwrap()
        .validate()
        .unwrap()
        .with_controller(std::sync::Arc::new(Stiff));
    let e = cavoid::sim::simulate(&sys).unwrap_err();
    assert!(e.is_breakdown(), "{e}");
    match e {
        cavoid::error::SimError::NoProgress {
            trials,
            time,
            start,
            ..
        } => {
            assert_eq!(trials, cavoid::sim::MAX_TRIALS_PER_PERIOD);
            assert!(start <= time && time < start + 0.01, "{start} {time}");
        }
        e => panic!("{e}"),
    }
}

// ------------------------------------------------------------------ silent passes

#[test]
fn a_falsifier_that_completed_no_simulation_exits_4_not_as_a_pass() {
    let (so, se) = expect(
        &[
            "falsify",
            "example-a",
            "--budget",
            "4",
            "--time-limit",
            "1e-300",
            "--no-save",
        ],
        4,
        "no simulation completed within the time limit of 1e-300 s: nothing was checked",
    );
    assert!(
        so.contains("NOTHING CHECKED") && !so.contains("no confirmed violation"),
        "{so} {se}"
    );
    // A merge of shards that simulated nothing is no pass either.
    let dir = tempfile::tempdir().unwrap();
    let [mut a, mut b] = falsify_shards(dir.path());
    for p in [&mut a, &mut b] {
        for field in ["simulations", "unconfirmed", "breakdowns", "restarts"] {
            p["outcome"][field] = json!(0);
        }
        p["outcome"]["best"] = Value::Null;
        p["outcome"]["others"] = json!([]);
    }
    let (fa, fb) = (
        write(dir.path(), "a.json", &a),
        write(dir.path(), "b.json", &b),
    );
    expect(&["merge", s(&fa), s(&fb)], 4, "nothing was checked");
}

#[test]
fn a_horizon_that_is_not_a_whole_number_of_steps_is_refused_with_the_nearest_whole_ones() {
    let mut v = example("a");
    v["simulation"]["horizon"] = json!(1.0);
    v["simulation"]["step"] = json!(0.7);
    assert_eq!(
        validation_error(&v),
        "simulation.horizon must be a whole number of simulation.step (0.7 s): the run ends at a sample instant (e.g. 0.7 s or 1.4 s), got 1 (1.4285714285714286 steps)"
    );
    // Decimal steps whose ratio is whole only up to rounding are whole.
    for (h, st) in [(120.0, 0.01), (8.64, 0.01), (0.3, 0.1), (1e7, 0.01)] {
        v["simulation"]["horizon"] = json!(h);
        v["simulation"]["step"] = json!(st);
        v["simulation"]["mode"] = json!("sampled");
        Scenario::from_json(&v.to_string())
            .unwrap()
            .validate()
            .unwrap();
    }
}

#[test]
fn a_sensing_table_that_lists_a_pair_twice_is_refused() {
    let mut v = example("a");
    v["sensing"] = json!({"model": "sequence", "period": 0.5, "pairs": [
        {"i": 0, "j": 1, "values": [[0.0, 0.0]]},
        {"i": 1, "j": 0, "values": [[0.1, 0.0]]},
        {"i": 0, "j": 1, "values": [[0.1, 0.0]]}
    ]});
    assert_eq!(
        validation_error(&v),
        "sensing.pairs[2] must be the only entry of the ordered pair (i, j) = (0, 1) (sensing.pairs[0] gives it too), got a duplicate"
    );
}

// ------------------------------------------------------------------ lost results

#[test]
fn an_output_path_that_names_an_input_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = example("a");
    v["simulation"]["horizon"] = json!(1.0);
    let f = write(dir.path(), "s.json", &v);
    let before = std::fs::read(&f).unwrap();
    std::os::unix::fs::symlink(&f, dir.path().join("link.json")).unwrap();
    std::fs::hard_link(&f, dir.path().join("hard.json")).unwrap();
    let dotted = format!("{}/./s.json", dir.path().display());
    for out in [
        s(&f),
        &dotted,
        s(&dir.path().join("link.json")),
        s(&dir.path().join("hard.json")),
    ] {
        expect(&["simulate", s(&f), "--trace", out], 2, "is the input file");
        expect(
            &["falsify", s(&f), "--budget", "1", "--no-save", "--out", out],
            2,
            "is the input file",
        );
        expect(
            &[
                "bracket",
                s(&f),
                "--hypothesis",
                "noise",
                "--no-save",
                "--out",
                out,
            ],
            2,
            "is the input file",
        );
    }
    // The output directory's summary.json is the input.
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let inside = write(&out_dir, "summary.json", &v);
    expect(
        &["simulate", s(&inside), "--out", s(&out_dir)],
        2,
        "is the input file",
    );
    expect(
        &["audit", s(&inside), "--out", s(&out_dir)],
        2,
        "is the input file",
    );
    let spec = dir.path().join("spec.json");
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/design_spec_example_a.json"
        ),
        &spec,
    )
    .unwrap();
    expect(
        &["design", s(&spec), "--out", s(&spec)],
        2,
        "is the input file",
    );
    assert_eq!(std::fs::read(&f).unwrap(), before);
    // A different file is written as before.
    let other = dir.path().join("trace.csv");
    let (c, _, se) = run(&["simulate", s(&f), "--trace", s(&other)]);
    assert_eq!(c, Some(0), "{se}");
}

#[test]
fn design_checks_its_output_path_before_the_synthesis() {
    let (_, se) = expect(
        &[
            "design",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/scenarios/design_spec_example_a.json"
            ),
            "--out",
            "/nonexistent-dir/x.json",
        ],
        2,
        "cannot write /nonexistent-dir/x.json",
    );
    // The synthesis reports its choice on stderr when it ran: it did not.
    assert!(!se.contains("design ("), "{se}");
}

/// `falsify` on a planted defect that it falsifies at once; `corpus` is where it saves.
fn falsify_planted(corpus: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let planted = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/planted/separation_below_r.json"
    );
    let mut args = vec!["falsify", planted, "--budget", "50", "--corpus", s(corpus)];
    args.extend_from_slice(extra);
    run(&args)
}

#[test]
fn a_counterexample_that_cannot_be_saved_is_printed_whole_and_exits_5() {
    let dir = tempfile::tempdir().unwrap();
    // Where the counterexample goes: found once, then its file names are taken by directories,
    // so that the corpus directory passes the check before the search but the save fails.
    let first = dir.path().join("first");
    let (c, so, se) = falsify_planted(&first, &["--json"]);
    assert_eq!(c, Some(1), "{se}");
    let saved: Value = serde_json::from_str(&so).unwrap();
    let name = Path::new(saved["saved"].as_str().unwrap())
        .file_name()
        .unwrap()
        .to_owned();
    let blocked = dir.path().join("blocked");
    std::fs::create_dir_all(blocked.join(&name)).unwrap();
    std::fs::create_dir_all(blocked.join(Path::new(&name).with_extension("bin"))).unwrap();
    for json in [true, false] {
        let (c, so, se) = falsify_planted(&blocked, if json { &["--json"] } else { &[] });
        assert_eq!(c, Some(5), "{so}\n{se}");
        assert!(
            se.contains("cannot save the counterexample into")
                && se.contains("printed on standard output"),
            "{se}"
        );
        // The case that violates is on stdout, as JSON either way.
        let doc = if json {
            so.clone()
        } else {
            so[so.find("\n{").unwrap()..].to_string()
        };
        let v: Value = serde_json::from_str(&doc).unwrap();
        assert_eq!(
            v["outcome"]["found"]["case"],
            saved["outcome"]["found"]["case"]
        );
        assert!(v["saved"].is_null());
    }
    // --out on a full device: the result is printed; the counterexample was saved into the
    // corpus, so only the result file is missing (exit 2), unless it was not saved (exit 5).
    let (c, so, se) = falsify_planted(&first, &["--out", "/dev/full"]);
    assert_eq!(c, Some(2), "{so}\n{se}");
    assert!(
        se.contains("cannot write /dev/full")
            && se.contains("the result is printed")
            && so.contains("\"found\""),
        "{se}"
    );
    let (c, so, se) = falsify_planted(&first, &["--out", "/dev/full", "--no-save"]);
    assert_eq!(c, Some(5), "{so}\n{se}");
    assert!(
        se.contains("the counterexample is printed") && so.contains("\"case\""),
        "{se}"
    );
}

// ------------------------------------------------------------------ messages

#[test]
fn type_errors_inside_tagged_objects_name_the_field_path() {
    let cases = [
        ("controller", json!({"law": "cbf", "k1": "3.0"}), "scenario JSON: controller.k1: invalid type: string \"3.0\", expected f64"),
        ("controller", json!({"law": "lqr"}), "scenario JSON: controller.law: unknown variant `lqr`, expected one of `paper`, `orca`, `cbf`"),
        ("controller", json!({"law": 3}), "scenario JSON: controller.law: invalid type: number 3, expected a string"),
        ("controller", json!({"law": "paper", "k1": 1}), "scenario JSON: controller.k1: unknown field `k1`"),
        ("sensing", json!({"model": "sequence", "period": 1.0, "pairs": [{"i": 0, "j": 1, "values": [[0, "x"]]}]}), "scenario JSON: sensing.pairs[0].values[0][1]: invalid type: string \"x\", expected f64"),
        ("sensing", json!({"model": "none", "radius": 1}), "scenario JSON: sensing.radius: unknown field `radius`"),
        ("sensing", json!({"model": "delay"}), "scenario JSON: sensing: missing field `samples`"),
    ];
    for (field, value, expected) in cases {
        let mut v = example("a");
        v[field] = value;
        let e = validation_error(&v);
        assert!(e.starts_with(expected), "{e}\nexpected {expected}");
    }
    // A field given twice is refused, not overwritten by its last value.
    let mut text = example("a").to_string();
    text.pop();
    text.push_str(r#","controller":{"law":"cbf","k1":1,"k1":2}}"#);
    let e = Scenario::from_json(&text).unwrap_err().to_string();
    assert!(
        e.starts_with("scenario JSON: controller.k1: duplicate field `k1`"),
        "{e}"
    );
    let mut v = example("a");
    v["agents"][2]["dynamics"] = json!({"model": "point_mass", "mass": "1", "damping": 0});
    let e = validation_error(&v);
    assert!(
        e.starts_with(
            "scenario JSON: agents[2].dynamics.mass: invalid type: string \"1\", expected f64"
        ),
        "{e}"
    );
    // The same through the CLI's case reader (a corpus entry's JSON).
    let dir = tempfile::tempdir().unwrap();
    let case = json!({"target": "falsify", "stress": "none", "scenario": v});
    let f = write(dir.path(), "case.json", &case);
    expect(
        &["certify", s(&f)],
        2,
        "scenario.agents[2].dynamics.mass: invalid type",
    );
}

#[test]
fn design_errors_name_the_fields_of_the_specification() {
    let spec: Value =
        serde_json::from_str(include_str!("../../scenarios/design_spec_example_a.json")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut e = spec.clone();
    e["safe_distance"] = json!(19.9);
    let f = write(dir.path(), "a.json", &e);
    // A valid specification no design satisfies: exit 1, said in its own fields.
    let (_, se) = expect(
        &["design", s(&f)],
        1,
        "no design satisfies the conditions: safe_distance = 19.9 leaves no room for r and h (r* <= r and r + Delta < h < R - Delta need safe_distance < detection_radius - 2 sensing_error_bound = 19.7",
    );
    assert!(!se.contains("h must be"), "{se}");
    let mut e = spec.clone();
    e["agents"][0]["mu"] = json!(1e-100);
    let f = write(dir.path(), "b.json", &e);
    let (_, se) = expect(
        &["design", s(&f)],
        2,
        "agents[0].mu must be at least 5e-100",
    );
    assert!(!se.contains("mu_bar must"), "{se}");
    let mut e = spec;
    e["agents"][1]["sigma"] = json!(-1.0);
    let f = write(dir.path(), "c.json", &e);
    let (_, se) = expect(&["design", s(&f)], 2, "agents[1].sigma must be > 0");
    assert!(!se.contains("objective"), "{se}");
}

#[test]
fn corpus_show_with_a_controller_the_case_cannot_take_says_why() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/corpus/adversarial_noise");
    let seed = std::fs::read_dir(dir)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let (c, so, se) = run(&[
        "corpus",
        "show",
        s(&seed),
        "--target",
        "adversarial_noise",
        "--controller",
        r#"{"law": "cbf", "k1": 1e9}"#,
    ]);
    assert_eq!(c, Some(2), "{so} {se}");
    assert!(
        se.contains("is not valid with --controller") && se.contains("controller.k1"),
        "{se}"
    );
}

#[test]
fn knots_shorter_than_a_sampling_period_are_refused_as_such() {
    expect(
        &["falsify", "example-a", "--horizon", "0.5", "--knots", "64", "--no-save"],
        2,
        "--knots 64 makes each knot's period horizon / knots = 0.0078125 s shorter than the sampling period simulation.step = 0.01 s: use at most 50 knots",
    );
}

/// A bracket of the sampling period whose scan reaches a value at which the knots would be
/// shorter than the period stops there with the reason and keeps the probes before it.
#[test]
fn a_bracket_that_meets_a_value_it_cannot_probe_keeps_its_earlier_probes() {
    let (so, _) = expect(
        &[
            "bracket",
            "example-a",
            "--hypothesis",
            "period",
            "--budget",
            "2",
            "--scan",
            "8",
            "--refine",
            "0",
            "--knots",
            "8",
            "--horizon",
            "2",
            "--no-save",
            "--json",
        ],
        0,
        "",
    );
    let b: Value = serde_json::from_str(&so).unwrap();
    let note = b["falsified"]["limit_note"].as_str().unwrap();
    assert!(
        note.starts_with("the scan stopped at period = ")
            && note.contains("shorter than the sampling period"),
        "{note}"
    );
    let probes = b["probes"].as_array().unwrap();
    assert!(!probes.is_empty(), "{so}");
    assert!(
        probes
            .iter()
            .all(|p| p["simulations"].as_u64().unwrap() > 0),
        "{so}"
    );
}
