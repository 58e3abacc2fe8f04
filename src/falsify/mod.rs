//! Robustness-guided falsification (S-TaLiRo / Breach style) on our simulator: minimize the
//! robustness of the safety properties over a [`SearchSpace`] of initial conditions, targets and
//! sensing-error sequences.
//!
//! Robustness of a run (normalized so that the properties compare):
//! rho = min( (min_t,i<j |q_i - q_j| - r) / R,  1 + 1e-9 - max_t,i |u_i| / mu_i,
//! 1 - (largest rise of V) / allowance [continuous loop] ).
//! rho <= 0 is a candidate violation of separation, the input bound or the decrease of V; it
//! counts once [`crate::fuzzing::confirm`] re-simulates it with the refined integrator. Every
//! simulated candidate scores at most [`WORST_SIMULATED`]; a run the simulator gave up on scores
//! [`NO_INFORMATION`], and candidates outside the box's initial hypotheses score
//! [`INFEASIBLE`] + shortfall / R, so the search is never drawn out of the hypotheses.
//! The separation robustness in metres (min distance - r, and - r*) is reported as well.
//!
//! Methods: uniform random sampling (the baseline), CMA-ES with IPOP restarts whose proposals a
//! linear surrogate pre-selects ([`screen`]) and whose starts, for the separation requirement,
//! include the candidates of least ballistic closest approach (`critical`), and a local
//! (1+lambda) evolution strategy started from the best of a random batch. Random sampling rejects
//! candidates below the initial separation (uniform on the feasible box); the two searches
//! simulate their repair ([`SearchSpace::repair`]) instead. Every candidate is
//! drawn from its own counter-based stream keyed by (seed, shard, generation, index), and a
//! generation is evaluated in parallel (rayon) and reduced in index order, so the result does not
//! depend on the number of threads. With `shard = (i, N)` random sampling takes the indices
//! k = i mod N and the other methods use the seed of shard i: N jobs together search what one
//! long run would, and their JSON results merge with [`merge`].

pub mod cmaes;
pub mod screen;
pub mod space;
pub mod stats;

use crate::fuzzing::oracle::run_until;
use crate::fuzzing::{Case, Target, Violation};
use crate::scenario::Mode;
use crate::sensing::PairRng;
use nalgebra::DVector;
use rand::RngCore;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
pub use space::{fold, Infeasible, NoiseChoice, SearchSpace, SpaceError, SpaceOptions};
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    Random,
    Cmaes,
    Local,
}

/// The requirement whose robustness guides the search and whose first confirmed violation ends
/// it (unless it keeps going); candidate violations of the other requirements are reported
/// ([`Outcome::others`]) and do not stop it. `Any` guides by the least of the three and stops on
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
    /// Wall-clock limit [s], checked between generations and, every 16 sample instants, inside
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

/// Robustness of one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// The normalized robustness rho (<= 0: candidate violation).
    pub robustness: f64,
    /// min distance - r [m] (None: infeasible, or no pair ever within R).
    pub separation: Option<f64>,
    /// min distance - r* [m].
    pub collision: Option<f64>,
    pub min_distance: Option<f64>,
    pub feasible: bool,
    /// The simulation was cut short by the time limit (not accounted).
    #[serde(skip)]
    pub interrupted: bool,
    /// The simulation broke down numerically (no information; counted in
    /// [`Outcome::breakdowns`]).
    #[serde(skip)]
    pub breakdown: bool,
}

impl Score {
    /// The score of a candidate that was not simulated (infeasible, or no valid system).
    fn unsimulated(robustness: f64) -> Score {
        Score {
            robustness,
            separation: None,
            collision: None,
            min_distance: None,
            feasible: false,
            interrupted: false,
            breakdown: false,
        }
    }
}

/// The best candidate so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// Index (1-based) of the simulation that found it.
    pub simulation: u64,
    pub score: Score,
    /// The candidate in cube coordinates.
    pub x: Vec<f64>,
}

/// A confirmed violation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Found {
    /// Simulations up to and including the violating one.
    pub simulations: u64,
    pub seconds: f64,
    pub violation: Violation,
    pub x: Vec<f64>,
    pub case: Case,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// [`SearchSpace::fingerprint`] of the space searched.
    pub space: String,
    pub method: Method,
    pub property: Property,
    pub budget: u64,
    pub time_limit: Option<f64>,
    pub keep_going: bool,
    #[serde(default)]
    pub stop_on_any: bool,
    pub seed: u64,
    pub shard: (u64, u64),
    pub dimension: usize,
    pub simulations: u64,
    pub infeasible: u64,
    /// Candidate violations the refined re-simulation did not confirm.
    pub unconfirmed: u64,
    /// Simulations that broke down numerically (non-finite state or V, integrator underflow):
    /// no information, never a violation.
    #[serde(default)]
    pub breakdowns: u64,
    pub restarts: u64,
    pub wall_seconds: f64,
    pub best: Option<Best>,
    /// The first confirmed violation of the requirement searched (in simulation order).
    pub found: Option<Found>,
    /// Candidate violations of the *other* requirements (unconfirmed; they do not stop the
    /// search), one entry per kind.
    #[serde(default)]
    pub others: Vec<Other>,
    pub stopped_by: Stop,
}

/// Candidate violations of one kind the requirement searched does not cover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Other {
    /// Candidates that showed this kind.
    pub candidates: u64,
    /// Simulations up to the first of them.
    pub simulation: u64,
    /// The first one (not confirmed).
    pub first: Violation,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    Violation,
    Budget,
    TimeLimit,
    /// Internal: the search is refused with [`FalsifyError::MostlyInfeasible`].
    Infeasible,
}

/// Progress after each generation.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Candidates accounted so far (simulated or outside the hypotheses).
    pub simulations: u64,
    pub budget: u64,
    pub best: f64,
    pub elapsed: f64,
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

/// The largest score of a simulated run (the Lyapunov requirement's when every pair stayed
/// beyond 2R).
pub const WORST_SIMULATED: f64 = 2.0;
/// The score of a run the simulator gave up on (no information; not a violation).
pub const NO_INFORMATION: f64 = 3.0;
/// The score of a candidate outside the hypotheses is this + shortfall / R.
pub const INFEASIBLE: f64 = 4.0;

/// The robustness of the Lyapunov requirement (V never rises by more than `allow`), in three
/// tiers, each below the next:
/// - V rose: 1 - rise / allow, below 0 for a violation;
/// - V fell throughout and some pair came within R: in (1, 1.5], from how slowly V fell at its
///   slowest, `max_rate` (per unit time: a change per step shrinks with the step, which the
///   integrator shortens where pairs enter R), as the fall over the horizon at that rate
///   relative to `allow`, on a log scale;
/// - no pair came within R: in [1.5, 2], from how far the closest pair stayed outside R. By
///   (14)-(16) V can rise only while some pair is within R (the avoidance and theta terms vanish
///   beyond it and V_dot is minus the friction dissipation), so a run of this tier is ranked by
///   how near it came to the only place a rise can start, not by its dissipation.
fn lyapunov_score(s: &crate::sim::Summary, allow: f64, big_r: f64) -> f64 {
    if s.lyapunov_max_increase > 0.0 {
        return 1.0 - s.lyapunov_max_increase / allow;
    }
    match s.min_distance {
        Some(d) if d < big_r => {
            let fall = (-s.lyapunov.max_rate).max(0.0) * s.horizon;
            (1.0 + 0.5 * (fall / allow).ln_1p() / 1e12f64.ln_1p()).min(1.5)
        }
        Some(d) => 1.5 + 0.5 * ((d - big_r) / big_r).min(1.0),
        None => WORST_SIMULATED,
    }
}

/// Evaluate one candidate: its score and, if it violates, the confirmed violation (Err: the
/// candidate violated but confirmation discarded it).
/// With `repair`, a candidate below the initial separation is evaluated at its repair
/// ([`SearchSpace::repair`]), returned as the third value.
#[allow(clippy::type_complexity)]
fn evaluate(
    space: &SearchSpace,
    x: &[f64],
    property: Property,
    stop: Property,
    repair: bool,
    deadline: Option<Instant>,
) -> (
    Score,
    Result<Option<(Violation, Case)>, ()>,
    Option<Vec<f64>>,
    Vec<Violation>,
) {
    let big_r = space.base().scenario.detection_radius;
    let infeasible = |Infeasible { shortfall }| Score::unsimulated(INFEASIBLE + shortfall / big_r);
    let (case, repaired) = match space.case(x) {
        Ok(c) => (c, None),
        Err(why) => match repair.then(|| space.repair(x)).flatten() {
            Some(r) => match space.case(&r) {
                Ok(c) => (c, Some(r)),
                Err(_) => return (infeasible(why), Ok(None), None, Vec::new()),
            },
            None => return (infeasible(why), Ok(None), None, Vec::new()),
        },
    };
    let Some((sys, result, violations)) = run_until(&case, deadline) else {
        return (
            Score::unsimulated(NO_INFORMATION),
            Ok(None),
            repaired,
            Vec::new(),
        );
    };
    let mut score = Score {
        robustness: -1.0,
        separation: None,
        collision: None,
        min_distance: None,
        feasible: true,
        interrupted: matches!(result, Err(crate::error::SimError::Interrupted { .. })),
        breakdown: crate::fuzzing::oracle::breakdown(&result).is_some(),
    };
    if let Ok(s) = &result {
        let sep = crate::fuzzing::oracle::separation_margin(s);
        let inp = 1.0 + 1e-9 - s.max_input_ratio;
        let lyap = if sys.mode() == Mode::Continuous && sys.controller().claims_lyapunov() {
            let allow = crate::fuzzing::oracle::lyapunov_allowance(&sys, s);
            lyapunov_score(s, allow, big_r)
        } else {
            1.0
        };
        score.robustness = match property {
            Property::Any => sep.min(inp).min(lyap),
            Property::Separation => sep,
            Property::InputBound => inp,
            Property::Lyapunov => lyap,
        };
        score.min_distance = s.min_distance;
        score.separation = s.min_distance.map(|d| d - s.r);
        score.collision = s.min_distance.map(|d| d - s.r_star);
    }
    // The requirement's own violation (the most severe of its kinds) is confirmed and may end
    // the search; the others are reported, unconfirmed (first of each kind).
    let (mine, others): (Vec<Violation>, Vec<Violation>) =
        violations.into_iter().partition(|v| stop.covers(v.kind));
    let mut others_first: Vec<Violation> = Vec::new();
    for v in others {
        if !others_first.iter().any(|o| o.kind == v.kind) {
            others_first.push(v);
        }
    }
    let verdict = match mine.first() {
        None => Ok(None),
        Some(v) => match crate::fuzzing::oracle::confirm_until(&case, v, deadline) {
            Some(_) => Ok(Some((v.clone(), case))),
            None => Err(()),
        },
    };
    if result.is_err() {
        // The simulator gave up, broke down or was interrupted: no information, so the search
        // is not drawn there.
        score.robustness = NO_INFORMATION;
    } else if mine.is_empty() && score.robustness <= 0.0 {
        // rho <= 0 at the edge of a threshold without an oracle violation: count it as not one.
        score.robustness = f64::MIN_POSITIVE;
    }
    (score, verdict, repaired, others_first)
}

/// The bookkeeping a search shares across methods.
struct Tally<'a> {
    space: &'a SearchSpace,
    opts: &'a Options,
    start: Instant,
    sims: u64,
    infeasible: u64,
    unconfirmed: u64,
    best: Option<Best>,
    found: Option<Found>,
    others: Vec<Other>,
    breakdowns: u64,
}

impl Tally<'_> {
    /// Evaluate a generation in parallel and account for it in index order. Returns the scores.
    fn generation(&mut self, xs: &[Vec<f64>]) -> Vec<f64> {
        let space = self.space;
        let property = self.opts.property;
        let stop = if self.opts.stop_on_any {
            Property::Any
        } else {
            property
        };
        // Random sampling stays uniform on the feasible box (rejection); the searches repair.
        let repair = self.opts.method != Method::Random;
        // (A limit beyond what an Instant can hold is no deadline at all.)
        let deadline = self.opts.time_limit.and_then(|t| {
            std::time::Duration::try_from_secs_f64(t)
                .ok()
                .and_then(|d| self.start.checked_add(d))
        });
        // Only as many as the budget has left are evaluated (the search ends with this
        // generation; the others score +inf, never the best).
        let rest = self.opts.budget.saturating_sub(self.candidates()) as usize;
        let results: Vec<_> = xs[..xs.len().min(rest)]
            .par_iter()
            .map(|x| evaluate(space, x, property, stop, repair, deadline))
            .collect();
        let mut out = Vec::with_capacity(xs.len());
        for (x, (score, verdict, repaired, others)) in xs.iter().zip(results) {
            // A repaired candidate is recorded as the point that was simulated.
            let x = repaired.as_deref().unwrap_or(x);
            out.push(score.robustness);
            if self.candidates() >= self.opts.budget || score.interrupted {
                // Evaluated past the budget (the rest of the generation): not accounted.
                continue;
            }
            // Every candidate counts toward the budget; those outside the box's hypotheses are
            // not simulated (uniform random sampling is then rejection sampling of the box).
            if !score.feasible {
                self.infeasible += 1;
            } else {
                self.sims += 1;
            }
            if score.breakdown {
                self.breakdowns += 1;
            }
            for v in others {
                match self.others.iter_mut().find(|o| o.first.kind == v.kind) {
                    Some(o) => o.candidates += 1,
                    None => self.others.push(Other {
                        candidates: 1,
                        simulation: self.sims,
                        first: v,
                    }),
                }
            }
            match verdict {
                Err(()) => self.unconfirmed += 1,
                Ok(Some((violation, case))) if self.found.is_none() => {
                    self.found = Some(Found {
                        simulations: self.sims,
                        seconds: self.start.elapsed().as_secs_f64(),
                        violation,
                        x: x.iter().map(|&v| fold(v)).collect(),
                        case: Case {
                            target: Target::Falsify,
                            ..case
                        },
                    })
                }
                Ok(_) => {}
            }
            if self
                .best
                .as_ref()
                .is_none_or(|b| score.robustness < b.score.robustness)
            {
                self.best = Some(Best {
                    simulation: self.sims,
                    x: x.iter().map(|&v| fold(v)).collect(),
                    score: score.clone(),
                });
            }
        }
        out.resize(xs.len(), f64::INFINITY);
        out
    }

    /// Candidates accounted so far (simulated or outside the hypotheses).
    fn candidates(&self) -> u64 {
        self.sims + self.infeasible
    }

    /// The box is (almost) outside the hypotheses: more than [`MAX_INFEASIBLE_FRACTION`] of at
    /// least [`INFEASIBLE_CHECK_AFTER`] candidates, or every candidate of a finished search.
    fn mostly_infeasible(&self) -> bool {
        let c = self.candidates();
        self.infeasible > 0
            && (self.sims == 0 && c >= self.opts.budget.min(INFEASIBLE_CHECK_AFTER)
                || c >= INFEASIBLE_CHECK_AFTER
                    && self.infeasible as f64 > MAX_INFEASIBLE_FRACTION * c as f64)
    }

    fn stop(&self) -> Option<Stop> {
        if self.found.is_some() && !self.opts.keep_going {
            Some(Stop::Violation)
        } else if self.mostly_infeasible() {
            Some(Stop::Infeasible)
        } else if self.candidates() >= self.opts.budget {
            Some(Stop::Budget)
        } else if self
            .opts
            .time_limit
            .is_some_and(|t| self.start.elapsed().as_secs_f64() >= t)
        {
            Some(Stop::TimeLimit)
        } else {
            None
        }
    }
}

/// A uniform point of the cube from stream (seed, k).
fn uniform(seed: u64, k: u64, stream: usize, d: usize) -> Vec<f64> {
    let mut rng = PairRng::new(seed, k, stream, 0x5eed);
    (0..d)
        .map(|_| ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64)
        .collect()
}

/// Uniform candidates drawn per candidate the kinematic prior of CMA-ES's starts selects (the
/// separation requirement; see `falsify`): it simulates the 1/64 of them whose pairs would come
/// closest at their initial velocities. Fixed before measuring, not tuned.
pub const PRIOR_POOL: usize = 64;

/// The `count` of `PRIOR_POOL * count` uniform candidates (stream (seed, index0 + b, 4)) whose
/// ballistic closest approach ([`SearchSpace::ballistic_closest_approach`]) is least, repaired
/// onto the feasible set first (candidates that cannot be repaired are left out); ties in pool
/// order. Costs no simulation: O(PRIOR_POOL count N^2 n) plus the repairs.
fn critical(space: &SearchSpace, seed: u64, index0: u64, count: usize) -> Vec<Vec<f64>> {
    let d = space.dim();
    let mut pool: Vec<(f64, Vec<f64>)> = (0..(PRIOR_POOL * count) as u64)
        .into_par_iter()
        .filter_map(|b| {
            let x = space.repair(&uniform(seed, index0 + b, 4, d))?;
            Some((space.ballistic_closest_approach(&x), x))
        })
        .collect();
    pool.sort_by(|a, b| a.0.total_cmp(&b.0));
    pool.truncate(count);
    pool.into_iter().map(|(_, x)| x).collect()
}

/// The largest search space CMA-ES accepts (its covariance matrix is d x d).
pub const MAX_CMAES_DIM: usize = 2000;

/// Run a search. `progress` is called after every generation.
pub fn falsify(
    space: &SearchSpace,
    opts: &Options,
    progress: &dyn Fn(&Progress),
) -> Result<Outcome, FalsifyError> {
    let (si, sn) = opts.shard;
    if sn == 0 || si >= sn || sn > MAX_SHARDS {
        return Err(FalsifyError::Invalid {
            field: "shard",
            constraint: "i/N with 1 <= N <= 1000000 and 0 <= i < N",
            got: format!("{si}/{sn}"),
        });
    }
    if opts.budget == 0 {
        return Err(FalsifyError::Invalid {
            field: "budget",
            constraint: ">= 1",
            got: "0".into(),
        });
    }
    if let Some(t) = opts.time_limit {
        if !(t.is_finite() && t > 0.0) {
            return Err(FalsifyError::Invalid {
                field: "time_limit",
                constraint: "a finite number of seconds > 0",
                got: t.to_string(),
            });
        }
    }
    let d = space.dim();
    if opts.method == Method::Cmaes && d > MAX_CMAES_DIM {
        return Err(FalsifyError::Invalid {
            field: "method",
            constraint: "cmaes only with at most 2000 coordinates (its covariance is d x d); use --method random or local, fewer --knots, or --noise scenario",
            got: format!("{d} coordinates"),
        });
    }
    let mut t = Tally {
        space,
        opts,
        start: Instant::now(),
        sims: 0,
        infeasible: 0,
        unconfirmed: 0,
        best: None,
        found: None,
        others: Vec::new(),
        breakdowns: 0,
    };
    // The methods other than random sampling search with the shard's own seed.
    let seed = if sn == 1 {
        opts.seed
    } else {
        crate::sensing::mix64(opts.seed ^ si.wrapping_mul(0xa076_1d64_78bd_642f))
    };
    let report = |t: &Tally| {
        progress(&Progress {
            simulations: t.candidates(),
            budget: opts.budget,
            best: t
                .best
                .as_ref()
                .map_or(f64::INFINITY, |b| b.score.robustness),
            elapsed: t.start.elapsed().as_secs_f64(),
        })
    };
    let mut restarts = 0;
    // One generation: evaluate, report, and stop if the search is over.
    let step = |t: &mut Tally, xs: &[Vec<f64>]| -> Result<Vec<f64>, Stop> {
        let f = t.generation(xs);
        report(t);
        t.stop().map_or(Ok(f), Err)
    };
    // `count` uniform candidates from stream (seed, index0 + b, `stream`).
    let uniforms = |index0: u64, stream: usize, count: u64| -> Vec<Vec<f64>> {
        (0..count)
            .map(|b| uniform(seed, index0 + b, stream, d))
            .collect()
    };
    // Simulate a batch as one generation; the candidates with their scores.
    let scored = |t: &mut Tally, xs: Vec<Vec<f64>>| {
        let f = step(t, &xs)?;
        Ok::<_, Stop>(xs.into_iter().zip(f).collect::<Vec<(Vec<f64>, f64)>>())
    };
    // The least robust of a batch (the first of equals; the cube's centre for an empty batch).
    let least = |batch: &[(Vec<f64>, f64)]| {
        batch
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .cloned()
            .unwrap_or((vec![0.5; d], f64::INFINITY))
    };
    let stopped_by = match opts.method {
        Method::Random => {
            // A fixed batch (not the thread count): the candidates evaluated, and so the result,
            // do not depend on the machine.
            let batch = 64u64;
            let mut k = 0u64;
            loop {
                // (Truncated to the budget's rest: the same candidates are accounted.)
                let rest = opts.budget.saturating_sub(t.candidates()).clamp(1, batch);
                let xs: Vec<Vec<f64>> = (0..rest)
                    .map(|b| uniform(opts.seed, (k + b) * sn + si, 0, d))
                    .collect();
                k += batch;
                if let Err(s) = step(&mut t, &xs) {
                    break s;
                }
            }
        }
        Method::Cmaes => {
            // IPOP-CMA-ES: restart from a random mean with twice the population when the search
            // stalls or has not improved for 10 + 30 d / lambda generations.
            // Each (re)start is centred on the best of a uniform batch of 2 lambda candidates
            // (robustness has plateaus where no pair interacts; a blind start often sits on one).
            // Each generation simulates the lambda of SCREEN_FACTOR x lambda proposals that a
            // linear model of this (re)start's last 2d simulated candidates ranks lowest
            // ([`screen::select`]; d <= screen::MAX_DIM, else the first lambda).
            // For the separation requirement the batch begins with lambda more: the least
            // ballistic closest approaches of PRIOR_POOL x lambda uniform candidates
            // ([`critical`]).
            let prior = matches!(opts.property, Property::Separation | Property::Any);
            let mut lambda = cmaes::Cmaes::default_lambda(d);
            'outer: loop {
                let index0 = restarts * 1_000_003;
                let mut xs = if prior {
                    critical(space, seed, index0, lambda)
                } else {
                    Vec::new()
                };
                xs.extend(uniforms(index0, 1, 2 * lambda as u64));
                let mut archive = match scored(&mut t, xs) {
                    Ok(b) => b,
                    Err(s) => break 'outer s,
                };
                let start = least(&archive).0;
                archive.drain(..archive.len().saturating_sub(screen::window(d)));
                let mut es = cmaes::Cmaes::new(DVector::from_vec(start), 0.2, Some(lambda));
                let patience = 10 + 30 * d as u64 / es.lambda as u64;
                let (mut best, mut since) = (f64::INFINITY, 0u64);
                loop {
                    // Above screen::MAX_DIM no model: the first lambda proposals, no more drawn.
                    let screened = d <= screen::MAX_DIM;
                    let factor = if screened { screen::SCREEN_FACTOR } else { 1 };
                    let proposals: Vec<DVector<f64>> = (0..es.lambda * factor)
                        .map(|k| es.sample(seed, restarts as usize + 2, k))
                        .collect();
                    // The model sees each proposal's cube point (folded, before any repair).
                    let folded: Vec<Vec<f64>> = proposals
                        .iter()
                        .map(|x| x.iter().map(|&v| fold(v)).collect())
                        .collect();
                    let model = screened.then(|| screen::Linear::fit(&archive)).flatten();
                    let pick = screen::select(model.as_ref(), &folded, es.lambda);
                    let xs: Vec<DVector<f64>> =
                        pick.iter().map(|&k| proposals[k].clone()).collect();
                    let plain: Vec<Vec<f64>> = xs.iter().map(|x| x.as_slice().to_vec()).collect();
                    let f = match step(&mut t, &plain) {
                        Ok(f) => f,
                        Err(s) => break 'outer s,
                    };
                    archive.extend(
                        pick.iter()
                            .map(|&k| folded[k].clone())
                            .zip(f.iter().copied()),
                    );
                    // Only the last window(d) are fitted to; keep no more.
                    let excess = archive.len().saturating_sub(screen::window(d));
                    archive.drain(..excess);
                    let gen_best = f.iter().copied().fold(f64::INFINITY, f64::min);
                    if gen_best < best - 1e-12 * best.abs() {
                        best = gen_best;
                        since = 0;
                    } else {
                        since += 1;
                    }
                    es.tell(&xs, &f);
                    if es.stalled(1e-9) || since > patience {
                        break;
                    }
                }
                restarts += 1;
                lambda = 2 * es.lambda;
            }
        }
        Method::Local => {
            // (1+lambda)-ES with a success rule on an isotropic step, from the best of a random
            // batch; restart from a new batch when the step collapses.
            let lambda = 16usize;
            'outer: loop {
                let (mut parent, mut fp) =
                    match scored(&mut t, uniforms(restarts * 1_000_003, 2, 2 * lambda as u64)) {
                        Ok(b) => least(&b),
                        Err(s) => break 'outer s,
                    };
                let mut sigma = 0.1;
                let mut gen = 0u64;
                while sigma > 1e-7 {
                    let kids: Vec<Vec<f64>> = (0..lambda)
                        .map(|k| {
                            let mut rng = PairRng::new(seed, gen, 3 + restarts as usize, k);
                            parent
                                .iter()
                                .map(|p| fold(p + sigma * cmaes::gaussian(&mut rng)))
                                .collect()
                        })
                        .collect();
                    gen += 1;
                    let f = match step(&mut t, &kids) {
                        Ok(f) => f,
                        Err(s) => break 'outer s,
                    };
                    let (k, fk) = f
                        .iter()
                        .enumerate()
                        .min_by(|a, b| a.1.total_cmp(b.1))
                        .map(|(k, f)| (k, *f))
                        .unwrap_or((0, f64::INFINITY));
                    if fk < fp {
                        parent = kids[k].clone();
                        fp = fk;
                        sigma = (sigma * 1.5).min(0.5);
                    } else {
                        sigma *= 0.7;
                    }
                }
                restarts += 1;
            }
        }
    };
    if stopped_by == Stop::Infeasible {
        return Err(FalsifyError::MostlyInfeasible {
            infeasible: t.infeasible,
            candidates: t.candidates(),
            min_separation: space.min_separation,
        });
    }
    Ok(Outcome {
        space: space.fingerprint().to_string(),
        method: opts.method,
        property: opts.property,
        budget: opts.budget,
        time_limit: opts.time_limit,
        keep_going: opts.keep_going,
        stop_on_any: opts.stop_on_any,
        seed: opts.seed,
        shard: opts.shard,
        dimension: d,
        simulations: t.sims,
        infeasible: t.infeasible,
        unconfirmed: t.unconfirmed,
        restarts,
        wall_seconds: t.start.elapsed().as_secs_f64(),
        best: t.best,
        found: t.found,
        others: t.others,
        breakdowns: t.breakdowns,
        stopped_by,
    })
}

/// Why results do not merge.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MergeError {
    #[error("nothing to merge")]
    Empty,
    #[error("result {index} is not a shard of the same sweep as result 1: its {field} is {got}, result 1's is {expected}")]
    Mismatch {
        /// 1-based position of the offending result.
        index: usize,
        field: &'static str,
        got: String,
        expected: String,
    },
    #[error("shard {shard}/{of} is given twice (results {first} and {second})")]
    Duplicate {
        shard: u64,
        of: u64,
        first: usize,
        second: usize,
    },
    #[error("{count} of the {of} shards are missing (first: {first:?}); merge an incomplete set only with --partial")]
    Incomplete {
        count: u64,
        /// The first missing shard indices (at most 10).
        first: Vec<u64>,
        of: u64,
    },
    /// A result whose own numbers cannot come from `cavoid falsify` (an edited or damaged file).
    #[error("result {index}: {field} must be {constraint}, got {got} (no search produces this: the file was edited or damaged)")]
    Invalid {
        /// 1-based position of the offending result.
        index: usize,
        field: &'static str,
        constraint: String,
        got: String,
    },
    /// The shards' counts add up past what a 64-bit count holds.
    #[error("the shards' {field} add up to more than {} (2^64 - 1): the results claim more than any sweep can have done", u64::MAX)]
    Overflow { field: &'static str },
}

impl Outcome {
    /// The numbers of a result read back from a file are those a search can produce: a shard
    /// index below a shard count of at most [`MAX_SHARDS`], at most `budget` candidates, breakdowns and unconfirmed candidates among the simulations, and
    /// indices of the best candidate, the violation and the other kinds within them. `index` is
    /// the result's 1-based position in the merge.
    pub fn check_as_result(&self, index: usize) -> Result<(), MergeError> {
        let bad = |field: &'static str, constraint: String, got: String| {
            Err(MergeError::Invalid {
                index,
                field,
                constraint,
                got,
            })
        };
        let (i, of) = self.shard;
        if !(1..=MAX_SHARDS).contains(&of) {
            return bad(
                "shard count",
                format!("in 1..={MAX_SHARDS}"),
                of.to_string(),
            );
        }
        if i >= of {
            return bad(
                "shard index",
                format!("< the shard count {of}"),
                format!("{i} (shard {i}/{of})"),
            );
        }
        if self.budget == 0 {
            return bad("budget", ">= 1".into(), "0".into());
        }
        let candidates = self.simulations.checked_add(self.infeasible);
        if candidates.is_none_or(|c| c > self.budget) {
            return bad(
                "simulations + infeasible",
                format!("<= the budget {}", self.budget),
                format!("{} + {}", self.simulations, self.infeasible),
            );
        }
        for (field, count) in [
            ("breakdowns", self.breakdowns),
            ("unconfirmed", self.unconfirmed),
        ] {
            if count > self.simulations {
                return bad(
                    field,
                    format!("<= simulations ({})", self.simulations),
                    count.to_string(),
                );
            }
        }
        if !(self.wall_seconds.is_finite() && self.wall_seconds >= 0.0) {
            return bad(
                "wall_seconds",
                "finite and >= 0".into(),
                self.wall_seconds.to_string(),
            );
        }
        if let Some(t) = self.time_limit {
            if !(t > 0.0 && t.is_finite()) {
                return bad("time_limit", "finite and > 0".into(), t.to_string());
            }
        }
        let within = |field: &'static str, k: u64| {
            if k == 0 || k > self.simulations {
                bad(
                    field,
                    format!("in 1..={} (the simulations)", self.simulations),
                    k.to_string(),
                )
            } else {
                Ok(())
            }
        };
        if let Some(b) = &self.best {
            // The best candidate may be one outside the hypotheses, found before any simulation.
            if b.simulation > self.simulations || (b.simulation == 0 && b.score.feasible) {
                return bad(
                    "best.simulation",
                    format!(
                        "in 1..={} (the simulations; 0 only for an infeasible candidate)",
                        self.simulations
                    ),
                    b.simulation.to_string(),
                );
            }
        }
        if let Some(f) = &self.found {
            within("found.simulations", f.simulations)?;
        }
        for o in &self.others {
            within("others[].simulation", o.simulation)?;
            if o.candidates == 0 || o.candidates > self.simulations {
                return bad(
                    "others[].candidates",
                    format!("in 1..={} (the simulations)", self.simulations),
                    o.candidates.to_string(),
                );
            }
        }
        Ok(())
    }
}

/// The merge of the shards of one sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Merged {
    /// The combined outcome (`shard` is (0, 1) when the set is complete).
    pub outcome: Outcome,
    /// The shard indices merged, ascending.
    pub shards: Vec<u64>,
    /// N: the number of shards of the sweep.
    pub of: u64,
    /// The shard indices that are missing (empty: the merge is the whole sweep).
    pub missing: Vec<u64>,
}

impl Merged {
    pub fn complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// Merge the results of shards of one sweep: simulations add up, the best candidate is the least
/// robust one, the violation the one found with the fewest simulations (ties: lowest shard).
///
/// The results must be shards of one sweep: the same search space ([`SearchSpace::fingerprint`]),
/// method, property, budget, seed, time limit, keep-going flag, dimension and shard count N, each
/// shard at most once. A set without every shard 0..N is refused unless `partial`, and then
/// reported with its missing shards.
pub fn merge(parts: &[Outcome], partial: bool) -> Result<Merged, MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?;
    for (k, p) in parts.iter().enumerate() {
        p.check_as_result(k + 1)?;
    }
    let of = first.shard.1;
    let mut seen = std::collections::BTreeMap::<u64, usize>::new();
    for (k, p) in parts.iter().enumerate() {
        let mismatch = |field: &'static str, got: String, expected: String| {
            Err(MergeError::Mismatch {
                index: k + 1,
                field,
                got,
                expected,
            })
        };
        macro_rules! same {
            ($field:ident, $name:literal) => {
                if p.$field != first.$field {
                    return mismatch(
                        $name,
                        format!("{:?}", p.$field),
                        format!("{:?}", first.$field),
                    );
                }
            };
        }
        same!(space, "search-space fingerprint (scenario and box options)");
        same!(method, "method");
        same!(property, "property");
        same!(budget, "budget");
        same!(seed, "seed");
        same!(keep_going, "keep_going");
        same!(stop_on_any, "stop_on_any");
        same!(dimension, "dimension");
        if p.time_limit.map(f64::to_bits) != first.time_limit.map(f64::to_bits) {
            return mismatch(
                "time_limit",
                format!("{:?}", p.time_limit),
                format!("{:?}", first.time_limit),
            );
        }
        if p.shard.1 != of {
            return mismatch("shard count", p.shard.1.to_string(), of.to_string());
        }
        let i = p.shard.0;
        if let Some(&f) = seen.get(&i) {
            return Err(MergeError::Duplicate {
                shard: i,
                of,
                first: f + 1,
                second: k + 1,
            });
        }
        seen.insert(i, k);
    }
    let missing: Vec<u64> = if seen.len() as u64 == of {
        Vec::new()
    } else {
        (0..of).filter(|i| !seen.contains_key(i)).collect()
    };
    if !missing.is_empty() && !partial {
        return Err(MergeError::Incomplete {
            count: of - seen.len() as u64,
            first: missing.iter().copied().take(10).collect(),
            of,
        });
    }
    // Merge in shard order, so that ties go to the lowest shard whatever the order of the files.
    let mut order: Vec<&Outcome> = parts.iter().collect();
    order.sort_by_key(|p| p.shard.0);
    let mut it = order.into_iter();
    let mut m = it.next().ok_or(MergeError::Empty)?.clone();
    let add = |field: &'static str, a: u64, b: u64| {
        a.checked_add(b).ok_or(MergeError::Overflow { field })
    };
    for p in it {
        m.simulations = add("simulations", m.simulations, p.simulations)?;
        m.infeasible = add("infeasible", m.infeasible, p.infeasible)?;
        m.unconfirmed = add("unconfirmed", m.unconfirmed, p.unconfirmed)?;
        m.breakdowns = add("breakdowns", m.breakdowns, p.breakdowns)?;
        m.restarts = add("restarts", m.restarts, p.restarts)?;
        m.wall_seconds = m.wall_seconds.max(p.wall_seconds);
        if let Some(b) = &p.best {
            if m.best
                .as_ref()
                .is_none_or(|mb| b.score.robustness < mb.score.robustness)
            {
                m.best = Some(b.clone());
            }
        }
        if let Some(f) = &p.found {
            if m.found
                .as_ref()
                .is_none_or(|mf| f.simulations < mf.simulations)
            {
                m.found = Some(f.clone());
            }
        }
        for o in &p.others {
            match m.others.iter_mut().find(|x| x.first.kind == o.first.kind) {
                Some(x) => {
                    x.candidates = add("others[].candidates", x.candidates, o.candidates)?;
                    if o.simulation < x.simulation {
                        x.simulation = o.simulation;
                        x.first = o.first.clone();
                    }
                }
                None => m.others.push(o.clone()),
            }
        }
        // What stopped the sweep: a violation in any shard, else a time limit that cut any
        // shard short (its budget was not spent), else the budget.
        match (p.stopped_by, m.stopped_by) {
            (Stop::Violation, _) => m.stopped_by = Stop::Violation,
            (Stop::TimeLimit, Stop::Budget) => m.stopped_by = Stop::TimeLimit,
            _ => {}
        }
    }
    let mut shards: Vec<u64> = parts.iter().map(|p| p.shard.0).collect();
    shards.sort_unstable();
    let merged = if missing.is_empty() {
        of
    } else {
        shards.len() as u64
    };
    m.budget = m
        .budget
        .checked_mul(merged)
        .ok_or(MergeError::Overflow { field: "budgets" })?;
    if missing.is_empty() {
        m.shard = (0, 1);
    }
    Ok(Merged {
        outcome: m,
        shards,
        of,
        missing,
    })
}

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

/// Write a confirmed violation into `dir` (= corpus/counterexamples) in the fuzz suite's format:
/// `falsify-<hash>.bin` (the candidate's cube coordinates, little-endian f64) and
/// `falsify-<hash>.json` (a [`crate::fuzzing::CorpusEntry`] with the case and the violation), both
/// written atomically. Returns the JSON path.
/// Where a counterexample ended up: saved into the corpus, or kept whole with the reason the
/// save failed (a full disk): never dropped.
pub type Kept = (
    Option<std::path::PathBuf>,
    Option<String>,
    Option<Box<Found>>,
);

/// [`save`] into `dir` (None: not asked to save), keeping the finding when the save fails.
pub fn save_or_keep(dir: Option<&std::path::Path>, found: &Found) -> Kept {
    match dir.map(|d| (d, save(d, found))) {
        None => (None, None, None),
        Some((_, Ok(p))) => (Some(p), None, None),
        Some((d, Err(e))) => (
            None,
            Some(format!(
                "cannot save the counterexample into {}: {e}",
                d.display()
            )),
            Some(Box::new(found.clone())),
        ),
    }
}

pub fn save(dir: &std::path::Path, found: &Found) -> std::io::Result<std::path::PathBuf> {
    use crate::fuzzing::corpus::{content_hash, write_entry};
    use crate::fuzzing::{CorpusEntry, ExpectedVerdict};
    let raw: Vec<u8> = found.x.iter().flat_map(|v| v.to_le_bytes()).collect();
    let case_json = serde_json::to_vec(&found.case).map_err(std::io::Error::other)?;
    let stem = format!("falsify-{}", content_hash(&case_json));
    let entry = CorpusEntry {
        target: Target::Falsify,
        input: format!("{stem}.bin"),
        expected: ExpectedVerdict::Violates,
        violation: Some(found.violation.clone()),
        stress: found.case.stress,
        case: found.case.clone(),
    };
    write_entry(dir, &raw, &entry)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space_of(case_json: &str) -> SearchSpace {
        let case: Case = serde_json::from_str(case_json).unwrap();
        SearchSpace::new(case, &SpaceOptions::default()).unwrap()
    }

    /// With every velocity coordinate at the cube's centre the agents are at rest at their
    /// nominal positions: the closest approach is the least initial distance.
    #[test]
    fn ballistic_closest_approach_at_rest_is_the_least_initial_distance() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/speed_above_eta.json"
        ));
        let sc = &space.base().scenario;
        let least = (0..sc.agents.len())
            .flat_map(|i| (i + 1..sc.agents.len()).map(move |j| (i, j)))
            .map(|(i, j)| {
                crate::vecops::dist(
                    &sc.agents[i].initial_position,
                    &sc.agents[j].initial_position,
                )
            })
            .fold(f64::INFINITY, f64::min);
        let got = space.ballistic_closest_approach(&vec![0.5; space.dim()]);
        let want = least / sc.detection_radius;
        assert!((got - want).abs() <= 1e-14 * want, "{got} vs {want}");
    }

    /// The closed form against a dense scan of the straight-line motions over the horizon: never
    /// above the scan's minimum, and below it by at most what the scan's step can miss.
    #[test]
    fn ballistic_closest_approach_matches_a_dense_scan() {
        for file in [
            include_str!("../../scenarios/planted/hard/speed_above_eta.json"),
            include_str!("../../scenarios/planted/hard/measurement_delay.json"),
        ] {
            let space = space_of(file);
            let big_r = space.base().scenario.detection_radius;
            let horizon = space.base().scenario.simulation.horizon;
            let steps = 20_000;
            for k in 0..20 {
                let Some(x) = space.repair(&uniform(9, k, 0, space.dim())) else {
                    continue;
                };
                let case = space.case(&x).expect("a repaired candidate is feasible");
                let agents = &case.scenario.agents;
                let vel = |a: &crate::scenario::AgentSpec| match &a.initial_velocity {
                    crate::scenario::InitialVelocity::Vector(v) => v.clone(),
                    _ => unreachable!("the space sets vectors"),
                };
                let (mut scan, mut fastest) = (f64::INFINITY, 0.0f64);
                for i in 0..agents.len() {
                    for j in i + 1..agents.len() {
                        let (vi, vj) = (vel(&agents[i]), vel(&agents[j]));
                        let w: Vec<f64> = vi.iter().zip(&vj).map(|(a, b)| a - b).collect();
                        fastest = fastest.max(crate::vecops::norm(&w));
                        for s in 0..=steps {
                            let t = horizon * s as f64 / steps as f64;
                            let p: Vec<f64> = (0..w.len())
                                .map(|c| {
                                    agents[i].initial_position[c] - agents[j].initial_position[c]
                                        + w[c] * t
                                })
                                .collect();
                            scan = scan.min(crate::vecops::norm(&p));
                        }
                    }
                }
                let got = space.ballistic_closest_approach(&x) * big_r;
                let slack = fastest * horizon / steps as f64;
                assert!(got <= scan * (1.0 + 1e-12), "{got} above the scan's {scan}");
                assert!(
                    got >= scan - slack,
                    "{got} below the scan's {scan} - {slack}"
                );
            }
        }
    }

    /// The prior's batch: `count` feasible candidates, the least closest approaches of the pool,
    /// in ascending order, the same on every call.
    #[test]
    fn critical_takes_the_least_closest_approaches_of_its_pool() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/speed_above_eta.json"
        ));
        let d = space.dim();
        let got = critical(&space, 4, 77, 5);
        assert_eq!(got, critical(&space, 4, 77, 5));
        assert_eq!(got.len(), 5);
        let mut pool: Vec<f64> = (0..(PRIOR_POOL * 5) as u64)
            .filter_map(|b| space.repair(&uniform(4, 77 + b, 4, d)))
            .map(|x| space.ballistic_closest_approach(&x))
            .collect();
        pool.sort_by(f64::total_cmp);
        let cpa: Vec<f64> = got
            .iter()
            .map(|x| space.ballistic_closest_approach(x))
            .collect();
        assert_eq!(cpa, pool[..5].to_vec());
        assert!(got.iter().all(|x| space.case(x).is_ok()));
    }

    /// Repair moves only initial positions, lands every pair at >= min_separation inside the
    /// box, and leaves a feasible candidate alone.
    #[test]
    fn repair_lands_on_the_feasible_set() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/r_below_condition_i.json"
        ));
        let (n, na) = (
            space.base().scenario.dimension,
            space.base().scenario.agents.len(),
        );
        let (mut repaired, mut feasible) = (0, 0);
        for k in 0..300 {
            let x = uniform(3, k, 0, space.dim());
            match (space.case(&x), space.repair(&x)) {
                (Ok(_), Some(r)) => {
                    feasible += 1;
                    assert_eq!(r, x, "a feasible candidate is returned unchanged");
                }
                (Ok(_), None) => panic!("a feasible candidate must repair to itself"),
                (Err(_), Some(r)) => {
                    repaired += 1;
                    let c = space.case(&r).expect("repaired candidate is feasible");
                    assert!(r.iter().all(|v| (0.0..=1.0).contains(v)));
                    for i in 0..na {
                        let o = 3 * n * i;
                        // Velocities and targets untouched.
                        assert_eq!(&r[o + n..o + 3 * n], &x[o + n..o + 3 * n]);
                    }
                    let q: Vec<_> = c
                        .scenario
                        .agents
                        .iter()
                        .map(|a| &a.initial_position)
                        .collect();
                    for i in 0..na {
                        for j in i + 1..na {
                            let d = crate::vecops::dist(q[i], q[j]);
                            assert!(d >= space.min_separation, "{d} < {}", space.min_separation);
                        }
                    }
                }
                (Err(_), None) => {}
            }
        }
        assert!(
            repaired > 100 && feasible > 0,
            "{repaired} repaired, {feasible} feasible"
        );
    }

    /// The search must never prefer a candidate outside the hypotheses (or one the simulator gave
    /// up on) to a simulated one, whatever requirement guides it: on the Lyapunov requirement the
    /// pre-rise scores lie in (1, 2], above the separation range.
    #[test]
    fn infeasible_candidates_score_worse_than_every_simulated_one() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/eps_zero_with_noise.json"
        ));
        for property in [
            Property::Lyapunov,
            Property::Separation,
            Property::InputBound,
            Property::Any,
        ] {
            let (mut worst_feasible, mut best_infeasible) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..200 {
                let x = uniform(7, k, 0, space.dim());
                let (s, _, _, _) = evaluate(&space, &x, property, property, false, None);
                if s.feasible {
                    assert!(
                        s.robustness <= WORST_SIMULATED,
                        "{property:?}: {}",
                        s.robustness
                    );
                    worst_feasible = worst_feasible.max(s.robustness);
                } else {
                    assert!(
                        s.robustness >= NO_INFORMATION,
                        "{property:?}: {}",
                        s.robustness
                    );
                    best_infeasible = best_infeasible.min(s.robustness);
                }
            }
            assert!(worst_feasible.is_finite() && best_infeasible.is_finite());
            assert!(best_infeasible > worst_feasible, "{property:?}");
        }
    }

    /// The Lyapunov requirement's three tiers on uniform candidates of
    /// hard/measurement_delay: a run whose pairs all stay outside R scores 1.5 + half its
    /// closest pair's distance beyond R (capped at R), above every run with a pair within R;
    /// those score in (1, 1.5] before V rises, and 1 - rise / allowance after.
    #[test]
    fn lyapunov_tiers_rank_interaction_below_distance_to_r() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/measurement_delay.json"
        ));
        let big_r = space.base().scenario.detection_radius;
        let (mut within, mut outside) = (Vec::new(), Vec::new());
        for k in 0..120 {
            let Some(x) = space.repair(&uniform(11, k, 0, space.dim())) else {
                continue;
            };
            let case = space.case(&x).expect("a repaired candidate is feasible");
            let (sys, result, _) = crate::fuzzing::run(&case).expect("the planted case builds");
            let sum = result.expect("the run completes");
            let allow = crate::fuzzing::oracle::lyapunov_allowance(&sys, &sum);
            let (score, _, _, _) = evaluate(
                &space,
                &x,
                Property::Lyapunov,
                Property::Lyapunov,
                false,
                None,
            );
            let rho = score.robustness;
            let d = sum.min_distance.expect("all pairs are tracked");
            if sum.lyapunov_max_increase > 0.0 {
                assert_eq!(rho, 1.0 - sum.lyapunov_max_increase / allow);
            } else if d < big_r {
                assert!(sum.lyapunov.max_rate < 0.0);
                assert!(rho > 1.0 && rho <= 1.5, "{rho}");
                within.push(rho);
            } else {
                assert_eq!(rho, 1.5 + 0.5 * ((d - big_r) / big_r).min(1.0));
                outside.push(rho);
            }
        }
        assert!(
            within.len() >= 10 && outside.len() >= 10,
            "{within:?} {outside:?}"
        );
        let worst_within = within.iter().copied().fold(f64::MIN, f64::max);
        let best_outside = outside.iter().copied().fold(f64::MAX, f64::min);
        assert!(
            worst_within < best_outside,
            "{worst_within} vs {best_outside}"
        );
    }
}
