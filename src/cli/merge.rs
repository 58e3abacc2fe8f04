//! `cavoid merge`: combine the JSON results of the shards of one sweep, `falsify --shard` or
//! `bracket --shard`.

use super::exit::{bad_input, outcome_exit, Failure};
use super::report;
use crate::bracket::Bracket;
use crate::falsify::Outcome;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    #[arg(required = true)]
    pub results: Vec<PathBuf>,
    /// Merge an incomplete set of shards (reported as partial, with the missing shards).
    #[arg(long)]
    pub partial: bool,
    #[arg(long)]
    pub json: bool,
}

impl MergeArgs {
    pub fn run(self) -> Result<i32, Failure> {
        let MergeArgs {
            results: files,
            partial,
            json,
        } = self;
        if files.is_empty() {
            return Err(bad_input("merge needs at least one result file"));
        }
        let mut values = Vec::new();
        for f in &files {
            let text = std::fs::read_to_string(f)
                .map_err(|e| bad_input(format!("cannot read {}: {e}", f.display())))?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| bad_input(format!("{}: JSON: {e}", f.display())))?;
            values.push((f.clone(), v));
        }
        // Shards of `cavoid bracket --shard i/N`.
        if values.iter().all(|(_, v)| v.get("hypothesis").is_some()) {
            return merge_brackets(values, json);
        }
        merge_falsify(values, partial, json)
    }
}

/// The shards of `falsify --shard i/N`: the files' JSON values (already read).
fn merge_falsify(
    values: Vec<(PathBuf, serde_json::Value)>,
    partial: bool,
    json: bool,
) -> Result<i32, Failure> {
    let mut parts = Vec::new();
    let mut source = String::new();
    for (f, v) in values {
        let f = &f;
        if v.get("shards").is_some() || v.get("complete").is_some() {
            return Err(bad_input(format!(
                "{} is the output of `cavoid merge`, not a shard's result: merge the shards' own `falsify --out` files",
                f.display()
            )));
        }
        if parts.is_empty() {
            source = v["scenario"].as_str().unwrap_or_default().to_string();
        }
        let o: Outcome = serde_json::from_value(v["outcome"].clone()).map_err(|e| {
            bad_input(format!(
                "{}: not a `cavoid falsify --out` result of this version: {e}",
                f.display()
            ))
        })?;
        parts.push(o);
    }
    let m = crate::falsify::merge(&parts, partial).map_err(|e| bad_input(e.to_string()))?;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "scenario": source,
                "outcome": m.outcome,
                "shards": m.shards,
                "of": m.of,
                "complete": m.complete(),
                "missing": m.missing,
            })
        );
    } else {
        report::falsify::print_merged(&source, &m);
    }
    outcome_exit(&m.outcome, "simulations of the merged shards")
}

/// The shards of `bracket --shard i/N`: the files' JSON values (already read).
fn merge_brackets(values: Vec<(PathBuf, serde_json::Value)>, json: bool) -> Result<i32, Failure> {
    let mut parts = Vec::with_capacity(values.len());
    for (f, v) in values {
        let b: Bracket = serde_json::from_value(v).map_err(|e| {
            bad_input(format!(
                "{}: not a `cavoid bracket --out` result of this version: {e}",
                f.display()
            ))
        })?;
        parts.push(b);
    }
    let b = crate::bracket::merge(&parts).map_err(bad_input)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&b).expect("serializable")
        );
    } else {
        report::bracket::print_merged(&b);
    }
    Ok(if b.contradiction || b.unproved_contradiction {
        1
    } else {
        0
    })
}
