//! Robustness-guided falsification (S-TaLiRo / Breach style) on our simulator: minimize the
//! robustness of the safety properties over a [`SearchSpace`] of initial conditions, targets and
//! sensing-error sequences.
//!
//! Robustness of a run (normalized so that the properties compare):
//! rho = min( (min_t,i<j |q_i - q_j| - r) / R,  1 + 1e-9 - max_t,i |u_i| / mu_i,
//! 1 - (largest rise of V) / allowance [continuous loop] ).
//! rho <= 0 is a candidate violation of separation, the input bound or the decrease of V; it
//! counts once [`crate::fuzzing::confirm`] re-simulates it with the refined integrator. Every
//! simulated candidate scores at most [`WORST_SIMULATED`]; a run the simulator gave up on scores
//! [`NO_INFORMATION`], and candidates outside the box's initial hypotheses score
//! [`INFEASIBLE`] + shortfall / R, so the search is never drawn out of the hypotheses.
//! The separation robustness in metres (min distance - r, and - r*) is reported as well.
//!
//! Methods: uniform random sampling (the baseline), CMA-ES with IPOP restarts whose proposals a
//! linear surrogate pre-selects ([`screen`]) and whose starts, for the separation requirement,
//! include the candidates of least ballistic closest approach (`critical`), and a local
//! (1+lambda) evolution strategy started from the best of a random batch. Random sampling rejects
//! candidates below the initial separation (uniform on the feasible box); the two searches
//! simulate their repair ([`SearchSpace::repair`]) instead. Every candidate is
//! drawn from its own counter-based stream keyed by (seed, shard, generation, index), and a
//! generation is evaluated in parallel (rayon) and reduced in index order, so the result does not
//! depend on the number of threads. With `shard = (i, N)` random sampling takes the indices
//! k = i mod N and the other methods use the seed of shard i: N jobs together search what one
//! long run would, and their JSON results merge with [`merge`].
//!
//! ## Where things are
//!
//! - `options`: the method, the requirement that guides the search, the budget and
//!   the limits past which a search is refused;
//! - `score`: the robustness of one candidate ([`Score`]) and its evaluation;
//! - `candidates`: the uniform streams and the kinematic prior;
//! - `tally`: the bookkeeping of a search and when it stops;
//! - `search`: the loop of each method ([`falsify`]);
//! - `result`: what a search reports ([`Outcome`]);
//! - `merge`: the merge of shards ([`merge`]);
//! - `save`: counterexamples into the corpus ([`save`]);
//! - [`space`], [`cmaes`], [`screen`], [`stats`]: the search space, CMA-ES, the surrogate
//!   screen and the statistics of benchmark runs.

mod candidates;
pub mod cmaes;
mod merge;
mod options;
mod result;
mod save;
mod score;
pub mod screen;
mod search;
pub mod space;
pub mod stats;
pub mod sweep;
mod tally;

pub use candidates::PRIOR_POOL;
pub use merge::{merge, MergeError, Merged};
pub use options::{default_property, FalsifyError, Method, Options, Property};
pub use options::{INFEASIBLE_CHECK_AFTER, MAX_CMAES_DIM, MAX_INFEASIBLE_FRACTION, MAX_SHARDS};
pub use result::{Best, Found, Other, Outcome, Progress, Stop};
pub use save::{save, save_or_keep, validate_found, Kept, ValidateWhen, CHEAP_CONTINUOUS_WORK};
pub use score::{Score, INFEASIBLE, NO_INFORMATION, WORST_SIMULATED};
pub use search::falsify;
pub use space::{fold, Infeasible, NoiseChoice, SearchSpace, SpaceError, SpaceOptions};

/// The search space of a committed case with the default box (the unit tests' cases).
#[cfg(test)]
fn space_of(case_json: &str) -> SearchSpace {
    let case: crate::fuzzing::Case = serde_json::from_str(case_json).unwrap();
    SearchSpace::new(case, &SpaceOptions::default()).unwrap()
}
