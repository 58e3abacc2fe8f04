//! The validated replay of the sampled (zero-order-hold) loop: the input (2)-(6) enclosed at
//! each sample t_k over the state enclosure, the exact hold of (16) over the period, and the
//! motion between samples from the same closed form evaluated at tau in [0, T].

use super::ivec::{max_width, norm, point, sub, Tri};
use super::law::{pt, IntervalLaw};
use super::sensing::Errors;
use super::zoh::Hold;
use super::{Divergence, Options, Replay, Verdict};
use crate::fuzzing::oracle::{Violation, ViolationKind};
use crate::scenario::System;
use crate::sim::OwnedFrame;
use inari::{const_interval, Interval};

/// Sub-intervals of a period scanned for the least distance of the claimed pair.
const SCAN_PIECES: usize = 512;

pub(super) fn replay(
    sys: &System,
    claim: &Violation,
    frames: &[OwnedFrame],
    opts: &Options,
) -> Replay {
    let law = IntervalLaw::new(sys);
    let (n, na, dt) = (sys.n(), sys.n_agents(), sys.step());
    let (mut q, mut v) = super::initial_state(sys);
    let holds: Vec<Hold> = law
        .agents
        .iter()
        .map(|a| Hold::new(a.mass, a.damping, pt(dt)))
        .collect();
    let mut errs = Errors::new(sys, frames);
    let mut out = Replay::new(opts.record);
    // The periods [k T, (k + 1) T] that may contain the claimed time, decided in interval
    // arithmetic: one, or two when the time lies within rounding of a sample instant. A pair
    // claim is proved in either and refuted only in both.
    let last = sys.steps().saturating_sub(1);
    let guess = ((claim.time / dt).floor().max(0.0) as u64).min(last);
    let periods: Vec<u64> = (guess.saturating_sub(1)..=(guess + 1).min(last))
        .filter(|&k| {
            let tau = point(claim.time) - pt(k as f64) * pt(dt);
            tau.sup() >= 0.0 && tau.inf() <= dt
        })
        .collect();
    let k_claim = if claim.kind == ViolationKind::InputBound {
        (claim.time / dt).round() as u64
    } else {
        match periods.last() {
            Some(&k) => k,
            None => {
                out.reason = "the claimed time lies outside the horizon's periods".into();
                return out.finish(errs.check);
            }
        }
    };
    let mut scans: Vec<Replay> = Vec::new();
    let mut u = vec![const_interval!(0.0, 0.0); na * n];
    let (mut q_next, mut v_next) = (q.clone(), v.clone());
    let mut sensed = vec![None; na * na];
    for k in 0..=k_claim {
        if crate::interrupt::requested() {
            out.reason = format!("interrupted at sample {k} (crate::interrupt)");
            return out.finish(errs.check);
        }
        if let Err(e) = errs.begin(k, &q) {
            out.reason = e;
            return out.finish(errs.check);
        }
        // The sensed positions every agent may use (pairs that may be within R).
        let mut z = vec![const_interval!(0.0, 0.0); n];
        for i in 0..na {
            for j in 0..na {
                sensed[i * na + j] = None;
                if i == j {
                    continue;
                }
                sub(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n], &mut z);
                if Tri::le(norm(&z), law.big_r) != Tri::No {
                    sensed[i * na + j] = Some(errs.error(k, i, j, &q));
                }
            }
        }
        for i in 0..na {
            let row = &sensed[i * na..(i + 1) * na];
            law.input(i, &q, &v, &|j| row[j].clone(), &mut u[i * n..(i + 1) * n]);
        }
        out.steps = k + 1;
        if claim.kind == ViolationKind::InputBound && k == k_claim {
            let Some(a) = claim.agent else { break };
            let m = norm(&u[a * n..(a + 1) * n]) / pt(law.agents[a].mu);
            out.decide_above(m, const_interval!(1.0, 1.0), point(k as f64 * dt));
            return out.finish(errs.check);
        }
        if let (Some([i, j]), true) = (claim.pair, periods.contains(&k)) {
            let mut r = Replay::new(false);
            scan_period(&law, (&q, &v, &u), (i, j), k, dt, claim, &mut r);
            scans.push(r);
        }
        if k == k_claim {
            if claim.pair.is_some() {
                combine(&mut out, scans);
            }
            return out.finish(errs.check);
        }
        for a in 0..na {
            let r = a * n..(a + 1) * n;
            let (qn, vn) = (&mut q_next[r.clone()], &mut v_next[r.clone()]);
            holds[a].apply(&q[r.clone()], &v[r.clone()], &u[r], qn, vn);
        }
        std::mem::swap(&mut q, &mut q_next);
        std::mem::swap(&mut v, &mut v_next);
        let w = max_width(&q).max(max_width(&v));
        out.max_width = w;
        if let Some(rec) = out.trajectory.as_mut() {
            rec.push(super::Enclosure::of(pt((k + 1) as f64) * pt(dt), &q, &v));
        }
        if let Some(f) = frames.get(k as usize + 1) {
            if out.diverged.is_none() {
                out.diverged = Divergence::find(&q, &v, f, n).map(|mut d| {
                    d.sample = k + 1;
                    d
                });
            }
        }
        if !(w <= opts.max_width) {
            out.reason = format!(
                "the enclosure grew to width {w:.3e} at t = {} s (sample {}), above the \
                 limit {:.1e}",
                (k + 1) as f64 * dt,
                k + 1,
                opts.max_width
            );
            out.widened_at = Some((k + 1) as f64 * dt);
            return out.finish(errs.check);
        }
    }
    out.finish(errs.check)
}

/// The verdict over the periods that may contain the claimed time: the first proof, else a
/// refutation only when every period refutes, else undecided.
fn combine(out: &mut Replay, scans: Vec<Replay>) {
    let refuted = !scans.is_empty() && scans.iter().all(|r| r.verdict == Verdict::Refuted);
    let pick = scans
        .iter()
        .position(|r| r.verdict == Verdict::Proved)
        .or_else(|| scans.iter().position(|r| r.verdict == Verdict::Undecided))
        .unwrap_or(0);
    let Some(r) = scans.into_iter().nth(pick) else {
        out.reason = "no period to scan".into();
        return;
    };
    out.verdict = if refuted { Verdict::Refuted } else { r.verdict };
    out.enclosure = r.enclosure;
    out.at = r.at;
    out.least = r.least;
    out.reason = r.reason;
}

/// The claimed pair's distance over the period [t_k, t_k + T]: at the claimed time, then over
/// the period cut in [`SCAN_PIECES`] pieces; proved where an enclosure lies below the
/// threshold, refuted when every piece lies at or above it.
#[allow(clippy::too_many_arguments)]
fn scan_period(
    law: &IntervalLaw,
    (q, v, u): (&[Interval], &[Interval], &[Interval]),
    (i, j): (usize, usize),
    k: u64,
    dt: f64,
    claim: &Violation,
    out: &mut Replay,
) {
    let n = law.n;
    let t_k = pt(k as f64) * pt(dt);
    // The pair's relative position and velocity after tau, from the closed-form hold.
    let relative = |tau: Interval| -> (Vec<Interval>, Vec<Interval>) {
        let zero = const_interval!(0.0, 0.0);
        let (mut pi, mut vi, mut pj, mut vj) =
            (vec![zero; n], vec![zero; n], vec![zero; n], vec![zero; n]);
        let hi = Hold::new(law.agents[i].mass, law.agents[i].damping, tau);
        let hj = Hold::new(law.agents[j].mass, law.agents[j].damping, tau);
        let r = |a: usize| a * n..(a + 1) * n;
        hi.apply(&q[r(i)], &v[r(i)], &u[r(i)], &mut pi, &mut vi);
        hj.apply(&q[r(j)], &v[r(j)], &u[r(j)], &mut pj, &mut vj);
        let (mut z, mut w) = (vec![zero; n], vec![zero; n]);
        sub(&pi, &pj, &mut z);
        sub(&vi, &vj, &mut w);
        (z, w)
    };
    // |z(tau)| over an interval of times: the direct enclosure intersected with the mean-value
    // form |z(m)| + (z . z_dot / |z|)(tau) (tau - m), m the midpoint (tight near a minimum,
    // where the rate vanishes).
    let distance = |tau: Interval| -> Interval {
        let (z, w) = relative(tau);
        let d = norm(&z);
        if tau.wid() == 0.0 || d.inf() <= 0.0 {
            return d;
        }
        let m = point(tau.mid());
        let dm = norm(&relative(m).0);
        let mut zw = const_interval!(0.0, 0.0);
        for c in 0..n {
            zw += z[c] * w[c];
        }
        let mv = dm + zw / d * (tau - m);
        let x = d.intersection(mv);
        if x.is_empty() {
            d
        } else {
            x
        }
    };
    let thr = point(claim.threshold);

    // At the claimed time.
    let tau = (point(claim.time) - t_k).intersection(Interval::try_from((0.0, dt)).unwrap());
    if !tau.is_empty() {
        let d = distance(tau);
        out.enclosure = Some(d);
        out.at = Some(t_k + tau);
        if d.sup() < thr.inf() {
            out.verdict = Verdict::Proved;
        }
    }
    // Over the period: the least distance, enclosed by branch and bound, with a time at which
    // its upper end is attained.
    let pieces: Vec<(Interval, Interval)> = (0..SCAN_PIECES)
        .map(|p| {
            let a = pt(dt) * pt(p as f64) / pt(SCAN_PIECES as f64);
            let b = pt(dt) * pt((p + 1) as f64) / pt(SCAN_PIECES as f64);
            let tau = Interval::try_from((a.inf().max(0.0), b.sup().min(dt))).unwrap();
            (tau, distance(tau))
        })
        .collect();
    let (least, witness) = least_distance(&distance, pieces);
    out.least = Some(least);
    if out.verdict == Verdict::Proved {
        return;
    }
    let at_witness = distance(witness);
    if at_witness.sup() < thr.inf() {
        out.enclosure = Some(at_witness);
        out.at = Some(t_k + witness);
        out.verdict = Verdict::Proved;
    } else if least.inf() > thr.sup() {
        out.verdict = Verdict::Refuted;
        out.reason = format!(
            "the pair's least distance over the period [{}, {}] s is above {} (enclosed in \
             [{}, {}]), above the threshold {}; the f64 run's value {} {}",
            k as f64 * dt,
            (k + 1) as f64 * dt,
            least.inf(),
            least.inf(),
            least.sup(),
            claim.threshold,
            claim.value,
            if out.diverged.is_none() {
                "comes from its estimate of the closest approach between samples (the f64 \
                 states at the samples lie in the enclosures)"
            } else {
                "follows f64 states that left the enclosure (`diverged`)"
            }
        );
    } else {
        if out.enclosure.is_none() {
            out.enclosure = Some(at_witness);
            out.at = Some(t_k + witness);
        }
        out.reason = format!(
            "the least distance's enclosure [{}, {}] straddles the threshold {}",
            least.inf(),
            least.sup(),
            claim.threshold
        );
    }
}

/// The least of `distance(tau)` over the union of the pieces' times, enclosed by branch and
/// bound: an upper end from point evaluations, pieces whose enclosure lies above it dropped,
/// the rest halved, until the enclosure is within twice the width of a point evaluation (the
/// state enclosure's own) plus 1e-12 (relative), or 64 rounds have passed.
fn least_distance(
    distance: &dyn Fn(Interval) -> Interval,
    mut work: Vec<(Interval, Interval)>,
) -> (Interval, Interval) {
    const MAX_PIECES: usize = 4096;
    let point_sup = |tau: Interval| distance(point(tau.mid())).sup();
    let (mut upper, mut floor) = (f64::INFINITY, 0.0f64);
    let mut witness = point(0.0);
    for &(tau, _) in &work {
        let d = distance(point(tau.mid()));
        if d.sup() < upper {
            upper = d.sup();
            witness = point(tau.mid());
            // The width of a point evaluation: the state enclosure's own, below which no
            // splitting of times can go.
            floor = d.wid();
        }
    }
    let mut lower = work.iter().map(|p| p.1.inf()).fold(f64::INFINITY, f64::min);
    // The least lower end of the pieces dropped to bound the work (they are not refined, but
    // the minimum may lie in them).
    let mut dropped = f64::INFINITY;
    for _ in 0..64 {
        work.retain(|p| p.1.inf() <= upper);
        lower = work.iter().map(|p| p.1.inf()).fold(dropped, f64::min);
        if upper - lower <= 2.0 * floor + 1e-12 * (1.0 + upper.abs()) {
            break;
        }
        if work.len() > MAX_PIECES {
            work.sort_by(|a, b| a.1.inf().total_cmp(&b.1.inf()));
            for p in &work[MAX_PIECES..] {
                dropped = dropped.min(p.1.inf());
            }
            work.truncate(MAX_PIECES);
        }
        let mut next = Vec::with_capacity(2 * work.len());
        for (tau, _) in work {
            let m = tau.mid();
            for half in [(tau.inf(), m), (m, tau.sup())] {
                let Ok(t) = Interval::try_from(half) else {
                    continue;
                };
                let d = distance(t);
                let u = point_sup(t);
                if u < upper {
                    upper = u;
                    witness = point(t.mid());
                }
                next.push((t, d));
            }
        }
        work = next;
    }
    let lower = work
        .iter()
        .map(|p| p.1.inf())
        .fold(dropped.min(lower), f64::min);
    (
        Interval::try_from((lower.min(upper), upper)).unwrap_or(Interval::ENTIRE),
        witness,
    )
}
