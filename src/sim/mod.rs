//! The closed-loop simulator.
//!
//! Two modes (see [`Mode`]):
//!
//! * **Sampled** (a digital implementation): at every sample t_k = k T_s the sensing model is
//!   sampled, the control (2)-(4) is evaluated and held over [t_k, t_{k+1}). For (16) the plant
//!   is advanced by its exact zero-order-hold solution; other agents by adaptive
//!   Dormand-Prince 5(4) with the input held (the agents decouple when u is held).
//! * **Continuous** (the paper's setting): the control is evaluated continuously along an
//!   adaptive Dormand-Prince 5(4) solution of the full closed loop; sensing errors are sampled
//!   every T_s and held (they are piecewise constant), and steps end at the sample instants,
//!   except in stretches without interaction (no pair within R: the right-hand side depends
//!   neither on the errors nor on t, so a sample instant is no discontinuity), which are
//!   integrated in windows of up to 256 periods.
//!
//! **The theta term.** theta_ij = q_dot_i/((N-1)|q_dot_i|) is a Coulomb-friction-like force of
//! magnitude f_i = gamma_i k_i/(N-1) (k_i active neighbours) that switches at q_dot_i = 0. An
//! explicit integrator stepping across q_dot_i = 0 flips the force back and forth (chattering)
//! and injects energy the real system does not have. In continuous mode we therefore use the
//! Filippov solution: (a) a step in which an agent's velocity reverses is shortened to end at
//! the estimated zero crossing (repeated until |q_dot_i| <= v_band = 1e-6 max(1, max eta_i));
//! (b) there, if the theta terms can hold the agent (|F_i| <= f_i, with F_i the rest of the
//! input), the velocity is set to exactly 0 and the agent sticks; (c) for |q_dot_i| <= v_band
//! the theta sum is the Filippov selection -min(f_i, |F_i|) F_i/|F_i| (a stuck agent stays put
//! until |F_i| > f_i and then breaks away along F_i). Using the breakaway direction inside the
//! band, not q_dot/|q_dot|, matters when |F_i| is barely above f_i: the agent then creeps, the
//! direction of a tiny velocity turns arbitrarily fast, and an explicit integrator would need
//! steps of ~1e-8 s. The band changes positions by at most v_band times the time spent in it.
//! The paper's theta = 0 at q_dot = 0 is a measure-zero choice that has no effect except here. Stick events are counted in the summary. In sampled mode theta is
//! evaluated at the sample and held, which is exactly what a digital controller does.
//!
//! **Theta switching (discontinuity locking).** Whether neighbour j counts in agent i's theta
//! sum (|q_i - q_j| <= R and |q_i - q^_j| <= R) switches when a true or sensed distance crosses R:
//! a jump of gamma_i/(N-1) in the force. An error-controlled integrator that meets such a jump
//! inside a step rejects and halves until the step is ~1e-9 s long (a dozen trial steps per
//! crossing). The continuous loop therefore freezes these modes over each step (set from the
//! state at every sample instant and after every switch), checks them at the end of every trial
//! step, and when one has switched shortens the step to end just past the switching point
//! (linear interpolation of the switching function, repeated until the point lies in the last
//! 1e-6 T_s of the step), then switches. Within a step the right-hand side is smooth. The
//! switching surfaces are surfaces in position (|z| = R, |z^| = R), and the velocity is
//! continuous, so a surface is crossed transversally wherever its rate z . z_dot / |z| is not 0.
//! Where that rate vanishes on the surface (the switch acts on accelerations only: relative
//! degree 2) the solution can switch back and forth with ever shorter intervals (twisting, a
//! Zeno accumulation towards a second-order sliding motion): e.g. an agent at rest next to a
//! neighbour that passes tangentially at distance R, held by theta inside R and pulled towards
//! it outside. Locating every switch would then never reach the next sample instant. So once one
//! ordered pair has switched [`MAX_SWITCHES_PER_PAIR`] times within a sampling period, that pair's
//! further switches in the period are applied at the ends of accepted steps instead of located
//! (time stepping: the frozen-mode right-hand side is smooth, its error control sets the steps,
//! and the chattering has amplitude of order |z_ddot| h^2; first-order accurate for the Filippov
//! solution); other pairs are still located, unless a chattering pair's switch comes first in
//! the same step, when both switch at its end. Each (pair, period) that reaches the limit is
//! counted (`theta_chatter_periods`). The counts are in the summary (`theta_switches`,
//! `theta_switch_locations`, `theta_chatter_periods`).
//!
//! **Minimum distances between samples.** Safety is a continuous-time property. After every
//! step the distance of each pair is checked at the step's end and, when the pair's radial
//! velocity changes sign inside the step (closest approach inside), minimized over the cubic
//! Hermite interpolant of the relative motion (positions and velocities at both ends;
//! interpolation error O(dt^4)).
//!
//! **Parts.** Both loops share the engine's state (`engine`), the pair pass with its
//! neighbour lists (`pairs`, over the search of [`neighbors`]), the closest approach inside a
//! step (`closest`), the running statistics (`stats`, reported as a [`Summary`]) and the
//! service of the [`RunOptions`] at each sample (`options`, frames through a [`Recorder`]). The
//! sampled loop (`sampled`) holds the input of the control pass (`control`); the continuous
//! loop (`continuous`) integrates the right-hand side of `rhs` with the errors it holds, in
//! windows where nothing interacts (`window`), and may end early on the
//! [`isolation_certificate`]. V (14) itself is evaluated by [`crate::model::lyapunov::value`], the
//! region tests by [`crate::model::regions::Regions`].

mod closest;
mod continuous;
mod control;
pub mod dp54;
mod engine;
mod isolation;
pub mod neighbors;
mod options;
mod pairs;
mod record;
mod rhs;
mod sampled;
mod stats;
pub mod summary;
mod window;

use crate::error::SimError;
use crate::scenario::{Mode, System};
use engine::Engine;

pub use continuous::MAX_SWITCHES_PER_PAIR;
pub use isolation::isolation_certificate;
pub use options::RunOptions;
pub use pairs::{pair_index, MAX_NEIGHBOUR_PAIRS};
pub use record::{Frame, MemoryTrace, OwnedFrame, Recorder};
pub use summary::{
    AgentStats, IntegratorStats, LyapunovStats, PairStats, Summary, PAIR_TABLE_ROWS,
};

/// Most trial steps (accepted, rejected, shortened to an event) the adaptive integrator takes
/// per sampling period before the run ends as a numerical breakdown
/// ([`crate::error::SimError::NoProgress`], exit 3). The runs of the test suite, the committed
/// scenarios and the corpus take at most a few thousand (most need a handful); a law whose time
/// constant is 1e-6 of the period needs millions.
pub const MAX_TRIALS_PER_PERIOD: u64 = 100_000;

/// Simulate a validated scenario and return its summary.
pub fn simulate(sys: &System) -> Result<Summary, SimError> {
    simulate_with(sys, RunOptions::default())
}

/// Simulate with a recorder and/or a progress callback.
pub fn simulate_with(sys: &System, mut opts: RunOptions<'_>) -> Result<Summary, SimError> {
    let start = std::time::Instant::now();
    let mut e = Engine::new(sys);
    match sys.mode {
        Mode::Sampled => e.run_sampled(&mut opts)?,
        Mode::Continuous => e.run_continuous(&mut opts)?,
    }
    if let Some(err) = e.end.overflow.take() {
        return Err(err);
    }
    if let Some(time) = e.end.interrupted {
        return Err(SimError::Interrupted { time });
    }
    let s = e.summary(start.elapsed().as_secs_f64());
    // Never report inf/NaN as a number: such a run broke down.
    let reported = [
        ("V(0)", s.lyapunov.initial),
        ("V at the horizon", s.lyapunov.last),
        ("max V", s.lyapunov.max),
        ("the largest rise of V", s.lyapunov_max_increase),
        ("the least distance", s.min_distance.unwrap_or(0.0)),
        ("max |u_i| / mu_i", s.max_input_ratio),
        ("the largest sensing error", s.max_sensing_error),
    ];
    if let Some(&(quantity, _)) = reported.iter().find(|(_, v)| !v.is_finite()) {
        return Err(SimError::Overflow {
            quantity,
            time: s.stopped_at.unwrap_or(s.horizon),
            agent: None,
        });
    }
    Ok(s)
}
