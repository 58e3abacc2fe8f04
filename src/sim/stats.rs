//! The running statistics of a run (distances and region entries, the input bound, sensing
//! errors, V (14), the integrator's counts) and the summary built from them at the end.

use super::summary::{AgentStats, IntegratorStats, LyapunovStats, PairStats, Summary};
use super::Engine;
use crate::model::lyapunov;
use crate::model::regions::Regions;
use crate::scenario::System;
use crate::vecops;

/// What the summary reports, kept up to date during the run.
pub(super) struct Stats {
    /// Per-pair statistics are kept (the all-pairs search; the grid keeps none).
    pub(super) dense: bool,
    /// Dense mode: one entry per unordered pair (i < j), row-major.
    pub(super) pairs: Vec<PairStats>,
    /// Dense mode: each pair's distance at the last pair pass (recorded with the frames).
    pub(super) pair_dist: Vec<f64>,
    /// Dense mode: z . z_dot of every pair at the last pair pass (see `visit_all_pairs`).
    pub(super) pair_rate: Vec<f64>,
    pub(super) agents: Vec<AgentStats>,
    /// The least distance of the run: (distance, i, j, time).
    least: Option<(f64, usize, usize, f64)>,
    /// The largest |u_i| / mu_i: (ratio, agent, time).
    max_ratio: (f64, usize, f64),
    /// See [`Stats::note_input`].
    ratio_skip: Vec<f64>,
    pub(super) max_sensing_error: f64,
    pub(super) coincident: u64,
    pub(super) integ: IntegratorStats,
    pub(super) lyapunov: LyapunovTrack,
}

impl Stats {
    pub(super) fn new(sys: &System, dense: bool, method: &'static str) -> Self {
        let na = sys.n_agents();
        let mut pairs = Vec::new();
        if dense {
            for i in 0..na {
                for j in i + 1..na {
                    pairs.push(PairStats::new(i, j));
                }
            }
        }
        let agents = (0..na)
            .map(|i| AgentStats {
                agent: i,
                closest_distance: None,
                closest_partner: None,
                closest_time: None,
                max_input_ratio: 0.0,
                final_target_distance: 0.0,
            })
            .collect();
        Stats {
            dense,
            pair_dist: vec![0.0; pairs.len()],
            pair_rate: vec![0.0; pairs.len()],
            pairs,
            agents,
            least: None,
            max_ratio: (0.0, 0, 0.0),
            ratio_skip: vec![-1.0; na],
            max_sensing_error: 0.0,
            coincident: 0,
            integ: IntegratorStats {
                method,
                tolerance: sys.tolerance(),
                ..Default::default()
            },
            lyapunov: LyapunovTrack::new(),
        }
    }

    /// The input-bound statistic for every agent's input in `u` (N n values) at time t.
    pub(super) fn note_inputs(&mut self, sys: &System, u: &[f64], t: f64) {
        let n = sys.n();
        for (i, a) in sys.agents().iter().enumerate() {
            self.note_input(i, &u[i * n..(i + 1) * n], a.gains.mu, t);
        }
    }

    /// The input-bound statistic for |u_i|: as [`Stats::note_ratio`] with |u_i| / mu_i, but
    /// without its square root and division when |u_i|^2 <= `ratio_skip[i]` = (max ratio so
    /// far * mu_i)^2 (1 - 1e-12): then the ratio cannot exceed agent i's maximum (nor the global one,
    /// which is at least as large), whatever the rounding, and `note_ratio` would change nothing.
    #[inline]
    pub(super) fn note_input(&mut self, i: usize, u: &[f64], mu: f64, t: f64) {
        let n2 = vecops::norm2(u);
        if n2 <= self.ratio_skip[i] {
            return;
        }
        self.note_ratio(i, n2.sqrt() / mu, t);
        let m = self.agents[i].max_input_ratio * mu;
        let m2 = m * m;
        // Only where m^2 is a normal, finite number (no overflow, no subnormal rounding).
        self.ratio_skip[i] = if m2.is_normal() && m2 < 1e300 {
            m2 * (1.0 - 1e-12)
        } else {
            -1.0
        };
    }

    #[inline]
    fn note_ratio(&mut self, i: usize, ratio: f64, t: f64) {
        let s = &mut self.agents[i];
        if ratio > s.max_input_ratio {
            s.max_input_ratio = ratio;
        }
        if ratio > self.max_ratio.0 {
            self.max_ratio = (ratio, i, t);
        }
    }

    /// The least distance of the run so far.
    #[inline]
    pub(super) fn note_least(&mut self, i: usize, j: usize, dm: f64, tm: f64) {
        if self.least.is_none_or(|g| dm < g.0) {
            self.least = Some((dm, i, j, tm));
        }
    }

    /// Each agent's closest partner so far (pairs within R).
    #[inline]
    pub(super) fn note_closest(&mut self, i: usize, j: usize, dm: f64, tm: f64) {
        for (a, b) in [(i, j), (j, i)] {
            let s = &mut self.agents[a];
            if s.closest_distance.is_none_or(|c| dm < c) {
                s.closest_distance = Some(dm);
                s.closest_partner = Some(b);
                s.closest_time = Some(tm);
            }
        }
    }
}

impl PairStats {
    /// The pair's least distance dm (at time tm) over a step and the regions it has entered
    /// (`was_inside`: within R at the step's start).
    #[inline]
    pub(super) fn note(&mut self, regions: &Regions, dm: f64, tm: f64, was_inside: bool) {
        if dm < self.min_distance {
            self.min_distance = dm;
            self.min_distance_time = tm;
        }
        if regions.in_detection(dm) {
            if !was_inside {
                self.detection_entries += 1;
            }
            if self.first_detection.is_none() {
                self.first_detection = Some(tm);
            }
            if regions.within_conflict_radius(dm) && self.first_conflict.is_none() {
                self.first_conflict = Some(tm);
            }
            if regions.in_avoidance(dm) && self.first_avoidance.is_none() {
                self.first_avoidance = Some(tm);
            }
            if regions.in_antitarget(dm) && self.first_antitarget.is_none() {
                self.first_antitarget = Some(tm);
            }
        }
    }
}

/// The statistics of V (14) along the run: its last value, its largest rise from an earlier
/// low, its largest rise between evaluations and largest rate.
pub(super) struct LyapunovTrack {
    /// V at the last evaluation (recorded with the frames).
    pub(super) now: f64,
    started: bool,
    /// The time of the last evaluation.
    time: f64,
    pub(super) stats: LyapunovStats,
    /// The least V so far and when.
    low: (f64, f64),
}

impl LyapunovTrack {
    fn new() -> Self {
        LyapunovTrack {
            now: 0.0,
            started: false,
            time: 0.0,
            stats: LyapunovStats {
                initial: 0.0,
                last: 0.0,
                max: f64::NEG_INFINITY,
                max_increase: 0.0,
                max_increase_from: 0.0,
                max_increase_to: 0.0,
                max_step_change: 0.0,
                max_rate: 0.0,
            },
            low: (f64::INFINITY, 0.0),
        }
    }

    /// V = v at time t.
    fn note(&mut self, t: f64, v: f64) {
        self.now = v;
        let lyap = &mut self.stats;
        if !self.started {
            lyap.initial = v;
            lyap.max_step_change = f64::MIN;
            lyap.max_rate = f64::MIN;
            self.started = true;
        } else {
            lyap.max_step_change = lyap.max_step_change.max(v - lyap.last);
            if t > self.time {
                let rate = (v - lyap.last) / (t - self.time);
                lyap.max_rate = lyap.max_rate.max(rate);
            }
        }
        lyap.last = v;
        self.time = t;
        lyap.max = lyap.max.max(v);
        if v - self.low.0 > lyap.max_increase {
            lyap.max_increase = v - self.low.0;
            lyap.max_increase_from = self.low.1;
            lyap.max_increase_to = t;
        }
        if v < self.low.0 {
            self.low = (v, t);
        }
    }
}

impl Engine<'_> {
    /// V(t) (14) at the current state, with the V^a sum of the last pair pass and the given
    /// sum V^o, and the statistics of V.
    pub(super) fn note_lyapunov(&mut self, t: f64, objective_sum: f64) {
        let v = lyapunov::value(
            self.sys.n(),
            self.sys.agents(),
            &self.q,
            &self.qd,
            self.pairs.avoidance_sum,
            objective_sum,
        );
        if !v.is_finite() && self.end.overflow.is_none() {
            self.end.overflow = Some(self.lyapunov_overflow(t));
        }
        self.stats.lyapunov.note(t, v);
    }

    pub(super) fn summary(&mut self, wall: f64) -> Summary {
        let sys = self.sys;
        let n = self.n;
        let stats = &mut self.stats;
        for (i, a) in sys.agents().iter().enumerate() {
            stats.agents[i].final_target_distance =
                vecops::dist(&self.q[i * n..(i + 1) * n], &a.objective.target);
        }
        let (min_distance, min_pair, min_time) = match stats.least {
            Some((d, i, j, t)) => (Some(d), Some([i, j]), Some(t)),
            None => (None, None, None),
        };
        let lyap = &stats.lyapunov.stats;
        let agent_steps = sys.steps() * self.na as u64;
        Summary {
            scenario: sys.name().to_string(),
            mode: sys.mode(),
            seed: sys.seed(),
            n_agents: self.na,
            dimension: n,
            horizon: sys.horizon(),
            step: sys.step(),
            steps: sys.steps(),
            min_distance,
            min_distance_pair: min_pair,
            min_distance_time: min_time,
            r: sys.regions().r,
            r_star: sys.regions().r_star,
            detection_radius: sys.regions().big_r,
            separation_holds: min_distance.is_none_or(|d| sys.regions().separated(d)),
            collision_free: min_distance.is_none_or(|d| sys.regions().collision_free(d)),
            max_input_ratio: stats.max_ratio.0,
            max_input_ratio_agent: stats.max_ratio.1,
            max_input_ratio_time: stats.max_ratio.2,
            input_bound_holds: stats.max_ratio.0 <= 1.0,
            lyapunov_max_increase: lyap.max_increase,
            lyapunov: lyap.clone(),
            max_sensing_error: stats.max_sensing_error,
            sensing_declared_bound: sys.sensing().declared_bound(n),
            sensing_error_bound: sys.delta(),
            coincident_samples: stats.coincident,
            // Moved out, not copied: the summary is taken once, at the end of the run.
            pairs: if stats.dense {
                Some(std::mem::take(&mut stats.pairs))
            } else {
                None
            },
            pairs_omitted: 0,
            agents: std::mem::take(&mut stats.agents),
            integrator: stats.integ.clone(),
            wall_time_s: wall,
            agent_steps,
            stopped_at: self.end.stopped_at,
            agent_steps_per_second: if wall > 0.0 {
                agent_steps as f64 / wall
            } else {
                f64::INFINITY
            },
        }
    }
}
