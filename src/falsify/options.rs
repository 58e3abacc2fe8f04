//! What a search is asked to do (method, guiding requirement, budget, seed, shard) and the
//! limits past which a request is refused.

use super::SpaceError;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    Random,
    Cmaes,
    Local,
}

/// The requirement whose robustness guides the search and whose first confirmed violation ends
/// it (unless it keeps going); candidate violations of the other requirements are reported
/// ([`Outcome::others`](super::Outcome::others)) and do not stop it. `Any` guides by the least of the three and stops on
/// any.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Property {
    /// The least of the three normalized robustness values.
    Any,
    /// (min distance - r) / R.
    Separation,
    /// 1 + 1e-9 - max |u_i| / mu_i.
    InputBound,
    /// V non-increasing (continuous loop): 1 - rise / allowance once V rose; before that in
    /// (1, 1.5] from the least rate at which V fell, if some pair came within R, and in [1.5, 2]
    /// from how far the closest pair stayed outside R, if none did (`lyapunov_score`).
    Lyapunov,
}

impl Property {
    /// Whether a confirmed violation of `kind` is a violation of this requirement (and so ends
    /// a search that does not keep going). Separation includes collisions (r* <= r).
    pub fn covers(self, kind: crate::fuzzing::ViolationKind) -> bool {
        use crate::fuzzing::ViolationKind as K;
        match self {
            Property::Any => true,
            Property::Separation => matches!(kind, K::Separation | K::Collision),
            Property::InputBound => kind == K::InputBound,
            Property::Lyapunov => kind == K::LyapunovIncrease,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    pub method: Method,
    pub property: Property,
    /// Number of candidates at most, simulated or not (a candidate outside the box's hypotheses
    /// is counted but not simulated; a search whose candidates are almost all outside is refused,
    /// see [`MAX_INFEASIBLE_FRACTION`]).
    pub budget: u64,
    pub seed: u64,
    /// Wall-clock limit (s), checked between generations and, every 16 sample instants, inside
    /// each simulation (a simulation cut short is not accounted).
    pub time_limit: Option<f64>,
    /// (i, N): this job is shard i of N.
    pub shard: (u64, u64),
    /// Keep searching after the first confirmed violation (to report the least robustness).
    pub keep_going: bool,
    /// A confirmed violation of *any* requirement ends the search, not only of `property`
    /// (`certify --attack`: every violation of a certified design is a contradiction).
    #[serde(default)]
    pub stop_on_any: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Cmaes,
            property: Property::Any,
            budget: 1000,
            seed: 0,
            time_limit: None,
            shard: (0, 1),
            keep_going: false,
            stop_on_any: false,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FalsifyError {
    #[error(transparent)]
    Space(#[from] SpaceError),
    #[error("{field} must be {constraint}, got {got}")]
    Invalid {
        field: &'static str,
        constraint: &'static str,
        got: String,
    },
    #[error("the search box lies (almost) outside the hypotheses: {infeasible} of {candidates} candidates had an initial separation below {min_separation} m and were not simulated (at most {}% may be); lower --min-separation, widen --position-box, or use --method cmaes/local, which repair candidates", (100.0 * MAX_INFEASIBLE_FRACTION) as u32)]
    MostlyInfeasible {
        infeasible: u64,
        candidates: u64,
        min_separation: f64,
    },
}

/// Most shards of one sweep (`--shard i/N`).
pub const MAX_SHARDS: u64 = 1_000_000;

/// A search is refused ([`FalsifyError::MostlyInfeasible`]) once more than this fraction of its
/// candidates (after at least [`INFEASIBLE_CHECK_AFTER`]) lies outside the box's hypotheses: the
/// budget would be spent on candidates that are never simulated, and "no violation within the
/// budget" would read as a pass. hard/r_below_condition_i (3% feasible under random sampling) is
/// searched; a box with less than 1 feasible candidate in 100 is not.
pub const MAX_INFEASIBLE_FRACTION: f64 = 0.99;
/// Candidates before the infeasible fraction is judged (a search whose budget is smaller is
/// refused only if none of its candidates is feasible).
pub const INFEASIBLE_CHECK_AFTER: u64 = 200;

/// The largest search space CMA-ES accepts (its covariance matrix is d x d).
pub const MAX_CMAES_DIM: usize = 2000;

/// The requirement that guides the search by default for a case: the decrease of V for the
/// stress modes that break the proof's V_dot <= 0 step (theta's sign, noise above Delta, delay,
/// eps = 0, r below (i)), separation for those that break the energy budget or the initial
/// hypotheses, and the least of all three in theorem mode.
pub fn default_property(stress: crate::fuzzing::Stress) -> Property {
    use crate::fuzzing::Stress;
    match stress {
        Stress::ThetaWrongSign
        | Stress::NoiseAboveDelta
        | Stress::MeasurementDelay
        | Stress::EpsZeroWithNoise
        | Stress::RBelowConditionI => Property::Lyapunov,
        Stress::SampledData
        | Stress::AlphaAboveBudget
        | Stress::SeparationBelowR
        | Stress::SpeedAboveEta => Property::Separation,
        Stress::None => Property::Any,
    }
}
