//! `cavoid scenario`: print an embedded paper example (a starting point for a scenario file).

use super::exit::Failure;
use super::input::{EXAMPLE_A, EXAMPLE_B};
use clap::ValueEnum;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Embedded {
    ExampleA,
    ExampleB,
}

#[derive(clap::Args, Debug)]
pub struct ScenarioArgs {
    pub which: Embedded,
}

impl ScenarioArgs {
    pub fn run(self) -> Result<i32, Failure> {
        print!(
            "{}",
            match self.which {
                Embedded::ExampleA => EXAMPLE_A,
                Embedded::ExampleB => EXAMPLE_B,
            }
        );
        Ok(0)
    }
}
