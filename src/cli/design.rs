//! `cavoid design`: choose epsilon, r, h and the alpha budget for physical specifications and
//! write a scenario that `certify` accepts.

use super::args::VariantArg;
use super::exit::{bad_input, Failure};
use super::output;
use super::preflight::check_output;
use super::report::design::print_design;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct DesignArgs {
    /// Specification file (JSON): a scenario without avoidance_radius, h, epsilon, alpha,
    /// beta, mu_bar, gamma; per agent sigma, delta and target of (17) directly.
    pub spec: PathBuf,
    #[arg(long, value_enum, default_value = "paper")]
    pub variant: VariantArg,
    /// Write the scenario here (default: stdout).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl DesignArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let DesignArgs { spec, variant, out } = self;
        let text = std::fs::read_to_string(&spec)
            .map_err(|e| bad_input(format!("cannot read {}: {e}", spec.display())))?;
        // Where the result goes is checked before the synthesis (which can take a minute).
        if let Some(p) = &out {
            check_output(p, "--out", &[&spec])?;
        }
        let spec: crate::design::DesignSpec =
            crate::scenario::from_json_object(&text, "a design specification")
                .map_err(|e| bad_input(format!("{}: design spec JSON: {e}", spec.display())))?;
        let syn = match crate::design::synthesize(&spec, variant.variant()) {
            Ok(s) => s,
            Err(crate::design::DesignError::Input(e)) => return Err(bad_input(e)),
            Err(e) => {
                return Err(Failure {
                    code: 1,
                    message: e.to_string(),
                })
            }
        };
        let json = syn.scenario.to_json_pretty() + "\n";
        print_design(&syn);
        match out {
            Some(p) => output::write_atomic(&p, json.as_bytes())
                .map_err(|e| bad_input(format!("cannot write {}: {e}", p.display())))?,
            None => print!("{json}"),
        }
        Ok(if syn.all_hold { 0 } else { 1 })
    }
}
