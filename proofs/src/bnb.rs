//! A small branch-and-bound engine over boxes.
//!
//! Boxes are bisected exactly: a box [a, b] splits at the f64 `m = mid(a, b)` into [a, m] and
//! [m, b], so the two halves cover it with no gap whatever the rounding. The objective is an
//! interval extension `f(box) -> Option<Interval>` (`None`: the box does not meet the domain),
//! so each evaluation encloses the range of the true function over the box.
//!
//! * [`prove_le`] decides `sup f <= c`: holds when every box's enclosure is <= c; fails with a
//!   witness point whose (point) enclosure is > c; undecided when the box budget runs out or
//!   boxes get narrower than the tolerance without deciding.
//! * [`enclose_sup`] computes a certified enclosure [lo, hi] of `sup f` by best-first search:
//!   lo from point evaluations (witnesses), hi the largest upper bound still open.

use crate::certificate::{Verdict, Work};
use inari::{interval, Interval};
use std::collections::BinaryHeap;
use std::time::Instant;

/// A box: one interval per coordinate.
pub type IBox = Vec<Interval>;

/// Stopping rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// Largest number of box evaluations.
    pub max_boxes: u64,
    /// Boxes narrower than this (relative to the initial widths) are not split further.
    pub min_rel_width: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_boxes: 2_000_000,
            min_rel_width: 1e-12,
        }
    }
}

/// Result of [`prove_le`].
#[derive(Debug, Clone, PartialEq)]
pub struct Proof {
    pub verdict: Verdict,
    /// Certified upper bound of sup f over the part of the domain that was decided (the whole
    /// domain when the verdict is `Holds`).
    pub upper: f64,
    pub witness: Option<(Vec<f64>, Interval)>,
    pub work: Work,
}

fn point_box(b: &IBox) -> (Vec<f64>, IBox) {
    let p: Vec<f64> = b.iter().map(|x| x.mid()).collect();
    let pb = p.iter().map(|&x| pt(x)).collect();
    (p, pb)
}

fn split(b: &IBox) -> (IBox, IBox) {
    // Widest coordinate, relative to nothing: the caller scales coordinates sensibly.
    let (k, _) =
        b.iter().enumerate().fold(
            (0, -1.0),
            |acc, (k, x)| if x.wid() > acc.1 { (k, x.wid()) } else { acc },
        );
    let m = b[k].mid();
    let mut lo = b.clone();
    let mut hi = b.clone();
    lo[k] = iv(b[k].inf(), m);
    hi[k] = iv(m, b[k].sup());
    (lo, hi)
}

fn too_narrow(b: &IBox, init: &[f64], rel: f64) -> bool {
    b.iter()
        .zip(init)
        .all(|(x, w)| x.wid() <= rel * w.max(f64::MIN_POSITIVE))
}

/// Answer of a box test: the claim holds on the whole box, fails on the whole box, or unknown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tri {
    Yes,
    No,
    Unknown,
}

/// Decide a claim over the domain with a box test (`None`: the box misses the domain). A
/// refutation is only reported at a point (a box's midpoint) whose own test says `No`.
pub fn decide(domain: IBox, test: &dyn Fn(&IBox) -> Option<Tri>, budget: Budget) -> Proof {
    decide_with_seeds(domain, test, &[], budget)
}

/// [`decide`], first testing the given candidate points (e.g. where an analysis says the
/// supremum is attained), so that a false claim is refuted without searching for the witness.
pub fn decide_with_seeds(
    domain: IBox,
    test: &dyn Fn(&IBox) -> Option<Tri>,
    seeds: &[Vec<f64>],
    budget: Budget,
) -> Proof {
    let start = Instant::now();
    for s in seeds {
        let pb: IBox = s.iter().map(|&x| pt(x)).collect();
        if test(&pb) == Some(Tri::No) {
            return Proof {
                verdict: Verdict::Fails,
                upper: f64::INFINITY,
                witness: Some((s.clone(), Interval::EMPTY)),
                work: Work::new(seeds.len() as u64, start.elapsed().as_secs_f64()),
            };
        }
    }
    let init: Vec<f64> = domain.iter().map(|x| x.wid()).collect();
    let mut stack = vec![domain];
    let mut boxes = 0u64;
    let mut undecided = false;
    while let Some(b) = stack.pop() {
        if boxes >= budget.max_boxes {
            undecided = true;
            break;
        }
        boxes += 1;
        match test(&b) {
            None | Some(Tri::Yes) => continue,
            Some(_) => {}
        }
        let (p, pb) = point_box(&b);
        boxes += 1;
        if test(&pb) == Some(Tri::No) {
            return Proof {
                verdict: Verdict::Fails,
                upper: f64::INFINITY,
                witness: Some((p, Interval::EMPTY)),
                work: Work::new(boxes, start.elapsed().as_secs_f64()),
            };
        }
        if too_narrow(&b, &init, budget.min_rel_width) {
            undecided = true;
            continue;
        }
        let (l, h) = split(&b);
        stack.push(h);
        stack.push(l);
    }
    Proof {
        verdict: if undecided {
            Verdict::Undecided
        } else {
            Verdict::Holds
        },
        upper: f64::NAN,
        witness: None,
        work: Work::new(boxes, start.elapsed().as_secs_f64()),
    }
}

/// Decide sup_{x in domain} f(x) <= c, where f is an interval extension.
/// `c` is an enclosure of the bound: holds needs sup f <= inf c, a witness needs f > sup c.
pub fn prove_le(
    domain: IBox,
    f: &dyn Fn(&IBox) -> Option<Interval>,
    c: Interval,
    budget: Budget,
) -> Proof {
    let upper = std::cell::Cell::new(f64::NEG_INFINITY);
    let test = |b: &IBox| -> Option<Tri> {
        let y = f(b)?;
        if y.is_empty() {
            return None;
        }
        Some(if y.sup() <= c.inf() {
            upper.set(upper.get().max(y.sup()));
            Tri::Yes
        } else if y.inf() > c.sup() {
            Tri::No
        } else {
            Tri::Unknown
        })
    };
    let mut p = decide(domain, &test, budget);
    if p.verdict == Verdict::Holds {
        p.upper = upper.get();
    }
    if let Some((x, _)) = &p.witness {
        let pb: IBox = x.iter().map(|&v| pt(v)).collect();
        p.witness = Some((x.clone(), f(&pb).unwrap_or(Interval::EMPTY)));
    }
    p
}

/// Result of [`enclose_sup`].
#[derive(Debug, Clone, PartialEq)]
pub struct SupEnclosure {
    /// Certified: lo <= sup f <= hi.
    pub lo: f64,
    pub hi: f64,
    /// The point whose evaluation gave lo.
    pub witness: Vec<f64>,
    pub converged: bool,
    pub work: Work,
}

struct Node {
    ub: f64,
    b: IBox,
}
impl PartialEq for Node {
    fn eq(&self, o: &Self) -> bool {
        self.ub == o.ub
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.ub.total_cmp(&o.ub)
    }
}

/// Certified enclosure of sup f over the domain, to relative width `rel_tol`.
/// `seeds` are extra points to evaluate for the lower bound (e.g. a known maximizer).
pub fn enclose_sup(
    domain: IBox,
    f: &dyn Fn(&IBox) -> Option<Interval>,
    seeds: &[Vec<f64>],
    rel_tol: f64,
    budget: Budget,
) -> SupEnclosure {
    let start = Instant::now();
    let init: Vec<f64> = domain.iter().map(|x| x.wid()).collect();
    let mut boxes = 0u64;
    let mut lo = f64::NEG_INFINITY;
    let mut witness = Vec::new();
    let try_point = |p: Vec<f64>, boxes: &mut u64, lo: &mut f64, witness: &mut Vec<f64>| {
        let pb: IBox = p.iter().map(|&x| pt(x)).collect();
        *boxes += 1;
        if let Some(y) = f(&pb) {
            if !y.is_empty() && y.inf() > *lo {
                *lo = y.inf();
                *witness = p;
            }
        }
    };
    for s in seeds {
        try_point(s.clone(), &mut boxes, &mut lo, &mut witness);
    }
    let mut heap = BinaryHeap::new();
    boxes += 1;
    if let Some(y) = f(&domain) {
        if !y.is_empty() {
            heap.push(Node {
                ub: y.sup(),
                b: domain,
            });
        }
    }
    let mut converged = false;
    // Boxes that can no longer be split keep their bound in `floor`.
    let mut floor = f64::NEG_INFINITY;
    while let Some(Node { ub, b }) = heap.pop() {
        let hi = ub.max(floor);
        if hi - lo <= rel_tol * hi.abs() {
            heap.push(Node { ub, b });
            converged = true;
            break;
        }
        if boxes >= budget.max_boxes {
            heap.push(Node { ub, b });
            break;
        }
        let (p, _) = point_box(&b);
        try_point(p, &mut boxes, &mut lo, &mut witness);
        if too_narrow(&b, &init, budget.min_rel_width) {
            floor = floor.max(ub);
            continue;
        }
        let (l, h) = split(&b);
        for c in [l, h] {
            boxes += 1;
            if let Some(y) = f(&c) {
                if !y.is_empty() && y.sup() > lo {
                    heap.push(Node { ub: y.sup(), b: c });
                }
            }
        }
    }
    let hi = heap.peek().map(|n| n.ub).unwrap_or(lo).max(floor).max(lo);
    if heap.is_empty() && floor == f64::NEG_INFINITY {
        converged = true;
    }
    SupEnclosure {
        lo,
        hi,
        witness,
        converged,
        work: Work::new(boxes, start.elapsed().as_secs_f64()),
    }
}

/// The interval [a, b]. Total: where [a, b] is not a valid interval (a > b, NaN, an infinite
/// point) the result is the whole real line, the only sound enclosure of an unknown value, so
/// every comparison with it is undecided instead of a panic.
pub fn iv(a: f64, b: f64) -> Interval {
    interval!(a, b).unwrap_or(Interval::ENTIRE)
}

/// The point interval [x, x] of a finite f64; the whole real line for a non-finite x (see
/// [`iv`]).
pub fn pt(x: f64) -> Interval {
    interval!(x, x).unwrap_or(Interval::ENTIRE)
}
