//! The corpus format: `corpus/<target>/<name>` raw seed inputs (expected to pass), and
//! `corpus/counterexamples/<target>-<hash>.{bin,json}`: the raw input and its JSON rendering
//! (scenario, stress, violation, expected verdict), both written atomically.

use super::case::{decode, Case, Target};
use super::oracle::{check, confirm, Violation};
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
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        path.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

/// Why an input was not added.
#[derive(Debug, thiserror::Error)]
pub enum AddError {
    #[error("the input does not decode to a case for target {0}")]
    Undecodable(&'static str),
    #[error("no violation: the case passes (nothing to add)")]
    NoViolation,
    #[error("the candidate violation did not survive confirmation (refined integrator): {0:?}")]
    Unconfirmed(Violation),
    #[error("io: {0}")]
    Io(#[from] std::io::Error),
}

/// Decode, simulate, confirm, and save a counterexample into `dir` (= corpus/counterexamples).
pub fn add_counterexample(
    dir: &Path,
    target: Target,
    data: &[u8],
) -> Result<(PathBuf, CorpusEntry), AddError> {
    let case = decode(target, data).ok_or(AddError::Undecodable(target.name()))?;
    let (_, vs) = check(&case).ok_or(AddError::Undecodable(target.name()))?;
    let first = vs.first().cloned().ok_or(AddError::NoViolation)?;
    let confirmed = confirm(&case, &first).ok_or(AddError::Unconfirmed(first.clone()))?;
    let _ = confirmed;
    let stem = format!("{}-{}", target.stem(), content_hash(data));
    let bin = dir.join(format!("{stem}.bin"));
    let entry = CorpusEntry {
        target,
        input: format!("{stem}.bin"),
        expected: ExpectedVerdict::Violates,
        violation: Some(first),
        stress: case.stress,
        case,
    };
    write_atomic(&bin, data)?;
    let json = dir.join(format!("{stem}.json"));
    write_atomic(
        &json,
        (serde_json::to_string_pretty(&entry).expect("serializable") + "\n").as_bytes(),
    )?;
    Ok((json, entry))
}
