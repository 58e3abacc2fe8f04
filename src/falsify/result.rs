//! What a search reports: the best candidate, the first confirmed violation, the other kinds
//! of violation seen, what stopped it, and its progress after each generation.

use super::{Method, Property, Score};
use crate::fuzzing::{Case, Violation};
use serde::{Deserialize, Serialize};

/// The best candidate so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// Index (1-based) of the simulation that found it.
    pub simulation: u64,
    pub score: Score,
    /// The candidate in cube coordinates.
    pub x: Vec<f64>,
}

/// A confirmed violation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Found {
    /// Simulations up to and including the violating one.
    pub simulations: u64,
    pub seconds: f64,
    pub violation: Violation,
    pub x: Vec<f64>,
    pub case: Case,
    /// The violation's validated (interval) replay ([`crate::validate`]), when it was run:
    /// only a `proved` violation is a mathematical counterexample.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<crate::validate::Validation>,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// [`SearchSpace::fingerprint`](super::SearchSpace::fingerprint) of the space searched.
    pub space: String,
    pub method: Method,
    pub property: Property,
    pub budget: u64,
    pub time_limit: Option<f64>,
    pub keep_going: bool,
    #[serde(default)]
    pub stop_on_any: bool,
    pub seed: u64,
    pub shard: (u64, u64),
    pub dimension: usize,
    pub simulations: u64,
    pub infeasible: u64,
    /// Candidate violations the refined re-simulation did not confirm.
    pub unconfirmed: u64,
    /// Simulations that broke down numerically (non-finite state or V, integrator underflow):
    /// no information, never a violation.
    #[serde(default)]
    pub breakdowns: u64,
    pub restarts: u64,
    pub wall_seconds: f64,
    pub best: Option<Best>,
    /// The first confirmed violation of the requirement searched (in simulation order).
    pub found: Option<Found>,
    /// Candidate violations of the *other* requirements (unconfirmed; they do not stop the
    /// search), one entry per kind.
    #[serde(default)]
    pub others: Vec<Other>,
    pub stopped_by: Stop,
}

/// Candidate violations of one kind the requirement searched does not cover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Other {
    /// Candidates that showed this kind.
    pub candidates: u64,
    /// Simulations up to the first of them.
    pub simulation: u64,
    /// The first one (not confirmed).
    pub first: Violation,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    Violation,
    Budget,
    TimeLimit,
    /// Cut short by [`crate::interrupt::request`] (Ctrl-C in the Python package).
    Interrupted,
    /// Internal: the search is refused with [`FalsifyError::MostlyInfeasible`](super::FalsifyError::MostlyInfeasible).
    Infeasible,
}

/// Progress after each generation.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Candidates accounted so far (simulated or outside the hypotheses).
    pub simulations: u64,
    pub budget: u64,
    pub best: f64,
    pub elapsed: f64,
}
