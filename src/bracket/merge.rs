//! Merging the results of the N shards of one bracket.

use super::falsified::{status_of, uninformative};
use super::result::{least_of, ratio_of};
use super::{contradiction, violation_at_certified, AttackSummary, Bracket, Falsified, Probe};
use crate::falsify;

/// Combine the results of the N shards of one bracket (`cavoid bracket --shard i/N`): the same
/// scenario, hypothesis, options and certified side, the same grid of values, each shard once.
/// Each (value, attack) merges with [`falsify::merge`] (which checks that the runs are shards of
/// one sweep); the sides are then read off the merged grid. The counterexample is the first
/// shard's that confirmed a violation at the falsified value.
pub fn merge(parts: &[Bracket]) -> Result<Bracket, String> {
    let overflow = |field: &str| {
        format!(
            "the shards' {field} add up to more than {} (2^64 - 1): the results claim more than any bracket can have done",
            u64::MAX
        )
    };
    let first = parts.first().ok_or("nothing to merge")?;
    let n = first.options.shard.1;
    if n < 2 {
        return Err("result 1 is not a shard of a bracket (run with --shard i/N, N >= 2)".into());
    }
    if n > falsify::MAX_SHARDS {
        return Err(format!(
            "result 1: options.shard's count must be <= {}, got {n} (the file is not a result `cavoid bracket --out` wrote)",
            falsify::MAX_SHARDS
        ));
    }
    let Some(p) = first.hypothesis.parameter() else {
        return Err(format!(
            "result 1: hypothesis {} has no parameter to push (the file is not a result `cavoid bracket --out` wrote)",
            first.hypothesis.name()
        ));
    };
    let mut seen = vec![false; n as usize];
    for (k, b) in parts.iter().enumerate() {
        let mut o = b.options.clone();
        o.shard.0 = first.options.shard.0;
        let same = b.scenario == first.scenario
            && b.hypothesis == first.hypothesis
            && o == first.options
            && b.certified == first.certified
            && b.probes.len() == first.probes.len()
            && b.probes
                .iter()
                .zip(&first.probes)
                .all(|(p, q)| p.value == q.value && p.attacks.len() == q.attacks.len());
        if !same {
            return Err(format!(
                "result {} is not a shard of the same bracket as result 1 (scenario, hypothesis, options, certified side and probed values must agree)",
                k + 1
            ));
        }
        let i = b.options.shard.0;
        if i >= n {
            return Err(format!(
                "result {}: options.shard's index must be < its count {n}, got {i} (shard {i}/{n})",
                k + 1
            ));
        }
        if std::mem::replace(&mut seen[i as usize], true) {
            return Err(format!("result {}: shard {i}/{n} is given twice", k + 1));
        }
    }
    let missing: Vec<usize> = (0..n as usize).filter(|&i| !seen[i]).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(format!(
            "{} of the {n} shards are missing (first: [{}]): a bracket merges only whole",
            missing.len(),
            shown.join(", ")
        ));
    }
    let mut probes = Vec::with_capacity(first.probes.len());
    for (pi, p0) in first.probes.iter().enumerate() {
        let mut attacks = Vec::with_capacity(p0.attacks.len());
        for (ai, a0) in p0.attacks.iter().enumerate() {
            let outs: Vec<falsify::Outcome> = parts
                .iter()
                .map(|b| b.probes[pi].attacks[ai].outcome.clone())
                .collect();
            let m = falsify::merge(&outs, false)
                .map_err(|e| format!("at {} = {}: {e}", first.hypothesis.name(), p0.value))?;
            attacks.push(AttackSummary::of(a0.noise, m.outcome));
        }
        let least = least_of(&attacks);
        let simulations = attacks
            .iter()
            .try_fold(0u64, |s, a| s.checked_add(a.simulations))
            .ok_or_else(|| overflow("simulations"))?;
        probes.push(Probe {
            value: p0.value,
            simulations,
            least_robustness: least,
            violation: attacks.iter().find_map(|a| a.violation.clone()),
            wall_seconds: parts.iter().map(|b| b.probes[pi].wall_seconds).sum(),
            attacks,
        });
    }
    // The grid in probe order: the start, the scan, the reachable limit.
    let mut falsified_at = None;
    let mut clean = None;
    for p in &probes {
        if p.violation.is_some() {
            falsified_at = Some(p.value);
            break;
        }
        if !uninformative(p) {
            clean = Some(p.value);
        }
    }
    // The counterexample: the shard whose own violation at that value the merge reports (its
    // saved file is that violation's case), else any shard that saved one there.
    let (saved, violation, save_error, unsaved, validation) = match falsified_at {
        Some(v) => {
            let merged = probes
                .iter()
                .find(|p| p.value == v)
                .and_then(|p| p.violation.clone());
            let at_v = |b: &&Bracket| b.falsified.value == Some(v);
            parts
                .iter()
                .filter(at_v)
                .find(|b| b.falsified.violation == merged)
                .or_else(|| parts.iter().find(at_v))
                .map(|b| {
                    let f = &b.falsified;
                    (
                        f.saved.clone(),
                        f.violation.clone(),
                        f.save_error.clone(),
                        f.unsaved.clone(),
                        f.validation.clone(),
                    )
                })
                .unwrap_or((None, None, None, None, None))
        }
        None => (None, None, None, None, None),
    };
    let simulations = probes
        .iter()
        .try_fold(0u64, |s, p| s.checked_add(p.simulations))
        .ok_or_else(|| overflow("simulations"))?;
    let h = first.hypothesis;
    let from = first.certified.value.unwrap_or(first.nominal);
    let mut options = first.options.clone();
    options.shard = (0, n);
    let status = status_of(
        h,
        &options,
        from,
        falsified_at,
        clean,
        &probes,
        first.falsified.limit_note.as_deref(),
    );
    let ratio = ratio_of(p.harsh, first.certified.value, falsified_at);
    let mut b = Bracket {
        scenario: first.scenario.clone(),
        hypothesis: h,
        parameter: first.parameter.clone(),
        direction: first.direction,
        nominal: first.nominal,
        certified: first.certified.clone(),
        falsified: Falsified {
            value: falsified_at,
            violation,
            saved,
            clean_up_to: clean,
            status,
            limit_note: first.falsified.limit_note.clone(),
            simulations,
            save_error,
            unsaved,
            validation,
        },
        ratio,
        probes,
        options,
        wall_seconds: parts.iter().map(|b| b.wall_seconds).fold(0.0, f64::max),
        contradiction: false,
        unproved_contradiction: false,
    };
    b.contradiction = contradiction(&b);
    b.unproved_contradiction = violation_at_certified(&b) && !b.contradiction;
    Ok(b)
}
