//! What a command reads: a scenario file or an embedded paper example, or a case to search
//! around (a scenario, a planted case or a corpus entry), with errors that name the file.

use super::exit::{bad_input, Failure};
use crate::fuzzing::{Case, CorpusEntry, Stress, Target};
use crate::scenario::Scenario;

/// The paper's Example A (Section VI.A), embedded so that `cavoid` runs with no files.
pub const EXAMPLE_A: &str = include_str!("../../scenarios/paper_example_a.json");
/// The paper's Example B (Section VI.B).
pub const EXAMPLE_B: &str = include_str!("../../scenarios/paper_example_b.json");

/// A scenario file, or `example-a` / `example-b`; with the name reports give its source.
pub(crate) fn read_scenario(arg: &str) -> Result<(Scenario, String), Failure> {
    match arg {
        "example-a" => {
            return Ok((
                Scenario::from_json(EXAMPLE_A).map_err(bad_input)?,
                "example-a (embedded)".into(),
            ))
        }
        "example-b" => {
            return Ok((
                Scenario::from_json(EXAMPLE_B).map_err(bad_input)?,
                "example-b (embedded)".into(),
            ))
        }
        _ => {}
    }
    let text = std::fs::read_to_string(arg)
        .map_err(|e| bad_input(format!("cannot read scenario {arg}: {e}")))?;
    let s = Scenario::from_json(&text).map_err(|e| bad_input(format!("{arg}: {e}")))?;
    Ok((s, arg.to_string()))
}

/// A scenario, a planted case, or a corpus entry, as a case to search around.
pub(crate) fn read_case(arg: &str) -> Result<(Case, String), Failure> {
    if !std::path::Path::new(arg).is_file() {
        let (s, src) = read_scenario(arg)?;
        return Ok((
            Case {
                custom: Default::default(),
                target: Target::Falsify,
                stress: Stress::None,
                scenario: s,
            },
            src,
        ));
    }
    let text = std::fs::read_to_string(arg)
        .map_err(|e| bad_input(format!("cannot read scenario {arg}: {e}")))?;
    let value: serde_json::Value =
        crate::scenario::from_json_object(&text, "a scenario, planted case or corpus entry")
            .map_err(|e| bad_input(format!("{arg}: JSON: {e}")))?;
    fn with_path<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> Result<T, String> {
        serde_path_to_error::deserialize(v).map_err(crate::scenario::path_message)
    }
    let case = if value.get("case").is_some() {
        with_path(value)
            .map(|e: CorpusEntry| e.case)
            .map_err(|e| bad_input(format!("{arg}: corpus entry: {e}")))?
    } else if value.get("stress").is_some() {
        with_path::<Case>(value).map_err(|e| bad_input(format!("{arg}: case: {e}")))?
    } else {
        let (s, _) = read_scenario(arg)?;
        Case {
            custom: Default::default(),
            target: Target::Falsify,
            stress: Stress::None,
            scenario: s,
        }
    };
    Ok((case, arg.to_string()))
}

/// Why a case has no system ([`crate::fuzzing::Case::system`] is None): its scenario's
/// validation error, or a planted defect that takes no other controller.
pub(crate) fn why_no_system(case: &Case) -> String {
    match case.scenario.validate() {
        Err(e) => e.to_string(),
        Ok(_) => format!(
            "the planted defect {:?} modifies the paper's law and takes no other controller ({})",
            case.stress,
            case.scenario.controller.law_name()
        ),
    }
}
