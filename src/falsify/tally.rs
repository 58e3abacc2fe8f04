//! What a search has accounted so far (candidates, simulations, the best, the first confirmed
//! violation, the other kinds seen) and whether it is over.

use super::score::evaluate;
use super::{fold, Best, Found, Method, Options, Other, Property, SearchSpace, Stop};
use super::{INFEASIBLE_CHECK_AFTER, MAX_INFEASIBLE_FRACTION};
use crate::fuzzing::{Case, Target};
use rayon::prelude::*;
use std::time::Instant;

/// The bookkeeping a search shares across methods.
pub(super) struct Tally<'a> {
    pub(super) space: &'a SearchSpace,
    pub(super) opts: &'a Options,
    pub(super) start: Instant,
    pub(super) sims: u64,
    pub(super) infeasible: u64,
    pub(super) unconfirmed: u64,
    pub(super) best: Option<Best>,
    pub(super) found: Option<Found>,
    pub(super) others: Vec<Other>,
    pub(super) breakdowns: u64,
}

impl Tally<'_> {
    /// Evaluate a generation in parallel and account for it in index order. Returns the scores.
    pub(super) fn generation(&mut self, xs: &[Vec<f64>]) -> Vec<f64> {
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
                        validation: None,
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
    pub(super) fn candidates(&self) -> u64 {
        self.sims + self.infeasible
    }

    /// The box is (almost) outside the hypotheses: more than [`MAX_INFEASIBLE_FRACTION`] of at
    /// least [`INFEASIBLE_CHECK_AFTER`] candidates, or every candidate of a finished search.
    pub(super) fn mostly_infeasible(&self) -> bool {
        let c = self.candidates();
        self.infeasible > 0
            && (self.sims == 0 && c >= self.opts.budget.min(INFEASIBLE_CHECK_AFTER)
                || c >= INFEASIBLE_CHECK_AFTER
                    && self.infeasible as f64 > MAX_INFEASIBLE_FRACTION * c as f64)
    }

    pub(super) fn stop(&self) -> Option<Stop> {
        if self.found.is_some() && !self.opts.keep_going {
            Some(Stop::Violation)
        } else if self.mostly_infeasible() {
            Some(Stop::Infeasible)
        } else if crate::interrupt::requested() {
            Some(Stop::Interrupted)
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
