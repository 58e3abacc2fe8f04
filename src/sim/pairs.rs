//! The pair pass: which pairs are within R at a state (all pairs, or a Verlet list over the
//! uniform grid), the neighbour lists built from them, the V^a sum and the distance statistics.

use super::closest::closest_in_step;
use super::neighbors::Grid;
use super::Engine;
use crate::error::SimError;
use crate::limits::MAX_NEIGHBOUR_PAIRS;
use crate::model::lyapunov;
use crate::scenario::{Mode, System};
use crate::vecops;

/// Index of the unordered pair (i < j) in row-major order.
#[inline]
pub fn pair_index(i: usize, j: usize, na: usize) -> usize {
    i * na - i * (i + 1) / 2 + (j - i - 1)
}

/// The pairs within R at the last pair pass: each agent's neighbours, and the avoidance part of
/// V (14) summed over them.
pub(super) struct PairLists {
    /// Agent i's neighbours (true distance <= R) are `list[start[i]..start[i + 1]]`, ascending.
    pub(super) start: Vec<usize>,
    pub(super) list: Vec<u32>,
    /// The pairs (i < j) within R found by the last pass, in row-major order, and those the
    /// lists were last built from.
    edges: Vec<(u32, u32)>,
    built_from: Vec<(u32, u32)>,
    /// The fill cursors while the lists are built.
    fill: Vec<usize>,
    /// sum V^a (5) over the pairs of the last pass.
    pub(super) avoidance_sum: f64,
    /// Grid mode: the candidate pairs (None: every pair is visited, with per-pair statistics).
    verlet: Option<VerletList>,
}

impl PairLists {
    pub(super) fn new(sys: &System, all_pairs: bool) -> Self {
        let (n, na) = (sys.n(), sys.n_agents());
        PairLists {
            start: vec![0; na + 1],
            list: Vec::new(),
            edges: Vec::new(),
            // No pass has matched it: the first pass builds the lists.
            built_from: vec![(u32::MAX, u32::MAX)],
            fill: Vec::new(),
            avoidance_sum: 0.0,
            verlet: if all_pairs {
                None
            } else {
                Some(VerletList::new(n, na, sys.law().big_r))
            },
        }
    }

    /// Agent i's neighbours, ascending.
    #[inline]
    pub(super) fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i]..self.start[i + 1]]
    }

    /// Build the lists from the edges of the last pass; returns the longest list's length.
    fn build(&mut self, na: usize) -> usize {
        self.start.iter_mut().for_each(|s| *s = 0);
        for &(i, j) in &self.edges {
            self.start[i as usize + 1] += 1;
            self.start[j as usize + 1] += 1;
        }
        for a in 0..na {
            self.start[a + 1] += self.start[a];
        }
        self.list.resize(self.start[na], 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..na]);
        for &(i, j) in &self.edges {
            let (i, j) = (i as usize, j as usize);
            self.list[self.fill[i]] = j as u32;
            self.fill[i] += 1;
            self.list[self.fill[j]] = i as u32;
            self.fill[j] += 1;
        }
        // Edges arrive sorted by (i, j) from both neighbour searches, so each list is sorted.
        self.built_from.clone_from(&self.edges);
        (0..na)
            .map(|a| self.start[a + 1] - self.start[a])
            .max()
            .unwrap_or(0)
    }
}

/// Grid mode's candidate pairs: all pairs within R + skin at the last rebuild, sorted. The list
/// is rebuilt (with the uniform grid, cell side R + skin) as soon as some agent has moved more
/// than skin/2 since then, so every pair within R now is on it.
struct VerletList {
    grid: Grid,
    /// (i << 32) | j for each pair i < j, ascending.
    pairs: Vec<u64>,
    valid: bool,
    /// The positions at the last rebuild.
    q_build: Vec<f64>,
    skin: f64,
}

impl VerletList {
    fn new(n: usize, na: usize, big_r: f64) -> Self {
        // Verlet skin 0.1 R: lists are rebuilt when an agent has moved 0.05 R.
        VerletList {
            grid: Grid::new(n, 1.1 * big_r),
            pairs: Vec::new(),
            valid: false,
            q_build: vec![0.0; na * n],
            skin: 0.1 * big_r,
        }
    }

    /// Rebuild the list if some agent has moved more than skin/2 since the last rebuild; false
    /// if it would hold more than [`MAX_NEIGHBOUR_PAIRS`] pairs (it is then incomplete).
    fn refresh(&mut self, q: &[f64], n: usize, big_r: f64) -> bool {
        let skin = self.skin;
        if self.valid {
            let mut max_d2: f64 = 0.0;
            for (qa, qb) in q.chunks_exact(n).zip(self.q_build.chunks_exact(n)) {
                let mut d2 = 0.0;
                for k in 0..n {
                    let e = qa[k] - qb[k];
                    d2 += e * e;
                }
                max_d2 = max_d2.max(d2);
            }
            if 4.0 * max_d2 <= skin * skin {
                return true;
            }
        }
        let reach = big_r + skin;
        self.grid.build(q);
        let list = &mut self.pairs;
        list.clear();
        let complete = self.grid.for_each_candidate(|i, j| {
            if vecops::dist(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n]) <= reach {
                if list.len() == MAX_NEIGHBOUR_PAIRS {
                    return false;
                }
                list.push(((i as u64) << 32) | j as u64);
            }
            true
        });
        list.sort_unstable();
        self.q_build.copy_from_slice(q);
        self.valid = true;
        complete
    }
}

impl Engine<'_> {
    /// Visit all pairs that may be within R at the current state: neighbour lists, V^a sum,
    /// distances and statistics. With `interval = Some(dt)` the step [t - dt, t] is also
    /// searched for a closest approach between its ends.
    pub(super) fn pair_pass(&mut self, t: f64, interval: Option<f64>) {
        self.pairs.edges.clear();
        self.pairs.avoidance_sum = 0.0;
        // Taken out while its pairs are visited (moved, not copied).
        if let Some(mut verlet) = self.pairs.verlet.take() {
            if !verlet.refresh(&self.q, self.n, self.sys.law().big_r) && self.end.overflow.is_none()
            {
                // Lists that would not fit in memory: the run ends at the next sample instant.
                self.end.overflow = Some(SimError::Crowded { time: t });
            }
            for &p in &verlet.pairs {
                self.visit((p >> 32) as usize, (p & 0xffff_ffff) as usize, t, interval);
            }
            self.pairs.verlet = Some(verlet);
        } else {
            self.visit_all_pairs(t, interval);
        }
        if self.pairs.edges != self.pairs.built_from {
            let longest = self.pairs.build(self.na);
            self.sensed.fit(longest.max(self.na));
        }
        // V (14) at this state. In sampled mode the control pass at this same state evaluates
        // (17) anyway and completes V with its sum V^o_i before the value is recorded (one
        // evaluation of sech per agent, not two).
        if self.sys.mode() == Mode::Continuous {
            let vo = lyapunov::objective_sum(self.sys.n(), self.sys.agents(), &self.q);
            self.note_lyapunov(t, vo);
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
        let regions = self.sys.regions();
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
                let g0 = std::mem::replace(&mut self.stats.pair_rate[idx], g1);
                let d = d2.sqrt();
                self.note_distance(i, j, d);
                let (dm, tm) = match interval {
                    Some(dt) if g0 < 0.0 && g1 > 0.0 => self.closest_in_step(i, j, d, t, dt),
                    _ => (d, t),
                };
                let stats = &mut self.stats;
                let was_inside = interval.is_some() && regions.in_detection(stats.pair_dist[idx]);
                stats.pair_dist[idx] = d;
                stats.pairs[idx].note(&regions, dm, tm, was_inside);
                stats.note_least(i, j, dm, tm);
                if regions.in_detection(dm) {
                    stats.note_closest(i, j, dm, tm);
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
        let regions = self.sys.regions();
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
            self.stats.note_least(i, j, dm, tm);
            self.stats.note_closest(i, j, dm, tm);
        }
    }

    /// A pair at distance d at the pass's state: a neighbour edge within R, its V^a term, a
    /// coincidence at d = 0. V^a (5) is nonzero only within R_Delta < R. Pairs are visited in
    /// row-major (i, j) order by both neighbour searches, so the sum does not depend on which
    /// one runs.
    #[inline]
    fn note_distance(&mut self, i: usize, j: usize, d: f64) {
        if self.sys.regions().in_detection(d) {
            self.pairs.edges.push((i as u32, j as u32));
            if d < self.sys.r_delta() {
                self.pairs.avoidance_sum += self.sys.law().avoidance.value(d);
            }
        }
        if d == 0.0 {
            self.stats.coincident += 1;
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
}
