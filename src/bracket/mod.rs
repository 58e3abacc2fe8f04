//! `cavoid bracket`: how conservative is Theorem 5.1? One hypothesis is pushed along one
//! parameter, starting from the scenario's design, and bracketed between
//!
//! - the **certified side**: the furthest value for which `certify` holds (every hypothesis of
//!   the ledger, [`crate::certify`]), found by a scan and a bisection on certified verdicts;
//! - the **falsified side**: the nearest value (from the certified one, in the harsh direction)
//!   at which the falsifier ([`crate::falsify`], CMA-ES) finds a *confirmed separation or
//!   collision violation* with the property set to separation. A scan (going up the value
//!   doubles per probe, from 0 the first step doubles; going down the distance to the limit
//!   halves) and a bisection between the last clean and the first violating probe; each probe
//!   is one falsifier run per attack with a stated budget and seed.
//!
//! The falsified side bounds where the first real collision sits from the harsh side (a
//! replayable counterexample, saved to the corpus); "no violation found at the values probed up to
//! X in B simulations" bounds it from the other side only statistically, not a proof. Neither
//! side assumes monotonicity: the reported values are probes. A probe where no simulation
//! completed (time limit, breakdowns) is neither clean nor violated.
//!
//! ## The parameters
//!
//! The hypotheses with a parameter ([`Hypothesis::parameter`], [`crate::hypothesis`]) are
//! bracketed; the others are certified only. Each value of the parameter is a scenario (the
//! `apply` module) that both sides use. Where
//! the design states law (4)'s gains, they are re-derived for the new value as `cavoid design`
//! does (beta scaled with alpha and rounded up, mu_bar and gamma the f64 just below their
//! certified enclosures, L_bar = eps/((N-1) Delta) (1 - 1e-9)): the certified side is then about
//! the best design at that value, not a stale gain that fails law (4) at once.
//!
//! | hypothesis   | value                                  | harsh | scenario at the value                      | attacks                       |
//! |--------------|----------------------------------------|-------|--------------------------------------------|-------------------------------|
//! | `noise`      | k = sensing-error magnitude / Delta     | up    | uniform errors in the k Delta ball         | knots, farther, lyapunov_ascent, all of radius k Delta |
//! | `delay`      | measurement delay (samples)            | up    | sensing = delay                            | the delay itself              |
//! | `period`     | T of the zero-order-hold loop (s)      | up    | sampled loop, step T (0: continuous)       | knots in the Delta ball       |
//! | `alpha`      | c = alpha_i / alpha_i(file), all i     | up    | alpha_i c, gains re-derived                | knots                         |
//! | `speed`      | k = eta_i / eta_i(file)                | up    | eta_i k and q_dot_i(0) k                   | knots (speed ball k eta_i)    |
//! | `separation` | s = least initial separation / R       | down  | positions scaled about their centroid     | knots, least separation s R   |
//! | `radius`     | r (m; r* lowered with it)              | down  | avoidance_radius r, safe_distance min(r*, r)| knots                        |
//! | `epsilon`    | eps                                    | down  | epsilon eps, gains re-derived              | knots                         |
//! | `gamma`      | c = gamma_i / gamma_i(file), all i     | down  | gamma_i c                                  | knots                         |
//!
//! The period's certified side is the continuous loop alone (T = 0): no sampled-data condition
//! is certified (`proofs/SAMPLED_DATA.md` says why the route attempted does not close).
//!
//! ## Where things are
//!
//! - `apply`: a value of the parameter applied to the scenario, and the searches there (the
//!   hypothesis's own code: its file value, its scenario at a value, its attacks);
//! - `scan`: the values a scan and a bisection visit;
//! - `certified`: the certified side, by bisection on certify verdicts;
//! - `falsified`: the falsified side, by falsifier probes;
//! - `result`: what a bracket reports ([`Bracket`]);
//! - `options`: how a bracket is searched ([`Options`]);
//! - `merge`: the merge of the shards of one bracket ([`merge`]).

mod apply;
mod certified;
mod falsified;
mod merge;
mod options;
mod result;
mod scan;

use crate::falsify;
use crate::fuzzing::Case;
use apply::Base;
use cavoid_proofs::theorem::Variant;
use certified::certified_side;
use falsified::{falsified_side, status_of, Scan};
use options::check_options;
use result::ratio_of;
use std::path::Path;
use std::time::Instant;

pub use crate::hypothesis::{Direction, Hypothesis, Parameter};
pub use certified::CERTIFY_TOLERANCE;
pub use merge::merge;
pub use options::{Options, DEFAULT_TIME_LIMIT};
pub use result::{
    contradiction, violation_at_certified, AttackSummary, Bracket, Certified, CertifyProbe,
    Falsified, Probe,
};

/// Why a bracket could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum BracketError {
    #[error("the scenario does not validate: {0}")]
    Scenario(String),
    #[error("--hypothesis {hypothesis} does not apply to this scenario: {why}")]
    Inapplicable {
        hypothesis: &'static str,
        why: String,
    },
    #[error("{field} must be {constraint}, got {got}")]
    Invalid {
        field: &'static str,
        constraint: &'static str,
        got: String,
    },
    #[error("falsifier at {hypothesis} = {value}: {source}")]
    Falsify {
        hypothesis: &'static str,
        value: f64,
        source: falsify::FalsifyError,
    },
}

/// Bracket one hypothesis of a case. `corpus`: where the falsified side's counterexample is
/// saved (None: not saved). `progress` gets a line per certify verdict and falsifier run.
pub fn bracket(
    case: Case,
    source: &str,
    h: Hypothesis,
    opts: &Options,
    corpus: Option<&Path>,
    progress: &dyn Fn(&str),
) -> Result<Bracket, BracketError> {
    check_options(opts)?;
    let start = Instant::now();
    let base = Base::new(case, h)?;
    let nominal = base.nominal()?;
    let first_step = match h {
        Hypothesis::Delay => 1.0,
        _ => base.sys.step(),
    };
    let variant = opts.variant.unwrap_or(Variant::Both);
    let certified = certified_side(&base, nominal, first_step, variant, progress);

    // The falsified side: from the certified value (or the file's), in the harsh direction.
    let from = certified.value.unwrap_or(nominal);
    let Scan {
        probes,
        founds,
        falsified_at,
        clean,
        limit_note,
    } = falsified_side(&base, from, first_step, opts, progress)?;
    let simulations: u64 = probes.iter().map(|p| p.simulations).sum();
    let mut found = falsified_at.and_then(|v| founds.into_iter().find(|(w, _)| *w == v));
    if let Some((_, f)) = found.as_mut() {
        falsify::validate_found(f, falsify::ValidateWhen::Auto);
    }
    // A counterexample that cannot be saved is kept in the result, never dropped.
    let (saved, save_error, unsaved) = found.as_ref().map_or((None, None, None), |(_, f)| {
        falsify::save_or_keep(corpus, f)
    });
    let status = status_of(
        h,
        opts,
        from,
        falsified_at,
        clean,
        &probes,
        limit_note.as_deref(),
    );
    let ratio = ratio_of(base.p.harsh, certified.value, falsified_at);
    let mut b = Bracket {
        scenario: source.to_string(),
        hypothesis: h,
        parameter: base.p.what.to_string(),
        direction: base.p.harsh,
        nominal,
        certified,
        falsified: Falsified {
            value: falsified_at,
            violation: found.as_ref().map(|(_, f)| f.violation.clone()),
            saved,
            clean_up_to: clean,
            status,
            limit_note,
            simulations,
            save_error,
            unsaved,
            validation: found.as_ref().and_then(|(_, f)| f.validation.clone()),
        },
        ratio,
        probes,
        options: opts.clone(),
        wall_seconds: start.elapsed().as_secs_f64(),
        contradiction: false,
        unproved_contradiction: false,
    };
    b.contradiction = contradiction(&b);
    b.unproved_contradiction = violation_at_certified(&b) && !b.contradiction;
    Ok(b)
}
