//! `cavoid scenario`: print an embedded paper example (a starting point for a scenario file),
//! or the JSON Schema of the scenario format.

use super::exit::{bad_input, Failure};
use super::input::{EXAMPLE_A, EXAMPLE_B};
use clap::ValueEnum;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Embedded {
    ExampleA,
    ExampleB,
}

#[derive(clap::Args, Debug)]
pub struct ScenarioArgs {
    /// The example to print (required unless --schema).
    #[arg(required_unless_present = "schema")]
    pub which: Option<Embedded>,
    /// Print the JSON Schema (draft 2020-12) of the scenario format instead: every field with
    /// its type, default, description and single-field limits (the copy in the repository is
    /// docs/src/scenario.schema.json). Editors use it to complete and check scenario files.
    #[arg(long, conflicts_with = "which")]
    pub schema: bool,
}

impl ScenarioArgs {
    pub fn run(self) -> Result<i32, Failure> {
        if self.schema {
            print!("{}", crate::scenario::schema::scenario_schema_text());
            return Ok(0);
        }
        print!(
            "{}",
            match self.which {
                Some(Embedded::ExampleA) => EXAMPLE_A,
                Some(Embedded::ExampleB) => EXAMPLE_B,
                None =>
                    return Err(bad_input(
                        "cavoid scenario: name an example or pass --schema"
                    )),
            }
        );
        Ok(0)
    }
}
