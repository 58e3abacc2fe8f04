//! The scenario document: the types a scenario file (JSON) is read into, with each field's
//! meaning, unit and default.

use crate::controller::ControllerSpec;
use crate::json::tagged;
use crate::limits::MAX_GRID_DIMENSION;
use crate::sensing::spec::SensingSpec;
use serde::{Deserialize, Serialize};

/// A scenario document. Field names follow the paper: R = `detection_radius`,
/// Delta = `sensing_error_bound`, r* = `safe_distance`, r = `avoidance_radius`, h, epsilon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The JSON Schema the file follows, for editors (e.g. `"../docs/src/scenario.schema.json"`,
    /// the schema `cavoid scenario --schema` prints); not read by cavoid.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Free-form provenance notes (e.g. which numbers the paper prints and which were chosen).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Degrees of freedom n of every agent.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::dimension))]
    pub dimension: usize,
    /// R: detection radius (the paper's R = min_i R_i).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub detection_radius: f64,
    /// Delta: bound on the sensing error |d_ij| (the paper's max_i Delta_i).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::zero_or_positive))]
    pub sensing_error_bound: f64,
    /// r*: minimum safe distance (antitarget radius).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub safe_distance: f64,
    /// r: avoidance radius, r* <= r < R.
    pub avoidance_radius: f64,
    /// h = r_bar + Delta, 0 < h < R - Delta.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub h: f64,
    /// epsilon in [0, 1).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::epsilon))]
    pub epsilon: f64,
    /// L_bar of Theorem 5.1 as chosen by the design (the certificate then checks
    /// 0 < L_bar <= eps/((N-1) Delta)); absent: the largest allowed value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub l_bar: Option<f64>,
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::agents))]
    pub agents: Vec<AgentSpec>,
    #[serde(default)]
    pub sensing: SensingSpec,
    /// The avoidance law; absent: the paper's (2)-(6).
    #[serde(default, skip_serializing_if = "ControllerSpec::is_paper")]
    pub controller: ControllerSpec,
    pub simulation: SimulationSpec,
}

/// One agent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    pub dynamics: DynamicsSpec,
    /// Input bound mu_i: |u_i| <= mu_i.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub mu: f64,
    /// Bound eta_i on the initial speed assumed by the design.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub eta: f64,
    pub objective: ObjectiveSpec,
    /// beta_i as stated by the design; if absent, estimated numerically from (17).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub beta: Option<f64>,
    /// mu_bar_i as stated; if absent, mu / (N - 1 + eps + beta).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub mu_bar: Option<f64>,
    /// gamma_i as stated; if absent, eps * mu_bar.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub gamma: Option<f64>,
    pub initial_position: Vec<f64>,
    pub initial_velocity: InitialVelocity,
}

/// Agent dynamics (1).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct PointMassSpec {
    /// m (kg).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub mass: f64,
    /// rho (N s/m).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub damping: f64,
}

/// The parameters of `"model": "added_mass_field"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AddedMassFieldSpec {
    /// m (kg).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub mass: f64,
    /// a (kg), the added mass along w.
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub added_mass: f64,
    /// omega (1/m); |omega| L is at most [`MAX_WAVES_ACROSS`](crate::limits::MAX_WAVES_ACROSS) (L: the scenario's extent).
    pub wavenumber: f64,
    /// rho (N s/m).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::nonneg))]
    pub damping: f64,
}

/// The objective function (17).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub alpha: f64,
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub sigma: f64,
    pub delta: f64,
    pub target: Vec<f64>,
}

/// Initial velocity: an explicit vector, or the paper's rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(untagged)]
pub enum InitialVelocity {
    Vector(Vec<f64>),
    Rule(VelocityRule),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum VelocityRule {
    /// q_dot_i(0) = eta_i q_i^d / |q_i^d| (Section VI); zero when q_i^d = 0.
    EtaAlongTarget,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    #[serde(default)]
    pub mode: Mode,
    /// Simulated time (s).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub horizon: f64,
    /// Sample period T_s (s) (controller period in sampled mode, sensing period in both).
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub step: f64,
    #[serde(default)]
    pub seed: u64,
    /// Error tolerance (absolute and relative) of the adaptive integrator.
    #[serde(default = "default_tolerance")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::tolerance))]
    pub tolerance: f64,
    #[serde(default)]
    pub neighbor_search: NeighborSearch,
}

fn default_tolerance() -> f64 {
    1e-9
}
