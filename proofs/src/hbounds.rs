//! Condition (ii): the certified set of admissible h, {h in (r, R_Delta) : min(L2a(h), L2b(h))
//! <= L_bar}, as a union of intervals; the printed closed form (h_lower, h_upper) evaluated in
//! interval arithmetic; and where the two disagree. Also the set where L2b < L2a, which the
//! paper describes as "h > (1 + 4 sqrt(n) - 2 sqrt(n-1)) R_Delta / 8".

use crate::bnb::{iv, pt};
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
        if hi - lo <= tol {
            push_merge(&mut out.undecided, lo, hi);
            continue;
        }
        let m = 0.5 * (lo + hi);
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

/// The h-bounds report for given n, r, R_Delta (enclosure) and L_bar (enclosure).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HBounds {
    pub l_bar: [f64; 2],
    /// {h in (r, R_Delta) : min(L2a, L2b) <= L_bar}, certified inner approximation.
    pub admissible: IntervalSet,
    pub admissible_undecided: IntervalSet,
    /// Branch (9) alone: {L2a <= L_bar}; branch (10) alone: {L2b <= L_bar}.
    pub branch_a: IntervalSet,
    pub branch_b: IntervalSet,
    /// The printed (h_lower, h_upper) (outer enclosure of the endpoints), if defined.
    pub printed: Option<[f64; 2]>,
    pub printed_branch_a_defined: Option<bool>,
    pub printed_branch_b_defined: Option<bool>,
    /// h the printed interval admits although min(L2a, L2b) > L_bar there.
    pub printed_admits_failing: IntervalSet,
    /// h that satisfy min(L2a, L2b) <= L_bar but the printed interval excludes.
    pub printed_excludes_holding: IntervalSet,
    /// The tight variant: {h : max(1/h, 1/(R_Delta - h)) <= L_bar} = [1/L_bar, R_Delta - 1/L_bar].
    pub admissible_tight: IntervalSet,
    /// {h in (0, R_Delta) : L2b(h) < L2a(h)}, certified.
    pub l2b_better: IntervalSet,
    /// The printed threshold (1 + 4 sqrt(n) - 2 sqrt(n-1)) R_Delta / 8.
    pub printed_l2b_threshold: [f64; 2],
    pub boxes: u64,
}

pub fn h_bounds(n: usize, r: f64, r_delta: Interval, l_bar: Interval) -> HBounds {
    let sn = pt(n as f64).sqrt();
    let cn = c_n(n);
    let l2a = |h: Interval| h.recip() + r_delta * sn / (h * (r_delta - h));
    let l2b = |h: Interval| (r_delta - h).recip() + cn * r_delta / (pt(4.0) * h * (r_delta - h));
    let tol = 1e-12 * r_delta.sup();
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

    let x = l_bar * r_delta;
    let ka = pt(2.0) * (pt(1.0) + pt(2.0) * sn);
    let kb = pt(5.0) + pt(2.0) * pt(n as f64 - 1.0).sqrt();
    let ra = branch(x, l_bar, true, ka);
    let rb = branch(x, l_bar, false, kb);
    let mut printed = None;
    if let (Ok(ra), Ok(rb)) = (ra, rb) {
        let mut lo: Option<Interval> = None;
        let mut hi: Option<Interval> = None;
        for (l, u) in [ra, rb].into_iter().flatten() {
            lo = Some(lo.map_or(l, |v| v.min(l)));
            hi = Some(hi.map_or(u, |v| v.max(u)));
        }
        if let (Some(l), Some(u)) = (lo, hi) {
            printed = Some([l.inf(), u.sup()]);
        }
    }
    let (admits, excludes) = match printed {
        Some([pl, ph]) => {
            let p = vec![[pl.max(a), ph.min(b)]];
            let mut adm_outer = adm.inside.clone();
            for u in &adm.undecided {
                push_merge(&mut adm_outer, u[0], u[1]);
            }
            adm_outer.sort_by(|x, y| x[0].total_cmp(&y[0]));
            (difference(&p, &adm_outer), difference(&adm.inside, &p))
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
        printed,
        printed_branch_a_defined: ra.ok().map(|v| v.is_some()),
        printed_branch_b_defined: rb.ok().map(|v| v.is_some()),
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
