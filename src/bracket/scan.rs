//! The values a scan and a bisection visit: the distance to the start (or to the limit) doubles
//! per scan step; a bisection halves, on whole values for an integer parameter.

use super::{Direction, Parameter};

/// The k-th value of a scan from `start` in the harsh direction: the distance to the start
/// (or to the limit, going down) doubles per probe.
pub(super) fn scan_value(p: &Parameter, limit: f64, start: f64, first_step: f64, k: u32) -> f64 {
    let two_k = 2f64.powi(k as i32);
    match p.harsh {
        Direction::Up => {
            if start > 0.0 {
                start * two_k
            } else {
                first_step * two_k / 2.0
            }
        }
        Direction::Down => limit + (start - limit) / two_k,
    }
}

pub(super) fn midpoint(p: &Parameter, a: f64, b: f64) -> f64 {
    if p.integer {
        ((a + b) / 2.0).floor()
    } else {
        a + (b - a) / 2.0
    }
}

pub(super) fn close_enough(p: &Parameter, a: f64, b: f64, tol: f64) -> bool {
    if p.integer {
        (b - a).abs() <= 1.0
    } else {
        (b - a).abs() <= tol * a.abs().max(b.abs())
    }
}
