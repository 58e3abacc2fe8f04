//! Merging the results of the shards of one sweep, once each is checked to be a result a search
//! can produce.

use super::{Outcome, Stop, MAX_SHARDS};
use serde::{Deserialize, Serialize};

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
/// The results must be shards of one sweep: the same search space ([`SearchSpace::fingerprint`](super::SearchSpace::fingerprint)),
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
