//! The limits a scenario must respect, and why each exists: one home for every bound that
//! validation enforces (and that the scenario schema states).

/// Largest supported dimension n (direction sets and stack scratch are sized for it).
pub const MAX_DIMENSION: usize = 16;
/// Largest N in continuous mode, where sensing errors are tabulated for all ordered pairs.
pub const MAX_AGENTS_CONTINUOUS: usize = 512;
/// Largest N at all.
pub const MAX_AGENTS: usize = 1_000_000;
/// Largest magnitude of any number in a scenario (positions, radii, gains, masses, times): the
/// squares of distances (V^a (5), the neighbour test |z|^2 <= R^2) and the products of the law
/// stay far inside f64 (~1.8e308). Products that still overflow during a run are reported as a
/// numerical breakdown (exit 3), never printed as inf/NaN.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest value of a quantity that must be > 0 (radii, masses, gains, sigma, times).
pub const MIN_POSITIVE_MAGNITUDE: f64 = 1e-100;
/// Range of `simulation.tolerance`, the adaptive integrator's error tolerance: below 1e-14 the
/// steps drown in rounding, above 1e-2 the closest approaches are not resolved.
pub const MIN_TOLERANCE: f64 = 1e-14;
/// See [`MIN_TOLERANCE`].
pub const MAX_TOLERANCE: f64 = 1e-2;
/// Longest measurement delay of the `delay` sensing model, in sampling periods.
pub const MAX_DELAY_SAMPLES: usize = 1_000_000;
/// Most sample periods of a horizon (horizon / step).
pub const MAX_STEPS: f64 = 1e9;
/// Largest n for the uniform grid (it visits 3^n cells per agent).
pub const MAX_GRID_DIMENSION: usize = 6;
/// Largest table a sensing model keeps, in f64 numbers (5e7, 400 MB): the explicit sequence's
/// dense table N N knots n, the delay's history of (samples + 1) N n positions.
pub const MAX_SENSING_NUMBERS: usize = 50_000_000;
/// Largest stiffness of a law in the continuous loop, as (its fastest rate [1/s]) x
/// `simulation.step`: an explicit integrator needs about rate / 3 steps per second, so beyond
/// this the loop would take more than ~300 steps per sampling period for stiffness alone (ORCA's
/// 1 / tracking_time, the CBF's max(k1, sqrt(k0))), 100 times the work of the same run without.
pub const MAX_STIFFNESS_PER_STEP: f64 = 1e3;
/// Largest omega L of the added-mass model: M(q) = m I + a w w^T, w_k = cos(omega q_k), varies on
/// the length 1/omega, and an agent crossing the scenario's extent L (the widest side of the box
/// around every position and target, plus R) meets about omega L / pi extrema of it, each a few
/// steps.
pub const MAX_WAVES_ACROSS: f64 = 1e4;

/// Largest N for the all-pairs neighbour search, which keeps statistics for each of the
/// N (N - 1) / 2 pairs (about 128 bytes each: 4096 agents, 8.4e6 pairs, 1.1 GB). It serves
/// `neighbor_search: "all_pairs"`, and `"auto"` for n > [`MAX_GRID_DIMENSION`].
pub const MAX_AGENTS_ALL_PAIRS: usize = 4096;

/// Most trial steps (accepted, rejected, shortened to an event) the adaptive integrator takes
/// per sampling period before the run ends as a numerical breakdown
/// ([`crate::error::SimError::NoProgress`], exit 3). The runs of the test suite, the committed
/// scenarios and the corpus take at most a few thousand (most need a handful); a law whose time
/// constant is 1e-6 of the period needs millions.
pub const MAX_TRIALS_PER_PERIOD: u64 = 100_000;

/// Most pairs of agents within R + skin at once on the grid (its Verlet list, 8 bytes a pair,
/// and the neighbour lists built from it): a crowd packed tighter ends the run at the next sample
/// instant ([`crate::error::SimError::Crowded`], exit 3). A million agents with ten neighbours
/// each are 5e6 pairs. (The all-pairs search is bounded by [`MAX_AGENTS_ALL_PAIRS`].)
pub const MAX_NEIGHBOUR_PAIRS: usize = 20_000_000;
