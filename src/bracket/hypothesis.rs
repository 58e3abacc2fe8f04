//! The hypotheses a bracket pushes, their parameters and which way each gets harsher.

use crate::fuzzing::Stress;
use serde::{Deserialize, Serialize};

/// The hypothesis pushed along its parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hypothesis {
    Noise,
    Delay,
    Period,
    Alpha,
    Speed,
    Separation,
    Radius,
    Epsilon,
    Gamma,
}

/// Which way the parameter gets harsher.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Up,
    Down,
}

impl Hypothesis {
    pub const ALL: [Hypothesis; 9] = [
        Hypothesis::Noise,
        Hypothesis::Delay,
        Hypothesis::Period,
        Hypothesis::Alpha,
        Hypothesis::Speed,
        Hypothesis::Separation,
        Hypothesis::Radius,
        Hypothesis::Epsilon,
        Hypothesis::Gamma,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Hypothesis::Noise => "noise",
            Hypothesis::Delay => "delay",
            Hypothesis::Period => "period",
            Hypothesis::Alpha => "alpha",
            Hypothesis::Speed => "speed",
            Hypothesis::Separation => "separation",
            Hypothesis::Radius => "radius",
            Hypothesis::Epsilon => "epsilon",
            Hypothesis::Gamma => "gamma",
        }
    }

    /// What the value is.
    pub fn parameter(self) -> &'static str {
        match self {
            Hypothesis::Noise => "k = |d_ij| / Delta",
            Hypothesis::Delay => "delay [samples]",
            Hypothesis::Period => "T [s] (zero-order hold)",
            Hypothesis::Alpha => "c = alpha_i / alpha_i(file)",
            Hypothesis::Speed => "k = eta_i / eta_i(file), q_dot_i(0) scaled with it",
            Hypothesis::Separation => "s = min |q_i(0) - q_j(0)| / R",
            Hypothesis::Radius => "r [m]",
            Hypothesis::Epsilon => "epsilon",
            Hypothesis::Gamma => "c = gamma_i / gamma_i(file)",
        }
    }

    pub fn direction(self) -> Direction {
        match self {
            Hypothesis::Separation
            | Hypothesis::Radius
            | Hypothesis::Epsilon
            | Hypothesis::Gamma => Direction::Down,
            _ => Direction::Up,
        }
    }

    /// The assumption a value beyond the certified side breaks (the label of its
    /// counterexamples in the corpus).
    pub fn stress(self) -> Stress {
        match self {
            Hypothesis::Noise => Stress::NoiseAboveDelta,
            Hypothesis::Delay => Stress::MeasurementDelay,
            Hypothesis::Period => Stress::SampledData,
            Hypothesis::Alpha => Stress::AlphaAboveBudget,
            Hypothesis::Speed => Stress::SpeedAboveEta,
            Hypothesis::Separation => Stress::SeparationBelowR,
            Hypothesis::Radius => Stress::RBelowConditionI,
            Hypothesis::Epsilon | Hypothesis::Gamma => Stress::EpsZeroWithNoise,
        }
    }

    pub(super) fn integer(self) -> bool {
        self == Hypothesis::Delay
    }

    pub(super) fn limit_reachable(self) -> bool {
        matches!(self, Hypothesis::Epsilon | Hypothesis::Gamma)
    }

    fn from_name(s: &str) -> Option<Hypothesis> {
        Hypothesis::ALL.into_iter().find(|h| h.name() == s)
    }
}

impl std::str::FromStr for Hypothesis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Hypothesis::from_name(s).ok_or_else(|| {
            format!(
                "--hypothesis must be one of {}, got {s}",
                Hypothesis::ALL.map(|h| h.name()).join(", ")
            )
        })
    }
}
