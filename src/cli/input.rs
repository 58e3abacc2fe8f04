//! What a command reads: a scenario file or an embedded paper example, or a case to search
//! around (a scenario, a planted case or a corpus entry), with errors that name the file.

use super::exit::{bad_input, Failure};
use crate::fuzzing::{Case, Stress, Target};
use crate::scenario::Scenario;

pub use crate::scenario::{EXAMPLE_A, EXAMPLE_B};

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
    let case = Case::from_json(&text).map_err(|e| bad_input(format!("{arg}: {e}")))?;
    Ok((case, arg.to_string()))
}
