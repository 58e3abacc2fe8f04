//! Large scenarios: the certified initial separation by a sweep agrees with all pairs (and
//! refuses the canary one ulp below R), and the number of agents and threads is bounded.

use crate::support::{cavoid, example};
use cavoid::scenario::Scenario;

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
