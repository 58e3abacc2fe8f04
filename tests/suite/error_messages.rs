//! Error messages: a JSON error names the field path and the document's shape, a flag error says
//! what is allowed, and a knot sequence's errors name pair, knot and component.

use crate::support::{example, stderr_of, write};
use cavoid::scenario::Scenario;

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

/// A knot sequence's values are checked with field names built only for the message (the fuzz
/// targets validate every decoded case); the messages name pair, knot and component.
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
