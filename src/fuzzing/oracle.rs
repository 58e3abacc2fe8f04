//! The oracle: what counts as a violation, how a candidate is confirmed, and the feedback that
//! gives libFuzzer a gradient toward violations.

use super::case::Case;
use crate::error::SimError;
use crate::scenario::{Mode, System};
use crate::sim::{simulate, Summary};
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
    /// The state became NaN or infinite.
    NonFinite,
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

/// How much V may rise in the continuous loop before it counts (integration error allowance).
pub fn lyapunov_allowance(sys: &System, s: &Summary) -> f64 {
    1e3 * sys.tolerance * (1.0 + s.lyapunov.initial.abs())
}

/// The violations in a summary (most severe first).
pub fn violations(sys: &System, result: &Result<Summary, SimError>) -> Vec<Violation> {
    let s = match result {
        Ok(s) => s,
        Err(SimError::NonFinite { time, agent }) => {
            return vec![Violation {
                kind: ViolationKind::NonFinite,
                time: *time,
                pair: None,
                agent: Some(*agent),
                value: f64::NAN,
                threshold: 0.0,
            }]
        }
        Err(_) => return vec![],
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
    if sys.mode == Mode::Continuous && s.lyapunov_max_increase > lyapunov_allowance(sys, s) {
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

/// Simulate a case and return its summary and violations.
pub fn check(case: &Case) -> Option<(Result<Summary, SimError>, Vec<Violation>)> {
    let sys = case.system()?;
    let r = simulate(&sys);
    let v = violations(&sys, &r);
    Some((r, v))
}

/// Confirm a candidate: re-simulate with a refined integrator (continuous loop: tolerance / 1000;
/// sampled loop of (16): the zero-order-hold step is exact, so the re-run must reproduce it) and
/// keep the violation only if it persists by more than the difference between the two runs.
pub fn confirm(case: &Case, candidate: &Violation) -> Option<Violation> {
    let mut sys = case.system()?;
    if candidate.kind == ViolationKind::NonFinite {
        return matches!(simulate(&sys), Err(SimError::NonFinite { .. }))
            .then(|| candidate.clone());
    }
    if sys.mode == Mode::Continuous {
        sys.tolerance = (sys.tolerance * 1e-3).max(1e-14);
    }
    let r = simulate(&sys);
    let again = violations(&sys, &r);
    let v = again.into_iter().find(|v| v.kind == candidate.kind)?;
    let change = (v.value - candidate.value).abs();
    let margin = (v.threshold - v.value).abs();
    (margin > change).then_some(v)
}

/// Quantized robustness as coverage: a distinct branch per level of how close the run came to a
/// violation, so that libFuzzer keeps inputs that get closer (it has no gradient from `d < r`).
/// Level 0 is far from any violation; 47 is a violation.
pub fn robustness_level(s: &Summary) -> usize {
    let sep = s
        .min_distance
        .map(|d| (d - s.r) / s.detection_radius)
        .unwrap_or(1.0);
    let inp = 1.0 - s.max_input_ratio;
    let rho = sep.min(inp);
    if rho <= 0.0 {
        return 47;
    }
    // 2^-k buckets: rho in (2^-(k+1), 2^-k].
    ((-rho.log2()).floor().max(0.0) as usize).min(46)
}

/// Feed the robustness level to libFuzzer as coverage. Every arm is a separate edge.
#[inline(never)]
pub fn feedback(level: usize) -> usize {
    macro_rules! ladder {
        ($($k:literal)*) => {
            match level {
                $( $k => std::hint::black_box($k * 7919 + 1), )*
                _ => std::hint::black_box(0),
            }
        };
    }
    ladder!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47)
}
