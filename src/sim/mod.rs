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
//!   integrated in windows of up to 256 periods (`Engine::try_window`).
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
//! steps of ~1e-8 s. The band changes positions by at most v_band times the time spent in it. The paper's theta = 0 at q_dot = 0 is a measure-zero choice that has no
//! effect except here. Stick events are counted in the summary. In sampled mode theta is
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

mod closest;
pub mod dp54;
mod isolation;
pub mod neighbors;
mod options;
mod record;
mod rhs;
pub mod summary;

use crate::controller::{AgentView, Neighbours};
use crate::dynamics::{Dynamics, ZohCoefficients};
use crate::error::SimError;
use crate::scenario::{Mode, System};
use crate::sensing::{SenseContext, Sensor};
use crate::vecops;
use closest::closest_in_step;
use dp54::Dp54;
use neighbors::Grid;
use rhs::{ContinuousRhs, HeldErrors};
/// Most pairs of agents within R + skin at once on the grid (its Verlet list, 8 bytes a pair,
/// and the neighbour lists built from it): a crowd packed tighter ends the run at the next sample
/// instant ([`crate::error::SimError::Crowded`], exit 3). A million agents with ten neighbours
/// each are 5e6 pairs. (The all-pairs search is bounded by `scenario::MAX_AGENTS_ALL_PAIRS`.)
pub const MAX_NEIGHBOUR_PAIRS: usize = 20_000_000;

/// Most trial steps (accepted, rejected, shortened to an event) the adaptive integrator takes
/// per sampling period before the run ends as a numerical breakdown
/// ([`crate::error::SimError::NoProgress`], exit 3). The runs of the test suite, the committed
/// scenarios and the corpus take at most a few thousand (most need a handful); a law whose time
/// constant is 1e-6 of the period needs millions.
pub const MAX_TRIALS_PER_PERIOD: u64 = 100_000;

pub use isolation::isolation_certificate;
pub use options::RunOptions;
pub use record::{Frame, MemoryTrace, OwnedFrame, Recorder};
pub use summary::{
    AgentStats, IntegratorStats, LyapunovStats, PairStats, Summary, PAIR_TABLE_ROWS,
};

/// Theta-mode switches of one ordered pair within one sampling period in the continuous loop
/// after which that pair's further switches in the period are applied at step ends instead of
/// located (see the module docs: chattering at a surface where the switching rate vanishes). A
/// pair that crosses R ordinarily switches once or twice per period.
pub const MAX_SWITCHES_PER_PAIR: u32 = 32;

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
    if let Some(err) = e.overflow.take() {
        return Err(err);
    }
    if let Some(time) = e.interrupted {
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

/// Index of the unordered pair (i < j) in row-major order.
#[inline]
pub fn pair_index(i: usize, j: usize, na: usize) -> usize {
    i * na - i * (i + 1) / 2 + (j - i - 1)
}

struct Engine<'s> {
    sys: &'s System,
    n: usize,
    na: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    q_prev: Vec<f64>,
    qd_prev: Vec<f64>,
    sensor: Sensor,
    zoh: Vec<Option<ZohCoefficients>>,
    // Neighbours (true distance <= R) of the current state, CSR, each list sorted.
    nbr_start: Vec<usize>,
    nbr: Vec<u32>,
    edges: Vec<(u32, u32)>,
    /// The edges the neighbour lists were last built from.
    prev_edges: Vec<(u32, u32)>,
    grid: Option<Grid>,
    verlet: Vec<u64>,
    verlet_valid: bool,
    verlet_rebuilds: u64,
    q_build: Vec<f64>,
    skin: f64,
    zh: Vec<f64>,
    dtmp: Vec<f64>,
    // Metrics.
    dense: bool,
    pair_stats: Vec<PairStats>,
    pair_dist: Vec<f64>,
    /// Dense mode: z . z_dot of every pair at the last pair pass (see `visit`).
    pair_rate: Vec<f64>,
    agent_stats: Vec<AgentStats>,
    global_min: Option<(f64, usize, usize, f64)>,
    va_sum: f64,
    v_now: f64,
    v_partial: f64,
    lyap_started: bool,
    /// The time of the last evaluation of V.
    lyap_time: f64,
    lyap: LyapunovStats,
    v_low: (f64, f64),
    max_ratio: (f64, usize, f64),
    /// See [`note_input`].
    ratio_skip: Vec<f64>,
    max_d: f64,
    coincident: u64,
    integ: IntegratorStats,
    // Per-agent integrator scratch (sampled mode, non-(16) agents).
    agent_dp: Option<Dp54>,
    agent_h: Vec<f64>,
    /// The sample time at which [`isolation_certificate`] ended the run early.
    stopped_at: Option<f64>,
    /// The sample time at which the deadline passed.
    interrupted: Option<f64>,
    /// V left f64 (with the state finite): the run ends at the next sample instant.
    overflow: Option<SimError>,
    deadline_countdown: u32,
    /// The first sample that can be recorded / reported next (see `at_sample`).
    next_record: u64,
    next_progress: u64,
}

impl<'s> Engine<'s> {
    fn new(sys: &'s System) -> Self {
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
            v_partial: 0.0,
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

    /// The input-bound statistic for every agent's input in `u` (N n values) at time t.
    fn note_inputs(&mut self, u: &[f64], t: f64) {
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

    /// Which agent's term of V (14) left f64 (cold: the run ends with this error).
    #[cold]
    fn lyapunov_overflow(&self, t: f64) -> SimError {
        let n = self.n;
        let agent = self.sys.agents.iter().enumerate().position(|(i, a)| {
            let (q, qd) = (&self.q[i * n..(i + 1) * n], &self.qd[i * n..(i + 1) * n]);
            !(a.dynamics.kinetic_energy(q, qd) / a.gains.mu_bar).is_finite()
                || !a.objective.value(q).is_finite()
        });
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

    // ---------------------------------------------------------------- pairs and metrics

    /// Visit all pairs that may be within R at the current state: neighbour lists, V^a sum,
    /// distances and statistics. With `interval = Some(dt)` the step [t - dt, t] is also
    /// searched for a closest approach between its ends.
    fn pair_pass(&mut self, t: f64, interval: Option<f64>) {
        self.edges.clear();
        self.va_sum = 0.0;
        if self.grid.is_some() {
            self.refresh_verlet(t);
            let list = std::mem::take(&mut self.verlet);
            for &p in &list {
                self.visit((p >> 32) as usize, (p & 0xffff_ffff) as usize, t, interval);
            }
            self.verlet = list;
        } else {
            self.visit_all_pairs(t, interval);
        }
        if self.edges != self.prev_edges {
            self.build_neighbor_lists();
            self.prev_edges.clone_from(&self.edges);
        }
        // V (14) = sum_{i<j} V^a + sum_i V^o_i + sum_i q_dot^T M q_dot / (2 mu_bar_i), with the
        // V^a terms summed in `visit`.
        let n = self.n;
        let mut v = self.va_sum;
        for (i, a) in self.sys.agents.iter().enumerate() {
            let r = i * self.n..(i + 1) * self.n;
            v += a.dynamics.kinetic_energy(&self.q[r.clone()], &self.qd[r]) / a.gains.mu_bar;
        }
        self.v_partial = v;
        // In sampled mode the control pass at this same state evaluates (17) anyway and adds
        // sum V^o_i before the value is recorded (one evaluation of sech per agent, not two).
        if self.sys.mode == Mode::Continuous {
            let vo: f64 = self
                .sys
                .agents
                .iter()
                .enumerate()
                .map(|(i, a)| a.objective.value(&self.q[i * n..(i + 1) * n]))
                .sum();
            self.note_lyapunov(t, vo);
        }
    }

    /// Complete V(t) = (V^a + kinetic part) + sum V^o and update the statistics.
    fn note_lyapunov(&mut self, t: f64, objective_sum: f64) {
        let v = self.v_partial + objective_sum;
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

    /// All pairs, with per-pair statistics (dense mode): for each pair (i < j) in row-major
    /// order, its distance, the radial rate z . z_dot (kept: it is the next step's rate at its
    /// start, so `closest_in_step`, which searches only when the rate goes from negative to
    /// positive, is called only then; computed as `closest_in_step` computes it, so the result
    /// is the same), V^a, the closest approach inside the step and the statistics.
    fn visit_all_pairs(&mut self, t: f64, interval: Option<f64>) {
        // One body, compiled with the dimension a constant for n = 2, 3 (see `ContinuousRhs::eval`).
        match self.n {
            2 => self.visit_all_pairs_dim::<2>(t, interval),
            3 => self.visit_all_pairs_dim::<3>(t, interval),
            _ => self.visit_all_pairs_dim::<0>(t, interval),
        }
    }

    /// [`Engine::visit_all_pairs`] with the dimension `D` (0: `self.n`, read at run time).
    #[inline(always)]
    fn visit_all_pairs_dim<const D: usize>(&mut self, t: f64, interval: Option<f64>) {
        let (n, na) = (if D == 0 { self.n } else { D }, self.na);
        let regions = self.sys.regions;
        let big_r = regions.big_r;
        let mut idx = 0;
        for i in 0..na {
            for j in i + 1..na {
                let (qi, qj) = (&self.q[i * n..(i + 1) * n], &self.q[j * n..(j + 1) * n]);
                let (vi, vj) = (&self.qd[i * n..(i + 1) * n], &self.qd[j * n..(j + 1) * n]);
                let (mut d2, mut g1) = (0.0, 0.0);
                for k in 0..n {
                    let e = qi[k] - qj[k];
                    d2 += e * e;
                    g1 += e * (vi[k] - vj[k]);
                }
                debug_assert_eq!(idx, pair_index(i, j, na));
                let g0 = std::mem::replace(&mut self.pair_rate[idx], g1);
                let d = d2.sqrt();
                self.note_distance(i, j, d);
                let (dm, tm) = match interval {
                    Some(dt) if g0 < 0.0 && g1 > 0.0 => self.closest_in_step(i, j, d, t, dt),
                    _ => (d, t),
                };
                let was_inside = interval.is_some() && self.pair_dist[idx] <= big_r;
                self.pair_dist[idx] = d;
                let ps = &mut self.pair_stats[idx];
                if dm < ps.min_distance {
                    ps.min_distance = dm;
                    ps.min_distance_time = tm;
                }
                if dm <= big_r {
                    if !was_inside {
                        ps.detection_entries += 1;
                    }
                    if ps.first_detection.is_none() {
                        ps.first_detection = Some(tm);
                    }
                    if dm <= regions.r_bar && ps.first_conflict.is_none() {
                        ps.first_conflict = Some(tm);
                    }
                    if dm <= regions.r && ps.first_avoidance.is_none() {
                        ps.first_avoidance = Some(tm);
                    }
                    if dm <= regions.r_star && ps.first_antitarget.is_none() {
                        ps.first_antitarget = Some(tm);
                    }
                }
                if self.global_min.is_none_or(|g| dm < g.0) {
                    self.global_min = Some((dm, i, j, tm));
                }
                if dm <= big_r {
                    self.note_closest(i, j, dm, tm);
                }
                idx += 1;
            }
        }
    }

    /// A pair found by the neighbour search (grid mode, no per-pair statistics): only pairs
    /// within R matter (a pair cannot get closer than R between samples unless it is within R
    /// at one end or crosses, and a crossing pair is caught at the step's end).
    #[inline]
    fn visit(&mut self, i: usize, j: usize, t: f64, interval: Option<f64>) {
        let n = self.n;
        let qi = &self.q[i * n..(i + 1) * n];
        let qj = &self.q[j * n..(j + 1) * n];
        let mut d2 = 0.0;
        for k in 0..n {
            let e = qi[k] - qj[k];
            d2 += e * e;
        }
        let regions = self.sys.regions;
        if d2 > regions.big_r * regions.big_r {
            return;
        }
        let d = d2.sqrt();
        self.note_distance(i, j, d);
        let (dm, tm) = match interval {
            Some(dt) => self.closest_in_step(i, j, d, t, dt),
            None => (d, t),
        };
        if dm <= regions.big_r {
            if self.global_min.is_none_or(|g| dm < g.0) {
                self.global_min = Some((dm, i, j, tm));
            }
            self.note_closest(i, j, dm, tm);
        }
    }

    /// A pair at distance d at the pass's state: a neighbour edge within R, its V^a term, a
    /// coincidence at d = 0. V^a (5) is nonzero only within R_Delta < R. Pairs are visited in
    /// row-major (i, j) order by both neighbour searches, so the sum does not depend on which
    /// one runs.
    #[inline]
    fn note_distance(&mut self, i: usize, j: usize, d: f64) {
        if d <= self.sys.regions.big_r {
            self.edges.push((i as u32, j as u32));
            if d < self.sys.r_delta {
                self.va_sum += self.sys.law.avoidance.value(d);
            }
        }
        if d == 0.0 {
            self.coincident += 1;
        }
    }

    /// Each agent's closest partner so far (pairs within R).
    #[inline]
    fn note_closest(&mut self, i: usize, j: usize, dm: f64, tm: f64) {
        for (a, b) in [(i, j), (j, i)] {
            let s = &mut self.agent_stats[a];
            if s.closest_distance.is_none_or(|c| dm < c) {
                s.closest_distance = Some(dm);
                s.closest_partner = Some(b);
                s.closest_time = Some(tm);
            }
        }
    }

    /// Closest approach of pair (i, j) in the step [t - dt, t] that ends at distance d1.
    fn closest_in_step(&self, i: usize, j: usize, d1: f64, t: f64, dt: f64) -> (f64, f64) {
        closest_in_step(
            self.n,
            [&self.q_prev, &self.qd_prev, &self.q, &self.qd],
            i,
            j,
            d1,
            t,
            dt,
        )
    }

    /// Verlet list (grid mode): all pairs within R + skin at the last rebuild, sorted. It is
    /// rebuilt (with the uniform grid, cell side R + skin) as soon as some agent has moved more
    /// than skin/2 since then, so every pair within R now is on the list.
    fn refresh_verlet(&mut self, t: f64) {
        let n = self.n;
        let skin = self.skin;
        if self.verlet_valid {
            let mut max_d2: f64 = 0.0;
            for (qa, qb) in self.q.chunks_exact(n).zip(self.q_build.chunks_exact(n)) {
                let mut d2 = 0.0;
                for k in 0..n {
                    let e = qa[k] - qb[k];
                    d2 += e * e;
                }
                max_d2 = max_d2.max(d2);
            }
            if 4.0 * max_d2 <= skin * skin {
                return;
            }
        }
        let reach = self.sys.law.big_r + skin;
        let grid = self.grid.as_mut().expect("grid mode");
        grid.build(&self.q);
        let q = &self.q;
        let list = &mut self.verlet;
        list.clear();
        let complete = grid.for_each_candidate(|i, j| {
            if vecops::dist(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n]) <= reach {
                if list.len() == MAX_NEIGHBOUR_PAIRS {
                    return false;
                }
                list.push(((i as u64) << 32) | j as u64);
            }
            true
        });
        if !complete && self.overflow.is_none() {
            // Lists that would not fit in memory: the run ends at the next sample instant.
            self.overflow = Some(SimError::Crowded { time: t });
        }
        list.sort_unstable();
        self.q_build.copy_from_slice(&self.q);
        self.verlet_valid = true;
        self.verlet_rebuilds += 1;
    }

    fn build_neighbor_lists(&mut self) {
        let na = self.na;
        self.nbr_start.iter_mut().for_each(|s| *s = 0);
        for &(i, j) in &self.edges {
            self.nbr_start[i as usize + 1] += 1;
            self.nbr_start[j as usize + 1] += 1;
        }
        for a in 0..na {
            self.nbr_start[a + 1] += self.nbr_start[a];
        }
        self.nbr.resize(self.nbr_start[na], 0);
        // Reuse `cand` as the fill cursor storage would alias; use a simple per-agent cursor.
        let mut fill = std::mem::take(&mut self.zh);
        fill.clear();
        fill.extend(self.nbr_start[..na].iter().map(|&s| s as f64));
        for &(i, j) in &self.edges {
            let (i, j) = (i as usize, j as usize);
            self.nbr[fill[i] as usize] = j as u32;
            fill[i] += 1.0;
            self.nbr[fill[j] as usize] = i as u32;
            fill[j] += 1.0;
        }
        // Edges arrive sorted by (i, j) from both neighbour searches, so each list is sorted.
        self.zh = fill;
        let max_deg = (0..na)
            .map(|a| self.nbr_start[a + 1] - self.nbr_start[a])
            .max()
            .unwrap_or(0);
        self.zh.resize(max_deg.max(na) * self.n, 0.0);
    }

    // ---------------------------------------------------------------- control (sampled)

    /// Sample the sensors at t_k and evaluate (2)-(4) for every agent into `u`.
    fn control_pass(&mut self, k: u64, t: f64) {
        let n = self.n;
        let mut objective_sum = 0.0;
        self.sensor.begin_sample(k, &self.q);
        let sys = self.sys;
        let ctx = SenseContext {
            n,
            n_agents: self.na,
            q: &self.q,
            qd: &self.qd,
            avoidance: sys.law.avoidance,
            big_r: sys.law.big_r,
            epsilon: sys.law.epsilon,
        };
        for i in 0..self.na {
            let qi = &self.q[i * n..(i + 1) * n];
            let mut m = 0;
            for idx in self.nbr_start[i]..self.nbr_start[i + 1] {
                let j = self.nbr[idx] as usize;
                self.sensor.error(&ctx, i, j, &mut self.dtmp);
                let d2 = vecops::norm2(&self.dtmp);
                if d2 > self.max_d * self.max_d {
                    self.max_d = d2.sqrt();
                }
                let qj = &self.q[j * n..(j + 1) * n];
                let zh = &mut self.zh[m * n..(m + 1) * n];
                for c in 0..n {
                    zh[c] = qi[c] - qj[c] - self.dtmp[c];
                }
                m += 1;
            }
            let a = &sys.agents[i];
            let u = &mut self.u[i * n..(i + 1) * n];
            let qdi = &self.qd[i * n..(i + 1) * n];
            let out = sys.controller.input(
                &sys.law,
                &AgentView {
                    index: i,
                    agent: a,
                    q: qi,
                    qd: qdi,
                },
                &Neighbours {
                    n,
                    index: &self.nbr[self.nbr_start[i]..self.nbr_start[i + 1]],
                    sensed_rel: &self.zh[..m * n],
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
            note_input(
                &mut self.agent_stats,
                &mut self.max_ratio,
                &mut self.ratio_skip,
                i,
                u,
                a.gains.mu,
                t,
            );
        }
        self.note_lyapunov(t, objective_sum);
    }

    fn record(&mut self, opts: &mut RunOptions<'_>, t: f64) {
        if let Some(rec) = opts.recorder.as_deref_mut() {
            rec.frame(&Frame {
                t,
                q: &self.q,
                qd: &self.qd,
                u: &self.u,
                lyapunov: self.v_now,
                pair_distances: if self.dense {
                    Some(&self.pair_dist)
                } else {
                    None
                },
            });
        }
    }

    /// Record sample k (every `record_every` samples, and the last) and report progress about
    /// 200 times per run; true at the last sample.
    fn at_sample(&mut self, opts: &mut RunOptions<'_>, k: u64, t: f64) -> bool {
        let steps = self.sys.steps;
        // Sample k is recorded iff it is a multiple of `record_every` (or the last). The
        // divisions run only from the next multiple after the last sample tested on (samples
        // come in increasing order), not at every sample.
        if k >= self.next_record || k == steps {
            let every = opts.record_every.max(1);
            if k.is_multiple_of(every) || k == steps {
                self.record(opts, t);
            }
            self.next_record = (k / every).saturating_add(1).saturating_mul(every);
        }
        if k == steps || self.overflow.is_some() {
            return true;
        }
        if let Some(d) = opts.deadline {
            if self.deadline_countdown == 0 {
                self.deadline_countdown = 16;
                if std::time::Instant::now() >= d {
                    self.interrupted = Some(t);
                    return true;
                }
            }
            self.deadline_countdown -= 1;
        }
        if let Some(p) = opts.progress.as_deref_mut() {
            // At the first sample reached at or after each multiple of steps / 200 (windows
            // and holds may step over the multiple itself).
            if k >= self.next_progress {
                let stride = (steps / 200).max(1);
                p(k as f64 / steps as f64);
                self.next_progress = (k / stride).saturating_add(1).saturating_mul(stride);
            }
        }
        false
    }

    fn run_sampled(&mut self, opts: &mut RunOptions<'_>) -> Result<(), SimError> {
        let sys = self.sys;
        let (n, dt, steps) = (self.n, sys.step, sys.steps);
        self.pair_pass(0.0, None);
        for k in 0..=steps {
            let t = k as f64 * dt;
            self.control_pass(k, t);
            if self.at_sample(opts, k, t) {
                break;
            }
            // The state at t_k becomes the previous one (buffers swapped, not copied), and the
            // new state is written from it: q' = q + (phi_q v + b_q u), v' = phi_v v + b_v u.
            std::mem::swap(&mut self.q, &mut self.q_prev);
            std::mem::swap(&mut self.qd, &mut self.qd_prev);
            let mut finite = true;
            let mut general = false;
            {
                let (q, qd) = (&mut self.q, &mut self.qd);
                let (qp, qdp, u) = (&self.q_prev, &self.qd_prev, &self.u);
                for (i, zoh) in self.zoh.iter().enumerate() {
                    let Some(c) = zoh else {
                        general = true;
                        continue;
                    };
                    for k in i * n..(i + 1) * n {
                        let v = qdp[k];
                        let (qn, vn) = (
                            qp[k] + (c.phi_q * v + c.b_q * u[k]),
                            c.phi_v * v + c.b_v * u[k],
                        );
                        q[k] = qn;
                        qd[k] = vn;
                        finite &= qn.is_finite() & vn.is_finite();
                    }
                }
            }
            if general {
                for i in 0..self.na {
                    if self.zoh[i].is_none() {
                        let r = i * n..(i + 1) * n;
                        self.q[r.clone()].copy_from_slice(&self.q_prev[r.clone()]);
                        self.qd[r.clone()].copy_from_slice(&self.qd_prev[r]);
                        self.step_agent_held(i, dt, t)?;
                    }
                }
            }
            self.integ.accepted_steps += 1;
            if general || !finite {
                self.check_finite(t + dt)?;
            }
            self.pair_pass((k + 1) as f64 * dt, Some(dt));
        }
        Ok(())
    }

    /// Advance a general Lagrangian agent over dt with its input held (adaptive DP5(4)).
    fn step_agent_held(&mut self, i: usize, dt: f64, t: f64) -> Result<(), SimError> {
        let n = self.n;
        let sys = self.sys;
        let dynm = &sys.agents[i].dynamics;
        let dp = self.agent_dp.as_mut().expect("allocated when needed");
        let mut y = [0.0f64; 2 * crate::scenario::MAX_DIMENSION];
        let y = &mut y[..2 * n];
        y[..n].copy_from_slice(&self.q[i * n..(i + 1) * n]);
        y[n..].copy_from_slice(&self.qd[i * n..(i + 1) * n]);
        let u = &self.u[i * n..(i + 1) * n];
        let mut f = |y: &[f64], dy: &mut [f64]| {
            dy[..n].copy_from_slice(&y[n..]);
            dynm.acceleration(&y[..n], &y[n..], u, &mut dy[n..]);
        };
        let (acc, rej) =
            dp54::integrate(dp, &mut f, y, dt, &mut self.agent_h[i], self.sys.tolerance).map_err(
                |s| match s {
                    dp54::Stall::Underflow { time } => SimError::StepUnderflow {
                        time: t + time,
                        step: self.agent_h[i],
                    },
                    dp54::Stall::NoProgress { time, trials } => SimError::NoProgress {
                        start: t,
                        time: t + time,
                        step: self.agent_h[i],
                        trials,
                    },
                },
            )?;
        self.integ.rejected_steps += rej;
        let _ = acc;
        self.q[i * n..(i + 1) * n].copy_from_slice(&y[..n]);
        self.qd[i * n..(i + 1) * n].copy_from_slice(&y[n..]);
        Ok(())
    }

    // ---------------------------------------------------------------- continuous mode

    fn run_continuous(&mut self, opts: &mut RunOptions<'_>) -> Result<(), SimError> {
        let sys = self.sys;
        let (n, na, ts, steps) = (self.n, self.na, sys.step, sys.steps);
        let dim = na * n;
        let tol = sys.tolerance;
        let eta_max = sys.agents.iter().map(|a| a.eta).fold(1.0, f64::max);
        let v_band = 1e-6 * eta_max;
        let mut errs = HeldErrors::new(na, n);
        let mut y = vec![0.0; 2 * dim];
        y[..dim].copy_from_slice(&self.q);
        y[dim..].copy_from_slice(&self.qd);
        let mut rhs = ContinuousRhs {
            sys,
            v_band,
            n,
            na,
            u: vec![0.0; dim],
            force_norm: vec![0.0; na],
            friction: vec![0.0; na],
            zh: vec![0.0; na * n],
            neighbours_seen: false,
            modes: vec![false; na * na],
            locking: sys.controller.locks_neighbour_modes(sys),
            nb_index: vec![0; na],
            nb_modes: vec![false; na],
        };
        let mut dp = Dp54::new(2 * dim);
        let mut scratch = vec![0.0; 2 * dim];

        let mut h = ts.min(1e-3);
        self.pair_pass(0.0, None);
        // Windows of several periods without interaction (see `try_window`): in verdict-only
        // runs of any size, and in full runs of up to `FULL_RUN_WINDOW_AGENTS` agents (its pair
        // tests are O(N^2)) whose law declares that an agent without neighbours gets the
        // objective control (3) alone (smooth, no Coulomb-like term: no velocity reversal or
        // stick to locate); never for sensors with memory (a delay needs the state at every
        // sample instant).
        let full_run_windows =
            na <= FULL_RUN_WINDOW_AGENTS && sys.controller.alone_is_objective_control();
        let windows = (opts.verdict_only || full_run_windows) && !self.sensor.has_memory();
        let has_theta = rhs.locking;
        let mut window: u64 = 2;
        let mut backoff: u64 = 0;
        let mut wbuf = WindowBuffer::default();
        let mut k: u64 = 0;
        let mut next_exit_check: u64 = 0;
        let mut period_switches: Vec<(usize, u32)> = Vec::new();
        while k <= steps {
            let t0 = k as f64 * ts;
            // Samples over which the held errors stay the same (static sensors: none, bias, a
            // sequence between knots): the right-hand side does not change at those instants,
            // so the integrator steps across them (a "hold" of several periods).
            let mut hold = if opts.verdict_only {
                self.sensor
                    .unchanged_through(k)
                    .min(steps)
                    .min(k + MAX_WINDOW)
                    - k
            } else {
                1
            };
            if opts.recorder.is_some() {
                let every = opts.record_every.max(1);
                hold = hold.min(every - k % every);
            }
            let hold = hold.max(1);
            // Sample the sensors and hold the errors over [t_k, t_{k+hold}): now for the pairs that
            // can come within R during that time; any other pair that does gets its error (from
            // the same state at t_k) when an accepted step first brings it within R, and that step
            // is redone.
            errs.q_k.copy_from_slice(&self.q);
            errs.qd_k.copy_from_slice(&self.qd);
            self.sensor.begin_sample(k, &errs.q_k);
            errs.valid.iter_mut().for_each(|v| *v = false);
            errs.fill(&mut self.sensor, sys, hold as f64 * ts);
            for i in 0..na {
                for j in self.nbr_start[i]..self.nbr_start[i + 1] {
                    let j = self.nbr[j] as usize;
                    let e = vecops::norm(&errs.d[(i * na + j) * n..(i * na + j + 1) * n]);
                    self.max_d = self.max_d.max(e);
                }
            }
            // The input at t_k, for the record and the input-bound statistic.
            rhs.set_modes(&y, &errs);
            // (Every pair within R now is within reach, so it has its error.) This is also the
            // first stage of the next step (FSAL slot), which is therefore not evaluated again.
            rhs.eval(&y, &mut scratch, &errs);
            dp.set_first_derivative(&scratch);
            self.u.copy_from_slice(&rhs.u);
            self.note_inputs(&rhs.u, t0);
            if self.at_sample(opts, k, t0) {
                break;
            }
            // Every 8 samples or more: stop once no pair can come within R before the horizon.
            if opts.verdict_only && k >= next_exit_check {
                next_exit_check = k + 8;
                if isolation_certificate(sys, &y[..dim], &y[dim..], t0) {
                    self.stopped_at = Some(t0);
                    break;
                }
            }
            if windows && hold == 1 && backoff == 0 {
                let mut periods = window.min(steps - k);
                if opts.recorder.is_some() {
                    // Frames are recorded at multiples of record_every: end the window there.
                    let every = opts.record_every.max(1);
                    periods = periods.min(every - k % every);
                }
                if periods >= 2 {
                    if self.try_window(
                        &mut y, &mut dp, &mut rhs, &errs, &mut wbuf, k, periods, &mut h,
                    )? {
                        k += periods;
                        window = (2 * window).min(MAX_WINDOW);
                        continue;
                    }
                    window = 2;
                    backoff = 8;
                }
            } else {
                backoff = backoff.saturating_sub(1);
            }
            let t_end = (k + hold) as f64 * ts;
            let mut t = t0;
            let mut shortenings = 0u32;
            let mut locate_iters = 0u32;
            // Switches applied per ordered pair in the current sampling period (see
            // `MAX_SWITCHES_PER_PAIR`), and the period they count for.
            period_switches.clear();
            let mut counted_period = 0u64;
            let mut h_smooth = h;
            let mut inner = 0u32;
            let mut trials = 0u64;
            while t < t_end {
                // A law too stiff for the explicit integrator, or one that switches without end,
                // takes ever more trial steps: bounded per sampling period (exit 3), not a run
                // without end.
                trials += 1;
                if trials > MAX_TRIALS_PER_PERIOD * hold {
                    return Err(SimError::NoProgress {
                        start: t0,
                        time: t,
                        step: h,
                        trials: trials - 1,
                    });
                }
                // A chattering interval can take many steps: the deadline is checked inside it
                // too (every 1024 attempts).
                inner = inner.wrapping_add(1);
                if inner.is_multiple_of(1024) {
                    if let Some(d) = opts.deadline {
                        if std::time::Instant::now() >= d {
                            self.interrupted = Some(t);
                            return Ok(());
                        }
                    }
                }
                let remaining = t_end - t;
                let last = h >= remaining;
                let hh = if last { remaining } else { h };
                let mut f = |yy: &[f64], dy: &mut [f64]| rhs.eval(yy, dy, &errs);
                let err = dp.try_step(&mut f, &y, hh, tol);
                if err > 1.0 {
                    self.integ.rejected_steps += 1;
                    h = hh * Dp54::factor(err);
                    if h < 1e-14 * ts {
                        return Err(SimError::StepUnderflow { time: t, step: h });
                    }
                    continue;
                }
                // A pair without an error that came within R in this step: give it its error and
                // redo the step.
                if !errs.all_valid && errs.invalid_pairs_within(sys, &y, &dp.y_new, hh) {
                    self.integ.late_errors += 1;
                    let pairs = std::mem::take(&mut errs.pending);
                    errs.fill_pairs(&mut self.sensor, sys, &pairs);
                    errs.pending = pairs;
                    rhs.set_modes(&y, &errs);
                    dp.invalidate();
                    continue;
                }
                // A theta mode switches inside the step (a pair's sensed or true distance crosses
                // R): locate the switching point, stepping to just past it (the right-hand side is
                // smooth within each step because the modes are frozen), then switch.
                let mut switch_now = None;
                if has_theta {
                    if let Some((tau, pair)) = rhs.first_switch(&y, &dp.y_new, &errs) {
                        // A new sampling period inside a hold: the counts start again.
                        let period = ((t - t0) / ts) as u64;
                        if period != counted_period {
                            counted_period = period;
                            period_switches.clear();
                        }
                        let chattering = period_switches
                            .iter()
                            .any(|&(p, c)| p == pair && c >= MAX_SWITCHES_PER_PAIR);
                        if (1.0 - tau) * hh > 1e-6 * ts && locate_iters < 40 && !chattering {
                            if locate_iters == 0 {
                                h_smooth = h;
                            }
                            locate_iters += 1;
                            self.integ.rejected_steps += 1;
                            self.integ.theta_switch_locations += 1;
                            let h_new = (tau * hh * (1.0 + 1e-7)).max(1e-15 * ts);
                            if h_new < hh {
                                h = h_new;
                                continue;
                            }
                        }
                        switch_now = Some(pair);
                    }
                }
                // Velocity reversal inside the step: shorten it to end near the zero crossing.
                let mut h_event = f64::INFINITY;
                if shortenings < 10_000 {
                    for i in 0..na {
                        let v0 = &y[dim + i * n..dim + (i + 1) * n];
                        let v1 = &dp.y_new[dim + i * n..dim + (i + 1) * n];
                        let p0 = vecops::norm2(v0);
                        let p1 = vecops::dot(v0, v1);
                        if p0.sqrt() > v_band && p1 < 0.0 {
                            h_event = h_event.min(0.999 * hh * p0 / (p0 - p1));
                        }
                    }
                }
                if h_event < hh {
                    shortenings += 1;
                    self.integ.rejected_steps += 1;
                    self.integ.reversal_shortenings += 1;
                    h = h_event.max(1e-15 * ts);
                    continue;
                }
                self.q_prev.copy_from_slice(&y[..dim]);
                self.qd_prev.copy_from_slice(&y[dim..]);
                dp.accept(&mut y);
                self.integ.accepted_steps += 1;
                t = if last { t_end } else { t + hh };
                if !last {
                    h = hh * Dp54::factor(err);
                }
                // Filippov sticking: the last RHS evaluation was at the new state.
                let mut snapped = false;
                for i in 0..na {
                    let v = &mut y[dim + i * n..dim + (i + 1) * n];
                    let sp = vecops::norm(v);
                    if rhs.friction[i] > 0.0
                        && sp > 0.0
                        && sp <= v_band
                        && rhs.force_norm[i] <= rhs.friction[i]
                    {
                        v.iter_mut().for_each(|x| *x = 0.0);
                        snapped = true;
                        self.integ.stick_events += 1;
                    }
                }
                if snapped {
                    dp.invalidate();
                }
                if let Some(pair) = switch_now {
                    match period_switches.iter_mut().find(|(p, _)| *p == pair) {
                        Some((_, c)) => {
                            *c += 1;
                            if *c == MAX_SWITCHES_PER_PAIR {
                                self.integ.theta_chatter_periods += 1;
                            }
                        }
                        None => period_switches.push((pair, 1)),
                    }
                    // Switch, and evaluate the new right-hand side here: it is the next step's
                    // first stage, and its input is the one noted for this instant.
                    rhs.set_modes(&y, &errs);
                    rhs.eval(&y, &mut scratch, &errs);
                    dp.set_first_derivative(&scratch);
                    self.integ.theta_switches += 1;
                }
                if locate_iters > 0 && (switch_now.is_some() || locate_iters >= 40) {
                    // Back to the step size of the smooth stretch before the switch.
                    h = h.max(h_smooth);
                    locate_iters = 0;
                }
                self.q.copy_from_slice(&y[..dim]);
                self.qd.copy_from_slice(&y[dim..]);
                self.check_finite(t)?;
                self.pair_pass(t, Some(hh));
                self.note_inputs(&rhs.u, t);
            }
            self.integ.window_periods += hold - 1;
            k += hold;
        }
        Ok(())
    }

    /// Integrate over `periods` sampling periods from sample k in one go, if no pair comes within
    /// R during them; returns false (state untouched) otherwise.
    ///
    /// While no pair is within R, no agent has a neighbour: the right-hand side has no
    /// avoidance and no theta term, depends neither on the held sensing errors nor on t, and is
    /// smooth. The sample instants inside the window are then no discontinuities, so the
    /// integrator need not stop at them (nor restart its FSAL derivative there), and the errors
    /// of those samples are never used. A window is tried only when every pair is farther apart
    /// than 1.05 R + 2 (window length)(|v_i| + |v_j|); it is integrated into a buffer, and it is
    /// discarded (the loop redoes the period the ordinary way) as soon as any right-hand-side
    /// evaluation meets a pair within R, any accepted step's end or closest approach inside
    /// (the Hermite interpolant of [`closest_in_step`]) is within 1.01 R, or the step size
    /// collapses. Only then are the steps committed: the same bookkeeping (pair pass, V,
    /// input ratio) as for ordinary steps. Not used with a delay sensor; with a recorder
    /// windows end at recorded samples.
    #[allow(clippy::too_many_arguments)]
    fn try_window(
        &mut self,
        y: &mut Vec<f64>,
        dp: &mut Dp54,
        rhs: &mut ContinuousRhs<'_>,
        errs: &HeldErrors,
        buf: &mut WindowBuffer,
        k: u64,
        periods: u64,
        h: &mut f64,
    ) -> Result<bool, SimError> {
        let sys = self.sys;
        let (n, na, ts) = (self.n, self.na, sys.step);
        let dim = na * n;
        let t_start = k as f64 * ts;
        let t_end = (k + periods) as f64 * ts;
        let span = t_end - t_start;
        let big_r = sys.law.big_r;
        // Cheap pre-check from the state at t_k.
        for i in 0..na {
            let vi = vecops::norm(&y[dim + i * n..dim + (i + 1) * n]);
            for j in i + 1..na {
                let vj = vecops::norm(&y[dim + j * n..dim + (j + 1) * n]);
                let reach = 1.05 * big_r + 2.0 * span * (vi + vj);
                if vecops::dist(&y[i * n..(i + 1) * n], &y[j * n..(j + 1) * n]) <= reach {
                    return Ok(false);
                }
            }
        }
        buf.y0.clear();
        buf.y0.extend_from_slice(y);
        buf.steps.clear();
        buf.states.clear();
        let h0 = *h;
        // Accepted steps here can be much longer than a period: keep a margin of 1% of R between
        // any pair and R along the step (the Hermite interpolant's error over such a step is far
        // below that for the smooth, interaction-free motion).
        let clear = big_r * 1.01;
        let mut rejected = 0u64;
        let mut t = t_start;
        rhs.neighbours_seen = false;
        let ok = loop {
            if t >= t_end {
                break true;
            }
            let remaining = t_end - t;
            let last = *h >= remaining;
            let hh = if last { remaining } else { *h };
            let mut f = |yy: &[f64], dy: &mut [f64]| rhs.eval(yy, dy, errs);
            let err = dp.try_step(&mut f, y, hh, sys.tolerance);
            if rhs.neighbours_seen {
                break false;
            }
            if err > 1.0 {
                rejected += 1;
                *h = hh * Dp54::factor(err);
                if *h < 1e-6 * ts {
                    break false;
                }
                continue;
            }
            let (q0, qd0) = y.split_at(dim);
            let (q1, qd1) = dp.y_new.split_at(dim);
            let mut near = false;
            'pairs: for i in 0..na {
                for j in i + 1..na {
                    let d1 = vecops::dist(&q1[i * n..(i + 1) * n], &q1[j * n..(j + 1) * n]);
                    let (dm, _) = closest_in_step(n, [q0, qd0, q1, qd1], i, j, d1, t + hh, hh);
                    if !(dm > clear) {
                        near = true;
                        break 'pairs;
                    }
                }
            }
            if near {
                break false;
            }
            buf.steps.push(hh);
            buf.states.extend_from_slice(&dp.y_new);
            buf.states.extend_from_slice(&rhs.u);
            dp.accept(y);
            t = if last { t_end } else { t + hh };
            if !last {
                *h = hh * Dp54::factor(err);
            }
        };
        if !ok {
            y.copy_from_slice(&buf.y0);
            *h = h0;
            dp.invalidate();
            return Ok(false);
        }
        // Commit: the bookkeeping of each accepted step, in order.
        self.integ.rejected_steps += rejected;
        let mut t = t_start;
        let stride = 3 * dim;
        for (s, &hh) in buf.steps.iter().enumerate() {
            let rec = &buf.states[s * stride..(s + 1) * stride];
            self.q_prev.copy_from_slice(&self.q);
            self.qd_prev.copy_from_slice(&self.qd);
            self.q.copy_from_slice(&rec[..dim]);
            self.qd.copy_from_slice(&rec[dim..2 * dim]);
            self.integ.accepted_steps += 1;
            t = if s + 1 == buf.steps.len() {
                t_end
            } else {
                t + hh
            };
            self.check_finite(t)?;
            self.pair_pass(t, Some(hh));
            self.note_inputs(&rec[2 * dim..], t);
        }
        self.integ.window_periods += periods;
        Ok(true)
    }

    fn summary(&mut self, wall: f64) -> Summary {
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
        let r = sys.regions.r;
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
            r,
            r_star: sys.regions.r_star,
            detection_radius: sys.regions.big_r,
            separation_holds: min_distance.is_none_or(|d| d > r),
            collision_free: min_distance.is_none_or(|d| d > sys.regions.r_star),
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

/// Full runs (not verdict-only) of up to this many agents integrate interaction-free stretches
/// in windows ([`Engine::try_window`]); larger ones step period by period.
const FULL_RUN_WINDOW_AGENTS: usize = 64;

/// Longest window of [`Engine::try_window`], in sampling periods.
const MAX_WINDOW: u64 = 256;

/// Scratch of [`Engine::try_window`]: the state at the window's start, the accepted step sizes,
/// and per step the new state and the input of the last evaluation (3 N n values).
#[derive(Default)]
struct WindowBuffer {
    y0: Vec<f64>,
    steps: Vec<f64>,
    states: Vec<f64>,
}

/// The input-bound statistic for |u_i|: as [`note_ratio`] with |u_i| / mu_i, but without its
/// square root and division when |u_i|^2 <= skip[i] = (max ratio so far * mu_i)^2 (1 - 1e-12):
/// then the ratio cannot exceed agent i's maximum (nor the global one, which is at least as
/// large), whatever the rounding, and `note_ratio` would change nothing.
#[inline]
#[allow(clippy::too_many_arguments)]
fn note_input(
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

#[inline]
fn note_ratio(stats: &mut [AgentStats], max: &mut (f64, usize, f64), i: usize, ratio: f64, t: f64) {
    let s = &mut stats[i];
    if ratio > s.max_input_ratio {
        s.max_input_ratio = ratio;
    }
    if ratio > max.0 {
        *max = (ratio, i, t);
    }
}
