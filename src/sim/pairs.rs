//! The pair pass: which pairs are within R at a state (all pairs, or a Verlet list over the
//! uniform grid), the neighbour lists built from them, the V^a sum and the distance statistics.

use super::closest::closest_in_step;
use super::engine::Engine;
use crate::error::SimError;
use crate::lyapunov;
use crate::scenario::Mode;
use crate::vecops;

/// Most pairs of agents within R + skin at once on the grid (its Verlet list, 8 bytes a pair,
/// and the neighbour lists built from it): a crowd packed tighter ends the run at the next sample
/// instant ([`crate::error::SimError::Crowded`], exit 3). A million agents with ten neighbours
/// each are 5e6 pairs. (The all-pairs search is bounded by `scenario::MAX_AGENTS_ALL_PAIRS`.)
pub const MAX_NEIGHBOUR_PAIRS: usize = 20_000_000;

/// Index of the unordered pair (i < j) in row-major order.
#[inline]
pub fn pair_index(i: usize, j: usize, na: usize) -> usize {
    i * na - i * (i + 1) / 2 + (j - i - 1)
}

impl Engine<'_> {
    /// Visit all pairs that may be within R at the current state: neighbour lists, V^a sum,
    /// distances and statistics. With `interval = Some(dt)` the step [t - dt, t] is also
    /// searched for a closest approach between its ends.
    pub(super) fn pair_pass(&mut self, t: f64, interval: Option<f64>) {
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
        // V (14) at this state. In sampled mode the control pass at this same state evaluates
        // (17) anyway and completes V with its sum V^o_i before the value is recorded (one
        // evaluation of sech per agent, not two).
        if self.sys.mode == Mode::Continuous {
            let vo = lyapunov::objective_sum(self.sys, &self.q);
            self.note_lyapunov(t, vo);
        }
    }

    /// All pairs, with per-pair statistics (dense mode): for each pair (i < j) in row-major
    /// order, its distance, the radial rate z . z_dot (kept: it is the next step's rate at its
    /// start, so `closest_in_step`, which searches only when the rate goes from negative to
    /// positive, is called only then; computed as `closest_in_step` computes it, so the result
    /// is the same), V^a, the closest approach inside the step and the statistics.
    pub(super) fn visit_all_pairs(&mut self, t: f64, interval: Option<f64>) {
        // One body, compiled with the dimension a constant for n = 2, 3 (see `ContinuousRhs::eval`).
        match self.n {
            2 => self.visit_all_pairs_dim::<2>(t, interval),
            3 => self.visit_all_pairs_dim::<3>(t, interval),
            _ => self.visit_all_pairs_dim::<0>(t, interval),
        }
    }

    /// [`Engine::visit_all_pairs`] with the dimension `D` (0: `self.n`, read at run time).
    #[inline(always)]
    pub(super) fn visit_all_pairs_dim<const D: usize>(&mut self, t: f64, interval: Option<f64>) {
        let (n, na) = (if D == 0 { self.n } else { D }, self.na);
        let regions = self.sys.regions;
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
                let was_inside = interval.is_some() && regions.in_detection(self.pair_dist[idx]);
                self.pair_dist[idx] = d;
                let ps = &mut self.pair_stats[idx];
                if dm < ps.min_distance {
                    ps.min_distance = dm;
                    ps.min_distance_time = tm;
                }
                if regions.in_detection(dm) {
                    if !was_inside {
                        ps.detection_entries += 1;
                    }
                    if ps.first_detection.is_none() {
                        ps.first_detection = Some(tm);
                    }
                    if regions.within_conflict_radius(dm) && ps.first_conflict.is_none() {
                        ps.first_conflict = Some(tm);
                    }
                    if regions.in_avoidance(dm) && ps.first_avoidance.is_none() {
                        ps.first_avoidance = Some(tm);
                    }
                    if regions.in_antitarget(dm) && ps.first_antitarget.is_none() {
                        ps.first_antitarget = Some(tm);
                    }
                }
                if self.global_min.is_none_or(|g| dm < g.0) {
                    self.global_min = Some((dm, i, j, tm));
                }
                if regions.in_detection(dm) {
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
    pub(super) fn visit(&mut self, i: usize, j: usize, t: f64, interval: Option<f64>) {
        let n = self.n;
        let qi = &self.q[i * n..(i + 1) * n];
        let qj = &self.q[j * n..(j + 1) * n];
        let mut d2 = 0.0;
        for k in 0..n {
            let e = qi[k] - qj[k];
            d2 += e * e;
        }
        let regions = self.sys.regions;
        // Most pairs on the Verlet list are beyond R: skipped before the square root (the
        // region tests below are on d).
        if d2 > regions.big_r * regions.big_r {
            return;
        }
        let d = d2.sqrt();
        self.note_distance(i, j, d);
        let (dm, tm) = match interval {
            Some(dt) => self.closest_in_step(i, j, d, t, dt),
            None => (d, t),
        };
        if regions.in_detection(dm) {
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
    pub(super) fn note_distance(&mut self, i: usize, j: usize, d: f64) {
        if self.sys.regions.in_detection(d) {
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
    pub(super) fn note_closest(&mut self, i: usize, j: usize, dm: f64, tm: f64) {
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
    pub(super) fn closest_in_step(
        &self,
        i: usize,
        j: usize,
        d1: f64,
        t: f64,
        dt: f64,
    ) -> (f64, f64) {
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
    pub(super) fn refresh_verlet(&mut self, t: f64) {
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

    pub(super) fn build_neighbor_lists(&mut self) {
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
}
