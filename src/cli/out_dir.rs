//! The directory `--out <dir>` of `audit` and `simulate`: checked before the run, then
//! summary.json and the figures written into it.

use super::exit::{bad_input, Failure};
use super::figures::{self, FIGURE_MAX_AGENTS};
use super::output;
use super::preflight::refuse_overwriting;
use super::simulation::Run;
use crate::check;
use crate::scenario::System;
use std::path::{Path, PathBuf};

/// The files `--out <dir>` of `simulate` and `audit` may write.
const OUT_DIR_FILES: [&str; 5] = [
    "summary.json",
    "trajectories.svg",
    "distances.svg",
    "lyapunov.svg",
    "certificate.json",
];

/// Create the output directory and check that it takes files, before a long run.
pub(crate) fn prepare_out_dir(dir: &Path, input: Option<&Path>) -> Result<(), Failure> {
    if let Some(input) = input {
        for f in OUT_DIR_FILES {
            refuse_overwriting(&dir.join(f), "--out", &[input])?;
        }
    }
    std::fs::create_dir_all(dir)
        .and_then(|_| output::check_writable(&dir.join("summary.json")))
        .map_err(|e| bad_input(format!("cannot write into {}: {e}", dir.display())))
}

/// Write summary.json (the summary, the f64 design checks, the scenario's source) and the
/// figures the run's frames allow into `dir`; returns the files written.
pub(crate) fn write_outputs(
    dir: &Path,
    sys: &System,
    r: &Run,
    checks: &[check::Check],
    source: &str,
) -> Result<Vec<PathBuf>, Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| bad_input(format!("cannot create {}: {e}", dir.display())))?;
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), Failure> {
        let p = dir.join(name);
        output::write_atomic(&p, bytes)
            .map_err(|e| bad_input(format!("cannot write {}: {e}", p.display())))?;
        written.push(p);
        Ok(())
    };
    let doc = serde_json::json!({
        "scenario_source": source,
        "summary": r.summary,
        "design_checks_f64": checks,
    });
    put(
        "summary.json",
        serde_json::to_string_pretty(&doc)
            .expect("serializable")
            .as_bytes(),
    )?;
    let frames = &r.frames.frames;
    if sys.n_agents() <= FIGURE_MAX_AGENTS && !frames.is_empty() {
        let marker = (sys.horizon() / 240.0).max(sys.step());
        let t = figures::trajectories(sys, frames, marker)
            .map_err(|e| bad_input(format!("figure: {e}")))?;
        put("trajectories.svg", t.as_bytes())?;
        if frames[0].pair_distances.len() == sys.n_agents() * (sys.n_agents() - 1) / 2 {
            let d =
                figures::distances(sys, frames).map_err(|e| bad_input(format!("figure: {e}")))?;
            put("distances.svg", d.as_bytes())?;
        }
    }
    if !frames.is_empty() {
        let v = figures::lyapunov(frames).map_err(|e| bad_input(format!("figure: {e}")))?;
        put("lyapunov.svg", v.as_bytes())?;
    }
    Ok(written)
}
