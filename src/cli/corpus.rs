//! `cavoid corpus add` and `cavoid corpus show`: the counterexample corpus
//! (corpus/counterexamples/) and the fuzzer artifacts it is made from.

use super::exit::{bad_input, Failure};
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum CorpusCommand {
    /// Decode a fuzzer artifact, confirm its violation with a refined integrator, and save the raw
    /// input and its JSON rendering (atomically). Exit 0 if added, 1 if it does not violate or
    /// does not survive confirmation, 2 on bad input.
    Add {
        artifact: PathBuf,
        /// adversarial_noise, adversarial_init, or `planted:<stress mode>` (e.g. planted:theta_wrong_sign).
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

impl CorpusCommand {
    pub fn run(self) -> Result<i32, Failure> {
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
        match self {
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
                        case.system_or_why().err().unwrap_or_default()
                    ))
                })?;
                println!(
                    "{}",
                    serde_json::to_string_pretty(
                        &serde_json::json!({ "case": case, "violations": v })
                    )
                    .expect("serializable")
                );
                Ok(if v.is_empty() { 0 } else { 1 })
            }
        }
    }
}
