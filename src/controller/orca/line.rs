//! The directed line bounding a half-plane of permitted velocities: a port of RVO2's `Line.h`.
//!
//! Geometry conventions (as in RVO2): a [`Line`] is a directed line; the permitted half-plane
//! lies to its *left*. A velocity `v` violates the line iff `det(direction, point - v) > 0`, and
//! `det(direction, point - v)` is the (signed) distance by which it does so (`direction` has unit
//! length).

use super::vector2::V2;

/// A directed line; the half-plane of permitted velocities lies on its left.
/// RVO2's `RVO::Line`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line<F> {
    /// A point on the line.
    pub point: V2<F>,
    /// The unit direction of the line.
    pub direction: V2<F>,
}
