//! Sensing-error models: agent i senses agent j at $\hat q^i_j(t) = q_j(t) + d_{ij}(t)$ with
//! $\lVert d_{ij}(t) \rVert \le \Delta$ (Section II). Every model produces $d_{ij}$ at the sensing
//! sample instants $t_k = k T_s$ from the state at $t_k$; the error is held until the next sample.
//!
//! Each model declares the largest error it can produce ([`SensingModel::declared_bound`]);
//! scenario validation rejects a model whose bound exceeds the scenario's Delta unless the
//! scenario opts into it (a stress test). The delay model has no a-priori bound: the simulator
//! reports the largest error every model actually produced.
//!
//! Random models use a counter-based generator keyed by (seed, k, i, j), so the error of a pair
//! at a sample does not depend on the order in which pairs are visited, on the neighbour
//! search, or on threads: same scenario and seed give bit-identical runs.

mod adversary;
mod rng;
mod sensor;
pub mod spec;

pub use adversary::Adversary;
pub use rng::{mix64, uniform_in_ball, PairRng};
pub use sensor::Sensor;
pub use spec::SensingSpec;

use crate::model::avoidance::AvoidanceFunction;
use crate::vecops;

/// A sensing-error model (validated form; see `scenario::SensingSpec` for the JSON).
#[derive(Debug, Clone, PartialEq)]
pub enum SensingModel {
    /// d = 0.
    None,
    /// d uniform in the ball of the given radius, redrawn every sample (Section VI.A).
    UniformBall { radius: f64 },
    /// The same constant vector for every measurement (a calibration offset).
    Bias { vector: Vec<f64> },
    /// q^_j(t_k) = q_j(t_{k - samples}); before t = 0 the initial position is used.
    Delay { samples: usize },
    /// The relative position q_j - q_i is rounded componentwise to multiples of `step`:
    /// |d| <= step sqrt(n) / 2.
    Quantization { step: f64 },
    /// Piecewise-constant errors: `values[((i * N + j) * knots + m) * n ..]` holds d_ij on
    /// [m * period, (m + 1) * period); the last knot is held after the end.
    Sequence {
        period: f64,
        knots: usize,
        values: Vec<f64>,
    },
    /// A closed-loop adversary with errors on the sphere of the given radius.
    Adversary { kind: Adversary, radius: f64 },
    /// An error model of your own (not selectable from JSON).
    Custom(CustomModel),
}

/// A sensing-error model of your own: d_ij at each sample, with its declared bound.
///
/// The simulator calls [`ErrorModel::error`] at the sample instants t_k = k T_s for the pairs
/// that may be within R (the error is held until the next sample, as for the built-in models),
/// so it must be a deterministic function of its arguments (derive randomness from the sample
/// index and the pair, e.g. with [`PairRng`]).
pub trait ErrorModel: Send + Sync + std::fmt::Debug {
    /// A short name.
    fn name(&self) -> &str;
    /// The largest |d_ij| the model can produce in dimension n, if it knows one. `certify`
    /// treats it as the model's claim, not as a checked fact (the sensing hypothesis is then
    /// undecided).
    fn declared_bound(&self, n: usize) -> Option<f64>;
    /// d_ij at sample k (the sensed position of j seen by i is q_j + d_ij), written to `out`.
    fn error(&self, k: u64, ctx: &SenseContext, i: usize, j: usize, out: &mut [f64]);
}

/// A user's [`ErrorModel`] (compared by identity).
#[derive(Debug, Clone)]
pub struct CustomModel(pub std::sync::Arc<dyn ErrorModel>);

impl PartialEq for CustomModel {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl SensingModel {
    /// The largest |d_ij| the model can produce in dimension n, if known a priori.
    pub fn declared_bound(&self, n: usize) -> Option<f64> {
        match self {
            SensingModel::None => Some(0.0),
            SensingModel::UniformBall { radius } => Some(*radius),
            SensingModel::Bias { vector } => Some(vecops::norm(vector)),
            SensingModel::Delay { samples } => {
                if *samples == 0 {
                    Some(0.0)
                } else {
                    None
                }
            }
            SensingModel::Quantization { step } => Some(step * (n as f64).sqrt() / 2.0),
            SensingModel::Sequence { values, .. } => {
                Some(values.chunks(n).map(vecops::norm).fold(0.0, f64::max))
            }
            SensingModel::Adversary { radius, .. } => Some(*radius),
            SensingModel::Custom(m) => m.0.declared_bound(n),
        }
    }
}

/// What a closed-loop model may look at when it picks an error.
pub struct SenseContext<'a> {
    pub n: usize,
    pub n_agents: usize,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub avoidance: AvoidanceFunction,
    pub big_r: f64,
    pub epsilon: f64,
}
