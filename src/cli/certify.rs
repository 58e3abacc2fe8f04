//! `cavoid certify`: the hypothesis ledger of Theorem 5.1 (Corollary 5.1 when Delta = 0) in
//! interval arithmetic and, with `--attack`, the falsifier against a certified design.

use super::args::{parse_seed, VariantArg};
use super::exit::{bad_input, Failure};
use super::input::read_case;
use super::report::attack::{contradiction_line, print_attack};
use super::report::certificate::print_certificate;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CertifyArgs {
    /// Scenario file (JSON), `example-a` / `example-b`, or a planted case / corpus entry.
    pub scenario: String,
    /// One JSON object (`ledger`, `derivation_steps`, `all_hold`, `not_holding`, ...) instead
    /// of the table (with --attack, the attack report under "attack").
    #[arg(long)]
    pub json: bool,
    /// The full ledger as a table, one row per hypothesis and agent (as in --json), instead of
    /// the verdict, the entries that do not hold and the rest grouped by hypothesis.
    #[arg(long, short)]
    pub verbose: bool,
    /// Lipschitz constant for Theorem 5.1: the paper's (7), the certified tight one, or both.
    #[arg(long, value_enum, default_value = "paper")]
    pub variant: VariantArg,
    /// If certified, attack the design with the falsifier (CMA-ES) in theorem mode: initial
    /// separation >= R, speeds <= eta, |d_ij| <= Delta, continuous loop; BUDGET simulations
    /// split evenly over properties (separation, input bound, V) x sensing errors (knots,
    /// farther, lyapunov_ascent; the file's own when Delta = 0).
    #[arg(long, value_name = "BUDGET", num_args = 0..=1, default_missing_value = "200")]
    pub attack: Option<u64>,
    /// Seed of the attack (each run's seed is derived from it), 0..=2^64-1.
    #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: u64,
    /// Where the attack saves a confirmed violation (replayed by cargo test).
    #[arg(long, default_value = "corpus/counterexamples")]
    pub corpus: PathBuf,
}

impl CertifyArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let CertifyArgs {
            scenario,
            json,
            verbose,
            variant,
            attack,
            seed,
            corpus,
        } = self;
        if attack == Some(0) {
            return Err(bad_input("--attack must be >= 1 simulation, got 0"));
        }
        let (case, _) = read_case(&scenario)?;
        case.scenario.validate().map_err(bad_input)?;
        let sys = case
            .system_or_why()
            .map_err(|why| bad_input(format!("{scenario}: {why}")))?;
        let spinner = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new_spinner();
            b.set_message(format!(
                "certifying the ledger of {} agents (each distinct objective once)",
                sys.n_agents()
            ));
            b.enable_steady_tick(std::time::Duration::from_millis(120));
            b
        });
        let rep = crate::certify::certify(&sys, variant.variant());
        if let Some(b) = spinner {
            b.finish_and_clear();
        }
        let Some(budget) = attack else {
            if json {
                println!("{}", serde_json::to_string(&rep).expect("serializable"));
            } else {
                print_certificate(&rep, verbose);
            }
            return Ok(if rep.all_hold { 0 } else { 1 });
        };
        let report = if rep.all_hold {
            Some(
                crate::attack::attack(&case.scenario, budget, seed, Some(&corpus))
                    .map_err(bad_input)?,
            )
        } else {
            None
        };
        // Proved contradictions and unproved f64 violations both exit 1; only the proved ones
        // are reported as counterexamples to Theorem 5.1.
        let contradictions = report.as_ref().map_or(0, |r| r.contradictions + r.unproved);
        if json {
            let mut v = serde_json::to_value(&rep).expect("serializable");
            v["attack"] = serde_json::to_value(&report).expect("serializable");
            println!("{v}");
        } else {
            print_certificate(&rep, verbose);
            match &report {
                Some(r) => print_attack(r),
                None => println!(
                    "\nattack skipped: the design is not certified, so nothing is claimed to attack"
                ),
            }
        }
        if json && contradictions > 0 {
            for r in report.iter().flat_map(|r| &r.runs) {
                if let Some(line) = contradiction_line(r) {
                    eprintln!("{line}");
                }
            }
        }
        let unsaved: Vec<&crate::attack::AttackRun> = report
            .iter()
            .flat_map(|r| &r.runs)
            .filter(|r| r.save_error.is_some())
            .collect();
        if !unsaved.is_empty() {
            if !json {
                println!("\nthe contradictions, not saved:");
                for r in &unsaved {
                    println!(
                        "{}",
                        serde_json::to_string_pretty(&r.unsaved).expect("serializable")
                    );
                }
            }
            return Err(Failure {
                code: crate::error::EXIT_NOT_SAVED,
                message: format!(
                    "{}; the counterexample is printed on standard output",
                    unsaved
                        .iter()
                        .filter_map(|r| r.save_error.as_deref())
                        .collect::<Vec<_>>()
                        .join("; ")
                ),
            });
        }
        Ok(if rep.all_hold && contradictions == 0 {
            0
        } else {
            1
        })
    }
}
