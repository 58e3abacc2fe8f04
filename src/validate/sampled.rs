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
    let mut q: Vec<Interval> = sys
        .agents()
        .iter()
        .flat_map(|a| a.q0.iter().map(|&x| point(x)))
        .collect();
    let mut v: Vec<Interval> = sys
        .agents()
        .iter()
        .flat_map(|a| a.qd0.iter().map(|&x| point(x)))
        .collect();
    let holds: Vec<Hold> = law
        .agents
        .iter()
        .map(|a| Hold::new(a.mass, a.damping, pt(dt)))
        .collect();
    let mut errs = Errors::new(sys, frames);
    let mut out = Replay::new(opts.record);
    // The period that contains the claimed time (its end, for a claim at a sample instant).
    let k_claim = ((claim.time / dt).ceil() as u64)
        .saturating_sub(1)
        .min(sys.steps().saturating_sub(1));
    let k_claim = if claim.kind == ViolationKind::InputBound {
        (claim.time / dt).round() as u64
    } else {
        k_claim
    };
    let mut u = vec![const_interval!(0.0, 0.0); na * n];
    let (mut q_next, mut v_next) = (q.clone(), v.clone());
    let mut sensed = vec![None; na * na];
    for k in 0..=k_claim {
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
        if k == k_claim {
            if let Some([i, j]) = claim.pair {
                scan_period(&law, &holds, (&q, &v, &u), (i, j), k, dt, claim, &mut out);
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

/// The claimed pair's distance over the period [t_k, t_k + T]: at the claimed time, then over
/// the period cut in [`SCAN_PIECES`] pieces; proved where an enclosure lies below the
/// threshold, refuted when every piece lies at or above it.
#[allow(clippy::too_many_arguments)]
fn scan_period(
    law: &IntervalLaw,
    holds: &[Hold],
    (q, v, u): (&[Interval], &[Interval], &[Interval]),
    (i, j): (usize, usize),
    k: u64,
    dt: f64,
    claim: &Violation,
    out: &mut Replay,
) {
    let n = law.n;
    let t_k = pt(k as f64) * pt(dt);
    let distance = |tau: Interval| -> Interval {
        let mut pi = vec![const_interval!(0.0, 0.0); n];
        let mut vi = pi.clone();
        let mut pj = pi.clone();
        let mut vj = pi.clone();
        let hi = Hold::new(law.agents[i].mass, law.agents[i].damping, tau);
        let hj = Hold::new(law.agents[j].mass, law.agents[j].damping, tau);
        hi.apply(
            &q[i * n..(i + 1) * n],
            &v[i * n..(i + 1) * n],
            &u[i * n..(i + 1) * n],
            &mut pi,
            &mut vi,
        );
        hj.apply(
            &q[j * n..(j + 1) * n],
            &v[j * n..(j + 1) * n],
            &u[j * n..(j + 1) * n],
            &mut pj,
            &mut vj,
        );
        let mut z = vec![const_interval!(0.0, 0.0); n];
        sub(&pi, &pj, &mut z);
        norm(&z)
    };
    let _ = holds;
    let thr = point(claim.threshold);
    // At the claimed time.
    let tau = (point(claim.time) - t_k).intersection(Interval::try_from((0.0, dt)).unwrap());
    if !tau.is_empty() {
        let d = distance(tau);
        out.enclosure = Some(d);
        out.at = Some(t_k + tau);
        if d.sup() < thr.inf() {
            out.verdict = Verdict::Proved;
            return;
        }
    }
    // Over the period.
    let mut all_above = true;
    let mut best: Option<(Interval, Interval)> = None;
    for p in 0..SCAN_PIECES {
        let a = pt(dt) * pt(p as f64) / pt(SCAN_PIECES as f64);
        let b = pt(dt) * pt((p + 1) as f64) / pt(SCAN_PIECES as f64);
        let tau = Interval::try_from((a.inf().max(0.0), b.sup().min(dt))).unwrap();
        let d = distance(tau);
        if d.sup() < thr.inf() {
            out.enclosure = Some(d);
            out.at = Some(t_k + tau);
            out.verdict = Verdict::Proved;
            return;
        }
        if d.inf() < thr.sup() {
            all_above = false;
        }
        if best.is_none_or(|(bd, _)| d.sup() < bd.sup()) {
            best = Some((d, tau));
        }
    }
    if let Some((d, tau)) = best {
        if out.enclosure.is_none_or(|e| d.sup() < e.sup()) {
            out.enclosure = Some(d);
            out.at = Some(t_k + tau);
        }
    }
    out.verdict = if all_above {
        Verdict::Refuted
    } else {
        Verdict::Undecided
    };
    if out.verdict == Verdict::Refuted {
        out.reason = format!(
            "the pair's distance is at least {} over the whole period [{}, {}] s",
            claim.threshold,
            k as f64 * dt,
            (k + 1) as f64 * dt
        );
    } else {
        out.reason = "the distance's enclosure straddles the threshold".into();
    }
}
