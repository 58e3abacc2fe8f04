//! Where a confirmed violation goes: into the corpus in the fuzz suite's format, or kept whole
//! with the reason when it cannot be saved.

use super::Found;
use crate::fuzzing::Target;

/// Where a counterexample ended up: saved into the corpus, or kept whole with the reason the
/// save failed (a full disk): never dropped.
pub type Kept = (
    Option<std::path::PathBuf>,
    Option<String>,
    Option<Box<Found>>,
);

/// [`save`] into `dir` (None: not asked to save), keeping the finding when the save fails.
pub fn save_or_keep(dir: Option<&std::path::Path>, found: &Found) -> Kept {
    match dir.map(|d| (d, save(d, found))) {
        None => (None, None, None),
        Some((_, Ok(p))) => (Some(p), None, None),
        Some((d, Err(e))) => (
            None,
            Some(format!(
                "cannot save the counterexample into {}: {e}",
                d.display()
            )),
            Some(Box::new(found.clone())),
        ),
    }
}

/// Write a confirmed violation into `dir` (= corpus/counterexamples) in the fuzz suite's format:
/// `falsify-<hash>.bin` (the candidate's cube coordinates, little-endian f64) and
/// `falsify-<hash>.json` (a [`crate::fuzzing::CorpusEntry`] with the case and the violation), both
/// written atomically. Returns the JSON path.
pub fn save(dir: &std::path::Path, found: &Found) -> std::io::Result<std::path::PathBuf> {
    use crate::fuzzing::corpus::{content_hash, write_entry};
    use crate::fuzzing::{CorpusEntry, ExpectedVerdict};
    let raw: Vec<u8> = found.x.iter().flat_map(|v| v.to_le_bytes()).collect();
    let case_json = serde_json::to_vec(&found.case).map_err(std::io::Error::other)?;
    let stem = format!("falsify-{}", content_hash(&case_json));
    let entry = CorpusEntry {
        target: Target::Falsify,
        input: format!("{stem}.bin"),
        expected: ExpectedVerdict::Violates,
        violation: Some(found.violation.clone()),
        stress: found.case.stress,
        case: found.case.clone(),
        validation: None,
    };
    write_entry(dir, &raw, &entry)
}
