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
mod integrator;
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
use crate::model::lyapunov;
use crate::scenario::{Mode, System};
use crate::sensing::Sensor;
use crate::vecops;
use control::Sensed;
use options::Cadence;
use pairs::PairLists;
use sampled::ZohPlant;
use stats::Stats;

pub use crate::limits::{MAX_NEIGHBOUR_PAIRS, MAX_TRIALS_PER_PERIOD};
pub use continuous::MAX_SWITCHES_PER_PAIR;
pub use isolation::isolation_certificate;
pub use options::{figure_record_every, RunOptions};
pub use pairs::pair_index;
pub use record::{Frame, MemoryTrace, OwnedFrame, Recorder};
pub use summary::{
    AgentStats, IntegratorStats, LyapunovStats, PairStats, Summary, PAIR_TABLE_ROWS,
};

/// Simulate a validated scenario and return its summary.
pub fn simulate(sys: &System) -> Result<Summary, SimError> {
    simulate_with(sys, RunOptions::default())
}

/// Simulate with a recorder and/or a progress callback.
pub fn simulate_with(sys: &System, mut opts: RunOptions<'_>) -> Result<Summary, SimError> {
    let start = std::time::Instant::now();
    let mut e = Engine::new(sys);
    match sys.mode() {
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

// The state a run carries through either loop: the system, the state (q, q_dot) now and at the
// last step's start, the input, the sensor, and the parts each loop updates (pair lists,
// statistics, the sampled loop's plant, the schedule of the run options, how the run ended).

struct Engine<'s> {
    sys: &'s System,
    n: usize,
    na: usize,
    /// The state now and at the start of the last step (the closest approach inside a step is
    /// searched between them).
    q: Vec<f64>,
    qd: Vec<f64>,
    q_prev: Vec<f64>,
    qd_prev: Vec<f64>,
    /// The input evaluated at the last sample instant (held over the period in sampled mode).
    u: Vec<f64>,
    sensor: Sensor,
    plant: ZohPlant,
    pairs: PairLists,
    sensed: Sensed,
    stats: Stats,
    cadence: Cadence,
    end: Ending,
}

/// How a run ended before its horizon, if it did.
#[derive(Default)]
struct Ending {
    /// The sample time at which [`isolation_certificate`](super::isolation_certificate) ended
    /// the run early.
    stopped_at: Option<f64>,
    /// The sample time at which the deadline passed.
    interrupted: Option<f64>,
    /// V left f64 (with the state finite), or the neighbour lists would not fit: the run ends
    /// at the next sample instant.
    overflow: Option<SimError>,
}

impl<'s> Engine<'s> {
    fn new(sys: &'s System) -> Self {
        let n = sys.n();
        let na = sys.n_agents();
        let mut q = Vec::with_capacity(na * n);
        let mut qd = Vec::with_capacity(na * n);
        for a in sys.agents() {
            q.extend_from_slice(&a.q0);
            qd.extend_from_slice(&a.qd0);
        }
        let all_pairs = sys.neighbor_search().all_pairs(na, n);
        let plant = ZohPlant::new(sys);
        let method = match sys.mode() {
            Mode::Sampled if plant.has_general_agents() => {
                "zero-order hold; exact for (16), Dormand-Prince 5(4) otherwise"
            }
            Mode::Sampled => "zero-order hold, exact solution of (16)",
            Mode::Continuous => "Dormand-Prince 5(4), Filippov treatment of theta",
        };
        Engine {
            sys,
            n,
            na,
            q_prev: q.clone(),
            qd_prev: qd.clone(),
            q,
            qd,
            u: vec![0.0; na * n],
            sensor: Sensor::new(sys.sensing().clone(), sys.seed(), n, na, sys.step()),
            plant,
            pairs: PairLists::new(sys, all_pairs),
            sensed: Sensed::new(n),
            stats: Stats::new(sys, all_pairs, method),
            cadence: Cadence::default(),
            end: Ending::default(),
        }
    }

    /// Which agent's term of V (14) left f64 (cold: the run ends with this error).
    #[cold]
    fn lyapunov_overflow(&self, t: f64) -> SimError {
        let agent =
            lyapunov::nonfinite_agent_term(self.sys.n(), self.sys.agents(), &self.q, &self.qd);
        SimError::Overflow {
            quantity: "V (14)",
            time: t,
            agent,
        }
    }

    fn check_finite(&self, t: f64) -> Result<(), SimError> {
        for i in 0..self.na {
            let r = i * self.n..(i + 1) * self.n;
            if !vecops::all_finite(&self.q[r.clone()]) || !vecops::all_finite(&self.qd[r]) {
                return Err(SimError::NonFinite { time: t, agent: i });
            }
        }
        Ok(())
    }
}
