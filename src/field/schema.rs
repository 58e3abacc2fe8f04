//! The single-field constraints of [`field`](super) as JSON Schema keywords: the transforms the
//! scenario types name in `#[schemars(transform = ...)]`, so the schema states the same bounds,
//! from the same constants, that validation enforces.

use crate::limits::{MAX_MAGNITUDE, MIN_POSITIVE_MAGNITUDE};
pub use schemars;
use schemars::Schema;
use serde_json::{json, Value};

fn set(s: &mut Schema, key: &str, value: Value) {
    s.insert(key.into(), value);
}

/// [`finite`](super::finite): a number of magnitude at most [`MAX_MAGNITUDE`] (JSON has no
/// NaN or infinity). Applied by the scenario schema to every number that has no other bound.
pub fn finite(s: &mut Schema) {
    if s.get("minimum").is_none() && s.get("exclusiveMinimum").is_none() {
        set(s, "minimum", json!(-MAX_MAGNITUDE));
    }
    if s.get("maximum").is_none() && s.get("exclusiveMaximum").is_none() {
        set(s, "maximum", json!(MAX_MAGNITUDE));
    }
}

/// [`positive`](super::positive): at least [`MIN_POSITIVE_MAGNITUDE`] and at most
/// [`MAX_MAGNITUDE`].
pub fn positive(s: &mut Schema) {
    set(s, "minimum", json!(MIN_POSITIVE_MAGNITUDE));
    set(s, "maximum", json!(MAX_MAGNITUDE));
}

/// [`nonneg`](super::nonneg): at least 0 and at most [`MAX_MAGNITUDE`].
pub fn nonneg(s: &mut Schema) {
    set(s, "minimum", json!(0.0));
    set(s, "maximum", json!(MAX_MAGNITUDE));
}

/// A bound such as Delta: 0, or at least [`MIN_POSITIVE_MAGNITUDE`] (and at most
/// [`MAX_MAGNITUDE`]).
pub fn zero_or_positive(s: &mut Schema) {
    nonneg(s);
    set(
        s,
        "anyOf",
        json!([{ "const": 0.0 }, { "minimum": MIN_POSITIVE_MAGNITUDE }]),
    );
}

/// `dimension`: n in 1..=[`MAX_DIMENSION`](crate::limits::MAX_DIMENSION).
pub fn dimension(s: &mut Schema) {
    set(s, "minimum", json!(1));
    set(s, "maximum", json!(crate::limits::MAX_DIMENSION));
}

/// `agents`: N in 2..=[`MAX_AGENTS`](crate::limits::MAX_AGENTS).
pub fn agents(s: &mut Schema) {
    set(s, "minItems", json!(2));
    set(s, "maxItems", json!(crate::limits::MAX_AGENTS));
}

/// `epsilon`: in [0, 1).
pub fn epsilon(s: &mut Schema) {
    set(s, "minimum", json!(0.0));
    set(s, "exclusiveMaximum", json!(1.0));
}

/// `simulation.tolerance`: in [[`MIN_TOLERANCE`](crate::limits::MIN_TOLERANCE),
/// [`MAX_TOLERANCE`](crate::limits::MAX_TOLERANCE)].
pub fn tolerance(s: &mut Schema) {
    set(s, "minimum", json!(crate::limits::MIN_TOLERANCE));
    set(s, "maximum", json!(crate::limits::MAX_TOLERANCE));
}

/// `sensing.samples` of the delay model: at most
/// [`MAX_DELAY_SAMPLES`](crate::limits::MAX_DELAY_SAMPLES).
pub fn delay_samples(s: &mut Schema) {
    set(s, "maximum", json!(crate::limits::MAX_DELAY_SAMPLES));
}
