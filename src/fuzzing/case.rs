//! Decoding fuzzer bytes into cases.

use crate::controller::Controller;
pub use crate::hypothesis::Stress;
use crate::scenario::{AdversarySpec, ControllerSpec, DelaySpec, PointMassSpec, SequenceSpec};
use crate::scenario::{
    AgentSpec, DynamicsSpec, InitialVelocity, Mode, NeighborSearch, ObjectiveSpec, PairSequence,
    Scenario, SensingSpec, SimulationSpec,
};
use crate::sensing::Adversary;
use arbitrary::Unstructured;
use serde::{Deserialize, Serialize};

/// Which fuzz target decoded the bytes (they read them differently).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// The fuzzer chooses the scenario family and the sensing errors.
    AdversarialNoise,
    /// Zero or fixed noise; the fuzzer chooses initial positions, velocities and targets.
    AdversarialInit,
    /// As `adversarial_init`, with one stress mode forced (the planted-defect benchmark); the
    /// forced mode is part of the target, so saved inputs replay the same way.
    Planted(Stress),
    /// Found by `cavoid falsify` (the raw input is the candidate's cube coordinates, not bytes
    /// to decode; the JSON case is replayed directly).
    Falsify,
}

impl Target {
    pub fn name(self) -> &'static str {
        match self {
            Target::AdversarialNoise => "adversarial_noise",
            Target::AdversarialInit => "adversarial_init",
            Target::Planted(_) => "planted",
            Target::Falsify => "falsify",
        }
    }
    /// `adversarial_noise`, `adversarial_init`, or `planted:<stress>` (e.g. `planted:theta_wrong_sign`).
    pub fn from_name(s: &str) -> Option<Target> {
        match s {
            "adversarial_noise" => Some(Target::AdversarialNoise),
            "adversarial_init" => Some(Target::AdversarialInit),
            "falsify" => Some(Target::Falsify),
            _ => {
                let stress = s.strip_prefix("planted:")?;
                let st: Stress =
                    serde_json::from_value(serde_json::Value::String(stress.into())).ok()?;
                Some(Target::Planted(st))
            }
        }
    }
    /// File-name stem: the name, and the forced stress for `planted`.
    pub fn stem(self) -> String {
        match self {
            Target::Planted(s) => format!(
                "planted-{}",
                serde_json::to_value(s)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default()
            ),
            t => t.name().to_string(),
        }
    }
}

/// A decoded case: a scenario (as JSON-renderable data) plus what was done to it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub target: Target,
    pub stress: Stress,
    /// The scenario, with its controller (`scenario.controller`; the paper's law by default).
    pub scenario: Scenario,
    /// A controller of your own that replaces the scenario's (not part of the JSON: a case with
    /// one is attacked, not saved): see `examples/my_controller.rs`.
    #[serde(skip)]
    pub custom: CustomController,
}

/// A user's [`Controller`] for a [`Case`] (compared by identity).
#[derive(Debug, Clone, Default)]
pub struct CustomController(pub Option<std::sync::Arc<dyn Controller>>);

impl PartialEq for CustomController {
    fn eq(&self, other: &Self) -> bool {
        match (&self.0, &other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => std::sync::Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl Case {
    /// A case from JSON text: a corpus entry (an object with `case`; its case), a planted case
    /// (with `stress`) or a scenario. Errors name the field path, prefixed with what the text
    /// was read as (`corpus entry: `, `case: `; `JSON: ` when it is no JSON object).
    pub fn from_json(text: &str) -> Result<Case, String> {
        Case::from_json_entry(text).map(|(case, _)| case)
    }

    /// [`Case::from_json`], with the corpus entry when the text is one (its recorded violation
    /// is what `cavoid validate` proves).
    pub fn from_json_entry(text: &str) -> Result<(Case, Option<super::CorpusEntry>), String> {
        let value: serde_json::Value =
            crate::json::from_json_object(text, "a scenario, planted case or corpus entry")
                .map_err(|e| format!("JSON: {e}"))?;
        fn with_path<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> Result<T, String> {
            serde_path_to_error::deserialize(v).map_err(crate::json::path_message)
        }
        if value.get("case").is_some() {
            with_path(value)
                .map(|e: super::CorpusEntry| (e.case.clone(), Some(e)))
                .map_err(|e| format!("corpus entry: {e}"))
        } else if value.get("stress").is_some() {
            with_path::<Case>(value)
                .map(|c| (c, None))
                .map_err(|e| format!("case: {e}"))
        } else {
            Scenario::from_json(text)
                .map(|s| (Case::of_scenario(s), None))
                .map_err(|e| e.to_string())
        }
    }

    /// The validated system, with the planted defect applied, or why there is none: the
    /// scenario's validation error, or a planted defect that takes no other controller.
    pub fn system_or_why(&self) -> Result<crate::scenario::System, String> {
        let mut sys = self.scenario.validate().map_err(|e| e.to_string())?;
        if let Some(c) = &self.custom.0 {
            sys = sys.with_controller(c.clone());
        }
        if self.stress == Stress::ThetaWrongSign {
            // The planted defect is a modified paper's law: not a case for another controller.
            if !sys.controller().is_paper() {
                return Err(format!(
                    "the planted defect {:?} modifies the paper's law and takes no other controller ({})",
                    self.stress,
                    self.scenario.controller.law_name()
                ));
            }
            let law = *sys.law();
            sys = sys.with_controller(std::sync::Arc::new(super::planted::WrongSignTheta(law)));
        }
        Ok(sys)
    }

    /// A scenario as a theorem-mode case for the falsifier (target `falsify`, no stress).
    pub fn of_scenario(scenario: Scenario) -> Case {
        Case {
            target: Target::Falsify,
            stress: Stress::None,
            scenario,
            custom: CustomController::default(),
        }
    }

    /// The case with another controller: the scenario's (`spec`, recorded in the JSON).
    pub fn with_controller(mut self, spec: ControllerSpec) -> Case {
        self.scenario.controller = spec;
        self
    }

    /// The case attacking a controller of your own (not recorded in the JSON).
    pub fn with_custom(mut self, controller: std::sync::Arc<dyn Controller>) -> Case {
        self.custom = CustomController(Some(controller));
        self
    }

    /// [`Case::system_or_why`] without the reason.
    pub fn system(&self) -> Option<crate::scenario::System> {
        self.system_or_why().ok()
    }
}

fn unit(u: &mut Unstructured) -> f64 {
    // 16 bits of resolution in [0, 1].
    u.arbitrary::<u16>().unwrap_or(0) as f64 / 65535.0
}

fn range(u: &mut Unstructured, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit(u)
}

/// A vector in the ball of the given radius (n coordinates in [-1, 1]^n, scaled into the ball).
fn in_ball(u: &mut Unstructured, n: usize, radius: f64) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| range(u, -1.0, 1.0)).collect();
    let norm = crate::vecops::norm(&v);
    let s = if norm > 1.0 { radius / norm } else { radius };
    v.iter().map(|x| x * s).collect()
}

/// The physical part of a case: everything but the design.
struct Physics {
    r_star_frac: f64,
    eps: f64,
    masses: Vec<f64>,
    dampings: Vec<f64>,
    mus: Vec<f64>,
    etas: Vec<f64>,
    sigmas: Vec<f64>,
    deltas: Vec<f64>,
}

/// Derive a design that satisfies Theorem 5.1 (Delta > 0) or Corollary 5.1 (Delta = 0) with
/// margins, in f64: returns (r*, r, h, eps, alpha per agent, beta per agent) or None.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn theorem_design(
    n: usize,
    na: usize,
    big_r: f64,
    delta: f64,
    eps: f64,
    r_star_frac: f64,
    lambda_max: &[f64],
    mus: &[f64],
    etas: &[f64],
    objectives: &[(f64, f64)],
    h_pos: f64,
) -> Option<(f64, f64, f64, f64, Vec<f64>, Vec<f64>)> {
    use crate::model::theory;
    // The decoder's own R - Delta (round to nearest), kept so that every committed input decodes
    // to the same case bit for bit; the controller holds `theory::r_delta` (rounded down).
    let rd = big_r - delta;
    // beta for alpha = 1, 1e-6 above the f64 estimate (whose relative accuracy is 1e-12).
    let beta1: Vec<f64> = objectives
        .iter()
        .map(|&(sigma, dl)| {
            crate::model::objective::Objective::new(1.0, sigma, dl, vec![0.0; n])
                .beta_estimate()
                .value
                * (1.0 + 1e-6)
        })
        .collect();
    let (eps, r_star, r, h) = if delta > 0.0 {
        let lbar = theory::l_bar_max(eps, na, delta) * (1.0 - 1e-6);
        let r = theory::r_min_paper(n, lbar, delta);
        let r_star = (r_star_frac * r).max(1e-3 * r);
        let (lo, hi) = crate::model::theory::printed_h_bounds(lbar, rd, n)?;
        // Keep away from the ends of the printed interval and require r < h_lower.
        if !(r < lo && hi < rd && lo < hi) {
            return None;
        }
        let w = hi - lo;
        let h = lo + w * (0.01 + 0.98 * h_pos);
        (eps, r_star, r, h)
    } else {
        let r_star = r_star_frac * big_r * 0.5;
        let r = r_star;
        let h = r + (big_r - r) * (0.05 + 0.9 * h_pos);
        (0.0, r_star, r, h)
    };
    if !(r < h && h < rd) {
        return None;
    }
    // (iii) / (15) with equal alpha: solve sum alpha = 0.9 * budget(alpha) by bisection.
    let base = if delta > 0.0 {
        (rd + h) / 2.0
    } else {
        (big_r + h) / 2.0
    } - r;
    let kinetic = |alpha: f64| -> f64 {
        (0..na)
            .map(|i| {
                let mu_bar = theory::mu_bar_law_4(mus[i], na, eps, beta1[i] * alpha);
                theory::kinetic_term(lambda_max[i], etas[i], mu_bar)
            })
            .sum()
    };
    let slack = |alpha: f64| 0.9 * (base - kinetic(alpha)) - na as f64 * alpha;
    if slack(0.0) <= 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (0.0, base / na as f64);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if slack(m) > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    if lo <= 1e-9 {
        return None;
    }
    let alphas = vec![lo; na];
    let betas = beta1.iter().map(|b| b * lo).collect();
    Some((r_star, r, h, eps, alphas, betas))
}

/// Decode bytes into a case, or None when the bytes do not describe a feasible one.
pub fn decode(target: Target, data: &[u8]) -> Option<Case> {
    if target == Target::Falsify {
        return None;
    }
    let mut u = Unstructured::new(data);
    let stress: Stress = match target {
        // The planted-defect benchmark forces its mode (no byte is spent on it).
        Target::Planted(st) => st,
        _ if u.arbitrary::<u8>().ok()? < 160 => Stress::None,
        _ => u.arbitrary().ok()?,
    };
    let n = if u.arbitrary::<bool>().ok()? { 3 } else { 2 };
    let na = 2 + (u.arbitrary::<u8>().ok()? % 7) as usize;
    let big_r = range(&mut u, 5.0, 40.0);
    let init_like = matches!(target, Target::AdversarialInit | Target::Planted(_));
    // Modes whose broken assumption is about the sensing error need Delta > 0.
    let needs_noise = matches!(stress, Stress::EpsZeroWithNoise | Stress::RBelowConditionI);
    let zero_noise = init_like && u.arbitrary::<bool>().ok()? && !needs_noise;
    let mut delta = if zero_noise {
        0.0
    } else {
        big_r * range(&mut u, 0.002, 0.03)
    };
    let p = Physics {
        r_star_frac: range(&mut u, 0.2, 1.0),
        eps: range(&mut u, 0.3, 0.95),
        masses: (0..na).map(|_| range(&mut u, 0.5, 5.0)).collect(),
        dampings: (0..na).map(|_| range(&mut u, 0.0, 1.0)).collect(),
        mus: (0..na).map(|_| range(&mut u, 10.0, 200.0)).collect(),
        etas: (0..na).map(|_| range(&mut u, 0.0, 3.0)).collect(),
        sigmas: (0..na).map(|_| range(&mut u, 0.3, 1.5) * big_r).collect(),
        deltas: (0..na).map(|_| range(&mut u, 1.0, 7.0).round()).collect(),
    };
    let h_pos = unit(&mut u);
    let objectives: Vec<(f64, f64)> = p
        .sigmas
        .iter()
        .copied()
        .zip(p.deltas.iter().copied())
        .collect();
    let (r_star, r, h, mut eps, mut alphas, betas) = theorem_design(
        n,
        na,
        big_r,
        delta,
        p.eps,
        p.r_star_frac,
        &p.masses,
        &p.mus,
        &p.etas,
        &objectives,
        h_pos,
    )?;
    let alpha_design = alphas.clone();
    // Initial state: a lattice with spacing >= R (x (1 + gap)) and jitter that keeps pairs >= R.
    let gap = range(&mut u, 0.01, 0.5);
    let spacing = big_r * (1.0 + gap);
    let side = (na as f64).powf(1.0 / n as f64).ceil() as usize;
    let jitter = (spacing - big_r) / 2.0 * 0.999;
    let mut q0 = Vec::new();
    for i in 0..na {
        let mut idx = i;
        let off = in_ball(&mut u, n, jitter);
        let mut q = vec![0.0; n];
        for k in 0..n {
            q[k] = (idx % side) as f64 * spacing + off[k];
            idx /= side;
        }
        q0.push(q);
    }
    let extent = spacing * side as f64;
    let targets: Vec<Vec<f64>> = (0..na)
        .map(|_| {
            (0..n)
                .map(|_| range(&mut u, -0.25, 1.25) * extent)
                .collect()
        })
        .collect();
    let mut v0: Vec<Vec<f64>> = (0..na)
        .map(|i| in_ball(&mut u, n, p.etas[i] * (1.0 - 1e-9)))
        .collect();
    // Sensing.
    let mut sensing = if delta == 0.0 {
        SensingSpec::None
    } else if init_like {
        SensingSpec::Adversary(AdversarySpec {
            kind: Adversary::Farther,
            radius: None,
            allow_exceeding_bound: false,
        })
    } else {
        match u.arbitrary::<u8>().ok()? % 4 {
            0 => SensingSpec::Adversary(AdversarySpec {
                kind: Adversary::LyapunovAscent,
                radius: None,
                allow_exceeding_bound: false,
            }),
            1 => SensingSpec::Adversary(AdversarySpec {
                kind: Adversary::Farther,
                radius: None,
                allow_exceeding_bound: false,
            }),
            _ => {
                let knots = 1 + (u.arbitrary::<u8>().ok()? % 8) as usize;
                let mut pairs = Vec::new();
                for i in 0..na {
                    for j in 0..na {
                        if i != j {
                            let values = (0..knots)
                                .map(|_| in_ball(&mut u, n, delta * (1.0 - 1e-12)))
                                .collect();
                            pairs.push(PairSequence { i, j, values });
                        }
                    }
                }
                SensingSpec::Sequence(SequenceSpec {
                    period: range(&mut u, 0.05, 2.0),
                    pairs,
                    allow_exceeding_bound: false,
                })
            }
        }
    };
    let mut mode = Mode::Continuous;
    let mut step = 0.01;
    // Break one assumption if asked to.
    match stress {
        Stress::None | Stress::ThetaWrongSign => {}
        Stress::NoiseAboveDelta => {
            let k = range(&mut u, 2.0, 10.0);
            sensing = SensingSpec::Adversary(AdversarySpec {
                kind: Adversary::Farther,
                radius: Some(k * delta.max(0.01 * big_r)),
                allow_exceeding_bound: true,
            });
        }
        Stress::SampledData => {
            // The controller held over a sampling period of 0.2-2 s (the proof assumes a
            // continuous-time law).
            mode = Mode::Sampled;
            step = range(&mut u, 0.2, 2.0);
        }
        Stress::MeasurementDelay => {
            sensing = SensingSpec::Delay(DelaySpec {
                samples: 1 + (u.arbitrary::<u8>().ok()? % 50) as usize,
            })
        }
        Stress::EpsZeroWithNoise => eps = 0.0,
        Stress::RBelowConditionI => {
            // The sensor is worse than the design assumed: Delta raised (declared and produced,
            // by the worst-case adversary) until r is well below what (i) requires for it.
            let factor = crate::model::theory::c_n(n) * (na as f64 - 1.0) / (4.0 * eps) + 1.0;
            // (i) needs r >= factor * Delta; take Delta = k r / factor with k in [2, 10], capped
            // so that r - Delta and R - Delta - h stay positive.
            let k = range(&mut u, 2.0, 10.0);
            delta = (k * r / factor).min(0.9 * r).min(0.9 * (big_r - h));
            sensing = SensingSpec::Adversary(AdversarySpec {
                kind: Adversary::LyapunovAscent,
                radius: None,
                allow_exceeding_bound: false,
            });
        }
        Stress::AlphaAboveBudget => {
            // 3x to 300x the (iii) budget (log-uniform).
            let k = 3.0 * 100f64.powf(unit(&mut u));
            alphas.iter_mut().for_each(|a| *a *= k)
        }
        Stress::SeparationBelowR => {
            let shrink = range(&mut u, 0.05, 0.9);
            q0.iter_mut()
                .for_each(|q| q.iter_mut().for_each(|x| *x *= shrink));
        }
        Stress::SpeedAboveEta => {
            // Speeds of the order of what full braking stops within R (sqrt(mu/m R)), in
            // directions the input chooses.
            for (i, v) in v0.iter_mut().enumerate() {
                let speed =
                    p.etas[i] + range(&mut u, 0.5, 3.0) * (p.mus[i] / p.masses[i] * big_r).sqrt();
                *v = in_ball(&mut u, n, 1.0);
                let norm = crate::vecops::norm(v).max(1e-12);
                v.iter_mut().for_each(|x| *x *= speed / norm);
            }
        }
    }
    let agents = (0..na)
        .map(|i| {
            // beta scales with alpha (only (iii) is broken by AlphaAboveBudget).
            let beta = betas[i] * alphas[i] / alpha_design[i];
            let mu_bar = crate::model::theory::mu_bar_law_4(p.mus[i], na, eps, beta) * (1.0 - 1e-9);
            AgentSpec {
                dynamics: DynamicsSpec::PointMass(PointMassSpec {
                    mass: p.masses[i],
                    damping: p.dampings[i],
                }),
                mu: p.mus[i],
                eta: p.etas[i],
                objective: ObjectiveSpec {
                    alpha: alphas[i],
                    sigma: p.sigmas[i],
                    delta: p.deltas[i],
                    target: targets[i].clone(),
                },
                beta: Some(beta),
                mu_bar: Some(mu_bar),
                gamma: Some(crate::model::theory::gamma_law_4(eps, mu_bar) * (1.0 - 1e-9)),
                initial_position: q0[i].clone(),
                initial_velocity: InitialVelocity::Vector(v0[i].clone()),
            }
        })
        .collect();
    // A whole number of sampling periods (validation refuses any other horizon), the nearest to
    // the drawn length.
    let horizon = (range(&mut u, 2.0, 10.0) / step).round().max(1.0) * step;
    let scenario = Scenario {
        schema: None,
        name: format!("fuzz_{}", target.name()),
        description: String::new(),
        notes: vec![],
        dimension: n,
        detection_radius: big_r,
        sensing_error_bound: delta,
        safe_distance: r_star,
        avoidance_radius: r,
        h,
        epsilon: eps,
        l_bar: None,
        agents,
        sensing,
        controller: Default::default(),
        simulation: SimulationSpec {
            mode,
            horizon,
            step,
            seed: 0,
            tolerance: 1e-9,
            neighbor_search: NeighborSearch::AllPairs,
        },
    };
    // Reject what validation rejects (e.g. a stress value out of range).
    scenario.validate().ok()?;
    Some(Case {
        custom: Default::default(),
        target,
        stress,
        scenario,
    })
}
