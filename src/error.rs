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
    /// The state became NaN or infinite (reported, never silently propagated). `agent` is the
    /// 0-based index; the message names it 1-based.
    #[error("numerical breakdown: the state of agent {} became non-finite at t = {time} s", agent + 1)]
    NonFinite { time: f64, agent: usize },
    /// The adaptive integrator could not meet its tolerance: its step fell below its floor,
    /// 1e-14 of the sampling period in the continuous loop, 1e-14 of the period or of 1 s (the
    /// larger) for an agent integrated on its own over a hold.
    #[error("numerical breakdown: the integrator's step size fell to {step:e} s at t = {time} s, below its floor (1e-14 of the sampling period, or of 1 s for an agent integrated over a hold), without meeting its tolerance")]
    StepUnderflow { time: f64, step: f64 },
    /// The adaptive integrator took [`crate::limits::MAX_TRIALS_PER_PERIOD`] trial steps per
    /// sampling period without reaching the period's end: the closed loop is stiffer than an
    /// explicit integrator can follow (a tiny time constant, huge gains, an inertia that varies
    /// on a tiny length scale, a law that switches without end).
    #[error("numerical breakdown: the integrator cannot make progress: {trials} trial steps from t = {start} s reached only t = {time} s (last step {step:e} s; at most {} per sampling period); the closed loop is stiffer than the explicit integrator can follow (e.g. a tiny tracking time, huge CBF gains, an inertia varying on a tiny length scale): soften the law, or use mode \"sampled\"", crate::limits::MAX_TRIALS_PER_PERIOD)]
    NoProgress {
        /// Start of the sampling period (or hold) that was not completed.
        start: f64,
        /// How far the integrator got.
        time: f64,
        step: f64,
        trials: u64,
    },
    /// A reported quantity (V, a distance, an input ratio) is not a finite number although the
    /// state stayed finite: the scenario's magnitudes overflow f64 in a product.
    /// `agent` is the 0-based index of the agent whose term overflowed, when one did; the
    /// message names it 1-based.
    #[error("numerical breakdown: {quantity} left the range of f64 at t = {time} s{}; the magnitudes of this scenario overflow f64", agent.map(|a| format!(" (the term of agent {})", a + 1)).unwrap_or_default())]
    Overflow {
        quantity: &'static str,
        time: f64,
        agent: Option<usize>,
    },
    /// More than [`crate::limits::MAX_NEIGHBOUR_PAIRS`] pairs of agents came within reach of each
    /// other at once (a crowd packed so tightly that its neighbour lists would not fit).
    #[error("the run cannot be carried: more than {} pairs of agents were within R (plus the neighbour lists' skin of R/10) at once at t = {time} s, the most the neighbour lists hold (a crowd that dense needs memory for N^2 pairs)", crate::limits::MAX_NEIGHBOUR_PAIRS)]
    Crowded { time: f64 },
    /// The run passed its deadline ([`crate::sim::RunOptions::deadline`]) at this sample time.
    #[error("interrupted at t = {time} s: the time limit passed")]
    Interrupted { time: f64 },
}

impl SimError {
    /// A numerical breakdown of an accepted scenario (non-finite state, integrator underflow):
    /// neither a property that failed nor a counterexample; the CLI exits with
    /// [`EXIT_BREAKDOWN`].
    pub fn is_breakdown(&self) -> bool {
        matches!(
            self,
            SimError::NonFinite { .. }
                | SimError::StepUnderflow { .. }
                | SimError::NoProgress { .. }
                | SimError::Crowded { .. }
                | SimError::Overflow { .. }
        )
    }
}

/// Exit code of the command-line tool: every checked property holds (or nothing was checked).
pub const EXIT_OK: i32 = 0;
/// Exit code: a checked property fails (a violation, a condition that does not hold).
pub const EXIT_FAILS: i32 = 1;
/// Exit code: bad input (a file, a flag, a scenario that does not validate).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code: numerical breakdown of an accepted scenario (non-finite state, integrator step
/// underflow, an integrator that cannot make progress): the arithmetic could not carry the run,
/// so nothing was decided.
pub const EXIT_BREAKDOWN: i32 = 3;
/// Exit code: nothing was checked, so nothing can be reported as holding: e.g. a falsifier whose
/// time limit passed before any simulation completed (a pass needs at least one).
pub const EXIT_NOTHING_CHECKED: i32 = 4;
/// Exit code: a counterexample was found but could not be written where it was asked to go (a
/// full disk, a vanished directory): the whole result is printed on standard output instead,
/// and the message on standard error says which write failed.
pub const EXIT_NOT_SAVED: i32 = 5;

/// A number as short text that reads back to it: as Rust displays it (0.1, 20, -0.5), and in
/// exponent form when very large or small (1e308, not 309 digits).
pub fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-5..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}
/// [`num`] of `x` rounded to 4 significant digits (for derived quantities in a message, where
/// 999999999.9999999 would only distract from 1e9).
pub fn num4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return num(x);
    }
    let p = 10f64.powi(3 - x.abs().log10().floor() as i32);
    let r = (x * p).round() / p;
    num(if r.is_finite() { r } else { x })
}
