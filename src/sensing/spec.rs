//! The `"sensing"` object of a scenario file: one spec per sensing-error model, its defaults,
//! and its validation into a [`SensingModel`].

use super::{Adversary, SensingModel};
use crate::error::ScenarioError;
use crate::field::{check_vector, nonneg, positive, vector};
use crate::json::tagged;
use crate::limits::*;
use serde::{Deserialize, Serialize};

/// Sensing-error model.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum SensingSpec {
    #[default]
    None,
    /// Uniform in the ball of `radius` (default: Delta), redrawn every sample.
    UniformBall(UniformBallSpec),
    /// The same error vector for every pair at every sample.
    Bias(BiasSpec),
    /// Measurement delay of a whole number of samples.
    Delay(DelaySpec),
    /// Positions rounded to a grid of `step`.
    Quantization(QuantizationSpec),
    /// Explicit piecewise-constant errors per ordered pair; unlisted pairs get 0.
    Sequence(SequenceSpec),
    /// A closed-loop worst case in the ball of `radius` (default: Delta).
    Adversary(AdversarySpec),
}

impl<'de> Deserialize<'de> for SensingSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (model, fields) = tagged::object(d, "model")?;
        match model.as_str() {
            "none" => tagged::variant::<tagged::NoFields, _>(fields).map(|_| SensingSpec::None),
            "uniform_ball" => tagged::variant(fields).map(SensingSpec::UniformBall),
            "bias" => tagged::variant(fields).map(SensingSpec::Bias),
            "delay" => tagged::variant(fields).map(SensingSpec::Delay),
            "quantization" => tagged::variant(fields).map(SensingSpec::Quantization),
            "sequence" => tagged::variant(fields).map(SensingSpec::Sequence),
            "adversary" => tagged::variant(fields).map(SensingSpec::Adversary),
            other => Err(tagged::unknown(
                "model",
                other,
                &[
                    "none",
                    "uniform_ball",
                    "bias",
                    "delay",
                    "quantization",
                    "sequence",
                    "adversary",
                ],
            )),
        }
    }
}

/// The parameters of `"model": "uniform_ball"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct UniformBallSpec {
    /// Radius of the ball (m); default Delta.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub radius: Option<f64>,
    /// Accept a radius above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "bias"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct BiasSpec {
    /// The error d_ij (m), one vector of length n for every pair.
    pub vector: Vec<f64>,
    /// Accept |vector| above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "delay"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct DelaySpec {
    /// The delay in sampling periods; its history (samples + 1) N n is at most
    /// [`MAX_SENSING_NUMBERS`] numbers.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::delay_samples))]
    pub samples: usize,
}

/// The parameters of `"model": "quantization"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct QuantizationSpec {
    /// The grid's step (m) (the error is at most step sqrt(n) / 2).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub step: f64,
    /// Accept step sqrt(n) / 2 above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "sequence"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SequenceSpec {
    /// Length of each knot's period (s), at least the sampling period.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub period: f64,
    /// The errors of the listed ordered pairs, each pair at most once.
    pub pairs: Vec<PairSequence>,
    /// Accept values above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "adversary"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AdversarySpec {
    pub kind: Adversary,
    /// Radius of the ball the adversary picks from (m); default Delta.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub radius: Option<f64>,
    /// Accept a radius above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// d_ij on consecutive periods for one ordered pair (i senses j); 0-based agent indices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct PairSequence {
    pub i: usize,
    pub j: usize,
    pub values: Vec<Vec<f64>>,
}

impl SensingSpec {
    /// The validated model (fields named `sensing.<field>`); `steps` sample periods of
    /// length `step` make the horizon.
    pub fn build(
        &self,
        n: usize,
        na: usize,
        delta: f64,
        step: f64,
        steps: u64,
    ) -> Result<SensingModel, ScenarioError> {
        let check_bound = |field: &str, bound: f64, allow: bool| -> Result<(), ScenarioError> {
            if !allow && bound > delta {
                Err(ScenarioError::invalid(
                    field,
                    format!(
                        "<= sensing_error_bound ({delta}) (set allow_exceeding_bound: true for a stress test)"
                    ),
                    bound,
                ))
            } else {
                Ok(())
            }
        };
        Ok(match self {
            SensingSpec::None => SensingModel::None,
            SensingSpec::UniformBall(UniformBallSpec {
                radius,
                allow_exceeding_bound,
            }) => {
                let radius = nonneg("sensing.radius", radius.unwrap_or(delta))?;
                check_bound("sensing.radius", radius, *allow_exceeding_bound)?;
                SensingModel::UniformBall { radius }
            }
            SensingSpec::Bias(BiasSpec {
                vector: v,
                allow_exceeding_bound,
            }) => {
                let v = vector("sensing.vector", v, n)?;
                check_bound(
                    "|sensing.vector|",
                    crate::vecops::norm(&v),
                    *allow_exceeding_bound,
                )?;
                SensingModel::Bias { vector: v }
            }
            SensingSpec::Delay(DelaySpec { samples }) => {
                if *samples > MAX_DELAY_SAMPLES {
                    return Err(ScenarioError::invalid(
                        "sensing.samples",
                        format!("<= {MAX_DELAY_SAMPLES}"),
                        samples,
                    ));
                }
                // The history the delay keeps: (samples + 1) snapshots of every position.
                let history = (*samples as f64 + 1.0) * na as f64 * n as f64;
                if history > MAX_SENSING_NUMBERS as f64 {
                    return Err(ScenarioError::invalid(
                        "sensing.samples",
                        format!(
                            "such that the delay's history (samples + 1) N n = ({} + 1) * {na} * {n} fits in {} (it would need {})",
                            samples,
                            numbers_size(MAX_SENSING_NUMBERS as f64),
                            numbers_size(history)
                        ),
                        samples,
                    ));
                }
                if *samples as u64 > steps {
                    return Err(ScenarioError::invalid(
                        "sensing.samples",
                        format!("<= the number of steps of the horizon ({steps} = simulation.horizon / simulation.step): a longer delay never delivers a measurement"),
                        samples,
                    ));
                }
                SensingModel::Delay { samples: *samples }
            }
            SensingSpec::Quantization(QuantizationSpec {
                step: qs,
                allow_exceeding_bound,
            }) => {
                let qs = positive("sensing.step", *qs)?;
                check_bound(
                    "sensing.step * sqrt(n) / 2",
                    qs * (n as f64).sqrt() / 2.0,
                    *allow_exceeding_bound,
                )?;
                SensingModel::Quantization { step: qs }
            }
            SensingSpec::Sequence(SequenceSpec {
                period,
                pairs,
                allow_exceeding_bound,
            }) => {
                let period = positive("sensing.period", *period)?;
                if period < step {
                    return Err(ScenarioError::invalid(
                        "sensing.period",
                        format!(">= simulation.step ({step})"),
                        period,
                    ));
                }
                let knots = pairs
                    .iter()
                    .map(|p| p.values.len())
                    .max()
                    .unwrap_or(1)
                    .max(1);
                let size = na
                    .saturating_mul(na)
                    .saturating_mul(knots)
                    .saturating_mul(n);
                if size > MAX_SENSING_NUMBERS {
                    return Err(ScenarioError::invalid(
                        "sensing.pairs",
                        format!(
                            "at most {} in the dense table N N knots n = {na} * {na} * {knots} * {n}",
                            numbers_size(MAX_SENSING_NUMBERS as f64)
                        ),
                        format!("{} numbers", numbers_size(size as f64)),
                    ));
                }
                let mut values = vec![0.0; size];
                // The entry that gave each ordered pair.
                let mut listed = std::collections::HashMap::with_capacity(pairs.len());
                for (pi, ps) in pairs.iter().enumerate() {
                    let f = |s: &str| format!("sensing.pairs[{pi}].{s}");
                    if ps.i >= na {
                        return Err(ScenarioError::invalid(f("i"), format!("< N ({na})"), ps.i));
                    }
                    if ps.j >= na || ps.j == ps.i {
                        return Err(ScenarioError::invalid(
                            f("j"),
                            format!("< N ({na}) and != i"),
                            ps.j,
                        ));
                    }
                    if let Some(first) = listed.insert((ps.i, ps.j), pi) {
                        return Err(ScenarioError::invalid(
                            format!("sensing.pairs[{pi}]"),
                            format!(
                                "the only entry of the ordered pair (i, j) = ({}, {}) (sensing.pairs[{first}] gives it too)",
                                ps.i, ps.j
                            ),
                            "a duplicate",
                        ));
                    }
                    if ps.values.is_empty() {
                        return Err(ScenarioError::invalid(
                            f("values"),
                            "a non-empty list",
                            "[]",
                        ));
                    }
                    for m in 0..knots {
                        let last = m.min(ps.values.len() - 1);
                        let src = &ps.values[last];
                        // Field names are formatted only for an error message.
                        check_vector(|| f(&format!("values[{last}]")), src, n)?;
                        let norm = crate::vecops::norm(src);
                        if !*allow_exceeding_bound && norm > delta {
                            check_bound(&format!("|{}|", f(&format!("values[{m}]"))), norm, false)?;
                        }
                        let base = ((ps.i * na + ps.j) * knots + m) * n;
                        values[base..base + n].copy_from_slice(src);
                    }
                }
                SensingModel::Sequence {
                    period,
                    knots,
                    values,
                }
            }
            SensingSpec::Adversary(AdversarySpec {
                kind,
                radius,
                allow_exceeding_bound,
            }) => {
                let radius = nonneg("sensing.radius", radius.unwrap_or(delta))?;
                check_bound("sensing.radius", radius, *allow_exceeding_bound)?;
                SensingModel::Adversary {
                    kind: *kind,
                    radius,
                }
            }
        })
    }
}

/// `count` f64 numbers as a size a reader takes in at a glance ("3.2e10 numbers, 256 GB").
fn numbers_size(count: f64) -> String {
    let bytes = 8.0 * count;
    let (v, unit) = if bytes >= 1e12 {
        (bytes / 1e12, "TB")
    } else if bytes >= 1e9 {
        (bytes / 1e9, "GB")
    } else {
        (bytes / 1e6, "MB")
    };
    format!("{count:.3e} numbers, {v:.1} {unit}")
}
