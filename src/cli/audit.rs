//! `cavoid audit` (and `cavoid` with no command): simulate a scenario (default: the embedded
//! Example A), certify it, and write figures, summary.json and certificate.json.

use super::args::RunArgs;
use super::exit::{bad_input, verdict, Failure};
use super::input::{read_scenario, EXAMPLE_A};
use super::out_dir::{prepare_out_dir, write_outputs};
use super::report::{certificate, summary};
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
    /// The full hypothesis ledger, one row per hypothesis and agent, after the whole summary
    /// (the default: both verdicts first, then the entries that do not hold, then the rest).
    #[arg(long, short)]
    pub verbose: bool,
}

impl Default for AuditArgs {
    /// The audit `cavoid` runs with no command.
    fn default() -> Self {
        AuditArgs {
            scenario: None,
            run: RunArgs::default(),
            out: PathBuf::from("cavoid-out"),
            verbose: false,
        }
    }
}

impl AuditArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let AuditArgs {
            scenario,
            run: args,
            out,
            verbose,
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
        let mut r = simulation::run(&sys, None, 1, true)?;
        if !args.every_pair {
            r.summary.keep_closest_pairs(crate::sim::PAIR_TABLE_ROWS);
        }
        let checks = check::numeric_checks(&sys);
        let cert = crate::certify::certify(&sys, cavoid_proofs::Variant::Both);
        println!("cavoid audit: {source}\n");
        if verbose {
            summary::print_summary(&r.summary);
            println!();
            certificate::print_full(&cert);
        } else {
            summary::print_verdict(&r.summary);
            certificate::print_verdict(&cert);
            println!();
            summary::print_summary(&r.summary);
            certificate::print_rest(&cert);
        }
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
