//! `cavoid validate`: replay a counterexample (a corpus entry, or the most severe violation of
//! a scenario's run) in interval arithmetic and answer proved / refuted / undecided.

use super::exit::{bad_input, Failure};
use super::input::read_case;
use crate::fuzzing::CorpusEntry;
use crate::validate::{validate, Options, ValidateError, Validation, Verdict};
use std::io::Write as _;

#[derive(clap::Args, Debug)]
#[command(
    long_about = "Replay counterexamples in interval arithmetic (inari, outward rounding) up to \
    the reported violation and answer, for each: proved (the exact closed loop of (2)-(6) and \
    (16), with the recorded sensing errors, violates the property: the enclosure of the distance \
    lies below the threshold at a stated time, of |u_i|/mu_i above 1, or of V(t2) - V(t1) above \
    0), refuted (the enclosure shows the violation does not happen there: the f64 run was an \
    artifact) or undecided (the enclosure straddles the threshold or grew too wide; where and how \
    wide is reported). A FILE is a corpus entry (its recorded violation is validated), or a \
    scenario, planted case, example-a or example-b (the most severe violation of an f64 run is \
    validated). The paper's law on point masses is covered, in both loops.\n\nExit codes: 0 when \
    every claim is proved, 1 when some claim is refuted or undecided (or not covered), 2 on bad \
    input.",
    after_help = "Examples:\n  cavoid validate corpus/counterexamples/planted-sampled_data-24af87dd5c9073a8.json\n  cavoid validate corpus/counterexamples/*.json --json\n  cavoid validate corpus/counterexamples/falsify-0224fc4134a80c57.json --write"
)]
pub struct ValidateArgs {
    /// Corpus entries, scenarios or planted cases.
    #[arg(required = true)]
    pub files: Vec<String>,
    /// One JSON array of {file, validation} (or {file, error}).
    #[arg(long)]
    pub json: bool,
    /// Write each corpus entry's validation into its JSON file (atomically).
    #[arg(long)]
    pub write: bool,
    /// Undecided once a state enclosure is wider than this (m or m/s).
    #[arg(long, default_value_t = 1.0)]
    pub max_width: f64,
    /// Continuous loop: the validated integrator's largest step (s; default: the scenario's
    /// sampling period / 10).
    #[arg(long)]
    pub step: Option<f64>,
    /// With --json: every state enclosure along the replay (`trajectory`: t, q and q_dot as
    /// [lo, hi]), for cross-checks against an independent solver.
    #[arg(long, requires = "json")]
    pub enclosures: bool,
}

impl ValidateArgs {
    pub fn run(self) -> Result<i32, Failure> {
        if !(self.max_width.is_finite() && self.max_width > 0.0) {
            return Err(bad_input(format!(
                "--max-width must be finite and > 0, got {}",
                self.max_width
            )));
        }
        if let Some(h) = self.step {
            if !(h.is_finite() && h > 0.0) {
                return Err(bad_input(format!("--step must be finite and > 0, got {h}")));
            }
        }
        let opts = Options {
            max_width: self.max_width,
            step: self.step,
            record: self.enclosures,
        };
        // Read everything first: bad input stops before any replay.
        let mut inputs = Vec::new();
        for f in &self.files {
            let entry = read_entry(f)?;
            let (case, _) = read_case(f)?;
            let sys = case
                .system_or_why()
                .map_err(|why| bad_input(format!("{f}: {why}")))?;
            if self.write && entry.is_none() {
                return Err(bad_input(format!(
                    "{f}: --write needs a corpus entry (a JSON file with \"case\" and \"violation\")"
                )));
            }
            inputs.push((f.clone(), entry, sys));
        }
        let mut all_proved = true;
        let mut records = Vec::new();
        for (f, entry, sys) in inputs {
            let claim = entry.as_ref().and_then(|e| e.violation.clone());
            let result = validate(&sys, claim.as_ref(), &opts);
            all_proved &= matches!(&result, Ok(v) if v.verdict == Verdict::Proved);
            if self.write {
                if let (Some(mut e), Ok(v)) = (entry, &result) {
                    e.validation = Some(serde_json::to_value(v).map_err(bad_input)?);
                    let text = serde_json::to_string_pretty(&e).map_err(bad_input)? + "\n";
                    crate::atomic::write_atomic(std::path::Path::new(&f), text.as_bytes())
                        .map_err(|err| bad_input(format!("cannot write {f}: {err}")))?;
                }
            }
            if !self.json {
                print_one(&f, &result);
            }
            records.push((f, result));
        }
        if self.json {
            let out: Vec<serde_json::Value> = records
                .iter()
                .map(|(f, r)| match r {
                    Ok(v) => serde_json::json!({ "file": f, "validation": v }),
                    Err(e) => serde_json::json!({ "file": f, "error": e.to_string() }),
                })
                .collect();
            let mut w = std::io::stdout().lock();
            serde_json::to_writer_pretty(&mut w, &out)
                .map_err(std::io::Error::from)
                .and_then(|_| writeln!(w))
                .map_err(|e| bad_input(format!("cannot write to stdout: {e}")))?;
        }
        Ok(if all_proved { 0 } else { 1 })
    }
}

/// The corpus entry in a file, if it is one.
fn read_entry(f: &str) -> Result<Option<CorpusEntry>, Failure> {
    if !std::path::Path::new(f).is_file() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(f).map_err(|e| bad_input(format!("cannot read {f}: {e}")))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad_input(format!("{f}: JSON: {e}")))?;
    if value.get("case").is_none() {
        return Ok(None);
    }
    serde_path_to_error::deserialize(value)
        .map(Some)
        .map_err(|e| {
            bad_input(format!(
                "{f}: corpus entry: {}",
                crate::scenario::path_message(e)
            ))
        })
}

fn print_one(f: &str, r: &Result<Validation, ValidateError>) {
    match r {
        Err(e) => println!("{f}: undecided: {e}"),
        Ok(v) => {
            let what = match (v.pair, v.agent) {
                (Some([i, j]), _) => format!("{:?} of agents {} and {}", v.kind, i + 1, j + 1),
                (_, Some(a)) => format!("{:?} of agent {}", v.kind, a + 1),
                _ => format!("{:?}", v.kind),
            };
            let enc = v
                .enclosure
                .map(|[a, b]| format!(" enclosure [{a}, {b}]"))
                .unwrap_or_default();
            let at =
                v.at.map(|[a, b]| format!(" at t in [{a}, {b}] s"))
                    .unwrap_or_default();
            println!(
                "{f}: {}: {what}, threshold {}{enc}{at} ({:?} loop, {} steps, {:.2} s)",
                v.verdict.as_str(),
                v.threshold,
                v.mode,
                v.steps,
                v.seconds
            );
            if v.verdict != Verdict::Proved {
                println!("  {}", v.reason);
            }
        }
    }
}
