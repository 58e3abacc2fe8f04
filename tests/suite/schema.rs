//! The JSON Schema of the scenario format (`cavoid scenario --schema`): the committed copy is
//! the generated one, every committed scenario follows it, a wrong one does not, and at the
//! boundary of every single-field limit it states, the schema and `Scenario::validate` agree.

use super::support::files_with_extension;
use cavoid::limits::*;
use cavoid::scenario::schema::{scenario_schema, scenario_schema_text};
use cavoid::scenario::Scenario;
use serde_json::{json, Value};
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const COMMITTED: &str = "docs/src/scenario.schema.json";

fn validator() -> jsonschema::Validator {
    jsonschema::validator_for(&scenario_schema())
        .expect("the schema is a valid draft 2020-12 schema")
}

fn schema_errors(v: &jsonschema::Validator, doc: &Value) -> Vec<String> {
    v.iter_errors(doc)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

#[test]
fn the_committed_schema_is_the_generated_one() {
    let committed = std::fs::read_to_string(Path::new(ROOT).join(COMMITTED)).unwrap_or_default();
    assert!(
        committed == scenario_schema_text(),
        "{COMMITTED} differs from the schema the types generate; regenerate it with\n  \
         cargo run --release -- scenario --schema > {COMMITTED}"
    );
}

#[test]
fn every_committed_scenario_follows_the_schema() {
    let v = validator();
    let mut files = files_with_extension(&Path::new(ROOT).join("scenarios"), "json");
    files.extend(files_with_extension(
        &Path::new(ROOT).join("corpus/counterexamples"),
        "json",
    ));
    let mut checked = 0;
    for f in &files {
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        // A scenario file, a planted case ({"scenario": ...}) or a counterexample
        // ({"case": {"scenario": ...}}); a design spec (no avoidance radius) is not a scenario.
        let scenario = if doc.get("avoidance_radius").is_some() {
            &doc
        } else if let Some(s) = doc.get("scenario") {
            s
        } else if let Some(s) = doc.get("case").and_then(|c| c.get("scenario")) {
            s
        } else {
            continue;
        };
        let errors = schema_errors(&v, scenario);
        assert!(errors.is_empty(), "{}: {errors:#?}", f.display());
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} scenarios found");
    for embedded in [cavoid::cli::EXAMPLE_A, cavoid::cli::EXAMPLE_B] {
        let doc: Value = serde_json::from_str(embedded).unwrap();
        assert!(schema_errors(&v, &doc).is_empty());
    }
}

#[test]
fn a_scenario_with_a_schema_key_is_read() {
    let mut a: Value = serde_json::from_str(cavoid::cli::EXAMPLE_A).unwrap();
    a["$schema"] = json!("../docs/src/scenario.schema.json");
    assert!(validator().is_valid(&a));
    let s: Scenario = serde_json::from_value(a).unwrap();
    s.validate().unwrap();
}

fn set(doc: &mut Value, path: &str, value: Value) {
    let mut at = doc;
    let keys: Vec<&str> = path.split('.').collect();
    for k in &keys[..keys.len() - 1] {
        at = match k.parse::<usize>() {
            Ok(i) => &mut at[i],
            Err(_) => &mut at[*k],
        };
    }
    let last = keys[keys.len() - 1];
    match last.parse::<usize>() {
        Ok(i) => at[i] = value,
        Err(_) => at[last] = value,
    }
}

/// Whether cavoid reads and validates the document.
fn cavoid_accepts(doc: &Value) -> Result<(), String> {
    let s: Scenario = serde_json::from_value(doc.clone()).map_err(|e| e.to_string())?;
    s.validate().map(|_| ()).map_err(|e| e.to_string())
}

#[test]
fn the_schema_and_validation_agree_at_every_single_field_limit() {
    let v = validator();
    let base: Value = serde_json::from_str(cavoid::cli::EXAMPLE_A).unwrap();
    // (field, a value just inside the limit, a value just outside it); Example A otherwise.
    let cases: Vec<(&str, Value, Value)> = vec![
        ("sensing_error_bound", json!(0.0), json!(-0.1)),
        (
            "sensing_error_bound",
            json!(MIN_POSITIVE_MAGNITUDE),
            json!(MIN_POSITIVE_MAGNITUDE / 2.0),
        ),
        ("epsilon", json!(0.0), json!(-1e-9)),
        ("epsilon", json!(0.999), json!(1.0)),
        (
            "agents.0.mu",
            json!(MAX_MAGNITUDE),
            json!(MAX_MAGNITUDE * 1.0000001),
        ),
        ("agents.0.mu", json!(MIN_POSITIVE_MAGNITUDE), json!(0.0)),
        ("agents.0.eta", json!(0.0), json!(-1.0)),
        (
            "agents.0.dynamics.mass",
            json!(MIN_POSITIVE_MAGNITUDE),
            json!(-1.5),
        ),
        ("agents.0.dynamics.damping", json!(0.0), json!(-1e-3)),
        ("agents.0.objective.alpha", json!(3.0), json!(0.0)),
        ("agents.0.objective.sigma", json!(5.0), json!(-5.0)),
        (
            "agents.0.initial_position.0",
            json!(-MAX_MAGNITUDE),
            json!(-MAX_MAGNITUDE * 1.0000001),
        ),
        ("agents.0.beta", json!(0.5), json!(0.0)),
        ("agents.0.gamma", json!(0.0), json!(-1.0)),
        (
            "simulation.tolerance",
            json!(MIN_TOLERANCE),
            json!(MIN_TOLERANCE / 2.0),
        ),
        (
            "simulation.tolerance",
            json!(MAX_TOLERANCE),
            json!(MAX_TOLERANCE * 2.0),
        ),
        ("simulation.seed", json!(u64::MAX), json!(-1)),
        ("simulation.mode", json!("sampled"), json!("discrete")),
        (
            "simulation.neighbor_search",
            json!("all_pairs"),
            json!("kd_tree"),
        ),
        (
            "sensing",
            json!({"model": "uniform_ball"}),
            json!({"model": "uniform"}),
        ),
        (
            "sensing",
            json!({"model": "uniform_ball", "radius": 0.1}),
            json!({"model": "uniform_ball", "radius": -0.1}),
        ),
        (
            "sensing",
            json!({"model": "delay", "samples": 3}),
            json!({"model": "delay", "samples": -3}),
        ),
        (
            "sensing",
            json!({"model": "quantization", "step": 0.1}),
            json!({"model": "quantization", "step": 0.0}),
        ),
        (
            "controller",
            json!({"law": "paper"}),
            json!({"law": "paper", "k1": 1.0}),
        ),
        (
            "controller",
            json!({"law": "cbf", "k1": 2.0}),
            json!({"law": "cbf", "k1": 0.0}),
        ),
        (
            "controller",
            json!({"law": "orca", "max_speed": 1.0}),
            json!({"law": "orca", "max_sped": 1.0}),
        ),
        ("controller", json!({"law": "orca"}), json!({"law": "rvo"})),
        ("name", json!("x"), json!(7)),
    ];
    for (field, inside, outside) in cases {
        let mut ok = base.clone();
        set(&mut ok, field, inside.clone());
        let mut bad = base.clone();
        set(&mut bad, field, outside.clone());
        assert!(
            schema_errors(&v, &ok).is_empty(),
            "{field} = {inside}: the schema refuses it: {:?}",
            schema_errors(&v, &ok)
        );
        if let Err(e) = cavoid_accepts(&ok) {
            panic!("{field} = {inside}: validation refuses it: {e}");
        }
        assert!(
            v.is_valid(&bad) == false,
            "{field} = {outside}: the schema accepts it"
        );
        assert!(
            cavoid_accepts(&bad).is_err(),
            "{field} = {outside}: validation accepts it"
        );
    }
}

#[test]
fn the_schema_rejects_wrong_scenarios() {
    let v = validator();
    let base: Value = serde_json::from_str(cavoid::cli::EXAMPLE_A).unwrap();
    let mut misspelled = base.clone();
    misspelled["detection_radus"] = json!(20.0);
    let mut one_agent = base.clone();
    one_agent["agents"] = json!([base["agents"][0].clone()]);
    let mut no_simulation = base.clone();
    no_simulation.as_object_mut().unwrap().remove("simulation");
    let mut flat = base.clone();
    flat["dimension"] = json!(0);
    let mut deep = base.clone();
    deep["dimension"] = json!(MAX_DIMENSION + 1);
    for (what, doc) in [
        ("a misspelled field", misspelled),
        ("one agent", one_agent),
        ("no simulation", no_simulation),
        ("dimension 0", flat),
        ("dimension above the limit", deep),
    ] {
        assert!(!v.is_valid(&doc), "the schema accepts {what}");
        assert!(cavoid_accepts(&doc).is_err(), "validation accepts {what}");
    }
}

#[test]
fn the_schema_states_the_limits_constants() {
    let s = scenario_schema();
    let p = &s["properties"];
    assert_eq!(p["dimension"]["maximum"], json!(MAX_DIMENSION));
    assert_eq!(p["agents"]["minItems"], json!(2));
    assert_eq!(p["agents"]["maxItems"], json!(MAX_AGENTS));
    let sim = &s["$defs"]["SimulationSpec"]["properties"];
    assert_eq!(sim["tolerance"]["minimum"], json!(MIN_TOLERANCE));
    assert_eq!(sim["tolerance"]["maximum"], json!(MAX_TOLERANCE));
    assert_eq!(sim["horizon"]["minimum"], json!(MIN_POSITIVE_MAGNITUDE));
    let delay = s["$defs"]["SensingSpec"]["oneOf"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["properties"]["model"]["const"] == "delay")
        .expect("the delay model");
    assert_eq!(
        delay["properties"]["samples"]["maximum"],
        json!(MAX_DELAY_SAMPLES)
    );
    let mu = &s["$defs"]["AgentSpec"]["properties"]["mu"];
    assert_eq!(mu["minimum"], json!(MIN_POSITIVE_MAGNITUDE));
    assert_eq!(mu["maximum"], json!(MAX_MAGNITUDE));
    let position = &s["$defs"]["AgentSpec"]["properties"]["initial_position"]["items"];
    assert_eq!(position["minimum"], json!(-MAX_MAGNITUDE));
}
