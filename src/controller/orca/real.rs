//! The port's scalar: `f32` or `f64` with the semantics of C++'s `std::min`, `std::max`,
//! `std::fabs` and `std::sqrt`, and RVO2's `RVO_EPSILON` (RVO2 computes in `float`; the constant is
//! in `Vector2.cc`, in older releases `Definitions.h`).
//!
//! Everything in the port is generic over [`Real`]; the `f32` instantiation is RVO2's own
//! arithmetic, the `f64` one is what the ORCA controller uses.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// The float types ORCA is implemented for (`f32`, `f64`). Sealed.
///
/// `min`/`max` have the semantics of C++ `std::min`/`std::max`
/// (`b < a ? b : a` and `a < b ? b : a`), which matters for signed zeros
/// when reproducing RVO2 bit-for-bit.
pub trait Real:
    sealed::Sealed
    + Copy
    + Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + 'static
{
    /// `0`.
    const ZERO: Self;
    /// `1`.
    const ONE: Self;
    /// RVO2's `RVO_EPSILON = 0.00001F` (parallel-line threshold).
    const RVO_EPSILON: Self;
    /// Square root (correctly rounded, like `std::sqrt`).
    fn sqrt(self) -> Self;
    /// Absolute value (`std::fabs`).
    fn abs(self) -> Self;
    /// Conversion from `f64` (rounding to nearest).
    fn from_f64(x: f64) -> Self;
    /// Conversion to `f64` (exact).
    fn to_f64(self) -> f64;
    /// `std::min(self, other)`: `other < self ? other : self`.
    #[inline]
    fn min(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// `std::max(self, other)`: `self < other ? other : self`.
    #[inline]
    fn max(self, other: Self) -> Self {
        if self < other {
            other
        } else {
            self
        }
    }
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const RVO_EPSILON: Self = 0.00001;
    #[inline]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const RVO_EPSILON: Self = 0.00001;
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
}
