//! Where a command's results go, checked before the work that produces them: an output path
//! never names one of the command's inputs, and it (or the corpus directory) takes files.

use super::exit::{bad_input, Failure};
use super::output;
use std::path::Path;

/// Refuse an output path that names one of the command's input files (by file identity, see
/// [`crate::atomic::overwrites`]): a result never replaces what it was computed from.
pub(crate) fn refuse_overwriting(out: &Path, flag: &str, inputs: &[&Path]) -> Result<(), Failure> {
    match inputs.iter().find(|i| crate::atomic::overwrites(out, i)) {
        Some(i) => Err(bad_input(format!(
            "{flag} {} is the input file {}: refusing to write over it (choose another path)",
            out.display(),
            i.display()
        ))),
        None => Ok(()),
    }
}

/// An output file given by `flag`: not one of `inputs`, and writable.
pub(crate) fn check_output(out: &Path, flag: &str, inputs: &[&Path]) -> Result<(), Failure> {
    refuse_overwriting(out, flag, inputs)?;
    output::check_writable(out)
        .map_err(|e| bad_input(format!("cannot write {}: {e}", out.display())))
}

/// The directory `--corpus` where a confirmed violation is saved takes files (unless
/// `--no-save`): a long search must not find a counterexample it cannot keep.
pub(crate) fn check_corpus(dir: &Path) -> Result<(), Failure> {
    crate::atomic::check_dir_writable(dir).map_err(|e| {
        bad_input(format!(
            "cannot write into {} (--corpus; or --no-save): {e}",
            dir.display()
        ))
    })
}
