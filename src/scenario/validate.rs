//! [`Scenario::validate`]: every constraint of a scenario file, checked once, into a [`System`].

use super::*;
use crate::controller::{AvoidanceFunction, ControlLaw, Gains, LawContext};
use crate::error::{num, num4, ScenarioError};
use crate::field::{finite, nonneg, positive, vector};
use crate::model::dynamics::{AddedMassField, Dynamics, PointMass};
use crate::model::objective::Objective;
use crate::model::regions::Regions;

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
        let r_delta = crate::model::theory::r_delta(big_r, delta);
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
        let tolerance = tolerance(sim.tolerance)?;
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
        let controller = self.controller.build(&LawContext {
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
            seed: sim.seed,
            tolerance,
            neighbor_search: sim.neighbor_search,
        })
    }
}

/// `simulation.tolerance`: > 0, in [1e-14, 1e-2].
pub(super) fn tolerance(tolerance: f64) -> Result<f64, ScenarioError> {
    let tolerance = positive("simulation.tolerance", tolerance)?;
    if !(MIN_TOLERANCE..=MAX_TOLERANCE).contains(&tolerance) {
        return Err(ScenarioError::invalid(
            "simulation.tolerance",
            format!("in [{MIN_TOLERANCE:e}, {MAX_TOLERANCE:e}]"),
            tolerance,
        ));
    }
    Ok(tolerance)
}
