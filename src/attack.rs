//! `cavoid certify --attack`: try to break a certified design with the falsifier.
//!
//! A certificate (`cavoid certify`, all_hold) says that Theorem 5.1 (Corollary 5.1 when
//! Delta = 0) applies: in the continuous-time closed loop no pair ever comes closer than r, V (14)
//! never increases and |u_i| <= mu_i, for *every* initial state with pairwise separation >= R and
//! speeds |q_dot_i(0)| <= eta_i, every target and every sensing error with |d_ij| <= Delta.
//! [`attack`] searches that set in theorem mode ([`Stress::None`]) with the robustness-guided
//! falsifier ([`crate::falsify`], CMA-ES): around the file's initial positions (box +- R/2) and
//! targets (box +- R), over the speed ball of radius eta_i, with the sensing errors chosen by
//! three adversaries. A confirmed violation found there is a *contradiction*: the certificate or
//! the simulator is wrong.
//!
//! ## Runs and budget
//!
//! One falsifier run per (property, noise): the properties Separation, InputBound and Lyapunov,
//! each guiding the search (every run stops at the first confirmed violation of *any* property);
//! the noises Knots (piecewise-constant errors in the Delta-ball, 3 knots per ordered pair),
//! Farther and LyapunovAscent (the core's closed-loop adversaries) when Delta > 0, and the
//! file's own sensing model (which the certificate bounds by Delta = 0) when Delta = 0. So 9 runs
//! when Delta > 0, 3 when Delta = 0, in the order property-major (Separation x Knots, Separation x
//! Farther, ...). The budget B (simulations) is split evenly over the K runs: run k gets
//! floor(B / K) simulations, plus one for k < B mod K, and at least one (so the total is
//! max(B, K)). Run k (0-based) searches with seed mix64(seed + (k + 1) 0x9e3779b97f4a7c15)
//! ([`run_seed`]), so an attack is reproducible from (file, budget, seed).
//!
//! ## The theorem's hypotheses
//!
//! The falsifier's box ([`SearchSpace`]) follows the hypotheses ([`crate::hypothesis`]: speed,
//! noise, separation) by default: the speed ball has radius max(eta_i, |q_dot_i(0)|)
//! (1 - 1e-12) per agent, which is eta_i (1 - 1e-12) when the file's speeds are within eta_i
//! (certified files are); the sensing errors stay inside the Delta-ball ((1 - 1e-12) Delta for
//! the knots, Delta for the adversaries); the least initial separation defaults to min(R, the
//! file's), which is R for a file whose initial separation is at least R. The attack sets the
//! least separation to R explicitly (the same value for a certified file; for one below R it
//! keeps the hypothesis), and if some |q_dot_i(0)| > eta_i it sets the speed ball to min_i eta_i.
//! The loop is set to continuous (the hypothesis period: the theorem is continuous-time;
//! certified files already are). A confirmed violation's case is re-certified
//! ([`AttackRun::case_certified`]) so that a report shows whether it lies inside the hypotheses.

use crate::falsify::{
    self, FalsifyError, Method, NoiseChoice, Options, Property, SearchSpace, SpaceError,
    SpaceOptions, Stop,
};
use crate::fuzzing::{Case, Stress, Target, Violation};
use crate::scenario::{AddedMassFieldSpec, PointMassSpec, UniformBallSpec};
use crate::scenario::{Mode, Scenario};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The properties that guide the runs, in order.
pub const PROPERTIES: [Property; 3] = [
    Property::Separation,
    Property::InputBound,
    Property::Lyapunov,
];

/// The sensing-error searches when Delta > 0, in order.
pub const NOISES: [NoiseChoice; 3] = [
    NoiseChoice::Knots,
    NoiseChoice::Farther,
    NoiseChoice::LyapunovAscent,
];

/// Knots per ordered pair of the sensing-error search (the falsifier's default).
pub const KNOTS: usize = 3;

/// Why an attack could not run.
#[derive(Debug, thiserror::Error)]
pub enum AttackError {
    #[error("the scenario does not validate: {0}")]
    Scenario(String),
    #[error("search space ({noise:?}): {source}")]
    Space {
        noise: NoiseChoice,
        source: SpaceError,
    },
    #[error("falsifier: {0}")]
    Falsify(#[from] FalsifyError),
}

/// One falsifier run of an attack.
#[derive(Debug, Clone, Serialize)]
pub struct AttackRun {
    /// The requirement whose robustness guided the search.
    pub property: Property,
    pub noise: NoiseChoice,
    pub seed: u64,
    /// This run's share of the budget.
    pub budget: u64,
    /// Simulations accounted (candidates outside the hypotheses are not simulated).
    pub simulations: u64,
    pub infeasible: u64,
    /// Candidate violations the refined re-simulation did not confirm.
    pub unconfirmed: u64,
    /// Coordinates of the search space.
    pub dimension: usize,
    /// The least normalized robustness rho of the guiding property (<= 0: violation).
    pub least_robustness: Option<f64>,
    /// At that candidate: min distance - r (m; None: no pair came within R).
    pub least_robustness_separation: Option<f64>,
    pub wall_seconds: f64,
    pub stopped_by: Stop,
    /// A confirmed violation of the f64 simulation (a contradiction of the certificate when its
    /// validated replay proves it).
    pub violation: Option<Violation>,
    /// The violation's validated (interval) replay ([`crate::validate`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub validation: Option<crate::validate::Validation>,
    /// Whether the violating case itself certifies (paper or tight route): true places it
    /// inside the theorem's hypotheses.
    pub case_certified: Option<bool>,
    /// Where the counterexample was saved (`falsify-<hash>.json` in the corpus directory).
    pub saved: Option<PathBuf>,
    /// Why it could not be saved, if it could not (a full disk, say): it is then in `unsaved`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub save_error: Option<String>,
    /// The counterexample that could not be saved: the whole finding, case included.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unsaved: Option<Box<crate::falsify::Found>>,
}

impl AttackRun {
    /// A confirmed violation that the validated replay proves, with every sensing error
    /// certified within Delta.
    pub fn proved(&self) -> bool {
        self.violation.is_some()
            && self
                .validation
                .as_ref()
                .is_some_and(|v| v.proves_with_admissible_errors())
    }
}

/// The box the attack searched (the same for every run but the noise).
#[derive(Debug, Clone, Serialize)]
pub struct AttackSpace {
    /// R (m).
    pub detection_radius: f64,
    /// Delta (m).
    pub sensing_error_bound: f64,
    /// Half-width of the initial-position box around the file's (m; R / 2).
    pub position_box: f64,
    /// Half-width of the target box around the file's (m; R).
    pub target_box: f64,
    /// Least initial pairwise separation of a candidate (m; R: the hypothesis).
    pub min_separation: f64,
    /// Radius of the speed ball, when not per agent eta_i (see the module doc).
    pub speed: Option<f64>,
    /// Per agent eta_i.
    pub eta: Vec<f64>,
    pub horizon: f64,
    pub mode: Mode,
}

/// What an attack did.
#[derive(Debug, Clone, Serialize)]
pub struct AttackReport {
    pub scenario: String,
    pub method: Method,
    pub budget: u64,
    pub seed: u64,
    pub space: AttackSpace,
    pub runs: Vec<AttackRun>,
    /// Simulations over all runs.
    pub simulations: u64,
    /// Runs whose confirmed violation the validated replay proves: each contradicts the
    /// certificate (a counterexample to Theorem 5.1 for a certified design).
    pub contradictions: u64,
    /// Runs with a confirmed f64 violation that the validated replay does not prove (undecided
    /// or refuted): not a counterexample to Theorem 5.1 unless proved.
    pub unproved: u64,
    pub wall_seconds: f64,
}

/// The seed of run k (0-based) of an attack with `seed`.
pub fn run_seed(seed: u64, k: usize) -> u64 {
    crate::sensing::mix64(seed.wrapping_add((k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15)))
}

/// The share of `budget` of run k of `runs`: floor(budget / runs) + (k < budget mod runs), at
/// least 1.
pub fn share(budget: u64, runs: usize, k: usize) -> u64 {
    let runs = runs.max(1) as u64;
    (budget / runs + u64::from((k as u64) < budget % runs)).max(1)
}

/// The (property, noise) pairs of an attack on a scenario with sensing bound `delta`, in order.
pub fn plan(delta: f64) -> Vec<(Property, NoiseChoice)> {
    let noises: &[NoiseChoice] = if delta > 0.0 {
        &NOISES
    } else {
        &[NoiseChoice::Scenario]
    };
    PROPERTIES
        .iter()
        .flat_map(|&p| noises.iter().map(move |&n| (p, n)))
        .collect()
}

/// The theorem-mode case of a scenario, in the continuous loop.
fn theorem_case(scenario: &Scenario) -> Case {
    let mut s = scenario.clone();
    s.simulation.mode = Mode::Continuous;
    Case {
        custom: Default::default(),
        target: Target::Falsify,
        stress: Stress::None,
        scenario: s,
    }
}

/// The space options that keep the theorem's hypotheses (see the module doc).
fn space_options(scenario: &Scenario, noise: NoiseChoice) -> Result<SpaceOptions, AttackError> {
    let sys = scenario
        .validate()
        .map_err(|e| AttackError::Scenario(e.to_string()))?;
    let too_fast = sys
        .agents()
        .iter()
        .any(|a| crate::vecops::norm(&a.qd0) > a.eta);
    let speed = too_fast.then(|| {
        sys.agents()
            .iter()
            .map(|a| a.eta)
            .fold(f64::INFINITY, f64::min)
    });
    Ok(SpaceOptions {
        position_box: None,
        target_box: None,
        speed,
        min_separation: Some(scenario.detection_radius),
        noise,
        knots: KNOTS,
        noise_radius: None,
    })
}

/// The search space of an attack's runs with `noise`: theorem mode, continuous loop, inside the
/// theorem's hypotheses.
pub fn search_space(scenario: &Scenario, noise: NoiseChoice) -> Result<SearchSpace, AttackError> {
    let opts = space_options(scenario, noise)?;
    SearchSpace::new(theorem_case(scenario), &opts)
        .map_err(|source| AttackError::Space { noise, source })
}

/// Whether a case certifies by the paper route or the tight one.
fn certifies(case: &Case) -> Option<bool> {
    let sys = case.system()?;
    Some(
        crate::certify::certify(&sys, cavoid_proofs::Variant::Paper).all_hold
            || crate::certify::certify(&sys, cavoid_proofs::Variant::Tight).all_hold,
    )
}

/// Attack a (certified) design with the falsifier: the runs of [`plan`] with the budget split by
/// [`share`] and seeds [`run_seed`] (module doc). A confirmed violation is saved into
/// `corpus_dir` (if given) and counted as a contradiction. Runs in rayon's current pool.
pub fn attack(
    scenario: &Scenario,
    budget: u64,
    seed: u64,
    corpus_dir: Option<&Path>,
) -> Result<AttackReport, AttackError> {
    let start = Instant::now();
    let plan = plan(scenario.sensing_error_bound);
    let opts0 = space_options(scenario, NoiseChoice::Scenario)?;
    let mut runs = Vec::with_capacity(plan.len());
    let mut spaces: Vec<(NoiseChoice, SearchSpace)> = Vec::new();
    for (k, &(property, noise)) in plan.iter().enumerate() {
        if !spaces.iter().any(|(n, _)| *n == noise) {
            spaces.push((noise, search_space(scenario, noise)?));
        }
        let space = &spaces.iter().find(|(n, _)| *n == noise).expect("built").1;
        let opts = Options {
            method: Method::Cmaes,
            property,
            budget: share(budget, plan.len(), k),
            seed: run_seed(seed, k),
            time_limit: None,
            shard: (0, 1),
            keep_going: false,
            // Any confirmed violation of a certified design is a contradiction, whatever guides.
            stop_on_any: true,
        };
        let mut o = falsify::falsify(space, &opts, &|_| {})?;
        // Only a violation the validated replay proves is a counterexample to Theorem 5.1.
        if let Some(f) = o.found.as_mut() {
            falsify::validate_found(f, falsify::ValidateWhen::Always);
        }
        // A contradiction that cannot be saved is kept in the report, never dropped.
        let (saved, save_error, unsaved) = o
            .found
            .as_ref()
            .map_or((None, None, None), |f| falsify::save_or_keep(corpus_dir, f));
        let (violation, case_certified, validation) = match &o.found {
            Some(f) => (
                Some(f.violation.clone()),
                Some(certifies(&f.case).unwrap_or(false)),
                f.validation.clone(),
            ),
            None => (None, None, None),
        };
        runs.push(AttackRun {
            property,
            noise,
            seed: opts.seed,
            budget: opts.budget,
            simulations: o.simulations,
            infeasible: o.infeasible,
            unconfirmed: o.unconfirmed,
            dimension: o.dimension,
            least_robustness: o.best.as_ref().map(|b| b.score.robustness),
            least_robustness_separation: o.best.as_ref().and_then(|b| b.score.separation),
            wall_seconds: o.wall_seconds,
            stopped_by: o.stopped_by,
            violation,
            case_certified,
            validation,
            saved,
            save_error,
            unsaved,
        });
    }
    let base = &spaces[0].1;
    let space = AttackSpace {
        detection_radius: scenario.detection_radius,
        sensing_error_bound: scenario.sensing_error_bound,
        position_box: scenario.detection_radius / 2.0,
        target_box: scenario.detection_radius,
        min_separation: base.min_separation,
        speed: opts0.speed,
        eta: scenario.agents.iter().map(|a| a.eta).collect(),
        horizon: base.base().scenario.simulation.horizon,
        mode: base.base().scenario.simulation.mode,
    };
    Ok(AttackReport {
        scenario: scenario.name.clone(),
        method: Method::Cmaes,
        budget,
        seed,
        space,
        simulations: runs.iter().map(|r| r.simulations).sum(),
        contradictions: runs.iter().filter(|r| r.proved()).count() as u64,
        unproved: runs
            .iter()
            .filter(|r| r.violation.is_some() && !r.proved())
            .count() as u64,
        runs,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Random physical specifications for the certify x falsify sweep (`tests/search/certify_attack.rs`,
/// `examples/certify_attack.rs`): spec `index` of the stream `seed`, deterministic.
///
/// N in 2..=4 agents, n in 2..=3; R in [10, 30] m, r* in [0.04, 0.15] R; Delta = 0 for one spec
/// in four, else in [0.005, 0.08] r*; per agent a point mass (3 in 5) or the added-mass field
/// model, mass in [0.5, 3] kg, damping in [0, 0.3] (exactly 0 for one agent in five), added
/// mass in [0, 1.5], wavenumber in [0.05, 0.5]; mu in [20, 200] N, eta in [0.3, 3] m/s; (17)
/// with sigma in [1, 8] m and delta in [1, 8] (an integer for one agent in three). Initial
/// positions on a circle (in the first two coordinates; the third in [-R/4, R/4]) whose
/// neighbours are [1.02, 1.6] R apart, with a jitter of R/10, redrawn until every pair is at
/// least 1.000001 R apart; targets across the circle (-[0.3, 0.7] q_i(0) + a jitter of R/4), so
/// that paths cross; initial velocity eta_along_target (or a vector of norm [0, 1] eta for one
/// agent in three). Continuous loop over `horizon` seconds, sensing period 0.05 s, uniform-ball
/// sensing errors (none when Delta = 0).
pub fn random_spec(seed: u64, index: u64, horizon: f64) -> crate::design::DesignSpec {
    use crate::design::{AgentDesignSpec, DesignSpec};
    use crate::scenario::{
        DynamicsSpec, InitialVelocity, SensingSpec, SimulationSpec, VelocityRule,
    };
    use rand::RngCore;
    let mut rng = crate::sensing::PairRng::new(seed, index, 0xa77a, 0xc4);
    let mut u = move || ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    fn range(lo: f64, hi: f64, u: &mut dyn FnMut() -> f64) -> f64 {
        lo + (hi - lo) * u()
    }
    let na = 2 + (u() * 3.0) as usize % 3;
    let n = 2 + (u() * 2.0) as usize % 2;
    let big_r = range(10.0, 30.0, &mut u);
    let r_star = big_r * range(0.04, 0.15, &mut u);
    let delta = if u() < 0.25 {
        0.0
    } else {
        r_star * range(0.005, 0.08, &mut u)
    };
    // Initial positions: a jittered circle, redrawn until every pair is >= R apart.
    let positions = loop {
        let rho =
            big_r / (2.0 * (std::f64::consts::PI / na as f64).sin()) * range(1.02, 1.6, &mut u);
        let phase = range(0.0, std::f64::consts::TAU, &mut u);
        let q: Vec<Vec<f64>> = (0..na)
            .map(|i| {
                let a = phase + std::f64::consts::TAU * i as f64 / na as f64;
                let mut p = vec![
                    rho * a.cos() + range(-0.1, 0.1, &mut u) * big_r,
                    rho * a.sin() + range(-0.1, 0.1, &mut u) * big_r,
                ];
                if n == 3 {
                    p.push(range(-0.25, 0.25, &mut u) * big_r);
                }
                p
            })
            .collect();
        let ok = (0..na).all(|i| {
            (i + 1..na).all(|j| crate::vecops::dist(&q[i], &q[j]) >= big_r * (1.0 + 1e-6))
        });
        if ok {
            break q;
        }
    };
    let agents = positions
        .into_iter()
        .map(|q0| {
            let mass = range(0.5, 3.0, &mut u);
            let damping = if u() < 0.2 {
                0.0
            } else {
                range(0.0, 0.3, &mut u)
            };
            let dynamics = if u() < 0.6 {
                DynamicsSpec::PointMass(PointMassSpec { mass, damping })
            } else {
                DynamicsSpec::AddedMassField(AddedMassFieldSpec {
                    mass,
                    added_mass: range(0.0, 1.5, &mut u),
                    wavenumber: range(0.05, 0.5, &mut u),
                    damping,
                })
            };
            let eta = range(0.3, 3.0, &mut u);
            let shrink = range(0.3, 0.7, &mut u);
            let target: Vec<f64> = q0
                .iter()
                .map(|&x| -shrink * x + range(-0.25, 0.25, &mut u) * big_r)
                .collect();
            let initial_velocity = if u() < 1.0 / 3.0 {
                let v: Vec<f64> = (0..n).map(|_| range(-1.0, 1.0, &mut u)).collect();
                let norm = crate::vecops::norm(&v).max(1e-300);
                let s = eta * range(0.0, 1.0, &mut u) / norm;
                InitialVelocity::Vector(v.iter().map(|x| x * s).collect())
            } else {
                InitialVelocity::Rule(VelocityRule::EtaAlongTarget)
            };
            let sigma = range(1.0, 8.0, &mut u);
            let od = if u() < 1.0 / 3.0 {
                (range(1.0, 8.0, &mut u)).round()
            } else {
                range(1.0, 8.0, &mut u)
            };
            AgentDesignSpec {
                dynamics,
                mu: range(20.0, 200.0, &mut u),
                eta,
                sigma,
                delta: od,
                target,
                initial_position: q0,
                initial_velocity,
            }
        })
        .collect();
    DesignSpec {
        name: format!("random_design_{seed}_{index}"),
        dimension: n,
        detection_radius: big_r,
        sensing_error_bound: delta,
        safe_distance: r_star,
        epsilon: None,
        agents,
        sensing: if delta > 0.0 {
            SensingSpec::UniformBall(UniformBallSpec {
                radius: None,
                allow_exceeding_bound: false,
            })
        } else {
            SensingSpec::None
        },
        simulation: SimulationSpec {
            mode: Mode::Continuous,
            horizon,
            step: 0.05,
            seed: index,
            tolerance: 1e-9,
            neighbor_search: Default::default(),
        },
    }
}
