//! The state a run carries through either loop: the system, the state (q, q_dot) now and at the
//! last step's start, the input, the sensor, and the parts each loop updates (pair lists,
//! statistics, the sampled loop's plant, the schedule of the run options, how the run ended).

use super::control::Sensed;
use super::options::Cadence;
use super::pairs::PairLists;
use super::sampled::ZohPlant;
use super::stats::Stats;
use crate::error::SimError;
use crate::model::lyapunov;
use crate::scenario::{Mode, System};
use crate::sensing::Sensor;
use crate::vecops;

pub(super) struct Engine<'s> {
    pub(super) sys: &'s System,
    pub(super) n: usize,
    pub(super) na: usize,
    /// The state now and at the start of the last step (the closest approach inside a step is
    /// searched between them).
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    pub(super) q_prev: Vec<f64>,
    pub(super) qd_prev: Vec<f64>,
    /// The input evaluated at the last sample instant (held over the period in sampled mode).
    pub(super) u: Vec<f64>,
    pub(super) sensor: Sensor,
    pub(super) plant: ZohPlant,
    pub(super) pairs: PairLists,
    pub(super) sensed: Sensed,
    pub(super) stats: Stats,
    pub(super) cadence: Cadence,
    pub(super) end: Ending,
}

/// How a run ended before its horizon, if it did.
#[derive(Default)]
pub(super) struct Ending {
    /// The sample time at which [`isolation_certificate`](super::isolation_certificate) ended
    /// the run early.
    pub(super) stopped_at: Option<f64>,
    /// The sample time at which the deadline passed.
    pub(super) interrupted: Option<f64>,
    /// V left f64 (with the state finite), or the neighbour lists would not fit: the run ends
    /// at the next sample instant.
    pub(super) overflow: Option<SimError>,
}

impl<'s> Engine<'s> {
    pub(super) fn new(sys: &'s System) -> Self {
        let n = sys.n;
        let na = sys.n_agents();
        let mut q = Vec::with_capacity(na * n);
        let mut qd = Vec::with_capacity(na * n);
        for a in &sys.agents {
            q.extend_from_slice(&a.q0);
            qd.extend_from_slice(&a.qd0);
        }
        let all_pairs = sys.neighbor_search.all_pairs(na, n);
        let plant = ZohPlant::new(sys);
        let method = match sys.mode {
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
            sensor: Sensor::new(sys.sensing.clone(), sys.seed, n, na, sys.step),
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
    pub(super) fn lyapunov_overflow(&self, t: f64) -> SimError {
        let agent = lyapunov::nonfinite_agent_term(self.sys.n, &self.sys.agents, &self.q, &self.qd);
        SimError::Overflow {
            quantity: "V (14)",
            time: t,
            agent,
        }
    }

    pub(super) fn check_finite(&self, t: f64) -> Result<(), SimError> {
        for i in 0..self.na {
            let r = i * self.n..(i + 1) * self.n;
            if !vecops::all_finite(&self.q[r.clone()]) || !vecops::all_finite(&self.qd[r]) {
                return Err(SimError::NonFinite { time: t, agent: i });
            }
        }
        Ok(())
    }
}
