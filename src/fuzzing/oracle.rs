//! The oracle: what counts as a violation, how a candidate is confirmed, and the feedback that
//! gives libFuzzer a gradient toward violations.

use super::case::Case;
use crate::error::SimError;
use crate::scenario::{Mode, System};
use crate::sim::{simulate_with, RunOptions, Summary};

/// The oracle's simulation: to the horizon, or until the isolation certificate proves that the
/// verdict is decided ([`crate::sim::isolation_certificate`]).
pub fn simulate(sys: &System) -> Result<Summary, SimError> {
    simulate_until(sys, None)
}

/// [`simulate`], giving up with [`SimError::Interrupted`] once `deadline` has passed.
pub fn simulate_until(
    sys: &System,
    deadline: Option<std::time::Instant>,
) -> Result<Summary, SimError> {
    simulate_with(
        sys,
        RunOptions {
            verdict_only: true,
            deadline,
            ..Default::default()
        },
    )
}
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// Some pair closer than r (the design's avoidance radius).
    Separation,
    /// Some pair closer than r* (a collision).
    Collision,
    /// |u_i| > mu_i.
    InputBound,
    /// V increased in the continuous loop by more than the integration tolerance allows.
    LyapunovIncrease,
}

/// One violation: kind, when, which pair/agent, the value and the threshold it crossed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    pub kind: ViolationKind,
    pub time: f64,
    pub pair: Option<[usize; 2]>,
    pub agent: Option<usize>,
    pub value: f64,
    pub threshold: f64,
}

/// For messages: agents numbered from 1 (the JSON fields `pair` and `agent` are 0-based indices
/// into the scenario's `agents` array).
impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?} at t = {} s", self.kind, self.time)?;
        if let Some([i, j]) = self.pair {
            write!(f, ", agents {} and {}", i + 1, j + 1)?;
        }
        if let Some(a) = self.agent {
            write!(f, ", agent {}", a + 1)?;
        }
        write!(f, ": value {} vs threshold {}", self.value, self.threshold)
    }
}

/// How much V may rise in the continuous loop before it counts (integration error allowance).
pub fn lyapunov_allowance(sys: &System, s: &Summary) -> f64 {
    1e3 * sys.tolerance() * (1.0 + s.lyapunov.initial.abs())
}

/// The violations in a summary (most severe first). A run that did not complete (numerical
/// breakdown, interruption) has none: a breakdown ([`SimError::is_breakdown`]) is not a checked
/// property that failed and not a counterexample; see [`breakdown`].
pub fn violations(sys: &System, result: &Result<Summary, SimError>) -> Vec<Violation> {
    let Ok(s) = result else {
        return vec![];
    };
    let mut out = Vec::new();
    if let (Some(d), Some(p), Some(t)) = (s.min_distance, s.min_distance_pair, s.min_distance_time)
    {
        if d <= s.r_star {
            out.push(Violation {
                kind: ViolationKind::Collision,
                time: t,
                pair: Some(p),
                agent: None,
                value: d,
                threshold: s.r_star,
            });
        }
        if d <= s.r {
            out.push(Violation {
                kind: ViolationKind::Separation,
                time: t,
                pair: Some(p),
                agent: None,
                value: d,
                threshold: s.r,
            });
        }
    }
    if s.max_input_ratio > 1.0 + 1e-9 {
        out.push(Violation {
            kind: ViolationKind::InputBound,
            time: s.max_input_ratio_time,
            pair: None,
            agent: Some(s.max_input_ratio_agent),
            value: s.max_input_ratio,
            threshold: 1.0,
        });
    }
    if sys.mode() == Mode::Continuous
        && sys.controller().claims_lyapunov()
        && s.lyapunov_max_increase > lyapunov_allowance(sys, s)
    {
        out.push(Violation {
            kind: ViolationKind::LyapunovIncrease,
            time: s.lyapunov.max_increase_to,
            pair: None,
            agent: None,
            value: s.lyapunov_max_increase,
            threshold: lyapunov_allowance(sys, s),
        });
    }
    out
}

/// The numerical breakdown of a run, if it broke down (non-finite state, integrator underflow).
pub fn breakdown(result: &Result<Summary, SimError>) -> Option<&SimError> {
    result.as_ref().err().filter(|e| e.is_breakdown())
}

/// Simulate a case and return its summary and violations.
pub fn check(case: &Case) -> Option<(Result<Summary, SimError>, Vec<Violation>)> {
    run(case).map(|(_, r, v)| (r, v))
}

/// As [`check`], also returning the validated system.
#[allow(clippy::type_complexity)]
pub fn run(case: &Case) -> Option<(System, Result<Summary, SimError>, Vec<Violation>)> {
    run_until(case, None)
}

/// [`run`] with a deadline ([`simulate_until`]).
#[allow(clippy::type_complexity)]
pub fn run_until(
    case: &Case,
    deadline: Option<std::time::Instant>,
) -> Option<(System, Result<Summary, SimError>, Vec<Violation>)> {
    let sys = case.system()?;
    let r = simulate_until(&sys, deadline);
    let v = violations(&sys, &r);
    Some((sys, r, v))
}

/// Confirm a candidate: re-simulate with a refined integrator (continuous loop: tolerance / 1000;
/// sampled loop of (16): the zero-order-hold step is exact, so the re-run must reproduce it) and
/// keep the violation only if it persists by more than the difference between the two runs.
pub fn confirm(case: &Case, candidate: &Violation) -> Option<Violation> {
    confirm_until(case, candidate, None)
}

/// [`confirm`] with a deadline (the falsifier's `--time-limit`): a re-simulation the deadline
/// interrupts confirms nothing, so the candidate counts as unconfirmed.
pub fn confirm_until(
    case: &Case,
    candidate: &Violation,
    deadline: Option<std::time::Instant>,
) -> Option<Violation> {
    let mut sys = case.system()?;
    if sys.mode() == Mode::Continuous {
        let finer = (sys.tolerance() * 1e-3).max(1e-14);
        sys = sys.with_tolerance(finer).ok()?;
    }
    let r = simulate_until(&sys, deadline);
    if matches!(r, Err(SimError::Interrupted { .. })) {
        return None;
    }
    let again = violations(&sys, &r);
    let v = again.into_iter().find(|v| v.kind == candidate.kind)?;
    let change = (v.value - candidate.value).abs();
    let margin = (v.threshold - v.value).abs();
    (margin > change).then_some(v)
}

/// (min distance - r) / R (1 when no pair ever came within R): the separation robustness the
/// fuzz feedback and the falsifier share.
pub fn separation_margin(s: &Summary) -> f64 {
    s.min_distance
        .map(|d| (d - s.r) / s.detection_radius)
        .unwrap_or(1.0)
}

/// The levels below: 0 is far from a violation, 47 is a violation.
pub const LEVELS: usize = 48;

/// Quantized robustness as coverage: for each property a distinct branch per level of how close
/// the run came to violating it, so that libFuzzer keeps inputs that get closer (it has no
/// gradient from `d < r`). Returns the levels of (separation, input bound, V increase).
///
/// - separation: rho = (min distance - r) / R, level k for rho in (2^-(k+1), 2^-k];
/// - input bound: rho = 1 - max |u_i| / mu_i, the same buckets;
/// - V increase (continuous loop): ratio = largest increase / allowance, level 46 + floor(log2
///   ratio) clamped to 24..=46 once V rose; before that 23 - floor(log2(fall / allowance)) from
///   the least fall of V between two accepted integration steps (0..=23).
pub fn robustness_levels(sys: &System, s: &Summary) -> [usize; 3] {
    let bucket = |rho: f64| -> usize {
        if rho <= 0.0 {
            LEVELS - 1
        } else {
            ((-rho.log2()).floor().max(0.0) as usize).min(LEVELS - 2)
        }
    };
    let sep = separation_margin(s);
    let inp = 1.0 - s.max_input_ratio;
    let lyap = if sys.mode() != Mode::Continuous || !sys.controller().claims_lyapunov() {
        0
    } else if s.lyapunov_max_increase > 0.0 {
        let ratio = s.lyapunov_max_increase / lyapunov_allowance(sys, s);
        if ratio > 1.0 {
            LEVELS - 1
        } else {
            (46.0 + ratio.log2().floor()).clamp(24.0, 46.0) as usize
        }
    } else {
        // Before any rise: how little V fell in one integration step (fall / allowance = 2^k is
        // level 23 - k), so that inputs where V nearly stalls are kept.
        let fall = (-s.lyapunov.max_step_change).max(0.0) / lyapunov_allowance(sys, s);
        (23.0 - fall.log2().floor().max(0.0)).clamp(0.0, 23.0) as usize
    };
    [bucket(sep), bucket(inp), lyap]
}

/// Feed the robustness levels to libFuzzer as coverage: every (property, level) arm is a
/// separate edge.
#[inline(never)]
pub fn feedback(levels: [usize; 3]) -> usize {
    macro_rules! ladder {
        ($name:ident) => {
            #[inline(never)]
            fn $name(level: usize) -> usize {
                ladder!(@arms level; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47)
            }
        };
        (@arms $level:ident; $($k:literal)*) => {
            match $level {
                $( $k => std::hint::black_box($k * 7919 + 1), )*
                _ => std::hint::black_box(0),
            }
        };
    }
    ladder!(separation);
    ladder!(input_bound);
    ladder!(lyapunov);
    separation(levels[0]) ^ input_bound(levels[1]) ^ lyapunov(levels[2])
}
