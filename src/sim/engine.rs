//! The state a run carries: the system, the state (q, q_dot) now and at the last step's
//! start, the sensor, the pair lists, the statistics and how the run ends.

use super::dp54::Dp54;
use super::neighbors::Grid;
use super::summary::{AgentStats, IntegratorStats, LyapunovStats, PairStats};
use crate::dynamics::{Dynamics, ZohCoefficients};
use crate::error::SimError;
use crate::lyapunov;
use crate::scenario::{Mode, System};
use crate::sensing::Sensor;
use crate::vecops;

pub(super) struct Engine<'s> {
    pub(super) sys: &'s System,
    pub(super) n: usize,
    pub(super) na: usize,
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    pub(super) u: Vec<f64>,
    pub(super) q_prev: Vec<f64>,
    pub(super) qd_prev: Vec<f64>,
    pub(super) sensor: Sensor,
    pub(super) zoh: Vec<Option<ZohCoefficients>>,
    // Neighbours (true distance <= R) of the current state, CSR, each list sorted.
    pub(super) nbr_start: Vec<usize>,
    pub(super) nbr: Vec<u32>,
    pub(super) edges: Vec<(u32, u32)>,
    /// The edges the neighbour lists were last built from.
    pub(super) prev_edges: Vec<(u32, u32)>,
    pub(super) grid: Option<Grid>,
    pub(super) verlet: Vec<u64>,
    pub(super) verlet_valid: bool,
    pub(super) verlet_rebuilds: u64,
    pub(super) q_build: Vec<f64>,
    pub(super) skin: f64,
    pub(super) zh: Vec<f64>,
    pub(super) dtmp: Vec<f64>,
    // Metrics.
    pub(super) dense: bool,
    pub(super) pair_stats: Vec<PairStats>,
    pub(super) pair_dist: Vec<f64>,
    /// Dense mode: z . z_dot of every pair at the last pair pass (see `visit`).
    pub(super) pair_rate: Vec<f64>,
    pub(super) agent_stats: Vec<AgentStats>,
    pub(super) global_min: Option<(f64, usize, usize, f64)>,
    pub(super) va_sum: f64,
    pub(super) v_now: f64,
    pub(super) lyap_started: bool,
    /// The time of the last evaluation of V.
    pub(super) lyap_time: f64,
    pub(super) lyap: LyapunovStats,
    pub(super) v_low: (f64, f64),
    pub(super) max_ratio: (f64, usize, f64),
    /// See [`note_input`].
    pub(super) ratio_skip: Vec<f64>,
    pub(super) max_d: f64,
    pub(super) coincident: u64,
    pub(super) integ: IntegratorStats,
    // Per-agent integrator scratch (sampled mode, non-(16) agents).
    pub(super) agent_dp: Option<Dp54>,
    pub(super) agent_h: Vec<f64>,
    /// The sample time at which [`isolation_certificate`] ended the run early.
    pub(super) stopped_at: Option<f64>,
    /// The sample time at which the deadline passed.
    pub(super) interrupted: Option<f64>,
    /// V left f64 (with the state finite): the run ends at the next sample instant.
    pub(super) overflow: Option<SimError>,
    pub(super) deadline_countdown: u32,
    /// The first sample that can be recorded / reported next (see `at_sample`).
    pub(super) next_record: u64,
    pub(super) next_progress: u64,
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
        let dense = all_pairs;
        let mut pair_stats = Vec::new();
        if dense {
            for i in 0..na {
                for j in i + 1..na {
                    pair_stats.push(PairStats::new(i, j));
                }
            }
        }
        let zoh = sys
            .agents
            .iter()
            .map(|a| match (&a.dynamics, sys.mode) {
                (Dynamics::PointMass(p), Mode::Sampled) => Some(p.zoh_coefficients(sys.step)),
                _ => None,
            })
            .collect::<Vec<_>>();
        let needs_agent_dp = sys.mode == Mode::Sampled && zoh.iter().any(|z| z.is_none());
        let method = match sys.mode {
            Mode::Sampled if needs_agent_dp => {
                "zero-order hold; exact for (16), Dormand-Prince 5(4) otherwise"
            }
            Mode::Sampled => "zero-order hold, exact solution of (16)",
            Mode::Continuous => "Dormand-Prince 5(4), Filippov treatment of theta",
        };
        let agent_stats = (0..na)
            .map(|i| AgentStats {
                agent: i,
                closest_distance: None,
                closest_partner: None,
                closest_time: None,
                max_input_ratio: 0.0,
                final_target_distance: 0.0,
            })
            .collect();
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
            zoh,
            nbr_start: vec![0; na + 1],
            nbr: Vec::new(),
            edges: Vec::new(),
            prev_edges: vec![(u32::MAX, u32::MAX)],
            // Verlet skin 0.1 R: lists are rebuilt when an agent has moved 0.05 R.
            grid: if all_pairs {
                None
            } else {
                Some(Grid::new(n, 1.1 * sys.law.big_r))
            },
            verlet: Vec::new(),
            verlet_valid: false,
            verlet_rebuilds: 0,
            q_build: vec![0.0; na * n],
            skin: 0.1 * sys.law.big_r,
            zh: Vec::new(),
            dtmp: vec![0.0; n],
            dense,
            pair_dist: vec![0.0; pair_stats.len()],
            pair_rate: vec![0.0; pair_stats.len()],
            pair_stats,
            agent_stats,
            global_min: None,
            va_sum: 0.0,
            v_now: 0.0,
            lyap_started: false,
            lyap_time: 0.0,
            lyap: LyapunovStats {
                initial: 0.0,
                last: 0.0,
                max: f64::NEG_INFINITY,
                max_increase: 0.0,
                max_increase_from: 0.0,
                max_increase_to: 0.0,
                max_step_change: 0.0,
                max_rate: 0.0,
            },
            v_low: (f64::INFINITY, 0.0),
            max_ratio: (0.0, 0, 0.0),
            ratio_skip: vec![-1.0; na],
            max_d: 0.0,
            coincident: 0,
            integ: IntegratorStats {
                method,
                tolerance: sys.tolerance,
                ..Default::default()
            },
            agent_dp: if needs_agent_dp {
                Some(Dp54::new(2 * n))
            } else {
                None
            },
            agent_h: vec![sys.step; na],
            stopped_at: None,
            interrupted: None,
            overflow: None,
            deadline_countdown: 0,
            next_record: 0,
            next_progress: 0,
        }
    }

    /// Which agent's term of V (14) left f64 (cold: the run ends with this error).
    #[cold]
    pub(super) fn lyapunov_overflow(&self, t: f64) -> SimError {
        let agent = lyapunov::nonfinite_agent_term(self.sys, &self.q, &self.qd);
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
