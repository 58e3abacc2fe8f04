//! How a bracket is searched: the certify route, the falsifier's budget and seed per probe, the
//! scan and bisection limits, and the shard.

use super::BracketError;
use crate::falsify::Method;
use cavoid_proofs::theorem::Variant;
use serde::{Deserialize, Serialize};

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
    /// Wall-clock limit per falsifier run (s).
    pub time_limit: Option<f64>,
    /// (i, N): this job is shard i of N. With N > 1 the falsified side probes a fixed grid (the
    /// start and every scan value, no early stop and no bisection) and every falsifier run is
    /// shard i of N of its sweep; [`merge`](super::merge) combines the N results.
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

/// Wall-clock limit of one falsifier run by default (s): a sensing error several times Delta
/// can make the continuous loop chatter, and one probe must not take the whole bracket.
pub const DEFAULT_TIME_LIMIT: f64 = 10.0;

pub(super) fn check_options(opts: &Options) -> Result<(), BracketError> {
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
        return invalid("tolerance", "in (0, 1)", crate::error::num(opts.tolerance));
    }
    Ok(())
}
