//! How a command's result becomes the process's exit code: a [`Failure`] carries its code and
//! message, and the mappings that several commands share (a simulation's verdict, a search's
//! outcome, a simulation that broke down) live here once.

use crate::error::SimError;
use crate::falsify::Outcome;
use crate::sim::Summary;

/// An error with its exit code.
#[derive(Debug)]
pub struct Failure {
    pub code: i32,
    pub message: String,
}

/// Bad input: exit 2 with this message.
pub(crate) fn bad_input(m: impl std::fmt::Display) -> Failure {
    Failure {
        code: 2,
        message: m.to_string(),
    }
}

/// Exit code of a simulation (`audit`, `simulate`): 0 when separation and the input bound
/// hold, 1 otherwise.
pub(crate) fn verdict(s: &Summary) -> i32 {
    if s.separation_holds && s.input_bound_holds {
        0
    } else {
        1
    }
}

/// A simulation of an accepted scenario that did not finish: exit 3 for a numerical breakdown
/// (nothing was decided), 1 otherwise.
pub(crate) fn simulation_failed(e: SimError) -> Failure {
    Failure {
        code: if e.is_breakdown() {
            crate::error::EXIT_BREAKDOWN
        } else {
            crate::error::EXIT_FAILS
        },
        message: format!(
            "{e} (the scenario is accepted but the floating-point arithmetic cannot carry this run; nothing was decided: exit {})",
            crate::error::EXIT_BREAKDOWN
        ),
    }
}

/// The exit code of a falsification's (or a merge's) outcome: 1 with a confirmed violation;
/// 3 when every simulation broke down; 4 when none completed (nothing was checked: not a pass);
/// else 0.
pub(crate) fn outcome_exit(o: &Outcome, what: &str) -> Result<i32, Failure> {
    if o.found.is_some() {
        return Ok(crate::error::EXIT_FAILS);
    }
    if o.simulations == 0 {
        return Err(Failure {
            code: crate::error::EXIT_NOTHING_CHECKED,
            message: format!(
                "no simulation completed{}: nothing was checked, which is not a pass (raise --time-limit or --budget)",
                o.time_limit
                    .map(|t| format!(" within the time limit of {} s", crate::error::num(t)))
                    .unwrap_or_default()
            ),
        });
    }
    if o.breakdowns == o.simulations {
        return Err(Failure {
            code: crate::error::EXIT_BREAKDOWN,
            message: format!(
                "every one of the {} {what} broke down numerically (the magnitudes of this scenario overflow f64): nothing was searched",
                o.simulations
            ),
        });
    }
    Ok(crate::error::EXIT_OK)
}
