//! What a bracket reports: the certified side, the falsified side, every probe with its
//! falsifier runs, the ratio of the two sides, and whether they contradict each other.

use super::{Direction, Hypothesis, Options};
use crate::falsify::{self, Found, NoiseChoice};
use crate::fuzzing::Violation;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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
    /// min distance - r (m) at that candidate.
    pub least_separation: Option<f64>,
    pub violation: Option<Violation>,
    /// The falsifier's own result (shards of a bracket merge through it).
    pub outcome: falsify::Outcome,
}

impl AttackSummary {
    /// The summary of one falsifier run (its outcome kept for merging shards).
    pub(super) fn of(noise: NoiseChoice, o: falsify::Outcome) -> AttackSummary {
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
pub(super) fn least_of(attacks: &[AttackSummary]) -> Option<f64> {
    attacks
        .iter()
        .filter_map(|a| a.least_robustness)
        .reduce(f64::min)
}

/// falsified / certified going up, certified / falsified going down (None without both sides or
/// with a 0).
pub(super) fn ratio_of(
    harsh: Direction,
    certified: Option<f64>,
    falsified: Option<f64>,
) -> Option<f64> {
    match (certified, falsified) {
        (Some(c), Some(f)) if c != 0.0 && f != 0.0 => Some(match harsh {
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
    /// The counterexample's validated (interval) replay ([`crate::validate`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<crate::validate::Validation>,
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
    /// A confirmed violation at a certified value that the validated replay proves: a
    /// counterexample to Theorem 5.1 (exit 1 of `cavoid bracket`).
    pub contradiction: bool,
    /// A confirmed f64 violation at a certified value that the validated replay does not prove
    /// (exit 1 as well; not a counterexample to Theorem 5.1 unless proved).
    #[serde(default)]
    pub unproved_contradiction: bool,
}

/// A confirmed violation at a value on the certified side that the validated replay proves:
/// the certificate is wrong.
pub fn contradiction(b: &Bracket) -> bool {
    violation_at_certified(b)
        && b.falsified
            .validation
            .as_ref()
            .is_some_and(|v| v.proves_with_admissible_errors())
}

/// A confirmed f64 violation at a value on the certified side (proved or not): the certificate
/// or the simulator is wrong.
pub fn violation_at_certified(b: &Bracket) -> bool {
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
