//! Numbers the arithmetic cannot carry: values beyond the magnitude limits are refused with the
//! limit, a numerical breakdown has its own exit code (3) and is never a counterexample, norms
//! are scaled, and a law whose bounds are undefined says so in words.

use crate::support::{case_of, cavoid, example, expect_exit, stderr_of, write};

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

#[test]
fn box_options_beyond_the_magnitude_limit_are_named_as_such() {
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
}

/// A tiny nonzero Delta would make L_bar overflow.
#[test]
fn a_tiny_nonzero_delta_that_would_overflow_l_bar_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = example("a");
    a["sensing_error_bound"] = serde_json::json!(5e-324);
    let p = write(dir.path(), "tiny.json", &a);
    let (code, e) = stderr_of(&["check", &p]);
    assert_eq!(code, Some(2));
    assert!(
        e.contains("sensing_error_bound must be 0 or at least 1e-100"),
        "{e}"
    );
}

/// eps = 0 with Delta > 0: the bounds of (i) are undefined, said in words, never inf/null.
#[test]
fn eps_zero_with_noise_says_the_bounds_of_i_are_undefined_in_words() {
    let dir = tempfile::tempdir().unwrap();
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
}

/// A search in which every simulation breaks down decides nothing: exit 3, not 0.
#[test]
fn a_search_in_which_every_simulation_breaks_down_exits_3_and_so_does_its_merge() {
    let dir = tempfile::tempdir().unwrap();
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
