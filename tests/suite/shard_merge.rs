//! `cavoid merge` and `falsify::merge`: exactly the shards of one sweep are merged (same seed,
//! budget, method, property, search space and shard count, each shard once), a partial set only
//! when asked and said so, and a merged result is not a shard.

use crate::support::{case_of, cavoid, short_b, write};
use cavoid::falsify::{
    self, merge, MergeError, Method, Options, Property, SearchSpace, SpaceOptions,
};
use std::path::Path;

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

#[test]
fn the_output_of_a_merge_is_not_a_shard() {
    let dir = tempfile::tempdir().unwrap();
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
}
