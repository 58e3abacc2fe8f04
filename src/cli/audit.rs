//! `cavoid audit` (and `cavoid` with no command): simulate a scenario (default: the embedded
//! Example A), certify it, and write figures, summary.json and certificate.json.

use super::args::RunArgs;
use super::exit::{bad_input, verdict, Failure};
use super::input::{read_scenario, EXAMPLE_A};
use super::out_dir::{prepare_out_dir, write_outputs};
use super::report::{certificate::print_certificate, summary::print_summary};
use super::{output, simulation};
use crate::check;
use crate::scenario::Scenario;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct AuditArgs {
    /// Scenario file (JSON); default: the paper's Example A.
    pub scenario: Option<PathBuf>,
    #[command(flatten)]
    pub run: RunArgs,
    /// Output directory.
    #[arg(long, default_value = "cavoid-out")]
    pub out: PathBuf,
}

impl Default for AuditArgs {
    /// The audit `cavoid` runs with no command.
    fn default() -> Self {
        AuditArgs {
            scenario: None,
            run: RunArgs::default(),
            out: PathBuf::from("cavoid-out"),
        }
    }
}

impl AuditArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let AuditArgs {
            scenario,
            run: args,
            out,
        } = self;
        let (mut s, source) = match scenario {
            Some(ref p) => read_scenario(&p.to_string_lossy())?,
            None => (
                Scenario::from_json(EXAMPLE_A).map_err(bad_input)?,
                "paper Example A (embedded)".to_string(),
            ),
        };
        args.apply_overrides(&mut s);
        let sys = s.validate().map_err(bad_input)?;
        prepare_out_dir(&out, scenario.as_deref())?;
        let mut r = simulation::run(&sys, None, true)?;
        if !args.every_pair {
            r.summary.keep_closest_pairs(crate::sim::PAIR_TABLE_ROWS);
        }
        let checks = check::numeric_checks(&sys);
        println!("cavoid audit: {source}\n");
        print_summary(&r.summary);
        println!();
        let cert = crate::certify::certify(&sys, cavoid_proofs::Variant::Both);
        print_certificate(&cert);
        let mut files = write_outputs(&out, &sys, &r, &checks, &source)?;
        let p = out.join("certificate.json");
        output::write_atomic(
            &p,
            serde_json::to_string_pretty(&cert)
                .expect("serializable")
                .as_bytes(),
        )
        .map_err(|e| bad_input(format!("cannot write {}: {e}", p.display())))?;
        files.push(p);
        println!("\nwrote:");
        for f in files {
            println!("  {}", f.display());
        }
        Ok(verdict(&r.summary))
    }
}
