//! The falsified side: falsifier probes from the certified value in the harsh direction, a scan,
//! the reachable limit and a bisection between the last clean and the first violating probe,
//! and what the far end means in words.

use super::apply::Base;
use super::result::least_of;
use super::scan::{close_enough, midpoint, scan_value};
use super::{AttackSummary, BracketError, Hypothesis, Options, Probe};
use crate::falsify::{self, Found, Options as FalsifyOptions, Property, SearchSpace};
use std::time::Instant;

/// What a probe of the falsified side showed.
enum Verdict {
    Violated,
    Clean,
    /// No simulation completed (time limit, numerical breakdowns): neither clean nor violated.
    NoInformation,
    /// The value is not a valid scenario or search space (why).
    Invalid(String),
}

/// Run the falsifier's attacks at one value: its probe, or why the value cannot be probed (not
/// a valid scenario or search space there; the bracket keeps its earlier probes and says so).
fn probe(
    base: &Base,
    v: f64,
    opts: &Options,
    progress: &dyn Fn(&str),
) -> Result<Result<(Probe, Option<Found>), String>, BracketError> {
    let h = base.h;
    let case = match base.apply(v) {
        Ok(c) => c,
        Err(e) => return Ok(Err(e)),
    };
    let attacks = base.attacks(v, opts.knots);
    let k = attacks.len() as u64;
    let start = Instant::now();
    let mut out = Probe {
        value: v,
        attacks: Vec::new(),
        simulations: 0,
        least_robustness: None,
        violation: None,
        wall_seconds: 0.0,
    };
    let mut found = None;
    for (i, space_opts) in attacks.iter().enumerate() {
        let space = match SearchSpace::new(case.clone(), space_opts) {
            Ok(s) => s,
            Err(e) => return Ok(Err(e.to_string())),
        };
        let budget = (opts.budget / k + u64::from((i as u64) < opts.budget % k)).max(1);
        let fo = FalsifyOptions {
            method: opts.method,
            property: Property::Separation,
            budget,
            seed: opts.seed,
            time_limit: opts.time_limit,
            shard: opts.shard,
            keep_going: false,
            stop_on_any: false,
        };
        progress(&format!(
            "falsify {} = {v} ({:?}, {budget} candidates)",
            h.name(),
            space_opts.noise
        ));
        let o = match falsify::falsify(&space, &fo, &|_| {}) {
            Ok(o) => o,
            // The search box at this value lies outside the hypotheses: a limit of the scan.
            // (Not for the shards of a grid: whether a box is mostly infeasible depends on the
            // shard's own candidates, and shards must probe the same values to merge.)
            Err(e @ falsify::FalsifyError::MostlyInfeasible { .. }) if opts.shard.1 == 1 => {
                return Ok(Err(e.to_string()))
            }
            Err(e @ falsify::FalsifyError::Space(_)) => return Ok(Err(e.to_string())),
            Err(e) => {
                return Err(BracketError::Falsify {
                    hypothesis: h.name(),
                    value: v,
                    source: e,
                })
            }
        };
        out.simulations += o.simulations;
        let stop = o.found.clone();
        out.attacks.push(AttackSummary::of(space_opts.noise, o));
        if let Some(f) = stop {
            out.violation = Some(f.violation.clone());
            found = Some(f);
            break;
        }
    }
    out.least_robustness = least_of(&out.attacks);
    out.wall_seconds = start.elapsed().as_secs_f64();
    Ok(Ok((out, found)))
}

/// What the falsified side probed and found.
pub(super) struct Scan {
    /// Every probe, in the order run.
    pub(super) probes: Vec<Probe>,
    /// The confirmed violations with the value each was found at.
    pub(super) founds: Vec<(f64, Found)>,
    /// The nearest value with a confirmed violation.
    pub(super) falsified_at: Option<f64>,
    /// The furthest value probed clean below it.
    pub(super) clean: Option<f64>,
    /// Why the scan stopped before its last value, if it did.
    pub(super) limit_note: Option<String>,
}

/// The falsified side from `from` in the harsh direction: the start, the scan, the reachable
/// limit, then a bisection (shards probe the fixed grid of the start and the scan values).
pub(super) fn falsified_side(
    base: &Base,
    from: f64,
    first_step: f64,
    opts: &Options,
    progress: &dyn Fn(&str),
) -> Result<Scan, BracketError> {
    let (h, p) = (base.h, &base.p);
    let mut probes: Vec<Probe> = Vec::new();
    let mut founds: Vec<(f64, Found)> = Vec::new();
    let mut clean: Option<f64> = None;
    let mut run = |v: f64, probes: &mut Vec<Probe>| -> Result<Verdict, BracketError> {
        match probe(base, v, opts, progress)? {
            Err(why) => Ok(Verdict::Invalid(why)),
            Ok((p, f)) => {
                let verdict = match f {
                    Some(f) => {
                        founds.push((v, f));
                        Verdict::Violated
                    }
                    // Nothing simulated to the end (time limit, breakdowns): not clean.
                    None if uninformative(&p) => Verdict::NoInformation,
                    None => Verdict::Clean,
                };
                probes.push(p);
                Ok(verdict)
            }
        }
    };
    // The start itself (inside the certified side a violation is a contradiction).
    let mut falsified_at: Option<f64> = None;
    let mut limit_note = None;
    match run(from, &mut probes)? {
        Verdict::Violated => falsified_at = Some(from),
        Verdict::Clean => clean = Some(from),
        Verdict::NoInformation => {}
        Verdict::Invalid(why) => {
            limit_note = Some(format!(
                "the start {} = {from} was not probed: {why}",
                h.name()
            ))
        }
    }
    // Shards probe a fixed grid: every value, whatever the others found.
    let grid = opts.shard.1 > 1;
    if falsified_at.is_none() || grid {
        for k in 1..=opts.scan {
            let v = scan_value(p, base.limit(), from, first_step, k);
            if p.integer && v != v.floor() {
                continue;
            }
            match run(v, &mut probes)? {
                Verdict::Violated => {
                    falsified_at = falsified_at.or(Some(v));
                    if !grid {
                        break;
                    }
                }
                Verdict::Clean if falsified_at.is_none() => clean = Some(v),
                Verdict::Clean => {}
                Verdict::NoInformation => {}
                Verdict::Invalid(why) => {
                    limit_note = Some(format!("the scan stopped at {} = {v}: {why}", h.name()));
                    break;
                }
            }
        }
    }
    // A reachable limit (eps = 0, gamma = 0) is probed itself after a clean scan.
    if (falsified_at.is_none() || grid) && limit_note.is_none() && p.limit_reachable {
        let l = base.limit();
        if clean != Some(l) {
            match run(l, &mut probes)? {
                Verdict::Violated => falsified_at = falsified_at.or(Some(l)),
                Verdict::Clean if falsified_at.is_none() => clean = Some(l),
                Verdict::Clean => {}
                Verdict::NoInformation => {}
                Verdict::Invalid(why) => {
                    limit_note = Some(format!(
                        "the limit {} = {l} was not probed: {why}",
                        h.name()
                    ))
                }
            }
        }
    }
    // Bisect between the last clean probe and the first violating one.
    if let (Some(mut b), Some(mut a), false) = (falsified_at, clean, grid) {
        for _ in 0..opts.refine {
            if close_enough(p, a, b, opts.tolerance) {
                break;
            }
            let m = midpoint(p, a, b);
            if m == a || m == b {
                break;
            }
            match run(m, &mut probes)? {
                Verdict::Violated => b = m,
                Verdict::Clean => a = m,
                Verdict::NoInformation | Verdict::Invalid(_) => break,
            }
        }
        falsified_at = Some(b);
        clean = Some(a);
    }
    Ok(Scan {
        probes,
        founds,
        falsified_at,
        clean,
        limit_note,
    })
}

/// A probe where no simulation completed (and nothing was found).
pub(super) fn uninformative(p: &Probe) -> bool {
    p.violation.is_none()
        && !p
            .attacks
            .iter()
            .any(|a| a.simulations > a.breakdowns && a.least_robustness.is_some())
}

/// What the far end of a bracket means, in words.
pub(super) fn status_of(
    h: Hypothesis,
    opts: &Options,
    from: f64,
    falsified_at: Option<f64>,
    clean: Option<f64>,
    probes: &[Probe],
    limit_note: Option<&str>,
) -> String {
    let per = opts.budget;
    let simulations: u64 = probes.iter().map(|p| p.simulations).sum();
    let status = match (falsified_at, clean) {
        (Some(v), Some(c)) => format!(
            "confirmed violation at {} = {v}; none found at {c} in {} simulations (the first collision lies between {c} and {v}, or nearer the certified side: it is not proved absent at {c})",
            h.name(),
            probes
                .iter()
                .filter(|p| p.value == c)
                .map(|p| p.simulations)
                .sum::<u64>()
        ),
        (Some(v), None) => format!("confirmed violation at {} = {v}, the first value probed", h.name()),
        (None, Some(c)) => format!(
            "no violation found at any value probed from {from} to {} = {c} in {simulations} simulations ({per} candidates per value): a bound on where the first collision can start, not a proof{}",
            h.name(),
            limit_note.map(|n| format!("; {n}")).unwrap_or_default()
        ),
        (None, None) => format!(
            "nothing probed{}",
            limit_note.map(|n| format!(": {n}")).unwrap_or_default()
        ),
    };
    let skipped: Vec<f64> = probes
        .iter()
        .filter(|p| uninformative(p))
        .map(|p| p.value)
        .collect();
    let status = if skipped.is_empty() {
        status
    } else {
        format!(
            "{status}; no simulation completed at {:?} (time limit or numerical breakdown): not counted as clean",
            skipped
        )
    };
    let cut = probes
        .iter()
        .flat_map(|p| &p.attacks)
        .filter(|a| a.stopped_by == falsify::Stop::TimeLimit)
        .count();
    if cut > 0 {
        format!(
            "{status}; {cut} falsifier run(s) were cut short by the time limit ({} s) and searched less than their budget",
            crate::error::num(opts.time_limit.unwrap_or(f64::INFINITY))
        )
    } else {
        status
    }
}
