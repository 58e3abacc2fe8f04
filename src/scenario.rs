//! Scenario files (JSON) and their validation.
//!
//! A [`Scenario`] is the document a user writes; [`Scenario::validate`] turns it into a
//! [`System`] the simulator runs, or rejects it with a [`ScenarioError`] that names the field
//! (as a JSON path) and the constraint. Only what makes the controller or the simulation
//! ill-defined is rejected here (N < 2, r >= R, h >= R - Delta, non-finite numbers, ...). The
//! hypotheses of Theorem 5.1 (initial separation >= R, |q_dot(0)| <= eta, conditions (i)-(iii))
//! are *checked and reported*, not enforced, because breaking them on purpose is how stress
//! tests are built.

use crate::controller::{AvoidanceFunction, ControlLaw, ControllerChoice, Gains, LawContext};
use crate::dynamics::{AddedMassField, Dynamics, PointMass};
use crate::error::ScenarioError;
use crate::objective::Objective;
use crate::regions::Regions;
use crate::sensing::SensingModel;
use serde::{Deserialize, Serialize};

pub use crate::controller::{cbf::CbfSpec, orca::OrcaSpec, ControllerSpec};
pub use crate::sensing::spec::{
    AdversarySpec, BiasSpec, DelaySpec, PairSequence, QuantizationSpec, SensingSpec, SequenceSpec,
    UniformBallSpec,
};
pub use crate::limits::*;
pub use crate::model::agent::{Agent, Origin};
pub(crate) use crate::error::{num, num4};
pub use crate::json::{from_json_object, path_message};
use crate::json::tagged;
use crate::field::{finite, nonneg, positive, vector};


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

        let sensing = self.sensing.build(n, na, delta, step, steps_f as u64)?;

        let avoidance = AvoidanceFunction::new(h, r_delta);
        let controller = self
            .controller
            .build(&LawContext {
                n,
                big_r,
                delta,
                r,
                step,
                continuous: sim.mode == Mode::Continuous,
                agents: &agents,
            })?;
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

}
