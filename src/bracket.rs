//! `cavoid bracket`: how conservative is Theorem 5.1? One hypothesis is pushed along one
//! parameter, starting from the scenario's design, and bracketed between
//!
//! - the **certified side**: the furthest value for which `certify` holds (every hypothesis of
//!   the ledger, [`crate::certify`]), found by a scan and a bisection on certified verdicts;
//! - the **falsified side**: the nearest value (from the certified one, in the harsh direction)
//!   at which the falsifier ([`crate::falsify`], CMA-ES) finds a *confirmed separation or
//!   collision violation* with the property set to separation. A scan (going up the value
//!   doubles per probe, from 0 the first step doubles; going down the distance to the limit
//!   halves) and a bisection between the last clean and the first violating probe; each probe
//!   is one falsifier run per attack with a stated budget and seed.
//!
//! The falsified side bounds where the first real collision sits from the harsh side (a
//! replayable counterexample, saved to the corpus); "no violation found at the values probed up to
//! X in B simulations" bounds it from the other side only statistically, not a proof. Neither
//! side assumes monotonicity: the reported values are probes. A probe where no simulation
//! completed (time limit, breakdowns) is neither clean nor violated.
//!
//! ## The parameters ([`Hypothesis`])
//!
//! Each value of the parameter is a scenario ([`Hypothesis::apply`]) that both sides use. Where
//! the design states law (4)'s gains, they are re-derived for the new value as `cavoid design`
//! does (beta scaled with alpha and rounded up, mu_bar and gamma the f64 just below their
//! certified enclosures, L_bar = eps/((N-1) Delta) (1 - 1e-9)): the certified side is then about
//! the best design at that value, not a stale gain that fails law (4) at once.
//!
//! | hypothesis   | value                                  | harsh | scenario at the value                      | attacks                       |
//! |--------------|----------------------------------------|-------|--------------------------------------------|-------------------------------|
//! | `noise`      | k = sensing-error magnitude / Delta     | up    | uniform errors in the k Delta ball         | knots, farther, lyapunov_ascent, all of radius k Delta |
//! | `delay`      | measurement delay [samples]            | up    | sensing = delay                            | the delay itself              |
//! | `period`     | T of the zero-order-hold loop [s]      | up    | sampled loop, step T (0: continuous)       | knots in the Delta ball       |
//! | `alpha`      | c = alpha_i / alpha_i(file), all i     | up    | alpha_i c, gains re-derived                | knots                         |
//! | `speed`      | k = eta_i / eta_i(file)                | up    | eta_i k and q_dot_i(0) k                   | knots (speed ball k eta_i)    |
//! | `separation` | s = least initial separation / R       | down  | positions scaled about their centroid     | knots, least separation s R   |
//! | `radius`     | r [m] (r* lowered with it)             | down  | avoidance_radius r, safe_distance min(r*, r)| knots                        |
//! | `epsilon`    | eps                                    | down  | epsilon eps, gains re-derived              | knots                         |
//! | `gamma`      | c = gamma_i / gamma_i(file), all i     | down  | gamma_i c                                  | knots                         |
//!
//! The period's certified side is the continuous loop alone (T = 0): no sampled-data condition
//! is certified (`proofs/SAMPLED_DATA.md` says why the route attempted does not close).

use crate::falsify::{self, Found, Method, NoiseChoice, Options as FalsifyOptions, Property};
use crate::falsify::{SearchSpace, SpaceOptions};
use crate::fuzzing::{Case, Stress, Violation};
use crate::model::theory::{next_down, next_up};
use crate::scenario::{DelaySpec, UniformBallSpec};
use crate::scenario::{InitialVelocity, Mode, Scenario, SensingSpec};
use cavoid_proofs::quantities as q;
use cavoid_proofs::theorem::Variant;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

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

    fn integer(self) -> bool {
        self == Hypothesis::Delay
    }

    fn limit_reachable(self) -> bool {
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

/// Why a bracket could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum BracketError {
    #[error("the scenario does not validate: {0}")]
    Scenario(String),
    #[error("--hypothesis {hypothesis} does not apply to this scenario: {why}")]
    Inapplicable {
        hypothesis: &'static str,
        why: String,
    },
    #[error("{field} must be {constraint}, got {got}")]
    Invalid {
        field: &'static str,
        constraint: &'static str,
        got: String,
    },
    #[error("falsifier at {hypothesis} = {value}: {source}")]
    Falsify {
        hypothesis: &'static str,
        value: f64,
        source: falsify::FalsifyError,
    },
}

/// How a bracket is searched.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// The certify route (paper constants, tight, or either; None: either).
    #[serde(skip_deserializing)]
    pub variant: Option<Variant>,
    /// Falsifier candidates per probe (split evenly over its attacks).
    pub budget: u64,
    pub seed: u64,
    pub method: Method,
    /// Knots per ordered pair of the sensing-error search.
    pub knots: usize,
    /// Probes of the falsified side's scan (the distance from the start doubles per probe).
    pub scan: u32,
    /// Bisection probes of the falsified side at most.
    pub refine: u32,
    /// Relative width at which the falsified side's bisection stops.
    pub tolerance: f64,
    /// Wall-clock limit per falsifier run [s].
    pub time_limit: Option<f64>,
    /// (i, N): this job is shard i of N. With N > 1 the falsified side probes a fixed grid (the
    /// start and every scan value, no early stop and no bisection) and every falsifier run is
    /// shard i of N of its sweep; [`merge`] combines the N results.
    #[serde(default = "one_shard")]
    pub shard: (u64, u64),
}

fn one_shard() -> (u64, u64) {
    (0, 1)
}

impl Default for Options {
    fn default() -> Self {
        Options {
            variant: Some(Variant::Both),
            budget: 300,
            seed: 0,
            method: Method::Cmaes,
            knots: 3,
            scan: 6,
            refine: 6,
            tolerance: 0.05,
            time_limit: Some(DEFAULT_TIME_LIMIT),
            shard: (0, 1),
        }
    }
}

/// Wall-clock limit of one falsifier run by default [s]: a sensing error several times Delta
/// can make the continuous loop chatter, and one probe must not take the whole bracket.
pub const DEFAULT_TIME_LIMIT: f64 = 10.0;

/// One falsifier run of a probe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttackSummary {
    pub noise: NoiseChoice,
    pub budget: u64,
    pub simulations: u64,
    pub breakdowns: u64,
    /// Budget, time limit or a violation.
    pub stopped_by: falsify::Stop,
    /// The least separation robustness (min distance - r) / R found.
    pub least_robustness: Option<f64>,
    /// min distance - r [m] at that candidate.
    pub least_separation: Option<f64>,
    pub violation: Option<Violation>,
    /// The falsifier's own result (shards of a bracket merge through it).
    pub outcome: falsify::Outcome,
}

impl AttackSummary {
    /// The summary of one falsifier run (its outcome kept for merging shards).
    fn of(noise: NoiseChoice, o: falsify::Outcome) -> AttackSummary {
        // Only a simulated, informative candidate has a separation robustness.
        let best = o
            .best
            .as_ref()
            .filter(|b| b.score.feasible && b.score.robustness < falsify::NO_INFORMATION);
        AttackSummary {
            noise,
            budget: o.budget,
            simulations: o.simulations,
            breakdowns: o.breakdowns,
            stopped_by: o.stopped_by,
            least_robustness: best.map(|b| b.score.robustness),
            least_separation: best.and_then(|b| b.score.separation),
            violation: o.found.as_ref().map(|f| f.violation.clone()),
            outcome: o,
        }
    }
}

/// The least of the attacks' separation robustness.
fn least_of(attacks: &[AttackSummary]) -> Option<f64> {
    attacks
        .iter()
        .filter_map(|a| a.least_robustness)
        .reduce(f64::min)
}

/// falsified / certified going up, certified / falsified going down (None without both sides or
/// with a 0).
fn ratio_of(h: Hypothesis, certified: Option<f64>, falsified: Option<f64>) -> Option<f64> {
    match (certified, falsified) {
        (Some(c), Some(f)) if c != 0.0 && f != 0.0 => Some(match h.direction() {
            Direction::Up => f / c,
            Direction::Down => c / f,
        }),
        _ => None,
    }
}

/// One value the falsified side probed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub value: f64,
    /// The falsifier's runs, one per attack.
    pub attacks: Vec<AttackSummary>,
    pub simulations: u64,
    /// The least separation robustness over the attacks.
    pub least_robustness: Option<f64>,
    /// A confirmed separation or collision violation.
    pub violation: Option<Violation>,
    pub wall_seconds: f64,
}

/// One certify verdict of the certified side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CertifyProbe {
    pub value: f64,
    pub holds: bool,
    /// Ids of the hypotheses that do not hold (or the validation error).
    pub not_holding: Vec<String>,
}

/// The certified side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certified {
    /// The furthest value certified (None: not even the file's value certifies).
    pub value: Option<f64>,
    /// The nearest value beyond it that was not certified, and why (None: certified up to
    /// where the scan stopped).
    pub first_not: Option<CertifyProbe>,
    /// Every verdict, in the order computed.
    pub probes: Vec<CertifyProbe>,
    pub note: Option<String>,
}

/// The falsified side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Falsified {
    /// The nearest value with a confirmed separation / collision violation.
    pub value: Option<f64>,
    pub violation: Option<Violation>,
    /// The counterexample's corpus file (replayed by `cargo test`).
    pub saved: Option<PathBuf>,
    /// The furthest value probed without a violation, below the falsified one.
    pub clean_up_to: Option<f64>,
    /// What the far end means, in words.
    pub status: String,
    /// Why the scan stopped before its last value, if it did.
    #[serde(default)]
    pub limit_note: Option<String>,
    pub simulations: u64,
    /// Why the counterexample could not be saved into the corpus, if it could not (a full
    /// disk, say); it is then kept in `unsaved` instead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub save_error: Option<String>,
    /// The counterexample that could not be saved: the whole finding, case included.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsaved: Option<Box<Found>>,
}

/// A bracket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bracket {
    pub scenario: String,
    pub hypothesis: Hypothesis,
    pub parameter: String,
    pub direction: Direction,
    /// The file's own value.
    pub nominal: f64,
    pub certified: Certified,
    pub falsified: Falsified,
    /// falsified / certified (Up) or certified / falsified (Down); None if a side is missing or
    /// one of the values is 0.
    pub ratio: Option<f64>,
    pub probes: Vec<Probe>,
    pub options: Options,
    pub wall_seconds: f64,
    /// A confirmed violation at a certified value (exit 1 of `cavoid bracket`).
    pub contradiction: bool,
}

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

/// The bracket's view of a base case.
struct Base {
    case: Case,
    sys: crate::scenario::System,
}

impl Base {
    fn new(case: Case) -> Result<Base, BracketError> {
        let sys = case
            .scenario
            .validate()
            .map_err(|e| BracketError::Scenario(e.to_string()))?;
        Ok(Base { case, sys })
    }

    /// The far end of the parameter in the harsh direction (Down: approached, never reached
    /// unless [`Hypothesis::limit_reachable`]): the least initial separation stays above r (at r
    /// the violation is the initial state itself), the others go down to 0.
    fn limit(&self, h: Hypothesis) -> f64 {
        match (h.direction(), h) {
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
    fn nominal(&self, h: Hypothesis) -> Result<f64, BracketError> {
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
        })
    }

    /// The case at value `v` of the parameter (Err: the value is not a valid scenario).
    fn apply(&self, h: Hypothesis, v: f64) -> Result<Case, String> {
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
        }
        let beyond = match h.direction() {
            Direction::Up => v > self.nominal(h).unwrap_or(v),
            Direction::Down => v < self.nominal(h).unwrap_or(v),
        };
        if self.case.stress == Stress::None && beyond {
            case.stress = h.stress();
        }
        case.scenario
            .validate()
            .map_err(|e| format!("{} = {v}: {e}", h.name()))?;
        Ok(case)
    }

    /// The falsifier's searches at a value.
    fn attacks(&self, h: Hypothesis, v: f64, knots: usize) -> Vec<SpaceOptions> {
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
        match h {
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

/// The certify verdict at a value.
fn certify_at(base: &Base, h: Hypothesis, v: f64, variant: Variant) -> CertifyProbe {
    match base.apply(h, v) {
        Err(e) => CertifyProbe {
            value: v,
            holds: false,
            not_holding: vec![format!("invalid: {e}")],
        },
        Ok(case) => match case.system() {
            None => CertifyProbe {
                value: v,
                holds: false,
                not_holding: vec!["invalid".into()],
            },
            Some(sys) => {
                let rep = crate::certify::certify(&sys, variant);
                CertifyProbe {
                    value: v,
                    holds: rep.all_hold,
                    not_holding: rep.not_holding,
                }
            }
        },
    }
}

/// The k-th value of a scan from `start` in the harsh direction: the distance to the start
/// (or to the limit, going down) doubles per probe.
fn scan_value(h: Hypothesis, limit: f64, start: f64, first_step: f64, k: u32) -> f64 {
    let two_k = 2f64.powi(k as i32);
    match h.direction() {
        Direction::Up => {
            if start > 0.0 {
                start * two_k
            } else {
                first_step * two_k / 2.0
            }
        }
        Direction::Down => limit + (start - limit) / two_k,
    }
}

fn midpoint(h: Hypothesis, a: f64, b: f64) -> f64 {
    if h.integer() {
        ((a + b) / 2.0).floor()
    } else {
        a + (b - a) / 2.0
    }
}

fn close_enough(h: Hypothesis, a: f64, b: f64, tol: f64) -> bool {
    if h.integer() {
        (b - a).abs() <= 1.0
    } else {
        (b - a).abs() <= tol * a.abs().max(b.abs())
    }
}

/// What a probe of the falsified side showed.
enum Verdict {
    Violated,
    Clean,
    /// No simulation completed (time limit, numerical breakdowns): neither clean nor violated.
    NoInformation,
    /// The value is not a valid scenario or search space (why).
    Invalid(String),
}

/// Relative width of the certified side's bisection.
pub const CERTIFY_TOLERANCE: f64 = 1e-6;
/// Scan steps of the certified side at most.
const CERTIFY_SCAN: u32 = 40;

fn certified_side(
    base: &Base,
    h: Hypothesis,
    nominal: f64,
    first_step: f64,
    variant: Variant,
    progress: &dyn Fn(&str),
) -> Certified {
    let mut probes = Vec::new();
    let verdict = |v: f64, probes: &mut Vec<CertifyProbe>| {
        progress(&format!("certify {} = {v}", h.name()));
        let p = certify_at(base, h, v, variant);
        probes.push(p.clone());
        p
    };
    let at = verdict(nominal, &mut probes);
    if !at.holds {
        return Certified {
            value: None,
            first_not: Some(at),
            probes,
            note: Some("the file's own design is not certified: no certified side".into()),
        };
    }
    if h == Hypothesis::Period {
        // The theorem is continuous-time; no sampled-data condition is certified.
        let first = verdict(first_step, &mut probes);
        return Certified {
            value: Some(0.0),
            first_not: (!first.holds).then_some(first),
            probes,
            note: Some(
                "continuous loop only: no sampled-data condition T <= T* is certified (proofs/SAMPLED_DATA.md)"
                    .into(),
            ),
        };
    }
    // Scan until a value is not certified, then bisect.
    let (mut good, mut bad) = (nominal, None);
    for k in 1..=CERTIFY_SCAN {
        let v = scan_value(h, base.limit(h), nominal, first_step, k);
        if h.direction() == Direction::Down && v == base.limit(h) && !h.limit_reachable() {
            break;
        }
        let p = verdict(v, &mut probes);
        if p.holds {
            good = v;
        } else {
            bad = Some(p);
            break;
        }
    }
    let mut note = None;
    match &mut bad {
        None => {
            note = Some(format!(
                "certified at every value scanned, up to {good} (the scan stops there)"
            ))
        }
        Some(b) => {
            for _ in 0..64 {
                if close_enough(h, good, b.value, CERTIFY_TOLERANCE) {
                    break;
                }
                let m = midpoint(h, good, b.value);
                if m == good || m == b.value {
                    break;
                }
                let p = verdict(m, &mut probes);
                if p.holds {
                    good = m;
                } else {
                    *b = p;
                }
            }
        }
    }
    Certified {
        value: Some(good),
        first_not: bad,
        probes,
        note,
    }
}

/// Run the falsifier's attacks at one value: its probe, or why the value cannot be probed (not
/// a valid scenario or search space there; the bracket keeps its earlier probes and says so).
fn probe(
    base: &Base,
    h: Hypothesis,
    v: f64,
    opts: &Options,
    progress: &dyn Fn(&str),
) -> Result<Result<(Probe, Option<Found>), String>, BracketError> {
    let case = match base.apply(h, v) {
        Ok(c) => c,
        Err(e) => return Ok(Err(e)),
    };
    let attacks = base.attacks(h, v, opts.knots);
    let k = attacks.len() as u64;
    let start = Instant::now();
    let mut out = Probe {
        value: v,
        attacks: Vec::new(),
        simulations: 0,
        least_robustness: None,
        violation: None,
        wall_seconds: 0.0,
    };
    let mut found = None;
    for (i, space_opts) in attacks.iter().enumerate() {
        let space = match SearchSpace::new(case.clone(), space_opts) {
            Ok(s) => s,
            Err(e) => return Ok(Err(e.to_string())),
        };
        let budget = (opts.budget / k + u64::from((i as u64) < opts.budget % k)).max(1);
        let fo = FalsifyOptions {
            method: opts.method,
            property: Property::Separation,
            budget,
            seed: opts.seed,
            time_limit: opts.time_limit,
            shard: opts.shard,
            keep_going: false,
            stop_on_any: false,
        };
        progress(&format!(
            "falsify {} = {v} ({:?}, {budget} candidates)",
            h.name(),
            space_opts.noise
        ));
        let o = match falsify::falsify(&space, &fo, &|_| {}) {
            Ok(o) => o,
            // The search box at this value lies outside the hypotheses: a limit of the scan.
            // (Not for the shards of a grid: whether a box is mostly infeasible depends on the
            // shard's own candidates, and shards must probe the same values to merge.)
            Err(e @ falsify::FalsifyError::MostlyInfeasible { .. }) if opts.shard.1 == 1 => {
                return Ok(Err(e.to_string()))
            }
            Err(e @ falsify::FalsifyError::Space(_)) => return Ok(Err(e.to_string())),
            Err(e) => {
                return Err(BracketError::Falsify {
                    hypothesis: h.name(),
                    value: v,
                    source: e,
                })
            }
        };
        out.simulations += o.simulations;
        let stop = o.found.clone();
        out.attacks.push(AttackSummary::of(space_opts.noise, o));
        if let Some(f) = stop {
            out.violation = Some(f.violation.clone());
            found = Some(f);
            break;
        }
    }
    out.least_robustness = least_of(&out.attacks);
    out.wall_seconds = start.elapsed().as_secs_f64();
    Ok(Ok((out, found)))
}

fn check_options(opts: &Options) -> Result<(), BracketError> {
    let invalid = |field, constraint, got: String| {
        Err(BracketError::Invalid {
            field,
            constraint,
            got,
        })
    };
    if opts.budget == 0 {
        return invalid("budget", ">= 1", "0".into());
    }
    if !(1..=64).contains(&opts.knots) {
        return invalid("knots", "in 1..=64", opts.knots.to_string());
    }
    if !(1..=40).contains(&opts.scan) {
        return invalid("scan", "in 1..=40", opts.scan.to_string());
    }
    if opts.refine > 40 {
        return invalid("refine", "in 0..=40", opts.refine.to_string());
    }
    if !(opts.tolerance.is_finite() && opts.tolerance > 0.0 && opts.tolerance < 1.0) {
        return invalid(
            "tolerance",
            "in (0, 1)",
            crate::scenario::num(opts.tolerance),
        );
    }
    Ok(())
}

/// Bracket one hypothesis of a case. `corpus`: where the falsified side's counterexample is
/// saved (None: not saved). `progress` gets a line per certify verdict and falsifier run.
pub fn bracket(
    case: Case,
    source: &str,
    h: Hypothesis,
    opts: &Options,
    corpus: Option<&Path>,
    progress: &dyn Fn(&str),
) -> Result<Bracket, BracketError> {
    check_options(opts)?;
    let start = Instant::now();
    let base = Base::new(case)?;
    let nominal = base.nominal(h)?;
    let first_step = match h {
        Hypothesis::Delay => 1.0,
        _ => base.sys.step(),
    };
    let variant = opts.variant.unwrap_or(Variant::Both);
    let certified = certified_side(&base, h, nominal, first_step, variant, progress);

    // The falsified side: from the certified value (or the file's), in the harsh direction.
    let from = certified.value.unwrap_or(nominal);
    let mut probes: Vec<Probe> = Vec::new();
    let mut founds: Vec<(f64, Found)> = Vec::new();
    let mut clean: Option<f64> = None;
    let mut run = |v: f64, probes: &mut Vec<Probe>| -> Result<Verdict, BracketError> {
        match probe(&base, h, v, opts, progress)? {
            Err(why) => Ok(Verdict::Invalid(why)),
            Ok((p, f)) => {
                let verdict = match f {
                    Some(f) => {
                        founds.push((v, f));
                        Verdict::Violated
                    }
                    // Nothing simulated to the end (time limit, breakdowns): not clean.
                    None if uninformative(&p) => Verdict::NoInformation,
                    None => Verdict::Clean,
                };
                probes.push(p);
                Ok(verdict)
            }
        }
    };
    // The start itself (inside the certified side a violation is a contradiction).
    let mut falsified_at: Option<f64> = None;
    let mut limit_note = None;
    match run(from, &mut probes)? {
        Verdict::Violated => falsified_at = Some(from),
        Verdict::Clean => clean = Some(from),
        Verdict::NoInformation => {}
        Verdict::Invalid(why) => {
            limit_note = Some(format!(
                "the start {} = {from} was not probed: {why}",
                h.name()
            ))
        }
    }
    // Shards probe a fixed grid: every value, whatever the others found.
    let grid = opts.shard.1 > 1;
    if falsified_at.is_none() || grid {
        for k in 1..=opts.scan {
            let v = scan_value(h, base.limit(h), from, first_step, k);
            if h.integer() && v != v.floor() {
                continue;
            }
            match run(v, &mut probes)? {
                Verdict::Violated => {
                    falsified_at = falsified_at.or(Some(v));
                    if !grid {
                        break;
                    }
                }
                Verdict::Clean if falsified_at.is_none() => clean = Some(v),
                Verdict::Clean => {}
                Verdict::NoInformation => {}
                Verdict::Invalid(why) => {
                    limit_note = Some(format!("the scan stopped at {} = {v}: {why}", h.name()));
                    break;
                }
            }
        }
    }
    // A reachable limit (eps = 0, gamma = 0) is probed itself after a clean scan.
    if (falsified_at.is_none() || grid) && limit_note.is_none() && h.limit_reachable() {
        let l = base.limit(h);
        if clean != Some(l) {
            match run(l, &mut probes)? {
                Verdict::Violated => falsified_at = falsified_at.or(Some(l)),
                Verdict::Clean if falsified_at.is_none() => clean = Some(l),
                Verdict::Clean => {}
                Verdict::NoInformation => {}
                Verdict::Invalid(why) => {
                    limit_note = Some(format!(
                        "the limit {} = {l} was not probed: {why}",
                        h.name()
                    ))
                }
            }
        }
    }
    // Bisect between the last clean probe and the first violating one.
    if let (Some(mut b), Some(mut a), false) = (falsified_at, clean, grid) {
        for _ in 0..opts.refine {
            if close_enough(h, a, b, opts.tolerance) {
                break;
            }
            let m = midpoint(h, a, b);
            if m == a || m == b {
                break;
            }
            match run(m, &mut probes)? {
                Verdict::Violated => b = m,
                Verdict::Clean => a = m,
                Verdict::NoInformation | Verdict::Invalid(_) => break,
            }
        }
        falsified_at = Some(b);
        clean = Some(a);
    }
    let simulations: u64 = probes.iter().map(|p| p.simulations).sum();
    let found = falsified_at.and_then(|v| founds.into_iter().find(|(w, _)| *w == v));
    // A counterexample that cannot be saved is kept in the result, never dropped.
    let (saved, save_error, unsaved) = found.as_ref().map_or((None, None, None), |(_, f)| {
        falsify::save_or_keep(corpus, f)
    });
    let status = status_of(
        h,
        opts,
        from,
        falsified_at,
        clean,
        &probes,
        limit_note.as_deref(),
    );
    let ratio = ratio_of(h, certified.value, falsified_at);
    let mut b = Bracket {
        scenario: source.to_string(),
        hypothesis: h,
        parameter: h.parameter().to_string(),
        direction: h.direction(),
        nominal,
        certified,
        falsified: Falsified {
            value: falsified_at,
            violation: found.as_ref().map(|(_, f)| f.violation.clone()),
            saved,
            clean_up_to: clean,
            status,
            limit_note,
            simulations,
            save_error,
            unsaved,
        },
        ratio,
        probes,
        options: opts.clone(),
        wall_seconds: start.elapsed().as_secs_f64(),
        contradiction: false,
    };
    b.contradiction = contradiction(&b);
    Ok(b)
}

/// A probe where no simulation completed (and nothing was found).
fn uninformative(p: &Probe) -> bool {
    p.violation.is_none()
        && !p
            .attacks
            .iter()
            .any(|a| a.simulations > a.breakdowns && a.least_robustness.is_some())
}

/// What the far end of a bracket means, in words.
fn status_of(
    h: Hypothesis,
    opts: &Options,
    from: f64,
    falsified_at: Option<f64>,
    clean: Option<f64>,
    probes: &[Probe],
    limit_note: Option<&str>,
) -> String {
    let per = opts.budget;
    let simulations: u64 = probes.iter().map(|p| p.simulations).sum();
    let status = match (falsified_at, clean) {
        (Some(v), Some(c)) => format!(
            "confirmed violation at {} = {v}; none found at {c} in {} simulations (the first collision lies between {c} and {v}, or nearer the certified side: it is not proved absent at {c})",
            h.name(),
            probes
                .iter()
                .filter(|p| p.value == c)
                .map(|p| p.simulations)
                .sum::<u64>()
        ),
        (Some(v), None) => format!("confirmed violation at {} = {v}, the first value probed", h.name()),
        (None, Some(c)) => format!(
            "no violation found at any value probed from {from} to {} = {c} in {simulations} simulations ({per} candidates per value): a bound on where the first collision can start, not a proof{}",
            h.name(),
            limit_note.map(|n| format!("; {n}")).unwrap_or_default()
        ),
        (None, None) => format!(
            "nothing probed{}",
            limit_note.map(|n| format!(": {n}")).unwrap_or_default()
        ),
    };
    let skipped: Vec<f64> = probes
        .iter()
        .filter(|p| uninformative(p))
        .map(|p| p.value)
        .collect();
    let status = if skipped.is_empty() {
        status
    } else {
        format!(
            "{status}; no simulation completed at {:?} (time limit or numerical breakdown): not counted as clean",
            skipped
        )
    };
    let cut = probes
        .iter()
        .flat_map(|p| &p.attacks)
        .filter(|a| a.stopped_by == falsify::Stop::TimeLimit)
        .count();
    if cut > 0 {
        format!(
            "{status}; {cut} falsifier run(s) were cut short by the time limit ({} s) and searched less than their budget",
            crate::scenario::num(opts.time_limit.unwrap_or(f64::INFINITY))
        )
    } else {
        status
    }
}

/// A confirmed violation at a value on the certified side: the certificate or the simulator is
/// wrong.
pub fn contradiction(b: &Bracket) -> bool {
    let Some(c) = b.certified.value else {
        return false;
    };
    b.probes.iter().any(|p| {
        p.violation.is_some()
            && match b.direction {
                Direction::Up => p.value <= c,
                Direction::Down => p.value >= c,
            }
    })
}

/// Combine the results of the N shards of one bracket (`cavoid bracket --shard i/N`): the same
/// scenario, hypothesis, options and certified side, the same grid of values, each shard once.
/// Each (value, attack) merges with [`falsify::merge`] (which checks that the runs are shards of
/// one sweep); the sides are then read off the merged grid. The counterexample is the first
/// shard's that confirmed a violation at the falsified value.
pub fn merge(parts: &[Bracket]) -> Result<Bracket, String> {
    let overflow = |field: &str| {
        format!(
            "the shards' {field} add up to more than {} (2^64 - 1): the results claim more than any bracket can have done",
            u64::MAX
        )
    };
    let first = parts.first().ok_or("nothing to merge")?;
    let n = first.options.shard.1;
    if n < 2 {
        return Err("result 1 is not a shard of a bracket (run with --shard i/N, N >= 2)".into());
    }
    if n > falsify::MAX_SHARDS {
        return Err(format!(
            "result 1: options.shard's count must be <= {}, got {n} (the file is not a result `cavoid bracket --out` wrote)",
            falsify::MAX_SHARDS
        ));
    }
    let mut seen = vec![false; n as usize];
    for (k, b) in parts.iter().enumerate() {
        let mut o = b.options.clone();
        o.shard.0 = first.options.shard.0;
        let same = b.scenario == first.scenario
            && b.hypothesis == first.hypothesis
            && o == first.options
            && b.certified == first.certified
            && b.probes.len() == first.probes.len()
            && b.probes
                .iter()
                .zip(&first.probes)
                .all(|(p, q)| p.value == q.value && p.attacks.len() == q.attacks.len());
        if !same {
            return Err(format!(
                "result {} is not a shard of the same bracket as result 1 (scenario, hypothesis, options, certified side and probed values must agree)",
                k + 1
            ));
        }
        let i = b.options.shard.0;
        if i >= n {
            return Err(format!(
                "result {}: options.shard's index must be < its count {n}, got {i} (shard {i}/{n})",
                k + 1
            ));
        }
        if std::mem::replace(&mut seen[i as usize], true) {
            return Err(format!("result {}: shard {i}/{n} is given twice", k + 1));
        }
    }
    let missing: Vec<usize> = (0..n as usize).filter(|&i| !seen[i]).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(format!(
            "{} of the {n} shards are missing (first: [{}]): a bracket merges only whole",
            missing.len(),
            shown.join(", ")
        ));
    }
    let mut probes = Vec::with_capacity(first.probes.len());
    for (pi, p0) in first.probes.iter().enumerate() {
        let mut attacks = Vec::with_capacity(p0.attacks.len());
        for (ai, a0) in p0.attacks.iter().enumerate() {
            let outs: Vec<falsify::Outcome> = parts
                .iter()
                .map(|b| b.probes[pi].attacks[ai].outcome.clone())
                .collect();
            let m = falsify::merge(&outs, false)
                .map_err(|e| format!("at {} = {}: {e}", first.hypothesis.name(), p0.value))?;
            attacks.push(AttackSummary::of(a0.noise, m.outcome));
        }
        let least = least_of(&attacks);
        let simulations = attacks
            .iter()
            .try_fold(0u64, |s, a| s.checked_add(a.simulations))
            .ok_or_else(|| overflow("simulations"))?;
        probes.push(Probe {
            value: p0.value,
            simulations,
            least_robustness: least,
            violation: attacks.iter().find_map(|a| a.violation.clone()),
            wall_seconds: parts.iter().map(|b| b.probes[pi].wall_seconds).sum(),
            attacks,
        });
    }
    // The grid in probe order: the start, the scan, the reachable limit.
    let mut falsified_at = None;
    let mut clean = None;
    for p in &probes {
        if p.violation.is_some() {
            falsified_at = Some(p.value);
            break;
        }
        if !uninformative(p) {
            clean = Some(p.value);
        }
    }
    // The counterexample: the shard whose own violation at that value the merge reports (its
    // saved file is that violation's case), else any shard that saved one there.
    let (saved, violation, save_error, unsaved) = match falsified_at {
        Some(v) => {
            let merged = probes
                .iter()
                .find(|p| p.value == v)
                .and_then(|p| p.violation.clone());
            let at_v = |b: &&Bracket| b.falsified.value == Some(v);
            parts
                .iter()
                .filter(at_v)
                .find(|b| b.falsified.violation == merged)
                .or_else(|| parts.iter().find(at_v))
                .map(|b| {
                    let f = &b.falsified;
                    (
                        f.saved.clone(),
                        f.violation.clone(),
                        f.save_error.clone(),
                        f.unsaved.clone(),
                    )
                })
                .unwrap_or((None, None, None, None))
        }
        None => (None, None, None, None),
    };
    let simulations = probes
        .iter()
        .try_fold(0u64, |s, p| s.checked_add(p.simulations))
        .ok_or_else(|| overflow("simulations"))?;
    let h = first.hypothesis;
    let from = first.certified.value.unwrap_or(first.nominal);
    let mut options = first.options.clone();
    options.shard = (0, n);
    let status = status_of(
        h,
        &options,
        from,
        falsified_at,
        clean,
        &probes,
        first.falsified.limit_note.as_deref(),
    );
    let ratio = ratio_of(h, first.certified.value, falsified_at);
    let mut b = Bracket {
        scenario: first.scenario.clone(),
        hypothesis: h,
        parameter: first.parameter.clone(),
        direction: first.direction,
        nominal: first.nominal,
        certified: first.certified.clone(),
        falsified: Falsified {
            value: falsified_at,
            violation,
            saved,
            clean_up_to: clean,
            status,
            limit_note: first.falsified.limit_note.clone(),
            simulations,
            save_error,
            unsaved,
        },
        ratio,
        probes,
        options,
        wall_seconds: parts.iter().map(|b| b.wall_seconds).fold(0.0, f64::max),
        contradiction: false,
    };
    b.contradiction = contradiction(&b);
    Ok(b)
}
