//! Exact decisions of norm comparisons between f64 data.
//!
//! Some hypotheses compare a Euclidean norm of f64 inputs with an f64 bound: ||q_dot_i(0)|| <=
//! eta_i (Theorem 5.1 / Corollary 5.1) and ||d_ij|| <= Delta for a sensing model whose errors are
//! given vectors (a bias, an explicit sequence) or a rounding grid (Section II). An interval
//! enclosure of sqrt(sum x_k^2) is at least one rounding wide, so it cannot decide the case
//! ||x|| = bound (a design at its own limit, e.g. q_dot_i(0) = eta_i q_i^d / |q_i^d| of Section
//! VI with a Pythagorean q_i^d). Every f64 is a dyadic rational, so the comparison of the squares,
//! sum_k x_k^2 <= bound^2 for bound >= 0, is decided here exactly in rational arithmetic (GMP
//! through `rug`): no rounding, no tolerance.

use crate::certificate::Verdict;
use inari::{const_interval, Interval};
use rug::Rational;

/// Decide `weight * sum_k x_k^2 <= bound^2` with `bound >= 0`, i.e. sqrt(weight) ||x|| <= bound,
/// exactly. A negative bound fails (the left side is a norm, never negative). `None` when an
/// input is not finite (no exact value to compare).
fn weighted_norm_le(xs: &[f64], weight: Rational, bound: f64) -> Option<Verdict> {
    let b = Rational::from_f64(bound)?;
    let mut s = Rational::new();
    for &x in xs {
        s += Rational::from_f64(x)?.square();
    }
    if b < 0 {
        return Some(Verdict::Fails);
    }
    Some(if s * weight <= b.square() {
        Verdict::Holds
    } else {
        Verdict::Fails
    })
}

/// ||x||_2 <= bound, decided exactly (`None`: a non-finite input).
pub fn norm_le(xs: &[f64], bound: f64) -> Option<Verdict> {
    weighted_norm_le(xs, Rational::from(1), bound)
}

/// |step| sqrt(n) / 2 <= bound (the largest error of componentwise rounding to multiples of
/// `step` in R^n), decided exactly as n step^2 / 4 <= bound^2 (`None`: a non-finite input).
pub fn quantization_le(step: f64, n: usize, bound: f64) -> Option<Verdict> {
    weighted_norm_le(&[step], Rational::from((n as u64, 4u64)), bound)
}

/// a + b < c for f64 data, decided exactly (`None`: a non-finite input).
pub fn sum_lt(a: f64, b: f64, c: f64) -> Option<Verdict> {
    let (a, b, c) = (
        Rational::from_f64(a)?,
        Rational::from_f64(b)?,
        Rational::from_f64(c)?,
    );
    Some(if a + b < c {
        Verdict::Holds
    } else {
        Verdict::Fails
    })
}

/// The margin enclosure `m` of a claim `margin >= 0`, intersected with the sign an exact
/// decision `v` proved (`[0, inf)` for holds, `(-inf, 0]` for fails): still an enclosure of the
/// true margin, and consistent with the verdict next to it in the report.
pub fn sharpen(m: Interval, v: Verdict) -> Interval {
    const NON_NEG: Interval = const_interval!(0.0, f64::INFINITY);
    const NON_POS: Interval = const_interval!(f64::NEG_INFINITY, 0.0);
    match v {
        Verdict::Holds => m.intersection(NON_NEG),
        Verdict::Fails => m.intersection(NON_POS),
        Verdict::Undecided => m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn up(x: f64) -> f64 {
        f64::from_bits(x.to_bits() + 1)
    }
    fn down(x: f64) -> f64 {
        f64::from_bits(x.to_bits() - 1)
    }

    #[test]
    fn a_pythagorean_norm_equal_to_its_bound_holds_and_one_ulp_either_way_is_decided() {
        assert_eq!(norm_le(&[3.0, 4.0], 5.0), Some(Verdict::Holds));
        assert_eq!(norm_le(&[3.0, 4.0], down(5.0)), Some(Verdict::Fails));
        assert_eq!(norm_le(&[3.0, 4.0], up(5.0)), Some(Verdict::Holds));
        assert_eq!(norm_le(&[3.0, up(4.0)], 5.0), Some(Verdict::Fails));
        assert_eq!(norm_le(&[3.0, down(4.0)], 5.0), Some(Verdict::Holds));
    }

    #[test]
    fn negative_and_non_finite_bounds() {
        assert_eq!(norm_le(&[0.0, 0.0], -0.0), Some(Verdict::Holds));
        assert_eq!(norm_le(&[0.0], -f64::MIN_POSITIVE), Some(Verdict::Fails));
        assert_eq!(norm_le(&[1.0], f64::INFINITY), None);
        assert_eq!(norm_le(&[f64::NAN], 1.0), None);
    }

    #[test]
    fn squares_that_underflow_or_overflow_in_f64_are_still_exact() {
        // 1e-200^2 and 1e200^2 are not f64 numbers; their rational values are compared.
        let t = 1e-200;
        assert_eq!(norm_le(&[t, 0.0], t), Some(Verdict::Holds));
        assert_eq!(norm_le(&[t, f64::from_bits(1)], t), Some(Verdict::Fails));
        // (3, 4, 5) 2^600: the squares overflow f64, their rational values do not.
        let k = 2f64.powi(600);
        assert_eq!(norm_le(&[3.0 * k, 4.0 * k], 5.0 * k), Some(Verdict::Holds));
        assert_eq!(
            norm_le(&[3.0 * k, 4.0 * k], down(5.0 * k)),
            Some(Verdict::Fails)
        );
    }

    #[test]
    fn quantization_at_the_exact_limit_holds() {
        // n = 4: |s| sqrt(4)/2 = |s|.
        assert_eq!(quantization_le(0.15, 4, 0.15), Some(Verdict::Holds));
        assert_eq!(quantization_le(up(0.15), 4, 0.15), Some(Verdict::Fails));
        assert_eq!(quantization_le(-0.15, 4, 0.15), Some(Verdict::Holds));
        // n = 2: s sqrt(2)/2 <= Delta iff s^2 <= 2 Delta^2, never equal for f64 s and Delta.
        assert_eq!(quantization_le(0.2, 2, 0.15), Some(Verdict::Holds));
        assert_eq!(quantization_le(0.22, 2, 0.15), Some(Verdict::Fails));
    }

    #[test]
    fn sharpen_keeps_the_enclosure_and_the_sign() {
        let m = crate::bnb::iv(-1e-16, 1e-16);
        assert_eq!(sharpen(m, Verdict::Holds), crate::bnb::iv(0.0, 1e-16));
        assert_eq!(sharpen(m, Verdict::Fails), crate::bnb::iv(-1e-16, 0.0));
        assert_eq!(sharpen(m, Verdict::Undecided), m);
    }
}
