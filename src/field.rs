//! Checks of one scenario field against its constraint, each failing with an error that names
//! the field (as a JSON path), the constraint and the value.

#[cfg(feature = "schema")]
pub mod schema;

use crate::error::{num, ScenarioError};
use crate::limits::{MAX_MAGNITUDE, MIN_POSITIVE_MAGNITUDE};

/// `x`, finite and at most [`MAX_MAGNITUDE`] in magnitude.
pub fn finite(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        Err(ScenarioError::invalid(field, "a finite number", num(x)))
    } else if x.abs() > MAX_MAGNITUDE {
        Err(ScenarioError::invalid(
            field,
            format!("at most {MAX_MAGNITUDE:e} in magnitude (squares and products of the scenario's numbers must stay finite in f64)"),
            num(x),
        ))
    } else {
        Ok(x)
    }
}
/// `x`, finite and at least [`MIN_POSITIVE_MAGNITUDE`].
pub fn positive(field: &str, x: f64) -> Result<f64, ScenarioError> {
    finite(field, x)?;
    if !(x > 0.0) {
        Err(ScenarioError::invalid(field, "> 0", num(x)))
    } else if x < MIN_POSITIVE_MAGNITUDE {
        Err(ScenarioError::invalid(
            field,
            format!("at least {MIN_POSITIVE_MAGNITUDE:e} (a positive quantity whose square or reciprocal f64 can carry)"),
            num(x),
        ))
    } else {
        Ok(x)
    }
}
/// `x`, finite and >= 0.
pub fn nonneg(field: &str, x: f64) -> Result<f64, ScenarioError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(ScenarioError::invalid(field, ">= 0", num(x)))
    }
}
/// A copy of `v`, of length n with finite entries.
pub fn vector(field: &str, v: &[f64], n: usize) -> Result<Vec<f64>, ScenarioError> {
    check_vector(|| field.to_string(), v, n)?;
    Ok(v.to_vec())
}

/// [`vector`]'s checks without the copy, naming the field (`field()`) only when one fails: the
/// fuzz targets validate every decoded case, with up to N (N - 1) x 8 knot vectors.
pub fn check_vector(field: impl Fn() -> String, v: &[f64], n: usize) -> Result<(), ScenarioError> {
    if v.len() != n {
        return Err(ScenarioError::invalid(
            field(),
            format!("a vector of length {n} (the dimension)"),
            format!("length {}", v.len()),
        ));
    }
    for (k, x) in v.iter().enumerate() {
        // What `finite` accepts, tested before its message is built.
        if !(x.is_finite() && x.abs() <= MAX_MAGNITUDE) {
            finite(&format!("{}[{k}]", field()), *x)?;
        }
    }
    Ok(())
}
