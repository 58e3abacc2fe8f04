//! Condition (ii) of Theorem 5.1, $r < \underline h \le h \le \bar h < R_\Delta$: the certified
//! set of admissible h,
//!
//! ```math
//! \lbrace h \in (r, R_\Delta) : \min\lbrace L_{2a}(h), L_{2b}(h) \rbrace \le \bar L \rbrace,
//! ```
//!
//! as a union of intervals, with $L_{2a}$ and $L_{2b}$ Lemma 4.1's (9) and (10); the printed
//! closed form $(\underline h, \bar h)$ (the roots of $L_{2a} = \bar L$ and $L_{2b} = \bar L$,
//! the printed "2L" read as $2 \bar L$),
//!
//! ```math
//! \begin{aligned}
//! \underline h &= \min\Bigl\{ \frac{\bar L R_\Delta + 1 - \sqrt{D_a}}{2 \bar L},
//!   \frac{\bar L R_\Delta - 1 - \sqrt{D_b}}{2 \bar L} \Bigr\}, \qquad
//! \bar h = \max\Bigl\{ \frac{\bar L R_\Delta + 1 + \sqrt{D_a}}{2 \bar L},
//!   \frac{\bar L R_\Delta - 1 + \sqrt{D_b}}{2 \bar L} \Bigr\}, \\
//! D_a &= 1 + \bar L^2 R_\Delta^2 - 2 \bar L R_\Delta (1 + 2 \sqrt{n}), \qquad
//! D_b = 1 + \bar L^2 R_\Delta^2 - \bar L R_\Delta (5 + 2 \sqrt{n - 1}),
//! \end{aligned}
//! ```
//!
//! evaluated in interval arithmetic; and where the two disagree. Also the set where
//! $L_{2b} < L_{2a}$, which the paper describes as
//! $h > (1 + 4 \sqrt{n} - 2 \sqrt{n - 1}) R_\Delta / 8$.

use crate::bnb::{iv, pt};
use crate::certificate::{pair, ser_opt_pair, ser_pair, ser_pairs};
use crate::lemma41::c_n;
use inari::Interval;
use serde::Serialize;

/// A union of disjoint closed intervals, sorted.
pub type IntervalSet = Vec<[f64; 2]>;

/// Result of classifying a 1-D predicate over [a, b].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classified {
    /// Certainly inside the set.
    pub inside: IntervalSet,
    /// Neither proved in nor out at the tolerance (slivers around boundary points).
    pub undecided: IntervalSet,
    pub boxes: u64,
}

fn push_merge(set: &mut IntervalSet, a: f64, b: f64) {
    if let Some(last) = set.last_mut() {
        if last[1] >= a {
            last[1] = last[1].max(b);
            return;
        }
    }
    set.push([a, b]);
}

/// Union of interval sets in any order: sorted by left end, overlapping or touching intervals
/// merged (a merge of unsorted input would swallow the gaps between them).
pub fn union(parts: &[&IntervalSet]) -> IntervalSet {
    let mut all: Vec<[f64; 2]> = parts.iter().flat_map(|p| p.iter().copied()).collect();
    all.sort_by(|x, y| x[0].total_cmp(&y[0]).then(x[1].total_cmp(&y[1])));
    let mut out = IntervalSet::new();
    for [a, b] in all {
        push_merge(&mut out, a, b);
    }
    out
}

/// Largest number of boxes [`classify_le`] evaluates before it leaves the rest undecided.
pub const CLASSIFY_MAX_BOXES: u64 = 200_000;

/// Classify {x in [a, b] : f(x) <= c}: bisection with interval evaluation down to width tol.
pub fn classify_le(
    a: f64,
    b: f64,
    f: &dyn Fn(Interval) -> Interval,
    c: Interval,
    tol: f64,
) -> Classified {
    let mut out = Classified {
        inside: vec![],
        undecided: vec![],
        boxes: 0,
    };
    if !(a < b) || !a.is_finite() || !b.is_finite() {
        return out;
    }
    if c.is_empty() {
        out.undecided.push([a, b]);
        return out;
    }
    // Depth-first, left to right, so the output comes sorted.
    let mut stack = vec![(a, b)];
    while let Some((lo, hi)) = stack.pop() {
        out.boxes += 1;
        let y = f(iv(lo, hi));
        if y.is_empty() || y.inf() > c.sup() {
            continue;
        }
        if y.sup() <= c.inf() {
            push_merge(&mut out.inside, lo, hi);
            continue;
        }
        let m = 0.5 * (lo + hi);
        // Too narrow, not splittable in f64, or out of budget: undecided (never inside).
        if hi - lo <= tol || m <= lo || m >= hi || out.boxes >= CLASSIFY_MAX_BOXES {
            push_merge(&mut out.undecided, lo, hi);
            continue;
        }
        stack.push((m, hi));
        stack.push((lo, m));
    }
    out
}

/// Set difference of sorted interval sets (up to boundary points).
pub fn difference(a: &IntervalSet, b: &IntervalSet) -> IntervalSet {
    let mut out = vec![];
    for &[lo, hi] in a {
        let mut cur = lo;
        for &[blo, bhi] in b {
            if bhi <= cur || blo >= hi {
                continue;
            }
            if blo > cur {
                out.push([cur, blo.min(hi)]);
            }
            cur = cur.max(bhi);
            if cur >= hi {
                break;
            }
        }
        if cur < hi {
            out.push([cur, hi]);
        }
    }
    out.into_iter().filter(|[l, h]| h - l > 0.0).collect()
}

/// The printed roots of one branch: Some((lower, upper)) or None (negative discriminant), as
/// enclosures; `Err` when the discriminant's sign is not decided.
fn branch(
    x: Interval,
    l_bar: Interval,
    plus_one: bool,
    k: Interval,
) -> Result<Option<(Interval, Interval)>, ()> {
    let one = pt(1.0);
    let disc = one + x.sqr() - x * k;
    if disc.sup() < 0.0 {
        return Ok(None);
    }
    if disc.inf() < 0.0 {
        return Err(());
    }
    let s = disc.sqrt();
    let base = if plus_one { x + one } else { x - one };
    let two_l = pt(2.0) * l_bar;
    Ok(Some(((base - s) / two_l, (base + s) / two_l)))
}

/// Whether the printed closed forms of (ii) define h_lower and h_upper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PrintedStatus {
    /// At least one branch has a certainly non-negative discriminant, none an undecided one.
    Defined,
    /// Both discriminants are certainly negative: no real h_lower, h_upper exist.
    Undefined,
    /// The sign of a discriminant is not decided by the enclosures (or L_bar is not a
    /// positive finite number), so whether the printed bounds exist is not decided.
    Undecided,
}

/// The h-bounds report for given n, r, $R_\Delta$ (enclosure) and $\bar L$ (enclosure).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HBounds {
    #[serde(serialize_with = "ser_pair")]
    pub l_bar: [f64; 2],
    /// $\lbrace h \in (r, R_\Delta) : \min\lbrace L_{2a}, L_{2b} \rbrace \le \bar L \rbrace$,
    /// certified inner approximation.
    #[serde(serialize_with = "ser_pairs")]
    pub admissible: IntervalSet,
    #[serde(serialize_with = "ser_pairs")]
    pub admissible_undecided: IntervalSet,
    /// Branch (9) alone: $\lbrace L_{2a} \le \bar L \rbrace$; branch (10) alone:
    /// $\lbrace L_{2b} \le \bar L \rbrace$.
    #[serde(serialize_with = "ser_pairs")]
    pub branch_a: IntervalSet,
    #[serde(serialize_with = "ser_pairs")]
    pub branch_b: IntervalSet,
    pub printed_status: PrintedStatus,
    /// Enclosure of the printed h_lower (the min over the defined branches' lower roots).
    #[serde(serialize_with = "ser_opt_pair")]
    pub printed_lower: Option<[f64; 2]>,
    /// Enclosure of the printed h_upper (the max over the defined branches' upper roots).
    #[serde(serialize_with = "ser_opt_pair")]
    pub printed_upper: Option<[f64; 2]>,
    /// [inf h_lower, sup h_upper], for display only: every h in it is not certainly admitted
    /// by the printed interval (compare with `printed_lower` / `printed_upper`).
    #[serde(serialize_with = "ser_opt_pair")]
    pub printed: Option<[f64; 2]>,
    pub printed_branch_a_defined: Option<bool>,
    pub printed_branch_b_defined: Option<bool>,
    /// h the printed interval admits although min(L2a, L2b) > L_bar there.
    #[serde(serialize_with = "ser_pairs")]
    pub printed_admits_failing: IntervalSet,
    /// h that satisfy min(L2a, L2b) <= L_bar but the printed interval excludes.
    #[serde(serialize_with = "ser_pairs")]
    pub printed_excludes_holding: IntervalSet,
    /// The tight variant:
    /// $\lbrace h : \max\lbrace 1/h, 1/(R_\Delta - h) \rbrace \le \bar L \rbrace
    /// = [1/\bar L, R_\Delta - 1/\bar L]$.
    #[serde(serialize_with = "ser_pairs")]
    pub admissible_tight: IntervalSet,
    /// $\lbrace h \in (0, R_\Delta) : L_{2b}(h) < L_{2a}(h) \rbrace$, certified.
    #[serde(serialize_with = "ser_pairs")]
    pub l2b_better: IntervalSet,
    /// The printed threshold $(1 + 4 \sqrt{n} - 2 \sqrt{n - 1}) R_\Delta / 8$.
    #[serde(serialize_with = "ser_pair")]
    pub printed_l2b_threshold: [f64; 2],
    pub boxes: u64,
}

/// The printed closed forms of (ii): enclosures of (h_lower, h_upper) with their status.
pub fn printed_bounds(
    n: usize,
    r_delta: Interval,
    l_bar: Interval,
) -> (
    PrintedStatus,
    Option<(Interval, Interval)>,
    [Option<bool>; 2],
) {
    if l_bar.is_empty() || !(l_bar.inf() > 0.0) || !l_bar.sup().is_finite() {
        return (PrintedStatus::Undecided, None, [None, None]);
    }
    let sn = pt(n as f64).sqrt();
    let x = l_bar * r_delta;
    let ka = pt(2.0) * (pt(1.0) + pt(2.0) * sn);
    let kb = pt(5.0) + pt(2.0) * pt(n as f64 - 1.0).sqrt();
    let ra = branch(x, l_bar, true, ka);
    let rb = branch(x, l_bar, false, kb);
    let defined = [ra.ok().map(|v| v.is_some()), rb.ok().map(|v| v.is_some())];
    let (Ok(ra), Ok(rb)) = (ra, rb) else {
        return (PrintedStatus::Undecided, None, defined);
    };
    let mut lo: Option<Interval> = None;
    let mut hi: Option<Interval> = None;
    for (l, u) in [ra, rb].into_iter().flatten() {
        lo = Some(lo.map_or(l, |v| v.min(l)));
        hi = Some(hi.map_or(u, |v| v.max(u)));
    }
    match (lo, hi) {
        (Some(l), Some(u)) => (PrintedStatus::Defined, Some((l, u)), defined),
        _ => (PrintedStatus::Undefined, None, defined),
    }
}

pub fn h_bounds(n: usize, r: f64, r_delta: Interval, l_bar: Interval) -> HBounds {
    let sn = pt(n as f64).sqrt();
    let cn = c_n(n);
    let l2a = |h: Interval| h.recip() + r_delta * sn / (h * (r_delta - h));
    let l2b = |h: Interval| (r_delta - h).recip() + cn * r_delta / (pt(4.0) * h * (r_delta - h));
    let tol = 1e-12 * r_delta.sup().abs();
    let (a, b) = (r, r_delta.inf());
    let min_f = |h: Interval| l2a(h).min(l2b(h));
    let adm = classify_le(a, b, &min_f, l_bar, tol);
    let ba = classify_le(a, b, &l2a, l_bar, tol);
    let bb = classify_le(a, b, &l2b, l_bar, tol);
    let tight_f = |h: Interval| h.recip().max((r_delta - h).recip());
    let tight = classify_le(a, b, &tight_f, l_bar, tol);
    // L2b < L2a  <=>  L2b - L2a < 0; classify L2b - L2a <= 0 and drop boundary slivers.
    let diff = |h: Interval| l2b(h) - l2a(h);
    let better = classify_le(
        tol,
        b,
        &diff,
        iv(-f64::MIN_POSITIVE, -f64::MIN_POSITIVE),
        tol,
    );

    let (printed_status, lu, [pa, pb]) = printed_bounds(n, r_delta, l_bar);
    let printed = lu.map(|(l, u)| [l.inf(), u.sup()]);
    let (admits, excludes) = match lu {
        Some((l, u)) => {
            // Certainly admitted by the printed interval: [sup h_lower, inf h_upper]; possibly
            // admitted: [inf h_lower, sup h_upper]. "Admits failing" compares the possible set
            // with every h not certainly outside the admissible set.
            let possible = vec![[l.inf().max(a), u.sup().min(b)]];
            let certain = if l.sup() <= u.inf() {
                vec![[l.sup().max(a), u.inf().min(b)]]
            } else {
                vec![]
            };
            let adm_outer = union(&[&adm.inside, &adm.undecided]);
            (
                difference(&possible, &adm_outer),
                difference(&adm.inside, &certain),
            )
        }
        None => (vec![], adm.inside.clone()),
    };
    let thr = (pt(1.0) + pt(4.0) * sn - pt(2.0) * pt(n as f64 - 1.0).sqrt()) * r_delta / pt(8.0);
    HBounds {
        l_bar: [l_bar.inf(), l_bar.sup()],
        admissible: adm.inside,
        admissible_undecided: adm.undecided,
        branch_a: ba.inside,
        branch_b: bb.inside,
        printed_status,
        printed_lower: lu.map(|(l, _)| pair(l)),
        printed_upper: lu.map(|(_, u)| pair(u)),
        printed,
        printed_branch_a_defined: pa,
        printed_branch_b_defined: pb,
        printed_admits_failing: admits,
        printed_excludes_holding: excludes,
        admissible_tight: tight.inside,
        l2b_better: better.inside,
        printed_l2b_threshold: [thr.inf(), thr.sup()],
        boxes: adm.boxes + ba.boxes + bb.boxes + tight.boxes + better.boxes,
    }
}

/// Is x inside the set (certainly)?
pub fn contains(set: &IntervalSet, x: f64) -> bool {
    set.iter().any(|[a, b]| *a <= x && x <= *b)
}
