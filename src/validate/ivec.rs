//! Small interval-vector helpers (inari, outward rounding) and the three-valued comparison the
//! replay decides with: `x <= y` holds only when sup x <= inf y.

use inari::{const_interval, Interval};

/// a - b, componentwise.
pub(super) fn sub(a: &[Interval], b: &[Interval], out: &mut [Interval]) {
    for k in 0..out.len() {
        out[k] = a[k] - b[k];
    }
}

/// The Euclidean norm, enclosed.
pub(super) fn norm(v: &[Interval]) -> Interval {
    let mut s = const_interval!(0.0, 0.0);
    for x in v {
        s += x.sqr();
    }
    s.sqrt()
}

/// The hull of x and 0 (a term that may be switched off).
pub(super) fn hull_zero(x: Interval) -> Interval {
    x.convex_hull(const_interval!(0.0, 0.0))
}

/// The largest width of the intervals (infinite for an empty one or a NaN width, so that a
/// replay never goes on from it).
pub(super) fn max_width(v: &[Interval]) -> f64 {
    v.iter()
        .map(|x| {
            let w = x.wid();
            if x.is_empty() || w.is_nan() {
                f64::INFINITY
            } else {
                w
            }
        })
        .fold(0.0, f64::max)
}

/// The point interval of an f64.
pub(super) fn point(x: f64) -> Interval {
    Interval::try_from((x, x)).unwrap_or(Interval::ENTIRE)
}

/// Three-valued truth of a comparison of enclosures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Tri {
    Yes,
    No,
    Maybe,
}

impl Tri {
    /// x <= y for every value of both: Yes iff sup x <= inf y, No iff inf x > sup y.
    pub(super) fn le(x: Interval, y: Interval) -> Tri {
        if x.sup() <= y.inf() {
            Tri::Yes
        } else if x.inf() > y.sup() {
            Tri::No
        } else {
            Tri::Maybe
        }
    }
}
