//! 2-D vectors and their operations in RVO2's operation order: a port of RVO2's `Vector2.h`.
//!
//! A vector is a plain `[x, y]` ([`V2`]). Each operation computes exactly what RVO2's operator or
//! free function of the same name computes, in the same order (`Vector2::operator/` multiplies
//! by the reciprocal), so that the `f32` instantiation rounds as RVO2 does.

use super::real::Real;

/// A 2-D vector `[x, y]`.
pub type V2<F> = [F; 2];

#[inline]
pub(super) fn add<F: Real>(a: V2<F>, b: V2<F>) -> V2<F> {
    [a[0] + b[0], a[1] + b[1]]
}

#[inline]
pub(super) fn sub<F: Real>(a: V2<F>, b: V2<F>) -> V2<F> {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline]
pub(super) fn neg<F: Real>(a: V2<F>) -> V2<F> {
    [-a[0], -a[1]]
}

/// `scalar * vector` (and `vector * scalar`: multiplication commutes bitwise).
#[inline]
pub(super) fn scale<F: Real>(s: F, a: V2<F>) -> V2<F> {
    [s * a[0], s * a[1]]
}

/// `vector / scalar`: RVO2 multiplies by the reciprocal.
#[inline]
pub(super) fn div<F: Real>(a: V2<F>, s: F) -> V2<F> {
    let inv = F::ONE / s;
    [a[0] * inv, a[1] * inv]
}

/// Dot product `a * b`.
#[inline]
pub(super) fn dot<F: Real>(a: V2<F>, b: V2<F>) -> F {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
pub(super) fn abs_sq<F: Real>(a: V2<F>) -> F {
    dot(a, a)
}

#[inline]
pub(super) fn abs<F: Real>(a: V2<F>) -> F {
    abs_sq(a).sqrt()
}

/// `det(a, b) = a.x * b.y - a.y * b.x`.
#[inline]
pub(super) fn det<F: Real>(a: V2<F>, b: V2<F>) -> F {
    a[0] * b[1] - a[1] * b[0]
}

#[inline]
pub(super) fn normalize<F: Real>(a: V2<F>) -> V2<F> {
    div(a, abs(a))
}

#[inline]
pub(super) fn half<F: Real>() -> F {
    F::from_f64(0.5)
}
