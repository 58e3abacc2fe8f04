//! A value of a hypothesis's parameter applied to the scenario: the file's own value, the case
//! at a value (law (4)'s gains re-derived where the file states them), and the falsifier's
//! searches there.

use super::{BracketError, Direction, Hypothesis, Parameter};
use crate::falsify::{NoiseChoice, SpaceOptions};
use crate::fuzzing::{Case, Stress};
use crate::model::theory::{next_down, next_up};
use crate::scenario::{DelaySpec, UniformBallSpec};
use crate::scenario::{InitialVelocity, Mode, Scenario, SensingSpec};
use cavoid_proofs::quantities as q;

/// The scenario's law-(4) gains re-derived for its (eps, beta) where the base states them, with
/// `cavoid design`'s rounding (the f64 just below their certified enclosures).
fn rederive_gains(sc: &mut Scenario, stated_l_bar: bool) {
    let na = sc.agents.len();
    let eps = sc.epsilon;
    for a in &mut sc.agents {
        let (Some(_), Some(beta)) = (a.mu_bar, a.beta) else {
            continue;
        };
        let mu_bar = next_down(q::mu_bar_law_4(a.mu, na, eps, beta).inf());
        a.mu_bar = Some(mu_bar);
        if a.gamma.is_some() {
            a.gamma = Some(if eps == 0.0 {
                0.0
            } else {
                next_down(q::gamma_law_4(eps, mu_bar).inf())
            });
        }
    }
    if stated_l_bar && eps == 0.0 {
        // L_bar in (0, eps/((N-1) Delta)] is empty: leave it to the validator's default.
        sc.l_bar = None;
    } else if stated_l_bar && sc.sensing_error_bound > 0.0 {
        sc.l_bar =
            Some(crate::model::theory::l_bar_max(eps, na, sc.sensing_error_bound) * (1.0 - 1e-9));
    }
}

/// The bracket's view of a base case and of the hypothesis pushed.
pub(super) struct Base {
    pub(super) case: Case,
    pub(super) sys: crate::scenario::System,
    pub(super) h: Hypothesis,
    /// `h`'s parameter.
    pub(super) p: Parameter,
}

/// Why a hypothesis without a parameter is not bracketed.
const CERTIFIED_ONLY: &str = "it has no parameter to push: it is certified only (cavoid certify)";

impl Base {
    pub(super) fn new(case: Case, h: Hypothesis) -> Result<Base, BracketError> {
        let sys = case
            .scenario
            .validate()
            .map_err(|e| BracketError::Scenario(e.to_string()))?;
        let p = h
            .parameter()
            .ok_or_else(|| Self::inapplicable(h, CERTIFIED_ONLY))?;
        Ok(Base { case, sys, h, p })
    }

    /// The far end of the parameter in the harsh direction (Down: approached, never reached
    /// unless [`Parameter::limit_reachable`]): the least initial separation stays above r (at r
    /// the violation is the initial state itself), the others go down to 0.
    pub(super) fn limit(&self) -> f64 {
        match (self.p.harsh, self.h) {
            (Direction::Up, _) => f64::INFINITY,
            (Direction::Down, Hypothesis::Separation) => {
                self.case.scenario.avoidance_radius / self.case.scenario.detection_radius
            }
            (Direction::Down, _) => 0.0,
        }
    }

    fn inapplicable(h: Hypothesis, why: impl Into<String>) -> BracketError {
        BracketError::Inapplicable {
            hypothesis: h.name(),
            why: why.into(),
        }
    }

    /// The file's value of the parameter, or why the hypothesis does not apply.
    pub(super) fn nominal(&self) -> Result<f64, BracketError> {
        let h = self.h;
        let sc = &self.case.scenario;
        let sys = &self.sys;
        if !sys.controller().is_paper() {
            return Err(Self::inapplicable(
                h,
                format!(
                    "the scenario's controller is {}: a bracket sets Theorem 5.1's certified bound against the first violation, and the theorem is about the paper's law (2)-(6) only (use cavoid falsify for other laws)",
                    sys.controller().name()
                ),
            ));
        }
        Ok(match h {
            Hypothesis::Noise => {
                if sc.sensing_error_bound == 0.0 {
                    return Err(Self::inapplicable(
                        h,
                        "sensing_error_bound is 0 (a multiple of Delta = 0 is 0); bracket --hypothesis delay, or set a Delta > 0",
                    ));
                }
                1.0
            }
            Hypothesis::Delay => match sc.sensing {
                SensingSpec::Delay(DelaySpec { samples }) => samples as f64,
                _ => 0.0,
            },
            Hypothesis::Period => match sys.mode() {
                Mode::Continuous => 0.0,
                Mode::Sampled => sys.step(),
            },
            Hypothesis::Alpha => {
                if sys.agents().iter().all(|a| a.objective.alpha == 0.0) {
                    return Err(Self::inapplicable(
                        h,
                        "every alpha_i is 0 (a multiple of 0 is 0)",
                    ));
                }
                1.0
            }
            Hypothesis::Speed => {
                if sys.agents().iter().any(|a| a.eta == 0.0) {
                    return Err(Self::inapplicable(
                        h,
                        "some eta_i is 0 (speeds are measured in multiples of eta)",
                    ));
                }
                1.0
            }
            Hypothesis::Separation => {
                let d =
                    crate::sim::neighbors::closest_pair(sys.n_agents(), |i| &sys.agents()[i].q0)
                        .map_or(f64::INFINITY, |c| c.0);
                if !(d > 0.0 && d.is_finite()) {
                    return Err(Self::inapplicable(
                        h,
                        format!("the least initial separation is {d} m (positions are scaled about their centroid)"),
                    ));
                }
                let s = d / sc.detection_radius;
                if s <= sc.avoidance_radius / sc.detection_radius {
                    return Err(Self::inapplicable(
                        h,
                        format!("the least initial separation {d} m is already <= r = {} m (the violation would be the initial state)", sc.avoidance_radius),
                    ));
                }
                s
            }
            Hypothesis::Radius => sc.avoidance_radius,
            Hypothesis::Epsilon => {
                if sc.epsilon == 0.0 {
                    return Err(Self::inapplicable(
                        h,
                        "epsilon is already 0 (Corollary 5.1's design, no theta damping): nothing lies below it",
                    ));
                }
                sc.epsilon
            }
            Hypothesis::Gamma => {
                if sys.agents().iter().all(|a| a.gains.gamma == 0.0) {
                    return Err(Self::inapplicable(
                        h,
                        "every gamma_i is 0 (a multiple of 0 is 0): bracket --hypothesis epsilon",
                    ));
                }
                1.0
            }
            Hypothesis::ControlLaw
            | Hypothesis::Model
            | Hypothesis::Objective
            | Hypothesis::Gains
            | Hypothesis::InputBound
            | Hypothesis::Lemma41
            | Hypothesis::Lipschitz
            | Hypothesis::HRange
            | Hypothesis::ThetaCoversAvoidance => {
                return Err(Self::inapplicable(h, CERTIFIED_ONLY))
            }
        })
    }

    /// The case at value `v` of the parameter (Err: the value is not a valid scenario).
    pub(super) fn apply(&self, v: f64) -> Result<Case, String> {
        let h = self.h;
        let mut case = self.case.clone();
        let sc = &mut case.scenario;
        let base = &self.case.scenario;
        let sys = &self.sys;
        if !v.is_finite() {
            return Err(format!("{} = {v} is not finite", h.name()));
        }
        match h {
            Hypothesis::Noise => {
                let radius = v * base.sensing_error_bound;
                sc.sensing = SensingSpec::UniformBall(UniformBallSpec {
                    radius: Some(radius),
                    allow_exceeding_bound: radius > base.sensing_error_bound,
                });
            }
            Hypothesis::Delay => {
                sc.sensing = SensingSpec::Delay(DelaySpec {
                    samples: v as usize,
                })
            }
            Hypothesis::Period => {
                if v == 0.0 {
                    sc.simulation.mode = Mode::Continuous;
                } else {
                    sc.simulation.mode = Mode::Sampled;
                    sc.simulation.step = v;
                    // The horizon is a whole number of periods, the nearest to the file's (a
                    // period longer than the file's horizon stays refused: step > horizon).
                    if v <= sc.simulation.horizon {
                        sc.simulation.horizon = (sc.simulation.horizon / v).round() * v;
                    }
                }
            }
            Hypothesis::Alpha => {
                for a in &mut sc.agents {
                    a.objective.alpha *= v;
                    // beta of (17) is proportional to alpha: the stated bound scales with it.
                    if let Some(b) = a.beta {
                        a.beta = Some(next_up(next_up(b * v)));
                    }
                }
                rederive_gains(sc, false);
            }
            Hypothesis::Speed => {
                for (a, s) in sc.agents.iter_mut().zip(sys.agents()) {
                    a.eta *= v;
                    a.initial_velocity =
                        InitialVelocity::Vector(s.qd0.iter().map(|x| x * v).collect());
                }
            }
            Hypothesis::Separation => {
                let na = sys.n_agents();
                let n = sys.n();
                let d = crate::sim::neighbors::closest_pair(na, |i| &sys.agents()[i].q0)
                    .map_or(f64::INFINITY, |c| c.0);
                let lambda = v * base.detection_radius / d;
                let centroid: Vec<f64> = (0..n)
                    .map(|k| sys.agents().iter().map(|a| a.q0[k]).sum::<f64>() / na as f64)
                    .collect();
                for (a, s) in sc.agents.iter_mut().zip(sys.agents()) {
                    a.initial_position = (0..n)
                        .map(|k| centroid[k] + lambda * (s.q0[k] - centroid[k]))
                        .collect();
                }
            }
            Hypothesis::Radius => {
                sc.avoidance_radius = v;
                sc.safe_distance = base.safe_distance.min(v);
            }
            Hypothesis::Epsilon => {
                sc.epsilon = v;
                rederive_gains(sc, base.l_bar.is_some());
            }
            Hypothesis::Gamma => {
                for (a, s) in sc.agents.iter_mut().zip(sys.agents()) {
                    a.gamma = Some(s.gains.gamma * v);
                }
            }
            Hypothesis::ControlLaw
            | Hypothesis::Model
            | Hypothesis::Objective
            | Hypothesis::Gains
            | Hypothesis::InputBound
            | Hypothesis::Lemma41
            | Hypothesis::Lipschitz
            | Hypothesis::HRange
            | Hypothesis::ThetaCoversAvoidance => {
                return Err(format!("{}: {CERTIFIED_ONLY}", h.name()))
            }
        }
        let beyond = match self.p.harsh {
            Direction::Up => v > self.nominal().unwrap_or(v),
            Direction::Down => v < self.nominal().unwrap_or(v),
        };
        if let (Stress::None, true, Some(stress)) = (self.case.stress, beyond, h.stress()) {
            case.stress = stress;
        }
        case.scenario
            .validate()
            .map_err(|e| format!("{} = {v}: {e}", h.name()))?;
        Ok(case)
    }

    /// The falsifier's searches at a value.
    pub(super) fn attacks(&self, v: f64, knots: usize) -> Vec<SpaceOptions> {
        let base = &self.case.scenario;
        let space = |noise, noise_radius| SpaceOptions {
            noise,
            knots,
            noise_radius,
            ..SpaceOptions::default()
        };
        let delta = base.sensing_error_bound;
        let knots_or_own = if delta > 0.0 {
            NoiseChoice::Knots
        } else {
            NoiseChoice::Scenario
        };
        match self.h {
            Hypothesis::Noise => [
                NoiseChoice::Knots,
                NoiseChoice::Farther,
                NoiseChoice::LyapunovAscent,
            ]
            // Within the bound the searches keep their own margins (knots at Delta (1 - 1e-12)):
            // a radius of exactly Delta would put rounded knots a hair outside it.
            .map(|c| space(c, (v * delta > delta).then_some(v * delta)))
            .to_vec(),
            Hypothesis::Delay => vec![space(NoiseChoice::Scenario, None)],
            Hypothesis::Separation => vec![SpaceOptions {
                min_separation: Some(v * base.detection_radius),
                ..space(knots_or_own, None)
            }],
            _ => vec![space(knots_or_own, None)],
        }
    }
}
