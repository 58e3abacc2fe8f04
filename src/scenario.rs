//! Scenario files (JSON) and their validation.
//!
//! A [`Scenario`] is the document a user writes; [`Scenario::validate`] turns it into a
//! [`System`] the simulator runs, or rejects it with a [`ScenarioError`] that names the field
//! (as a JSON path) and the constraint. Only what makes the controller or the simulation
//! ill-defined is rejected here (N < 2, r >= R, h >= R - Delta, non-finite numbers, ...). The
//! hypotheses of Theorem 5.1 (initial separation >= R, |q_dot(0)| <= eta, conditions (i)-(iii))
//! are *checked and reported*, not enforced, because breaking them on purpose is how stress
//! tests are built.

use crate::controller::{
    cbf::Cbf, orca::Orca, AvoidanceFunction, ControlLaw, ControllerChoice, Gains,
};
use crate::dynamics::{AddedMassField, Dynamics, PointMass};
use crate::error::ScenarioError;
use crate::objective::Objective;
use crate::regions::Regions;
use crate::sensing::{Adversary, SensingModel};
use serde::{Deserialize, Serialize};

pub use crate::limits::*;
pub use crate::model::agent::{Agent, Origin};
pub(crate) use crate::error::{num, num4};
pub use crate::json::{from_json_object, path_message};
use crate::json::tagged;
use crate::field::{check_vector, finite, nonneg, positive, vector};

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

/// A scenario document. Field names follow the paper: R = `detection_radius`,
/// Delta = `sensing_error_bound`, r* = `safe_distance`, r = `avoidance_radius`, h, epsilon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Free-form provenance notes (e.g. which numbers the paper prints and which were chosen).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Degrees of freedom n of every agent.
    pub dimension: usize,
    /// R: detection radius (the paper's R = min_i R_i).
    pub detection_radius: f64,
    /// Delta: bound on the sensing error |d_ij| (the paper's max_i Delta_i).
    pub sensing_error_bound: f64,
    /// r*: minimum safe distance (antitarget radius).
    pub safe_distance: f64,
    /// r: avoidance radius, r* <= r < R.
    pub avoidance_radius: f64,
    /// h = r_bar + Delta, 0 < h < R - Delta.
    pub h: f64,
    /// epsilon in [0, 1).
    pub epsilon: f64,
    /// L_bar of Theorem 5.1 as chosen by the design (the certificate then checks
    /// 0 < L_bar <= eps/((N-1) Delta)); absent: the largest allowed value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l_bar: Option<f64>,
    pub agents: Vec<AgentSpec>,
    #[serde(default)]
    pub sensing: SensingSpec,
    /// The avoidance law; absent: the paper's (2)-(6).
    #[serde(default, skip_serializing_if = "ControllerSpec::is_paper")]
    pub controller: ControllerSpec,
    pub simulation: SimulationSpec,
}

/// Which avoidance law drives the agents (`"controller": {"law": "paper" | "orca" | "cbf", ...}`).
/// Every parameter of the peers is optional; the defaults are derived from the scenario and
/// documented per field. Theorem 5.1 (and so `cavoid certify`) is about `paper` only.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "law", rename_all = "snake_case")]
pub enum ControllerSpec {
    /// The paper's law (2)-(6); it has no parameters (`{"law": "paper", "k1": 1}` is refused).
    Paper {},
    /// ORCA (van den Berg et al. 2011) with a bounded-input velocity-tracking law, n = 2
    /// (see `controller::orca`).
    Orca(OrcaSpec),
    /// A CBF safety filter (exponential CBF for double integrators, min-norm QP solved by
    /// Clarabel; see `controller::cbf`).
    Cbf(CbfSpec),
}

impl<'de> Deserialize<'de> for ControllerSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (law, fields) = tagged::object(d, "law")?;
        match law.as_str() {
            "paper" => {
                tagged::variant::<tagged::NoFields, _>(fields).map(|_| ControllerSpec::Paper {})
            }
            "orca" => tagged::variant(fields).map(ControllerSpec::Orca),
            "cbf" => tagged::variant(fields).map(ControllerSpec::Cbf),
            other => Err(tagged::unknown("law", other, &["paper", "orca", "cbf"])),
        }
    }
}

/// The parameters of `"law": "orca"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrcaSpec {
    /// Agent radius r_a; default r/2 (a pair keeps r apart).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// ORCA's time horizon tau; default (R - 2 r_a) / (2 v_max), the time two agents at the
    /// largest v_max need to close the gap between R and contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_horizon: Option<f64>,
    /// Largest planned speed, one value for every agent; default per agent
    /// sqrt(mu_i (R - r) / (4 lambda_max_i)), the speed from which agent i can stop within
    /// (R - r)/8 at full input (ORCA assumes velocities change at once; an inertial agent
    /// needs the margin for its tracking lag).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_speed: Option<f64>,
    /// Time constant of the velocity-tracking law; default per agent
    /// lambda_max_i v_max_i / (4 mu_i) (a quarter of the time to reach v_max at full input).
    /// In mode "continuous" 1 / tracking_time x step is at most [`MAX_STIFFNESS_PER_STEP`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_time: Option<f64>,
    /// Slow-down time scale of the preferred velocity near the target; default 4 x the
    /// tracking time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settle_time: Option<f64>,
}

/// The parameters of `"law": "cbf"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CbfSpec {
    /// r_c of h_ij = |q_i - q^_j|^2 - r_c^2; default r.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// k1 > 0; default 2 p with p = sqrt(min_i mu_i / (max_i lambda_max_i R)). In mode
    /// "continuous" max(k1, sqrt(k0)) x step is at most [`MAX_STIFFNESS_PER_STEP`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    /// k0 > 0; default p^2 (a double pole at -p); s^2 + k1 s + k0 must be Hurwitz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k0: Option<f64>,
    /// Weight of the slack's square in the QP (the barrier rows are normalized, so a row is
    /// missed by at most 1/(1 + w) of the correction it asks for); default 1e6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slack_weight: Option<f64>,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec::Paper {}
    }
}

impl ControllerSpec {
    pub fn is_paper(&self) -> bool {
        matches!(self, ControllerSpec::Paper {})
    }

    /// "paper", "orca" or "cbf".
    pub fn law_name(&self) -> &'static str {
        match self {
            ControllerSpec::Paper {} => "paper",
            ControllerSpec::Orca(_) => "orca",
            ControllerSpec::Cbf(_) => "cbf",
        }
    }

    /// The runtime controller, validated (fields named `controller.<field>`).
    #[allow(clippy::too_many_arguments)]
    fn build(
        &self,
        n: usize,
        big_r: f64,
        delta: f64,
        r: f64,
        step: f64,
        mode: Mode,
        agents: &[Agent],
    ) -> Result<ControllerChoice, ScenarioError> {
        // A law faster than the continuous loop's explicit integrator can follow at a bounded
        // cost per sampling period is refused there (the sampled loop holds the input instead).
        let stiffness = |field: &str,
                         got: f64,
                         stated: bool,
                         rate: f64,
                         what: &str|
         -> Result<(), ScenarioError> {
            if mode == Mode::Continuous && rate * step > MAX_STIFFNESS_PER_STEP {
                return Err(ScenarioError::invalid(
                    format!("controller.{field}"),
                    format!(
                        "such that {what} x simulation.step <= {MAX_STIFFNESS_PER_STEP:e} in mode \"continuous\" (here {} /s x {} s = {}: a stiffness the explicit integrator cannot follow; use mode \"sampled\" or a gentler law{})",
                        num4(rate),
                        num(step),
                        num4(rate * step),
                        if stated {
                            ""
                        } else {
                            "; the value is the default derived from the scenario: state one"
                        }
                    ),
                    num(got),
                ));
            }
            Ok(())
        };
        let opt = |field: &str, x: Option<f64>| -> Result<Option<f64>, ScenarioError> {
            x.map(|x| positive(&format!("controller.{field}"), x))
                .transpose()
        };
        match self {
            ControllerSpec::Paper {} => Ok(ControllerChoice::Paper),
            ControllerSpec::Orca(OrcaSpec {
                radius,
                time_horizon,
                max_speed,
                tracking_time,
                settle_time,
            }) => {
                if n != 2 {
                    return Err(ScenarioError::invalid(
                        "controller.law",
                        "\"orca\" only for dimension 2 (ORCA's linear program is planar)",
                        format!("dimension {n}"),
                    ));
                }
                let radius = opt("radius", *radius)?.unwrap_or(r / 2.0);
                if !(2.0 * radius < big_r) {
                    return Err(ScenarioError::invalid(
                        "controller.radius",
                        format!("< detection_radius / 2 ({})", big_r / 2.0),
                        num(radius),
                    ));
                }
                let max_speed_all = opt("max_speed", *max_speed)?;
                let speeds: Vec<f64> = agents
                    .iter()
                    .map(|a| {
                        max_speed_all.unwrap_or_else(|| {
                            (a.gains.mu * (big_r - r)
                                / (4.0 * a.dynamics.inertia_bounds().lambda_max))
                                .sqrt()
                        })
                    })
                    .collect();
                let vmax = speeds.iter().cloned().fold(0.0, f64::max);
                let time_horizon = opt("time_horizon", *time_horizon)?
                    .unwrap_or((big_r - 2.0 * radius) / (2.0 * vmax));
                let tracking = opt("tracking_time", *tracking_time)?;
                let tracking_time: Vec<f64> = agents
                    .iter()
                    .zip(&speeds)
                    .map(|(a, v)| {
                        tracking.unwrap_or_else(|| {
                            a.dynamics.inertia_bounds().lambda_max * v / (4.0 * a.gains.mu)
                        })
                    })
                    .collect();
                let settle = opt("settle_time", *settle_time)?;
                let settle_time: Vec<f64> = tracking_time
                    .iter()
                    .map(|t| settle.unwrap_or(4.0 * t))
                    .collect();
                for (field, x) in [("max_speed", vmax), ("time_horizon", time_horizon)]
                    .into_iter()
                    .chain(speeds.iter().map(|v| ("max_speed", *v)))
                    .chain(tracking_time.iter().map(|t| ("tracking_time", *t)))
                    .chain(settle_time.iter().map(|t| ("settle_time", *t)))
                {
                    if !(x.is_finite() && x >= MIN_POSITIVE_MAGNITUDE) {
                        return Err(ScenarioError::invalid(
                            format!("controller.{field}"),
                            "a positive finite value (the default derived from the scenario is not; state it)",
                            num(x),
                        ));
                    }
                }
                for t in &tracking_time {
                    stiffness(
                        "tracking_time",
                        *t,
                        tracking.is_some(),
                        1.0 / t,
                        "the tracking rate 1 / tracking_time",
                    )?;
                }
                Ok(ControllerChoice::Orca(Orca {
                    radius,
                    time_horizon,
                    time_step: step,
                    max_speed: speeds,
                    tracking_time,
                    settle_time,
                }))
            }
            ControllerSpec::Cbf(CbfSpec {
                radius,
                k1,
                k0,
                slack_weight,
            }) => {
                let radius = opt("radius", *radius)?.unwrap_or(r);
                if !(radius < big_r - delta) {
                    return Err(ScenarioError::invalid(
                        "controller.radius",
                        format!("< detection_radius - sensing_error_bound ({}) (beyond it a neighbour enters already violating the barrier)", big_r - delta),
                        num(radius),
                    ));
                }
                let mu_min = agents
                    .iter()
                    .map(|a| a.gains.mu)
                    .fold(f64::INFINITY, f64::min);
                let lambda = agents
                    .iter()
                    .map(|a| a.dynamics.inertia_bounds().lambda_max)
                    .fold(0.0, f64::max);
                let p = (mu_min / (lambda * big_r)).sqrt();
                let (k1_stated, k0_stated) = (k1.is_some(), k0.is_some());
                let k1 = opt("k1", *k1)?.unwrap_or(2.0 * p);
                let k0 = opt("k0", *k0)?.unwrap_or(p * p);
                let slack_weight = opt("slack_weight", *slack_weight)?.unwrap_or(1e6);
                if slack_weight > 1e12 {
                    return Err(ScenarioError::invalid(
                        "controller.slack_weight",
                        "<= 1e12 (the QP's conditioning)",
                        num(slack_weight),
                    ));
                }
                for (field, x) in [("k1", k1), ("k0", k0)] {
                    if !(x.is_finite() && x >= MIN_POSITIVE_MAGNITUDE) {
                        return Err(ScenarioError::invalid(
                            format!("controller.{field}"),
                            "a positive finite value (the default derived from the scenario is not; state it)",
                            num(x),
                        ));
                    }
                }
                let (field, got, stated) = if k1 >= k0.sqrt() {
                    ("k1", k1, k1_stated)
                } else {
                    ("k0", k0, k0_stated)
                };
                let rate = k1.max(k0.sqrt());
                stiffness(
                    field,
                    got,
                    stated,
                    rate,
                    "the barrier's fastest rate max(k1, sqrt(k0))",
                )?;
                Ok(ControllerChoice::Cbf(Cbf {
                    radius,
                    k1,
                    k0,
                    slack_weight,
                }))
            }
        }
    }
}

/// One agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    pub dynamics: DynamicsSpec,
    /// Input bound mu_i: |u_i| <= mu_i.
    pub mu: f64,
    /// Bound eta_i on the initial speed assumed by the design.
    pub eta: f64,
    pub objective: ObjectiveSpec,
    /// beta_i as stated by the design; if absent, estimated numerically from (17).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// mu_bar_i as stated; if absent, mu / (N - 1 + eps + beta).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_bar: Option<f64>,
    /// gamma_i as stated; if absent, eps * mu_bar.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    pub initial_position: Vec<f64>,
    pub initial_velocity: InitialVelocity,
}

/// Agent dynamics (1).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum DynamicsSpec {
    /// (16): m q_ddot = u - rho q_dot.
    PointMass(PointMassSpec),
    /// M(q) = m I + a w w^T, w_k = cos(omega q_k), with damping rho.
    AddedMassField(AddedMassFieldSpec),
}

impl<'de> Deserialize<'de> for DynamicsSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (model, fields) = tagged::object(d, "model")?;
        match model.as_str() {
            "point_mass" => tagged::variant(fields).map(DynamicsSpec::PointMass),
            "added_mass_field" => tagged::variant(fields).map(DynamicsSpec::AddedMassField),
            other => Err(tagged::unknown(
                "model",
                other,
                &["point_mass", "added_mass_field"],
            )),
        }
    }
}

/// The parameters of `"model": "point_mass"`, (16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// m [kg].
    pub mass: f64,
    /// rho [N s/m].
    pub damping: f64,
}

/// The parameters of `"model": "added_mass_field"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AddedMassFieldSpec {
    /// m [kg].
    pub mass: f64,
    /// a [kg], the added mass along w.
    pub added_mass: f64,
    /// omega [1/m]; |omega| L is at most [`MAX_WAVES_ACROSS`] (L: the scenario's extent).
    pub wavenumber: f64,
    /// rho [N s/m].
    pub damping: f64,
}

/// The objective function (17).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    pub alpha: f64,
    pub sigma: f64,
    pub delta: f64,
    pub target: Vec<f64>,
}

/// Initial velocity: an explicit vector, or the paper's rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum InitialVelocity {
    Vector(Vec<f64>),
    Rule(VelocityRule),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VelocityRule {
    /// q_dot_i(0) = eta_i q_i^d / |q_i^d| (Section VI); zero when q_i^d = 0.
    EtaAlongTarget,
}

/// Sensing-error model.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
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
#[serde(deny_unknown_fields)]
pub struct UniformBallSpec {
    /// Radius of the ball [m]; default Delta.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Accept a radius above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "bias"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BiasSpec {
    /// The error d_ij [m], one vector of length n for every pair.
    pub vector: Vec<f64>,
    /// Accept |vector| above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "delay"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DelaySpec {
    /// The delay in sampling periods; its history (samples + 1) N n is at most
    /// [`MAX_SENSING_NUMBERS`] numbers.
    pub samples: usize,
}

/// The parameters of `"model": "quantization"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuantizationSpec {
    /// The grid's step [m] (the error is at most step sqrt(n) / 2).
    pub step: f64,
    /// Accept step sqrt(n) / 2 above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "sequence"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SequenceSpec {
    /// Length of each knot's period [s], at least the sampling period.
    pub period: f64,
    /// The errors of the listed ordered pairs, each pair at most once.
    pub pairs: Vec<PairSequence>,
    /// Accept values above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}

/// The parameters of `"model": "adversary"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdversarySpec {
    pub kind: Adversary,
    /// Radius of the ball the adversary picks from [m]; default Delta.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Accept a radius above Delta (a stress test).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_exceeding_bound: bool,
}


/// d_ij on consecutive periods for one ordered pair (i senses j); 0-based agent indices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairSequence {
    pub i: usize,
    pub j: usize,
    pub values: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Controller evaluated at samples and held over the period (a digital implementation).
    #[default]
    Sampled,
    /// Controller evaluated continuously (the paper's setting); sensing errors are still
    /// sampled and held over `step`.
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NeighborSearch {
    /// All pairs for N <= 64 (or n > 6), uniform grid with Verlet lists above.
    #[default]
    Auto,
    AllPairs,
    Grid,
}

impl NeighborSearch {
    /// Whether N agents in dimension n are searched pair by pair (with per-pair statistics)
    /// rather than on the uniform grid.
    pub fn all_pairs(self, n_agents: usize, n: usize) -> bool {
        match self {
            NeighborSearch::AllPairs => true,
            NeighborSearch::Grid => false,
            NeighborSearch::Auto => n_agents <= 64 || n > MAX_GRID_DIMENSION,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    #[serde(default)]
    pub mode: Mode,
    /// Simulated time [s].
    pub horizon: f64,
    /// Sample period T_s [s] (controller period in sampled mode, sensing period in both).
    pub step: f64,
    #[serde(default)]
    pub seed: u64,
    /// Error tolerance (absolute and relative) of the adaptive integrator.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    #[serde(default)]
    pub neighbor_search: NeighborSearch,
}

fn default_tolerance() -> f64 {
    1e-9
}


/// A validated scenario, ready to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub name: String,
    pub n: usize,
    pub law: ControlLaw,
    pub regions: Regions,
    pub delta: f64,
    pub r_delta: f64,
    pub h: f64,
    pub l_bar: Option<f64>,
    pub agents: Vec<Agent>,
    pub sensing: SensingModel,
    /// The avoidance law (the paper's unless the scenario says otherwise).
    pub controller: ControllerChoice,
    pub mode: Mode,
    pub horizon: f64,
    pub step: f64,
    pub steps: u64,
    pub seed: u64,
    pub tolerance: f64,
    pub neighbor_search: NeighborSearch,
}

impl System {
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }
}


impl Scenario {
    /// Parse a scenario from JSON text (no validation; see [`Scenario::validate`]).
    pub fn from_json(text: &str) -> Result<Scenario, ScenarioError> {
        from_json_object(text, "a scenario").map_err(ScenarioError::Json)
    }

    /// Parse and validate.
    pub fn load(text: &str) -> Result<(Scenario, System), ScenarioError> {
        let s = Scenario::from_json(text)?;
        let sys = s.validate()?;
        Ok((s, sys))
    }

    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("scenario serializes")
    }

    /// Check every constraint and build the runtime [`System`].
    pub fn validate(&self) -> Result<System, ScenarioError> {
        let n = self.dimension;
        if n == 0 || n > MAX_DIMENSION {
            return Err(ScenarioError::invalid(
                "dimension",
                format!("in 1..={MAX_DIMENSION}"),
                n,
            ));
        }
        let na = self.agents.len();
        if na < 2 {
            return Err(ScenarioError::invalid(
                "agents",
                "a list of at least 2 agents (N >= 2)",
                format!("{na} agents"),
            ));
        }
        if na > MAX_AGENTS {
            return Err(ScenarioError::invalid(
                "agents",
                format!("a list of at most {MAX_AGENTS} agents"),
                format!("{na} agents"),
            ));
        }
        let big_r = positive("detection_radius", self.detection_radius)?;
        let delta = nonneg("sensing_error_bound", self.sensing_error_bound)?;
        if delta != 0.0 && delta < MIN_POSITIVE_MAGNITUDE {
            // L_bar = eps / ((N - 1) Delta) and the law's Delta-terms must stay finite.
            return Err(ScenarioError::invalid(
                "sensing_error_bound",
                format!("0 or at least {MIN_POSITIVE_MAGNITUDE:e}"),
                num(delta),
            ));
        }
        if delta >= big_r {
            return Err(ScenarioError::invalid(
                "sensing_error_bound",
                format!("< detection_radius ({big_r})"),
                delta,
            ));
        }
        let r_star = positive("safe_distance", self.safe_distance)?;
        if r_star >= big_r {
            return Err(ScenarioError::invalid(
                "safe_distance",
                format!("< detection_radius ({big_r})"),
                r_star,
            ));
        }
        let r = finite("avoidance_radius", self.avoidance_radius)?;
        if r < r_star {
            return Err(ScenarioError::invalid(
                "avoidance_radius",
                format!(">= safe_distance ({r_star})"),
                r,
            ));
        }
        if r >= big_r {
            return Err(ScenarioError::invalid(
                "avoidance_radius",
                format!("< detection_radius ({big_r})"),
                r,
            ));
        }
        // Rounded down, never above the real R - Delta (see `theory::r_delta`).
        let r_delta = crate::theory::r_delta(big_r, delta);
        let h = positive("h", self.h)?;
        if h >= r_delta {
            return Err(ScenarioError::invalid(
                "h",
                format!("< detection_radius - sensing_error_bound ({r_delta})"),
                h,
            ));
        }
        let eps = finite("epsilon", self.epsilon)?;
        if !(0.0..1.0).contains(&eps) {
            return Err(ScenarioError::invalid("epsilon", "in [0, 1)", eps));
        }

        let mut agents = Vec::with_capacity(na);
        for (i, a) in self.agents.iter().enumerate() {
            let p = |f: &str| format!("agents[{i}].{f}");
            let dynamics = match &a.dynamics {
                DynamicsSpec::PointMass(PointMassSpec { mass, damping }) => {
                    Dynamics::PointMass(PointMass {
                        n,
                        mass: positive(&p("dynamics.mass"), *mass)?,
                        damping: nonneg(&p("dynamics.damping"), *damping)?,
                    })
                }
                DynamicsSpec::AddedMassField(AddedMassFieldSpec {
                    mass,
                    added_mass,
                    wavenumber,
                    damping,
                }) => Dynamics::AddedMassField(AddedMassField {
                    n,
                    mass: positive(&p("dynamics.mass"), *mass)?,
                    added_mass: nonneg(&p("dynamics.added_mass"), *added_mass)?,
                    wavenumber: finite(&p("dynamics.wavenumber"), *wavenumber)?,
                    damping: nonneg(&p("dynamics.damping"), *damping)?,
                }),
            };
            let mu = positive(&p("mu"), a.mu)?;
            let eta = nonneg(&p("eta"), a.eta)?;
            let o = &a.objective;
            let alpha = positive(&p("objective.alpha"), o.alpha)?;
            let sigma = positive(&p("objective.sigma"), o.sigma)?;
            let od = finite(&p("objective.delta"), o.delta)?;
            if od <= 0.5 {
                return Err(ScenarioError::invalid(
                    p("objective.delta"),
                    "> 0.5 (grad (17) is continuous at the target only then)",
                    od,
                ));
            }
            let target = vector(&p("objective.target"), &o.target, n)?;
            let objective = Objective::new(alpha, sigma, od, target.clone());
            let (beta, beta_origin) = match a.beta {
                Some(b) => (positive(&p("beta"), b)?, Origin::Stated),
                None => (objective.beta_estimate().value, Origin::Derived),
            };
            let derived = Gains::derived(mu, beta, na, eps);
            let (mu_bar, mu_bar_origin) = match a.mu_bar {
                Some(m) => (positive(&p("mu_bar"), m)?, Origin::Stated),
                None => (derived.mu_bar, Origin::Derived),
            };
            let (gamma, gamma_origin) = match a.gamma {
                Some(g) => (nonneg(&p("gamma"), g)?, Origin::Stated),
                None => (eps * mu_bar, Origin::Derived),
            };
            let q0 = vector(&p("initial_position"), &a.initial_position, n)?;
            let qd0 = match &a.initial_velocity {
                InitialVelocity::Vector(v) => vector(&p("initial_velocity"), v, n)?,
                InitialVelocity::Rule(VelocityRule::EtaAlongTarget) => {
                    let d = crate::vecops::norm(&target);
                    if d == 0.0 {
                        vec![0.0; n]
                    } else {
                        target.iter().map(|x| eta * x / d).collect()
                    }
                }
            };
            agents.push(Agent {
                dynamics,
                gains: Gains {
                    mu,
                    beta,
                    mu_bar,
                    gamma,
                },
                eta,
                objective,
                q0,
                qd0,
                beta_origin,
                mu_bar_origin,
                gamma_origin,
            });
        }

        // The added-mass model's inertia varies on the length 1/omega: across the scenario's
        // extent L (the widest side of the box around every position and target, plus R) it
        // must not oscillate more often than an integrator can follow (in both loops: the
        // sampled one integrates such an agent over each hold).
        let extent = (0..n)
            .map(|k| {
                let (lo, hi) = agents
                    .iter()
                    .flat_map(|a| [a.q0[k], a.objective.target[k]])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                        (lo.min(x), hi.max(x))
                    });
                hi - lo
            })
            .fold(0.0f64, f64::max)
            + big_r;
        for (i, a) in agents.iter().enumerate() {
            if let Dynamics::AddedMassField(m) = &a.dynamics {
                let waves = m.wavenumber.abs() * extent;
                if waves > MAX_WAVES_ACROSS {
                    return Err(ScenarioError::invalid(
                        format!("agents[{i}].dynamics.wavenumber"),
                        format!(
                            "such that |wavenumber| L <= {MAX_WAVES_ACROSS:e}, with L = {} m the scenario's extent (the widest side of the box around the positions and targets, plus R); here {}: M(q) would vary faster along the way than an integrator can follow",
                            num4(extent),
                            num4(waves)
                        ),
                        num(m.wavenumber),
                    ));
                }
            }
        }

        let sim = &self.simulation;
        let horizon = positive("simulation.horizon", sim.horizon)?;
        let step = positive("simulation.step", sim.step)?;
        if step > horizon {
            return Err(ScenarioError::invalid(
                "simulation.step",
                format!("<= simulation.horizon ({horizon})"),
                step,
            ));
        }
        let steps_f = (horizon / step).round();
        if steps_f > MAX_STEPS {
            return Err(ScenarioError::invalid(
                "simulation.horizon / simulation.step",
                format!("<= {MAX_STEPS:e} steps"),
                steps_f,
            ));
        }
        // The loops run whole sampling periods: a horizon between two multiples of the step
        // would be cut short (or run past) without a word. Decimal steps such as 0.01 are not
        // f64 values, so the multiple is compared with a slack (1e-9 of a step, and 1e-12 of the
        // count for the rounding of long horizons) far above their rounding.
        if ((horizon / step) - steps_f).abs() > 1e-9 + 1e-12 * steps_f {
            let lower = steps_f.min((horizon / step).floor()).max(1.0);
            return Err(ScenarioError::invalid(
                "simulation.horizon",
                format!(
                    "a whole number of simulation.step ({step} s): the run ends at a sample instant (e.g. {} s or {} s)",
                    num(lower * step),
                    num((lower + 1.0) * step)
                ),
                format!("{} ({} steps)", num(horizon), num(horizon / step)),
            ));
        }
        let tolerance = positive("simulation.tolerance", sim.tolerance)?;
        if !(1e-14..=1e-2).contains(&tolerance) {
            return Err(ScenarioError::invalid(
                "simulation.tolerance",
                "in [1e-14, 1e-2]",
                tolerance,
            ));
        }
        if sim.mode == Mode::Continuous && na > MAX_AGENTS_CONTINUOUS {
            return Err(ScenarioError::invalid(
                "agents",
                format!("at most {MAX_AGENTS_CONTINUOUS} agents in continuous mode (use mode \"sampled\")"),
                format!("{na} agents"),
            ));
        }

        let all_pairs = sim.neighbor_search.all_pairs(na, n);
        match sim.neighbor_search {
            NeighborSearch::Grid => {
                if n > MAX_GRID_DIMENSION {
                    return Err(ScenarioError::invalid(
                        "simulation.neighbor_search",
                        format!("\"auto\" or \"all_pairs\" for dimension {n}: the grid serves dimension <= {MAX_GRID_DIMENSION} (it visits 3^n cells per agent, 3^{n} here)"),
                        "\"grid\"",
                    ));
                }
            }
            NeighborSearch::AllPairs | NeighborSearch::Auto => {}
        }
        if all_pairs && na > MAX_AGENTS_ALL_PAIRS {
            let pairs = na as f64 * (na as f64 - 1.0) / 2.0;
            return Err(ScenarioError::invalid(
                "agents",
                format!(
                    "at most {MAX_AGENTS_ALL_PAIRS} agents with the all-pairs neighbour search (it keeps statistics for each of the N (N - 1) / 2 = {pairs:.3e} pairs, about {:.1} GB here){}",
                    pairs * 128.0 / 1e9,
                    if n > MAX_GRID_DIMENSION {
                        format!("; the grid serves dimension <= {MAX_GRID_DIMENSION}, this scenario has {n}")
                    } else {
                        "; use neighbor_search \"auto\" or \"grid\"".to_string()
                    }
                ),
                format!("{na} agents"),
            ));
        }

        let sensing = self.sensing_model(n, na, delta, step, steps_f as u64)?;

        let avoidance = AvoidanceFunction::new(h, r_delta);
        let controller = self
            .controller
            .build(n, big_r, delta, r, step, sim.mode, &agents)?;
        Ok(System {
            name: self.name.clone(),
            n,
            law: ControlLaw {
                n_agents: na,
                big_r,
                epsilon: eps,
                avoidance,
            },
            regions: Regions {
                r_star,
                r,
                r_bar: h - delta,
                big_r,
            },
            delta,
            r_delta,
            h,
            l_bar: match self.l_bar {
                Some(l) => Some(positive("l_bar", l)?),
                None => None,
            },
            agents,
            sensing,
            controller,
            mode: sim.mode,
            horizon,
            step,
            steps: steps_f as u64,
            seed: sim.seed,
            tolerance,
            neighbor_search: sim.neighbor_search,
        })
    }

    fn sensing_model(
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
        Ok(match &self.sensing {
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
                if *samples > 1_000_000 {
                    return Err(ScenarioError::invalid(
                        "sensing.samples",
                        "<= 1000000",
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
