//! The running statistics of a run (distances, input bound, sensing errors, V (14)) and the
//! summary built from them at the end.

use super::engine::Engine;
use super::summary::{AgentStats, Summary};
use crate::lyapunov;
use crate::vecops;

impl Engine<'_> {
    /// The input-bound statistic for every agent's input in `u` (N n values) at time t.
    pub(super) fn note_inputs(&mut self, u: &[f64], t: f64) {
        let n = self.n;
        for (i, a) in self.sys.agents.iter().enumerate() {
            note_input(
                &mut self.agent_stats,
                &mut self.max_ratio,
                &mut self.ratio_skip,
                i,
                &u[i * n..(i + 1) * n],
                a.gains.mu,
                t,
            );
        }
    }

    /// V(t) (14) at the current state, with the V^a sum of the last pair pass and the given
    /// sum V^o, and the statistics of V.
    pub(super) fn note_lyapunov(&mut self, t: f64, objective_sum: f64) {
        let v = lyapunov::value(self.sys, &self.q, &self.qd, self.va_sum, objective_sum);
        self.v_now = v;
        if !v.is_finite() && self.overflow.is_none() {
            self.overflow = Some(self.lyapunov_overflow(t));
        }
        if !self.lyap_started {
            self.lyap.initial = v;
            self.lyap.max_step_change = f64::MIN;
            self.lyap.max_rate = f64::MIN;
            self.lyap_started = true;
        } else {
            self.lyap.max_step_change = self.lyap.max_step_change.max(v - self.lyap.last);
            if t > self.lyap_time {
                let rate = (v - self.lyap.last) / (t - self.lyap_time);
                self.lyap.max_rate = self.lyap.max_rate.max(rate);
            }
        }
        self.lyap.last = v;
        self.lyap_time = t;
        self.lyap.max = self.lyap.max.max(v);
        if v - self.v_low.0 > self.lyap.max_increase {
            self.lyap.max_increase = v - self.v_low.0;
            self.lyap.max_increase_from = self.v_low.1;
            self.lyap.max_increase_to = t;
        }
        if v < self.v_low.0 {
            self.v_low = (v, t);
        }
    }

    pub(super) fn summary(&mut self, wall: f64) -> Summary {
        let sys = self.sys;
        let n = self.n;
        for (i, a) in sys.agents.iter().enumerate() {
            self.agent_stats[i].final_target_distance =
                vecops::dist(&self.q[i * n..(i + 1) * n], &a.objective.target);
        }
        let (min_distance, min_pair, min_time) = match self.global_min {
            Some((d, i, j, t)) => (Some(d), Some([i, j]), Some(t)),
            None => (None, None, None),
        };
        let agent_steps = sys.steps * self.na as u64;
        Summary {
            scenario: sys.name.clone(),
            mode: sys.mode,
            seed: sys.seed,
            n_agents: self.na,
            dimension: n,
            horizon: sys.horizon,
            step: sys.step,
            steps: sys.steps,
            min_distance,
            min_distance_pair: min_pair,
            min_distance_time: min_time,
            r: sys.regions.r,
            r_star: sys.regions.r_star,
            detection_radius: sys.regions.big_r,
            separation_holds: min_distance.is_none_or(|d| sys.regions.separated(d)),
            collision_free: min_distance.is_none_or(|d| sys.regions.collision_free(d)),
            max_input_ratio: self.max_ratio.0,
            max_input_ratio_agent: self.max_ratio.1,
            max_input_ratio_time: self.max_ratio.2,
            input_bound_holds: self.max_ratio.0 <= 1.0,
            lyapunov_max_increase: self.lyap.max_increase,
            lyapunov: self.lyap.clone(),
            max_sensing_error: self.max_d,
            sensing_declared_bound: sys.sensing.declared_bound(n),
            sensing_error_bound: sys.delta,
            coincident_samples: self.coincident,
            // Moved out, not copied: the summary is taken once, at the end of the run.
            pairs: if self.dense {
                Some(std::mem::take(&mut self.pair_stats))
            } else {
                None
            },
            pairs_omitted: 0,
            agents: std::mem::take(&mut self.agent_stats),
            integrator: self.integ.clone(),
            wall_time_s: wall,
            agent_steps,
            stopped_at: self.stopped_at,
            agent_steps_per_second: if wall > 0.0 {
                agent_steps as f64 / wall
            } else {
                f64::INFINITY
            },
        }
    }
}

/// The input-bound statistic for |u_i|: as [`note_ratio`] with |u_i| / mu_i, but without its
/// square root and division when |u_i|^2 <= skip[i] = (max ratio so far * mu_i)^2 (1 - 1e-12):
/// then the ratio cannot exceed agent i's maximum (nor the global one, which is at least as
/// large), whatever the rounding, and `note_ratio` would change nothing.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(super) fn note_input(
    stats: &mut [AgentStats],
    max: &mut (f64, usize, f64),
    skip: &mut [f64],
    i: usize,
    u: &[f64],
    mu: f64,
    t: f64,
) {
    let n2 = vecops::norm2(u);
    if n2 <= skip[i] {
        return;
    }
    note_ratio(stats, max, i, n2.sqrt() / mu, t);
    let m = stats[i].max_input_ratio * mu;
    let m2 = m * m;
    // Only where m^2 is a normal, finite number (no overflow, no subnormal rounding).
    skip[i] = if m2.is_normal() && m2 < 1e300 {
        m2 * (1.0 - 1e-12)
    } else {
        -1.0
    };
}

#[inline]
pub(super) fn note_ratio(
    stats: &mut [AgentStats],
    max: &mut (f64, usize, f64),
    i: usize,
    ratio: f64,
    t: f64,
) {
    let s = &mut stats[i];
    if ratio > s.max_input_ratio {
        s.max_input_ratio = ratio;
    }
    if ratio > max.0 {
        *max = (ratio, i, t);
    }
}
