//! The control pass of the sampled loop: sample the sensors at t_k and evaluate every agent's
//! input (2)-(4), to be held over the period.

use super::Engine;
use crate::controller::{AgentView, Neighbours};
use crate::sensing::SenseContext;
use crate::vecops;

/// The control pass's scratch: one sensing error d_ij, and agent i's sensed relative positions
/// z^_ij = q_i - q_j - d_ij (n values per neighbour).
pub(super) struct Sensed {
    error: Vec<f64>,
    rel: Vec<f64>,
}

impl Sensed {
    pub(super) fn new(n: usize) -> Self {
        Sensed {
            error: vec![0.0; n],
            rel: Vec::new(),
        }
    }

    /// Room for `rows` neighbours.
    pub(super) fn fit(&mut self, rows: usize) {
        self.rel.resize(rows * self.error.len(), 0.0);
    }
}

impl Engine<'_> {
    /// Sample the sensors at t_k and evaluate (2)-(4) for every agent into `u`.
    pub(super) fn control_pass(&mut self, k: u64, t: f64) {
        let n = self.n;
        let mut objective_sum = 0.0;
        self.sensor.begin_sample(k, &self.q);
        let sys = self.sys;
        let ctx = SenseContext {
            n,
            n_agents: self.na,
            q: &self.q,
            qd: &self.qd,
            avoidance: sys.law().avoidance,
            big_r: sys.law().big_r,
            epsilon: sys.law().epsilon,
        };
        let sensed = &mut self.sensed;
        let stats = &mut self.stats;
        for i in 0..self.na {
            let qi = &self.q[i * n..(i + 1) * n];
            let neighbours = self.pairs.of(i);
            for (m, &j) in neighbours.iter().enumerate() {
                let j = j as usize;
                self.sensor.error(&ctx, i, j, &mut sensed.error);
                let d2 = vecops::norm2(&sensed.error);
                if d2 > stats.max_sensing_error * stats.max_sensing_error {
                    stats.max_sensing_error = d2.sqrt();
                }
                let qj = &self.q[j * n..(j + 1) * n];
                let zh = &mut sensed.rel[m * n..(m + 1) * n];
                for c in 0..n {
                    zh[c] = qi[c] - qj[c] - sensed.error[c];
                }
            }
            let a = &sys.agents()[i];
            let u = &mut self.u[i * n..(i + 1) * n];
            let qdi = &self.qd[i * n..(i + 1) * n];
            let out = sys.controller().input(
                sys.law(),
                &AgentView {
                    index: i,
                    agent: a,
                    q: qi,
                    qd: qdi,
                },
                &Neighbours {
                    n,
                    index: neighbours,
                    sensed_rel: &sensed.rel[..neighbours.len() * n],
                    velocities: &self.qd,
                    modes: None,
                },
                u,
            );
            add_coulomb_held(out.coulomb, qdi, u);
            objective_sum += match out.objective_value {
                Some(v) => v,
                None => a.objective.value(qi),
            };
            stats.note_input(i, u, a.gains.mu, t);
        }
        self.note_lyapunov(t, objective_sum);
    }
}

/// The declared Coulomb-like term of a held input (sampled loop): u -= f q_dot/|q_dot| when
/// |q_dot| > 0, as (4) prints theta (0 at q_dot = 0).
#[inline]
fn add_coulomb_held(f: f64, qd: &[f64], u: &mut [f64]) {
    if f != 0.0 {
        let v = vecops::norm(qd);
        if v > 0.0 {
            vecops::axpy(-(f / v), qd, u);
        }
    }
}
