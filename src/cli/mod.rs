//! The `cavoid` command-line tool. Exit codes: 0 ok, 1 a checked property failed, 2 bad input,
//! 3 numerical breakdown, 4 nothing checked, 5 a counterexample not saved (printed instead).

pub mod args;
pub mod bracket;
pub mod bracket_figure;
pub mod exit;
pub mod falsify;
pub mod figures;
pub mod input;
pub mod merge;
mod out_dir;
pub mod output;
mod preflight;
mod report;
mod simulation;
pub mod sweep;

pub use args::{MethodArg, ModeArg, RunArgs, VariantArg};
pub use exit::Failure;
pub use input::{EXAMPLE_A, EXAMPLE_B};

use crate::check;
use crate::scenario::Scenario;
use args::parse_seed;
use clap::{Parser, Subcommand, ValueEnum};
use exit::{bad_input, verdict};
use input::{read_case, read_scenario, why_no_system};
use out_dir::{prepare_out_dir, write_outputs};
use preflight::{check_output, refuse_overwriting};
use report::attack::{contradiction_line, print_attack};
use report::certificate::print_certificate;
use report::checks::print_checks;
use report::design::print_design;
use report::summary::print_summary;
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(
    name = "cavoid",
    version,
    about = "Prove and break cooperative collision-avoidance controllers",
    long_about = "cavoid simulates the decentralized avoidance law of 'Lyapunov-Based Cooperative Avoidance \
Control for Multiple Lagrangian Systems with Bounded Sensing Uncertainties' (equations (1)-(6), (14), (16), (17)) \
and checks whether agents keep their separation r.\n\nWith no command it runs the default audit: the paper's \
Example A (embedded), with figures and a JSON summary written to cavoid-out/.\n\nExit codes: 0 ok, 1 a checked \
property failed (separation >= r or |u_i| <= mu_i), 2 bad input (the message names the field and the constraint), \
3 numerical breakdown of an accepted scenario (nothing decided; also an integrator that cannot make progress), \
4 nothing was checked (e.g. no simulation completed within falsify's time limit: not a pass), 5 a counterexample \
was found but could not be saved (it is printed on standard output instead), 130 interrupted.\n\nOutput files are written \
atomically (temporary file + rename); `-` is stdout; devices and FIFOs are written through; an output path that \
is one of the command's input files is refused.",
    after_help = "Examples:\n  cavoid                                  # audit of Example A -> cavoid-out/\n  cavoid simulate scenarios/paper_example_b.json --json\n  cavoid simulate my.json --mode sampled --seed 7 --trace run.csv\n  cavoid scenario example-a > my.json    # start a scenario from the paper's"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate a scenario (default: the embedded Example A), write figures and summary.json.
    Audit {
        /// Scenario file (JSON); default: the paper's Example A.
        scenario: Option<PathBuf>,
        #[command(flatten)]
        run: RunArgs,
        /// Output directory.
        #[arg(long, default_value = "cavoid-out")]
        out: PathBuf,
    },
    /// Simulate a scenario and report its summary (text, or JSON with --json).
    Simulate {
        /// Scenario file (JSON), or `example-a` / `example-b` for the embedded paper examples.
        scenario: String,
        #[command(flatten)]
        run: RunArgs,
        /// Also write figures (SVG) and summary.json to this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write a CSV trace of every sample (t, q, q_dot, u, V, pair distances).
        #[arg(long, value_name = "FILE.csv")]
        trace: Option<PathBuf>,
        /// Print the summary as one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Validate a scenario and evaluate the design conditions in f64 (not a certificate).
    Check {
        scenario: String,
        #[arg(long)]
        json: bool,
    },
    /// Certify the hypothesis ledger of Theorem 5.1 (Corollary 5.1 when Delta = 0) with interval
    /// arithmetic: every relation the proof uses (gains of law (4), theta dominance, Lemma 4.1,
    /// (i)-(iii), Properties 2.1/2.2/4.1/4.2, the input bound) and the file's hypotheses (initial
    /// state, sensing bound |d| <= Delta, continuous loop). The paper's intermediate derivation
    /// steps are reported separately. Exit 0 exactly when every hypothesis holds, i.e. the theorem
    /// applies to this design and this file; 1 if any fails or is undecided; 2 on bad input. With
    /// --attack, a certified design is then attacked with the falsifier inside the theorem's
    /// hypotheses; exit 1 on a confirmed violation (a contradiction, saved to --corpus).
    Certify {
        /// Scenario file (JSON), `example-a` / `example-b`, or a planted case / corpus entry.
        scenario: String,
        /// One JSON object (`ledger`, `derivation_steps`, `all_hold`, `not_holding`, ...) instead
        /// of the table (with --attack, the attack report under "attack").
        #[arg(long)]
        json: bool,
        /// Lipschitz constant for Theorem 5.1: the paper's (7), the certified tight one, or both.
        #[arg(long, value_enum, default_value = "paper")]
        variant: VariantArg,
        /// If certified, attack the design with the falsifier (CMA-ES) in theorem mode: initial
        /// separation >= R, speeds <= eta, |d_ij| <= Delta, continuous loop; BUDGET simulations
        /// split evenly over properties (separation, input bound, V) x sensing errors (knots,
        /// farther, lyapunov_ascent; the file's own when Delta = 0).
        #[arg(long, value_name = "BUDGET", num_args = 0..=1, default_missing_value = "200")]
        attack: Option<u64>,
        /// Seed of the attack (each run's seed is derived from it), 0..=2^64-1.
        #[arg(long, default_value_t = 0, allow_hyphen_values = true, value_parser = parse_seed)]
        seed: u64,
        /// Where the attack saves a confirmed violation (replayed by cargo test).
        #[arg(long, default_value = "corpus/counterexamples")]
        corpus: PathBuf,
    },
    /// Choose epsilon, r, h and the largest alpha budget satisfying Theorem 5.1 (Corollary 5.1
    /// when Delta = 0) for physical specifications, and write a scenario that `certify` accepts.
    Design {
        /// Specification file (JSON): a scenario without avoidance_radius, h, epsilon, alpha,
        /// beta, mu_bar, gamma; per agent sigma, delta and target of (17) directly.
        spec: PathBuf,
        #[arg(long, value_enum, default_value = "paper")]
        variant: VariantArg,
        /// Write the scenario here (default: stdout).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print an embedded scenario (a starting point for your own).
    Scenario { which: Embedded },
    /// Manage the counterexample corpus (corpus/counterexamples/).
    #[command(subcommand)]
    Corpus(CorpusCommand),
    /// Search for a separation (or input-bound, or V-rate) violation by minimizing robustness
    /// over initial conditions, targets and sensing errors (random / CMA-ES / local). Exit 0 if
    /// none is found within the budget, 1 if a confirmed violation is found (and saved to the
    /// corpus), 2 on bad input, 3 if every simulation broke down, 4 if no simulation completed
    /// (nothing was checked), 5 if the violation could not be saved (it is printed instead).
    Falsify(falsify::FalsifyArgs),
    /// Bracket one hypothesis of Theorem 5.1 between its certified bound (bisection on certify
    /// verdicts) and the first confirmed separation / collision violation the falsifier finds
    /// (scan + bisection over values, a stated budget and seed per value; the counterexample is
    /// saved to --corpus and replayed by cargo test). Text table, --json, --svg. Exit 0 when the
    /// bracket is computed (whether or not a violation was found), 1 on a confirmed violation
    /// at a certified value (a contradiction), 2 on bad input or an inapplicable hypothesis, 5
    /// if its counterexample could not be saved (it is printed instead, `falsified.unsaved`).
    Bracket(bracket::BracketArgs),
    /// Merge the JSON results (`falsify --out`) of the shards of one sweep. The files must be
    /// shards of one sweep (same scenario and box, method, property, budget, seed, time limit,
    /// shard count N), each shard once, with counts a search can produce; exit 2 otherwise.
    /// Exit 1 if a shard found a confirmed violation, 0 if none did, 4 if the shards simulated
    /// nothing.
    Merge(merge::MergeArgs),
}

#[derive(Subcommand, Debug)]
pub enum CorpusCommand {
    /// Decode a fuzzer artifact, confirm its violation with a refined integrator, and save the raw
    /// input and its JSON rendering (atomically). Exit 0 if added, 1 if it does not violate or
    /// does not survive confirmation, 2 on bad input.
    Add {
        artifact: PathBuf,
        /// adversarial_noise, adversarial_init, or planted:<stress mode> (e.g. planted:theta_wrong_sign).
        #[arg(long)]
        target: String,
        /// The law the fuzzer attacked (its CAVOID_CONTROLLER): paper, orca, cbf or a JSON
        /// controller object.
        #[arg(long, default_value = "paper")]
        controller: String,
        #[arg(long, default_value = "corpus/counterexamples")]
        dir: PathBuf,
    },
    /// Decode an input and print its case and verdict as JSON (no files written).
    Show {
        input: PathBuf,
        #[arg(long)]
        target: String,
        /// As for `add`.
        #[arg(long, default_value = "paper")]
        controller: String,
    },
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Embedded {
    ExampleA,
    ExampleB,
}

fn corpus_command(c: CorpusCommand) -> Result<i32, Failure> {
    use crate::fuzzing::{corpus, decode, Target};
    let parse_target = |t: &str| {
        Target::from_name(t).ok_or_else(|| {
            let modes: Vec<String> = crate::fuzzing::Stress::BROKEN
                .iter()
                .map(|s| format!("planted:{}", serde_json::to_value(s).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()))
                .collect();
            bad_input(format!(
                "--target must be adversarial_noise, adversarial_init or planted:<stress mode> ({}), got {t}",
                modes.join(", ")
            ))
        })
    };
    let parse_law = |v: &str| {
        crate::fuzzing::targets::parse_controller(v)
            .map_err(|e| bad_input(format!("--controller: {e}")))
    };
    match c {
        CorpusCommand::Add {
            artifact,
            target,
            controller,
            dir,
        } => {
            let t = parse_target(&target)?;
            let law = parse_law(&controller)?;
            let data = std::fs::read(&artifact)
                .map_err(|e| bad_input(format!("cannot read {}: {e}", artifact.display())))?;
            match corpus::add_counterexample(&dir, t, &law, &data) {
                Ok((path, entry)) => {
                    println!(
                        "added {} ({:?} mode): {}",
                        path.display(),
                        entry.stress,
                        entry
                            .violation
                            .as_ref()
                            .map_or("no violation".to_string(), |v| v.to_string())
                    );
                    Ok(0)
                }
                Err(corpus::AddError::Io(e)) => Err(bad_input(format!(
                    "cannot write into {}: {e}",
                    dir.display()
                ))),
                Err(corpus::AddError::Undecodable(_)) => Err(bad_input(format!(
                    "{} does not decode to a case for {target}",
                    artifact.display()
                ))),
                Err(corpus::AddError::Invalid(e)) => Err(bad_input(format!(
                    "{}: the case it decodes to is not valid with --controller {controller}: {e}",
                    artifact.display()
                ))),
                Err(e) => Err(Failure {
                    code: 1,
                    message: e.to_string(),
                }),
            }
        }
        CorpusCommand::Show {
            input,
            target,
            controller,
        } => {
            let t = parse_target(&target)?;
            let law = parse_law(&controller)?;
            let data = std::fs::read(&input)
                .map_err(|e| bad_input(format!("cannot read {}: {e}", input.display())))?;
            let case = decode(t, &data)
                .ok_or_else(|| {
                    bad_input(format!(
                        "{} does not decode to a case for {target}",
                        input.display()
                    ))
                })?
                .with_controller(law);
            let (_, v) = crate::fuzzing::check(&case).ok_or_else(|| {
                bad_input(format!(
                    "{}: the case it decodes to is not valid with --controller {controller}: {}",
                    input.display(),
                    why_no_system(&case)
                ))
            })?;
            println!(
                "{}",
                serde_json::to_string_pretty(&serde_json::json!({ "case": case, "violations": v }))
                    .expect("serializable")
            );
            Ok(if v.is_empty() { 0 } else { 1 })
        }
    }
}

/// Run the CLI; returns the process exit code.
pub fn main_with(cli: Cli) -> i32 {
    match dispatch(cli) {
        Ok(code) => code,
        Err(f) => {
            eprintln!("cavoid: {}", f.message);
            f.code
        }
    }
}

fn dispatch(cli: Cli) -> Result<i32, Failure> {
    let command = cli.command.unwrap_or(Command::Audit {
        scenario: None,
        run: RunArgs::default(),
        out: PathBuf::from("cavoid-out"),
    });
    match command {
        Command::Audit {
            scenario,
            run: args,
            out,
        } => {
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
        Command::Simulate {
            scenario,
            run: args,
            out,
            trace,
            json,
        } => {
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
                    output::CsvTrace::create(p, sys.n, sys.n_agents())
                        .map_err(|e| bad_input(format!("cannot create {}: {e}", p.display())))?,
                ),
                None => None,
            };
            let mut r = simulation::run(&sys, csv.as_mut(), out.is_some())?;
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
        Command::Check { scenario, json } => {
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
                    sys.n
                );
                print_checks(&checks);
            }
            Ok(0)
        }
        Command::Certify {
            scenario,
            json,
            variant,
            attack,
            seed,
            corpus,
        } => {
            if attack == Some(0) {
                return Err(bad_input("--attack must be >= 1 simulation, got 0"));
            }
            let (case, _) = read_case(&scenario)?;
            case.scenario.validate().map_err(bad_input)?;
            let sys = case
                .system()
                .ok_or_else(|| bad_input(format!("{scenario}: {}", why_no_system(&case))))?;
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
                    print_certificate(&rep);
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
            let contradictions = report.as_ref().map_or(0, |r| r.contradictions);
            if json {
                let mut v = serde_json::to_value(&rep).expect("serializable");
                v["attack"] = serde_json::to_value(&report).expect("serializable");
                println!("{v}");
            } else {
                print_certificate(&rep);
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
        Command::Design { spec, variant, out } => {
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
        Command::Corpus(c) => corpus_command(c),
        Command::Falsify(a) => a.run(),
        Command::Bracket(a) => a.run(),
        Command::Merge(a) => a.run(),
        Command::Scenario { which } => {
            print!(
                "{}",
                match which {
                    Embedded::ExampleA => EXAMPLE_A,
                    Embedded::ExampleB => EXAMPLE_B,
                }
            );
            Ok(0)
        }
    }
}
