//! Small allocation-free helpers on `&[f64]` vectors of runtime length n (the DOF of an agent).
//! One implementation serves every dimension; the hot loops of the simulator use these.

#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    // b (and out below) re-sliced to a's length: one bounds check, none in the loop.
    let b = &b[..a.len()];
    let mut s = 0.0;
    for k in 0..a.len() {
        s += a[k] * b[k];
    }
    s
}

#[inline(always)]
pub fn norm2(a: &[f64]) -> f64 {
    dot(a, a)
}

/// |a|, without overflow or underflow: the plain sum of squares, and where it overflows (a
/// component above ~1e154) or underflows (below ~1e-154) a sum scaled by the largest component.
/// Bit-identical to `norm2(a).sqrt()` wherever that is finite and normal.
#[inline(always)]
pub fn norm(a: &[f64]) -> f64 {
    let s = norm2(a);
    if s.is_finite() && s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        scaled_norm(a.len(), |k| a[k])
    }
}

/// sqrt(sum_k x(k)^2) scaled by max_k |x(k)| (the LAPACK dnrm2 idea, in two passes).
#[cold]
#[inline(never)]
fn scaled_norm(len: usize, x: impl Fn(usize) -> f64) -> f64 {
    let m = (0..len).map(|k| x(k).abs()).fold(0.0, f64::max);
    if m == 0.0 || !m.is_finite() {
        return if (0..len).any(|k| x(k).is_nan()) {
            f64::NAN
        } else {
            m
        };
    }
    let s: f64 = (0..len).map(|k| (x(k) / m) * (x(k) / m)).sum();
    m * s.sqrt()
}

/// out = a - b
#[inline]
pub fn sub(a: &[f64], b: &[f64], out: &mut [f64]) {
    let (b, out) = (&b[..a.len()], &mut out[..a.len()]);
    for k in 0..a.len() {
        out[k] = a[k] - b[k];
    }
}

/// |a - b|
#[inline(always)]
pub fn dist(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    let mut s = 0.0;
    for k in 0..a.len() {
        let d = a[k] - b[k];
        s += d * d;
    }
    if s.is_finite() && s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        // Overflow or underflow of the squares: see [`norm`]. (A difference that overflows
        // itself, e.g. 1e308 - (-1e308), is infinite: the distance is too.)
        scaled_norm(a.len(), |k| a[k] - b[k])
    }
}

/// out += s * a
#[inline(always)]
pub fn axpy(s: f64, a: &[f64], out: &mut [f64]) {
    let out = &mut out[..a.len()];
    for k in 0..a.len() {
        out[k] += s * a[k];
    }
}

pub fn all_finite(a: &[f64]) -> bool {
    a.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{a} vs {b}");
    }

    #[test]
    fn norm_and_dist_do_not_overflow_or_underflow() {
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        close(norm(&[3e200, 4e200]), 5e200);
        close(norm(&[3e-200, 4e-200]), 5e-200);
        close(dist(&[1e300, 0.0], &[-1e300, 0.0]), 2e300);
        close(dist(&[3e-170, 0.0], &[0.0, 4e-170]), 5e-170);
        assert_eq!(norm(&[0.0, 0.0]), 0.0);
        assert!(norm(&[f64::NAN, 1.0]).is_nan());
        assert_eq!(norm(&[f64::INFINITY, 1.0]), f64::INFINITY);
        // The fast path is untouched where it is finite and normal.
        let v = [0.1, 0.2, 0.3];
        assert_eq!(norm(&v).to_bits(), norm2(&v).sqrt().to_bits());
    }
}
