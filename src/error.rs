//! Error types. Every invalid input is rejected at the edge with the offending field named and the
//! violated constraint stated, e.g. `sensing_error_bound must be >= 0, got -0.1`.

use thiserror::Error;

/// A scenario (or a command-line argument that feeds one) that cannot be simulated as given.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ScenarioError {
    /// The JSON text does not parse or does not have the expected shape.
    #[error("scenario JSON: {0}")]
    Json(String),
    /// A field violates a constraint; `field` is the JSON path (e.g. `agents[2].mu`).
    #[error("{field} must be {constraint}, got {got}")]
    Invalid {
        field: String,
        constraint: String,
        got: String,
    },
}

impl ScenarioError {
    pub(crate) fn invalid(
        field: impl Into<String>,
        constraint: impl Into<String>,
        got: impl ToString,
    ) -> Self {
        ScenarioError::Invalid {
            field: field.into(),
            constraint: constraint.into(),
            got: got.to_string(),
        }
    }
}

/// Failures while running a simulation that are not input errors.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The state became NaN or infinite (reported, never silently propagated).
    #[error("non-finite state at t = {time} (agent {agent})")]
    NonFinite { time: f64, agent: usize },
    /// The adaptive integrator could not meet its tolerance.
    #[error("integrator step size underflow at t = {time} (step {step:e})")]
    StepUnderflow { time: f64, step: f64 },
}
