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
        validation: found
            .validation
            .as_ref()
            .and_then(|v| serde_json::to_value(v).ok()),
    };
    write_entry(dir, &raw, &entry)
}

/// When a confirmed violation is validated ([`crate::validate`]) before it is reported and saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum ValidateWhen {
    /// Where it is cheap: the sampled loop always; the continuous loop up to
    /// [`CHEAP_CONTINUOUS_WORK`] (validated steps to the violation times N^2).
    #[default]
    Auto,
    Always,
    Never,
}

/// The largest continuous-loop replay `auto` validates: (time of the violation / (T_s / 10))
/// N^2, about a second of work.
pub const CHEAP_CONTINUOUS_WORK: f64 = 2e7;

/// Validate `found`'s violation in interval arithmetic (its `validation`), as `when` says.
pub fn validate_found(found: &mut Found, when: ValidateWhen) {
    if when == ValidateWhen::Never {
        return;
    }
    let Some(sys) = found.case.system() else {
        return;
    };
    let n2 = (sys.n_agents() * sys.n_agents()) as f64;
    let work = found.violation.time.max(sys.step()) / (sys.step() / 10.0) * n2;
    let cheap = sys.mode() == crate::scenario::Mode::Sampled || work <= CHEAP_CONTINUOUS_WORK;
    if when == ValidateWhen::Auto && !cheap {
        return;
    }
    found.validation = crate::validate::validate(
        &sys,
        Some(&found.violation),
        &crate::validate::Options::default(),
    )
    .ok();
}
