//! Validated replay of a counterexample: the run replayed in interval arithmetic (inari,
//! outward rounding) up to the reported violation, with a three-valued answer.
//!
//! - **proved**: the exact closed loop of (2)-(6) and (16), with the recorded sensing errors,
//!   violates the property: an enclosure `[lo, hi]` of $\lVert q_i(t^*) - q_j(t^*) \rVert$ with
//!   `hi < threshold` at every time of a stated interval $t^*$ (or of $\lVert u_i \rVert / \mu_i$
//!   with `lo > 1`, or of $V(t_2) - V(t_1)$ (14) with `lo > 0`);
//! - **refuted**: the enclosure shows that the reported violation does not happen there (the
//!   f64 run was an artifact; `diverged` says where the f64 state first left the enclosure);
//! - **undecided**: the enclosure straddles the threshold or grew too wide (`widened_at`, and
//!   the width).
//!
//! What is exact and what is taken as given:
//!
//! - The closed loop's parameters are the validated f64 values the simulator runs with
//!   ($\bar\mu_i$, $\gamma_i$, $h$, $R_\Delta$, $R$, masses, dampings, the objective's
//!   parameters), taken as exact numbers; the law's arithmetic on them is enclosed.
//! - The sensing errors are inputs: the f64 values an f64 replay of the run used (the knots, the
//!   seeded draws, an adversary's choice at the recorded f64 state) are exact points, each
//!   decided exactly (rational arithmetic) to lie in the model's ball; an error one rounding
//!   outside it is pulled inside by a relative $2^{-50}$ and counted. A delay or a quantization
//!   is replayed as defined, on the enclosures.
//! - Wherever a state enclosure straddles a switching surface of (2)-(6) ($\lVert q_i - q_j
//!   \rVert = R$ for $j \in \mathcal N_i$, $\lVert \hat z \rVert = R$ for $\theta_{ij}$, the
//!   pieces $h$ and $R_\Delta$ of (6), $\dot q_i = 0$ for $\theta$'s direction) the hull of
//!   both branches is taken: sound, possibly wider. In the continuous loop this hull contains
//!   the Filippov set-valued right-hand side.
//!
//! The sampled loop (`sampled.rs`) uses the exact zero-order hold of (16) (`zoh.rs`); the
//! continuous loop (`continuous.rs`) a validated integrator (an a-priori enclosure by interval
//! Picard iteration, tightened by a second-order Taylor form of the input and Lohner's QR
//! method). Both cover the paper's law on point masses; other laws and dynamics are reported
//! as undecided, with the reason. The user guide's page "Validating counterexamples" states the method and where it
//! stops being tight.

mod continuous;
mod ivec;
mod law;
mod lohner;
mod sampled;
mod sensing;
mod zoh;

pub use sensing::SensingCheck;

use crate::fuzzing::oracle::{Violation, ViolationKind};
use crate::scenario::{Mode, System};
use crate::sim::{simulate_with, MemoryTrace, OwnedFrame, RunOptions, Summary};
use inari::Interval;
use serde::{Deserialize, Serialize};

/// The planted defect's law name (`fuzzing::planted`): the paper's law with theta's sign
/// flipped, replayed as such.
pub(crate) const WRONG_SIGN_LAW: &str = "paper with theta of the wrong sign (planted defect)";

/// The three answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Proved,
    Refuted,
    Undecided,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Proved => "proved",
            Verdict::Refuted => "refuted",
            Verdict::Undecided => "undecided",
        }
    }
}

/// How far a replay may go.
#[derive(Debug, Clone)]
pub struct Options {
    /// Give up (undecided) once a state enclosure is wider than this (m or m/s).
    pub max_width: f64,
    /// Continuous loop: the validated integrator's largest step (s); None: the scenario's
    /// sampling period / 10.
    pub step: Option<f64>,
    /// Keep the state enclosure after every sample (sampled loop) or validated step
    /// (continuous loop) in [`Validation::trajectory`].
    pub record: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_width: 1.0,
            step: None,
            record: false,
        }
    }
}

/// Where the f64 replay first left the enclosure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// The sample index (t = sample * step).
    pub sample: u64,
    /// The agent (0-based) and whether a position or a velocity component left.
    pub agent: usize,
    pub velocity: bool,
    /// How far outside (m or m/s).
    pub by: f64,
}

impl Divergence {
    pub(crate) fn find(q: &[Interval], v: &[Interval], f: &OwnedFrame, n: usize) -> Option<Self> {
        for (set, vals, vel) in [(q, &f.q, false), (v, &f.qd, true)] {
            for (c, (e, &x)) in set.iter().zip(vals.iter()).enumerate() {
                if !e.contains(x) {
                    let by = (e.inf() - x).max(x - e.sup());
                    return Some(Divergence {
                        sample: 0,
                        agent: c / n,
                        velocity: vel,
                        by,
                    });
                }
            }
        }
        None
    }
}

/// The state enclosure at one time: [lo, hi] of t (s), of every q component (m) and every
/// q_dot component (m/s), agent-major.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Enclosure {
    pub t: [f64; 2],
    pub q: Vec<[f64; 2]>,
    pub qd: Vec<[f64; 2]>,
}

impl Enclosure {
    pub(crate) fn of(t: Interval, q: &[Interval], v: &[Interval]) -> Enclosure {
        let p = |x: &Interval| [x.inf(), x.sup()];
        Enclosure {
            t: p(&t),
            q: q.iter().map(p).collect(),
            qd: v.iter().map(p).collect(),
        }
    }
}

/// The validation of one claimed violation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    pub verdict: Verdict,
    /// The claimed violation's kind, pair or agent, time and threshold.
    pub kind: ViolationKind,
    pub pair: Option<[usize; 2]>,
    pub agent: Option<usize>,
    pub claimed_time: f64,
    pub threshold: f64,
    /// The loop replayed and how.
    pub mode: Mode,
    pub method: String,
    /// The times at which the enclosure below holds ([lo, hi], s), and the enclosure of the
    /// decided quantity there (distance (m), |u_i| / mu_i, or V(t2) - V(t1)).
    pub at: Option<[f64; 2]>,
    pub enclosure: Option<[f64; 2]>,
    /// Sampled loop: the pair's least distance over the period that contains the claimed
    /// time, enclosed ([lo, hi], m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub least_distance: Option<[f64; 2]>,
    /// Samples (sampled loop) or validated steps (continuous loop) replayed.
    pub steps: u64,
    /// The widest state enclosure at the end of the replay (m or m/s).
    pub max_width: Option<f64>,
    /// Where the enclosure grew past the options' width (undecided).
    pub widened_at: Option<f64>,
    /// Where the f64 replay first left the enclosure (its state at a sample instant).
    pub diverged: Option<Divergence>,
    pub sensing: SensingCheck,
    /// Why (for refuted and undecided), or what was shown.
    pub reason: String,
    /// Wall time of the validation (s).
    pub seconds: f64,
    /// The state enclosures along the replay ([`Options::record`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<Vec<Enclosure>>,
}

/// The accumulator the replays fill.
pub(crate) struct Replay {
    pub verdict: Verdict,
    pub enclosure: Option<Interval>,
    pub at: Option<Interval>,
    pub steps: u64,
    pub max_width: f64,
    pub widened_at: Option<f64>,
    pub diverged: Option<Divergence>,
    pub reason: String,
    pub check: SensingCheck,
    pub method: String,
    pub trajectory: Option<Vec<Enclosure>>,
    pub least: Option<Interval>,
}

impl Replay {
    pub(crate) fn new(record: bool) -> Replay {
        Replay {
            verdict: Verdict::Undecided,
            enclosure: None,
            at: None,
            steps: 0,
            max_width: 0.0,
            widened_at: None,
            diverged: None,
            reason: String::new(),
            check: SensingCheck::default(),
            method: String::new(),
            trajectory: record.then(Vec::new),
            least: None,
        }
    }

    pub(crate) fn finish(mut self, check: SensingCheck) -> Replay {
        self.check = check;
        self
    }

    /// Decide `x > limit` (proved iff inf x > sup limit, refuted iff sup x <= inf limit).
    pub(crate) fn decide_above(&mut self, x: Interval, limit: Interval, at: Interval) {
        self.enclosure = Some(x);
        self.at = Some(at);
        self.verdict = if x.is_empty() {
            self.reason = "an empty enclosure (a bug: never a verdict)".into();
            Verdict::Undecided
        } else if x.inf() > limit.sup() {
            Verdict::Proved
        } else if x.sup() <= limit.inf() {
            self.reason = "the enclosure lies at or below the limit".into();
            Verdict::Refuted
        } else {
            self.reason = "the enclosure straddles the limit".into();
            Verdict::Undecided
        };
    }
}

impl Validation {
    /// A proved violation whose every sensing error is certified to satisfy |d_ij| <= Delta: a
    /// counterexample to Theorem 5.1 when the design is certified.
    pub fn proves_with_admissible_errors(&self) -> bool {
        self.verdict == Verdict::Proved
            && self.sensing.above_delta == 0
            && self.sensing.outside_ball == 0
    }
}

/// Errors that stop a validation before any verdict.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValidateError {
    #[error("the f64 replay of the run failed: {0}")]
    Replay(String),
    #[error("no violation to validate: the f64 replay of the run violates nothing")]
    NoViolation,
}

/// The initial state (q(0), q_dot(0)) as point enclosures, agent-major.
pub(crate) fn initial_state(sys: &System) -> (Vec<Interval>, Vec<Interval>) {
    let pts = |f: fn(&crate::model::agent::Agent) -> &Vec<f64>| {
        sys.agents()
            .iter()
            .flat_map(|a| f(a).iter().map(|&x| ivec::point(x)))
            .collect()
    };
    (pts(|a| &a.q0), pts(|a| &a.qd0))
}

/// The f64 replay: every sample recorded (the sensing errors are read at those states).
pub fn f64_replay(sys: &System) -> Result<(Summary, Vec<OwnedFrame>), ValidateError> {
    let mut trace = MemoryTrace::default();
    let s = simulate_with(
        sys,
        RunOptions {
            recorder: Some(&mut trace),
            record_every: 1,
            ..Default::default()
        },
    )
    .map_err(|e| ValidateError::Replay(e.to_string()))?;
    Ok((s, trace.frames))
}

/// Validate `claim` (a violation of the run of `sys`; None: the most severe violation of an
/// f64 replay).
pub fn validate(
    sys: &System,
    claim: Option<&Violation>,
    opts: &Options,
) -> Result<Validation, ValidateError> {
    let start = std::time::Instant::now();
    let (summary, frames) = f64_replay(sys)?;
    let found = crate::fuzzing::oracle::violations(sys, &Ok(summary.clone()));
    let claim = match claim {
        Some(c) => c.clone(),
        None => found.first().cloned().ok_or(ValidateError::NoViolation)?,
    };
    let not_covered = law::unsupported(sys).or_else(|| {
        (claim.kind == ViolationKind::LyapunovIncrease && sys.mode() == Mode::Sampled)
            .then(|| "V (14) is checked in the continuous loop only".to_string())
    });
    let mut r = match (not_covered, sys.mode()) {
        (Some(why), _) => {
            let mut r = Replay::new(false);
            r.method = "none: not covered".into();
            r.reason = why;
            r
        }
        (None, Mode::Sampled) => {
            let mut r = sampled::replay(sys, &claim, &frames, opts);
            r.method = "zero-order hold of (16) in closed form, the input (2)-(6) enclosed at \
                        each sample"
                .into();
            r
        }
        (None, Mode::Continuous) => continuous::replay(sys, &claim, &frames, &summary, opts),
    };
    if r.verdict == Verdict::Proved && r.check.outside_ball > 0 {
        r.verdict = Verdict::Undecided;
        r.reason = format!(
            "{} sensing errors of the f64 replay lie outside the model's ball",
            r.check.outside_ball
        );
    }
    if r.verdict == Verdict::Proved {
        r.reason = match claim.kind {
            ViolationKind::Collision | ViolationKind::Separation => {
                "the pair's distance lies below the threshold at a time in `at`".into()
            }
            ViolationKind::InputBound => "|u_i| exceeds mu_i at the sample in `at`".into(),
            ViolationKind::LyapunovIncrease => "V (14) rises from t1 to t2".into(),
        };
    }
    let pair = |x: Interval| [x.inf(), x.sup()];
    Ok(Validation {
        verdict: r.verdict,
        kind: claim.kind,
        pair: claim.pair,
        agent: claim.agent,
        claimed_time: claim.time,
        threshold: claim.threshold,
        mode: sys.mode(),
        method: r.method,
        at: r.at.map(pair),
        enclosure: r.enclosure.map(pair),
        least_distance: r.least.map(pair),
        steps: r.steps,
        max_width: Some(r.max_width),
        widened_at: r.widened_at,
        diverged: r.diverged,
        sensing: r.check,
        reason: r.reason,
        seconds: start.elapsed().as_secs_f64(),
        trajectory: r.trajectory,
    })
}
