//! `cavoid check`: validate a scenario and evaluate the design conditions in f64 (not a
//! certificate).

use super::exit::{bad_input, Failure};
use super::input::read_scenario;
use super::report::checks::print_checks;
use crate::check;
use std::io::Write as _;

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    pub scenario: String,
    #[arg(long)]
    pub json: bool,
}

impl CheckArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let CheckArgs { scenario, json } = self;
        let (s, _) = read_scenario(&scenario)?;
        let sys = s.validate().map_err(bad_input)?;
        let checks = check::numeric_checks(&sys);
        if json {
            // Streamed (no JSON tree in memory: a million agents have three checks each).
            #[derive(serde::Serialize)]
            struct Out<'a> {
                valid: bool,
                design_checks_f64: &'a [check::Check],
            }
            let mut w = std::io::BufWriter::new(std::io::stdout().lock());
            serde_json::to_writer(
                &mut w,
                &Out {
                    valid: true,
                    design_checks_f64: &checks,
                },
            )
            .map_err(std::io::Error::from)
            .and_then(|_| writeln!(w).and_then(|_| w.flush()))
            .map_err(|e| bad_input(format!("cannot write to stdout: {e}")))?;
        } else {
            println!(
                "{}: valid scenario ({} agents, n = {})",
                scenario,
                sys.n_agents(),
                sys.n()
            );
            print_checks(&checks);
        }
        Ok(0)
    }
}
