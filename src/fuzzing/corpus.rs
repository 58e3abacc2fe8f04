//! The corpus format: `corpus/<target>/<name>` raw seed inputs (expected to pass), and
//! `corpus/counterexamples/<target>-<hash>.{bin,json}`: the raw input and its JSON rendering
//! (scenario, stress, violation, expected verdict), both written atomically.

use super::case::{decode, Case, Target};
use super::oracle::{check, confirm, Violation};
use crate::scenario::ControllerSpec;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpectedVerdict {
    /// No violation (seeds).
    Passes,
    /// The recorded violation, reproduced bit for bit.
    Violates,
}

/// The JSON rendering of a corpus entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorpusEntry {
    pub target: Target,
    /// File name of the raw input next to this file.
    pub input: String,
    pub expected: ExpectedVerdict,
    /// The confirmed violation (counterexamples).
    pub violation: Option<Violation>,
    /// The broken assumption ("none": theorem mode).
    pub stress: super::case::Stress,
    pub case: Case,
    /// The validated (interval) replay of the violation, as `cavoid validate --json` reports
    /// it (a `validate::Validation`): whether the exact closed loop is proved to violate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<serde_json::Value>,
}

/// FNV-1a, for stable file names.
pub fn content_hash(data: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= b as u64;
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    format!("{h:016x}")
}

pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    crate::atomic::write_atomic(path, bytes)
}

/// Write an entry: the raw input as `dir/<entry.input>` and the JSON next to it (same stem,
/// `.json`), both atomically. Returns the JSON path.
pub(crate) fn write_entry(dir: &Path, raw: &[u8], entry: &CorpusEntry) -> std::io::Result<PathBuf> {
    let bin = dir.join(&entry.input);
    write_atomic(&bin, raw)?;
    let json = bin.with_extension("json");
    let text = serde_json::to_string_pretty(entry).map_err(std::io::Error::other)? + "\n";
    write_atomic(&json, text.as_bytes())?;
    Ok(json)
}

/// Why an input was not added.
#[derive(Debug, thiserror::Error)]
pub enum AddError {
    #[error("the input does not decode to a case for target {0}")]
    Undecodable(&'static str),
    #[error("the decoded case is not valid with this controller: {0}")]
    Invalid(String),
    #[error("no violation: the case passes (nothing to add)")]
    NoViolation,
    #[error("the candidate violation did not survive confirmation (refined integrator): {0}")]
    Unconfirmed(Violation),
    #[error("io: {0}")]
    Io(#[from] std::io::Error),
}

/// Decode, simulate, confirm, and save a counterexample into `dir` (= corpus/counterexamples).
pub fn add_counterexample(
    dir: &Path,
    target: Target,
    controller: &ControllerSpec,
    data: &[u8],
) -> Result<(PathBuf, CorpusEntry), AddError> {
    let case = decode(target, data)
        .ok_or(AddError::Undecodable(target.name()))?
        .with_controller(controller.clone());
    if let Err(e) = case.scenario.validate() {
        return Err(AddError::Invalid(e.to_string()));
    }
    let (_, vs) = check(&case).ok_or(AddError::Undecodable(target.name()))?;
    let first = vs.first().cloned().ok_or(AddError::NoViolation)?;
    let confirmed = confirm(&case, &first).ok_or(AddError::Unconfirmed(first.clone()))?;
    let _ = confirmed;
    let stem = if controller.is_paper() {
        format!("{}-{}", target.stem(), content_hash(data))
    } else {
        // The law's settings are part of the case: hash them with the input.
        let spec = serde_json::to_vec(controller).map_err(std::io::Error::other)?;
        format!(
            "{}-{}-{}",
            target.stem(),
            controller.law_name(),
            content_hash(&[data, &spec[..]].concat())
        )
    };
    let entry = CorpusEntry {
        target,
        input: format!("{stem}.bin"),
        expected: ExpectedVerdict::Violates,
        violation: Some(first),
        stress: case.stress,
        case,
        validation: None,
    };
    let json = write_entry(dir, data, &entry)?;
    Ok((json, entry))
}
