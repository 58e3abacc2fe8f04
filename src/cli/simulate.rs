//! `cavoid simulate`: simulate a scenario and report its summary (text or JSON), optionally
//! with a CSV trace and the `--out` directory's figures.

use super::args::RunArgs;
use super::exit::{bad_input, verdict, Failure};
use super::input::read_scenario;
use super::out_dir::{prepare_out_dir, write_outputs};
use super::preflight::refuse_overwriting;
use super::report::summary::print_summary;
use super::{output, simulation};
use crate::check;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Scenario file (JSON), or `example-a` / `example-b` for the embedded paper examples.
    pub scenario: String,
    #[command(flatten)]
    pub run: RunArgs,
    /// Also write figures (SVG) and summary.json to this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a CSV trace of every sample (t, q, q_dot, u, V, pair distances).
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// With --trace: write every K-th sample (and the last), K >= 1. In the continuous loop
    /// every written sample ends an integration step, so K is part of the run (the Python
    /// package's `record_every` gives the same bits).
    #[arg(long, value_name = "K", default_value_t = 1, requires = "trace")]
    pub record_every: u64,
    /// Print the summary as one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

impl SimulateArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let SimulateArgs {
            scenario,
            run: args,
            out,
            trace,
            record_every,
            json,
        } = self;
        if record_every == 0 {
            return Err(bad_input("--record-every must be >= 1, got 0"));
        }
        let (mut s, source) = read_scenario(&scenario)?;
        args.apply_overrides(&mut s);
        let sys = s.validate().map_err(bad_input)?;
        if let Some(dir) = &out {
            prepare_out_dir(dir, Some(Path::new(&scenario)))?;
        }
        if let Some(p) = &trace {
            refuse_overwriting(p, "--trace", &[Path::new(&scenario)])?;
        }
        let mut csv = match &trace {
            Some(p) => Some(
                output::CsvTrace::create(p, sys.n(), sys.n_agents())
                    .map_err(|e| bad_input(format!("cannot create {}: {e}", p.display())))?,
            ),
            None => None,
        };
        let mut r = simulation::run(&sys, csv.as_mut(), record_every, out.is_some())?;
        if !args.every_pair {
            r.summary.keep_closest_pairs(crate::sim::PAIR_TABLE_ROWS);
        }
        if let (Some(c), Some(p)) = (csv, &trace) {
            c.finish()
                .map_err(|e| bad_input(format!("cannot write {}: {e}", p.display())))?;
        }
        if let Some(dir) = &out {
            let checks = check::numeric_checks(&sys);
            write_outputs(dir, &sys, &r, &checks, &source)?;
        }
        if json {
            println!(
                "{}",
                serde_json::to_string(&r.summary).expect("serializable")
            );
        } else {
            print_summary(&r.summary);
        }
        Ok(verdict(&r.summary))
    }
}
