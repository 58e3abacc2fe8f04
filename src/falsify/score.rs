//! How robust one candidate is: the normalized robustness rho of the module doc of
//! [`crate::falsify`], the three tiers of the Lyapunov requirement, and the evaluation of a
//! candidate (simulate, score, confirm).

use super::{Infeasible, Property, SearchSpace};
use crate::fuzzing::oracle::run_until;
use crate::fuzzing::{Case, Violation};
use crate::scenario::Mode;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Robustness of one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// The normalized robustness rho (<= 0: candidate violation).
    pub robustness: f64,
    /// min distance - r (m; None: infeasible, or no pair ever within R).
    pub separation: Option<f64>,
    /// min distance - r* (m).
    pub collision: Option<f64>,
    pub min_distance: Option<f64>,
    pub feasible: bool,
    /// The simulation was cut short by the time limit (not accounted).
    #[serde(skip)]
    pub interrupted: bool,
    /// The simulation broke down numerically (no information; counted in
    /// [`Outcome::breakdowns`](super::Outcome::breakdowns)).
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
pub(super) fn evaluate(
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

#[cfg(test)]
mod tests {
    use super::super::candidates::uniform;
    use super::super::space_of;
    use super::*;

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
