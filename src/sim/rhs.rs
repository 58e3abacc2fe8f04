//! The continuous loop's right-hand side: the closed loop through the [`Controller`] with the
//! Filippov treatment of a declared Coulomb-like term and the frozen per-neighbour modes
//! (discontinuity locking, see the module docs of `sim`), and the sensing errors it holds over
//! each sample period (computed on demand for the pairs that may come within R).
//!
//! [`Controller`]: crate::controller::Controller

use super::closest::closest_in_step;
use crate::controller::{AgentView, Neighbours};
use crate::scenario::System;
use crate::sensing::{SenseContext, Sensor};
use crate::vecops;

/// Continuous mode: the sensing errors d_ij of the current sample (held over the period), the
/// state at the sample instant they are computed from, and which ordered pairs have one yet.
pub(super) struct HeldErrors {
    pub(super) q_k: Vec<f64>,
    pub(super) qd_k: Vec<f64>,
    /// d[(i * N + j) * n ..] = d_ij.
    pub(super) d: Vec<f64>,
    pub(super) valid: Vec<bool>,
    /// The pairs with an error, per agent i (CSR over `near`, each list ascending in j): the only
    /// pairs the right-hand side looks at.
    pub(super) near_start: Vec<usize>,
    pub(super) near: Vec<u32>,
    pub(super) all_valid: bool,
    /// Scratch: unordered pairs to fill.
    pub(super) pending: Vec<(u32, u32)>,
    /// Scratch: |q_dot_j(t_k)|.
    pub(super) speed: Vec<f64>,
}

impl HeldErrors {
    pub(super) fn new(na: usize, n: usize) -> Self {
        HeldErrors {
            q_k: vec![0.0; na * n],
            qd_k: vec![0.0; na * n],
            d: vec![0.0; na * na * n],
            valid: vec![false; na * na],
            near_start: vec![0; na + 1],
            near: Vec::with_capacity(na * na),
            all_valid: false,
            pending: Vec::new(),
            speed: vec![0.0; na],
        }
    }

    /// Compute the errors of the pairs that can come within R during `span` at their current
    /// speeds (distance at t_k below 1.0001 R + span (|v_i| + |v_j|)); the others get theirs on
    /// demand ([`HeldErrors::fill_pairs`]), from the same state at t_k, so the result does not
    /// depend on when an error is computed.
    pub(super) fn fill(&mut self, sensor: &mut Sensor, sys: &System, span: f64) {
        let (n, na) = (sys.n(), sys.n_agents());
        for (j, v) in self.speed.iter_mut().enumerate() {
            *v = vecops::norm(&self.qd_k[j * n..(j + 1) * n]);
        }
        let mut todo = std::mem::take(&mut self.pending);
        todo.clear();
        for i in 0..na {
            for j in i + 1..na {
                let reach = sys.law().big_r * 1.0001 + span * (self.speed[i] + self.speed[j]);
                let d = vecops::dist(&self.q_k[i * n..(i + 1) * n], &self.q_k[j * n..(j + 1) * n]);
                if d <= reach {
                    todo.push((i as u32, j as u32));
                }
            }
        }
        self.fill_pairs(sensor, sys, &todo);
        self.pending = todo;
    }

    /// Compute the errors d_ij and d_ji of the given unordered pairs (if missing) and rebuild the
    /// lists of pairs with an error.
    pub(super) fn fill_pairs(&mut self, sensor: &mut Sensor, sys: &System, pairs: &[(u32, u32)]) {
        let (n, na) = (sys.n(), sys.n_agents());
        let (q, qd) = (&self.q_k, &self.qd_k);
        let ctx = SenseContext {
            n,
            n_agents: na,
            q,
            qd,
            avoidance: sys.law().avoidance,
            big_r: sys.law().big_r,
            epsilon: sys.law().epsilon,
        };
        for &(a, b) in pairs {
            let (a, b) = (a as usize, b as usize);
            for (i, j) in [(a, b), (b, a)] {
                if !self.valid[i * na + j] {
                    sensor.error(
                        &ctx,
                        i,
                        j,
                        &mut self.d[(i * na + j) * n..(i * na + j + 1) * n],
                    );
                    self.valid[i * na + j] = true;
                }
            }
        }
        let mut all_valid = true;
        self.near.clear();
        for i in 0..na {
            self.near_start[i] = self.near.len();
            for j in 0..na {
                if i != j {
                    if self.valid[i * na + j] {
                        self.near.push(j as u32);
                    } else {
                        all_valid = false;
                    }
                }
            }
        }
        self.near_start[na] = self.near.len();
        self.all_valid = all_valid;
    }

    /// The pairs without an error that are within R (1.01 R if dt is longer than a period) at
    /// the end of the step y0 -> y1 of size dt, or at their closest approach inside it (into
    /// `self.pending`); true if there are any.
    pub(super) fn invalid_pairs_within(
        &mut self,
        sys: &System,
        y0: &[f64],
        y1: &[f64],
        dt: f64,
    ) -> bool {
        let (n, na) = (sys.n(), sys.n_agents());
        let dim = na * n;
        let (q0, qd0) = y0.split_at(dim);
        let (q1, qd1) = y1.split_at(dim);
        // A 1% margin for steps longer than a period (in holds): the Hermite estimate of the
        // closest approach over such a step is only an estimate, and an early error costs
        // nothing but the redone step.
        let limit = if dt > sys.step() * (1.0 + 1e-9) {
            sys.law().big_r * 1.01
        } else {
            sys.law().big_r
        };
        self.pending.clear();
        for i in 0..na {
            for j in i + 1..na {
                if self.valid[i * na + j] && self.valid[j * na + i] {
                    continue;
                }
                let d1 = vecops::dist(&q1[i * n..(i + 1) * n], &q1[j * n..(j + 1) * n]);
                let (dm, _) = closest_in_step(n, [q0, qd0, q1, qd1], i, j, d1, dt, dt);
                if dm <= limit {
                    self.pending.push((i as u32, j as u32));
                }
            }
        }
        !self.pending.is_empty()
    }
}

/// Right-hand side of the continuous closed loop with the Filippov treatment of theta.
pub(super) struct ContinuousRhs<'s> {
    pub(super) sys: &'s System,
    /// Below this speed the theta direction is the Filippov one (see the module docs).
    pub(super) v_band: f64,
    pub(super) n: usize,
    pub(super) na: usize,
    /// The input of the last evaluation.
    pub(super) u: Vec<f64>,
    /// |F_i| (input without theta) and f_i (theta magnitude) of the last evaluation.
    pub(super) force_norm: Vec<f64>,
    pub(super) friction: Vec<f64>,
    pub(super) zh: Vec<f64>,
    /// Set when some pair was within R at an evaluation (reset by the caller).
    pub(super) neighbours_seen: bool,
    /// The theta modes, frozen over a step (discontinuity locking): modes[i * N + j] says that j
    /// counts in agent i's theta sum (|q_i - q_j| <= R and |q_i - q^_j| <= R). The loop updates
    /// them at sample instants and at located switching points.
    pub(super) modes: Vec<bool>,
    /// The controller locks its per-neighbour modes (the paper's law: some gamma_i != 0);
    /// else the modes stay all false.
    pub(super) locking: bool,
    /// Scratch: the neighbours' indices and frozen modes handed to the controller.
    pub(super) nb_index: Vec<u32>,
    pub(super) nb_modes: Vec<bool>,
}

impl ContinuousRhs<'_> {
    pub(super) fn eval(&mut self, y: &[f64], dy: &mut [f64], errs: &HeldErrors) {
        // One body, compiled for n = 2 and n = 3 with the dimension a constant (every per-agent
        // loop below and in the inlined controller, objective and dynamics then has a known
        // trip count and is unrolled: no loop compares or reloaded lengths, which under the
        // fuzzers' instrumentation are a call each) and for any other n at run time. The
        // floating-point operations and their order are the same in all three.
        match self.n {
            2 => self.eval_dim::<2>(y, dy, errs),
            3 => self.eval_dim::<3>(y, dy, errs),
            _ => self.eval_dim::<0>(y, dy, errs),
        }
    }

    /// [`ContinuousRhs::eval`] with the dimension `D` (0: `self.n`, read at run time).
    #[inline(always)]
    fn eval_dim<const D: usize>(&mut self, y: &[f64], dy: &mut [f64], errs: &HeldErrors) {
        let (n, na) = (if D == 0 { self.n } else { D }, self.na);
        let dim = na * n;
        let (q, qd) = y.split_at(dim);
        let sys = self.sys;
        let big_r = sys.law().big_r;
        for i in 0..na {
            let qi = &q[i * n..(i + 1) * n];
            // Agent i's rows of the modes and the errors, sliced once.
            let modes_i = &self.modes[i * na..(i + 1) * na];
            let d_i = &errs.d[i * na * n..(i + 1) * na * n];
            let mut m = 0;
            for &j in &errs.near[errs.near_start[i]..errs.near_start[i + 1]] {
                let j = j as usize;
                let qj = &q[j * n..(j + 1) * n];
                let mode = modes_i[j];
                // Beyond R the avoidance term vanishes (|q^_j - q_i| > R_Delta); a pair beyond R
                // is kept only while its frozen theta mode still counts it.
                if vecops::dist(qi, qj) > big_r && !mode {
                    continue;
                }
                self.neighbours_seen = true;
                self.nb_index[m] = j as u32;
                self.nb_modes[m] = mode;
                let d = &d_i[j * n..(j + 1) * n];
                let zh = &mut self.zh[m * n..(m + 1) * n];
                for c in 0..n {
                    zh[c] = qi[c] - qj[c] - d[c];
                }
                m += 1;
            }
            let a = &sys.agents()[i];
            // The input is built in a local array (which the optimizer may keep in registers for
            // n = 2, 3) from the row's current content, as if the controller wrote the row
            // itself, and stored once.
            let u_row = &mut self.u[i * n..(i + 1) * n];
            let mut u_buf = [0.0f64; crate::scenario::MAX_DIMENSION];
            let u = &mut u_buf[..n];
            u.copy_from_slice(u_row);
            let qdi = &qd[i * n..(i + 1) * n];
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
                    index: &self.nb_index[..m],
                    sensed_rel: &self.zh[..m * n],
                    velocities: qd,
                    modes: if self.locking {
                        Some(&self.nb_modes[..m])
                    } else {
                        None
                    },
                },
                u,
            );
            let f = out.coulomb;
            let fnorm = vecops::norm(u);
            self.force_norm[i] = fnorm;
            self.friction[i] = f;
            if !(f >= 0.0) {
                // A negative declared magnitude is applied as written: no Filippov structure (a
                // NaN one makes the input NaN, a breakdown, as in the sampled loop).
                let v = vecops::norm(qdi);
                if v > 0.0 {
                    vecops::axpy(-f / v, qdi, u);
                }
            } else if f > 0.0 {
                let v = vecops::norm(qdi);
                if v > self.v_band {
                    vecops::axpy(-f / v, qdi, u);
                } else if fnorm <= f {
                    u.iter_mut().for_each(|x| *x = 0.0);
                } else {
                    let s = 1.0 - f / fnorm;
                    u.iter_mut().for_each(|x| *x *= s);
                }
            }
            u_row.copy_from_slice(u);
            dy[i * n..(i + 1) * n].copy_from_slice(qdi);
            a.dynamics
                .acceleration(qi, qdi, u, &mut dy[dim + i * n..dim + (i + 1) * n]);
        }
    }

    /// The switching function of pair (i, j)'s theta mode at state y: max(|z| - R, |z^| - R),
    /// <= 0 exactly when j counts in i's theta sum (the predicates of (4) as `smooth_part`
    /// evaluates them: true distance for N_i, sensed distance for theta).
    pub(super) fn switching(&self, y: &[f64], errs: &HeldErrors, i: usize, j: usize) -> f64 {
        let n = self.n;
        let (qi, qj) = (&y[i * n..(i + 1) * n], &y[j * n..(j + 1) * n]);
        let d = &errs.d[(i * self.na + j) * n..(i * self.na + j + 1) * n];
        let mut zh = [0.0f64; crate::scenario::MAX_DIMENSION];
        for c in 0..n {
            zh[c] = qi[c] - qj[c] - d[c];
        }
        let big_r = self.sys.law().big_r;
        let dt = vecops::dist(qi, qj);
        let ds = vecops::norm(&zh[..n]);
        if dt > big_r {
            dt - big_r
        } else {
            (ds - big_r).max(dt - big_r)
        }
    }

    /// The mode (j counts in i's theta sum) at state y.
    pub(super) fn mode_at(&self, y: &[f64], errs: &HeldErrors, i: usize, j: usize) -> bool {
        let n = self.n;
        let (qi, qj) = (&y[i * n..(i + 1) * n], &y[j * n..(j + 1) * n]);
        let big_r = self.sys.law().big_r;
        if vecops::dist(qi, qj) > big_r {
            return false;
        }
        let d = &errs.d[(i * self.na + j) * n..(i * self.na + j + 1) * n];
        let mut zh = [0.0f64; crate::scenario::MAX_DIMENSION];
        for c in 0..n {
            zh[c] = qi[c] - qj[c] - d[c];
        }
        vecops::norm(&zh[..n]) <= big_r
    }

    /// Set every mode from state y.
    pub(super) fn set_modes(&mut self, y: &[f64], errs: &HeldErrors) {
        let na = self.na;
        self.modes.iter_mut().for_each(|m| *m = false);
        if !self.locking {
            // No theta term (every gamma_i = 0): nothing to lock; neighbours by live distance.
            return;
        }
        for i in 0..na {
            for &j in &errs.near[errs.near_start[i]..errs.near_start[i + 1]] {
                let j = j as usize;
                self.modes[i * na + j] = self.mode_at(y, errs, i, j);
            }
        }
    }

    /// After a trial step y0 -> y1: None if no mode switches, else the fraction of the step at
    /// which the first switch happens (linear interpolation of the switching function) and the
    /// ordered pair (index i * N + j) that switches there.
    pub(super) fn first_switch(
        &self,
        y0: &[f64],
        y1: &[f64],
        errs: &HeldErrors,
    ) -> Option<(f64, usize)> {
        let na = self.na;
        let mut first: Option<(f64, usize)> = None;
        for i in 0..na {
            for &j in &errs.near[errs.near_start[i]..errs.near_start[i + 1]] {
                let j = j as usize;
                if self.mode_at(y1, errs, i, j) == self.modes[i * na + j] {
                    continue;
                }
                let (g0, g1) = (
                    self.switching(y0, errs, i, j),
                    self.switching(y1, errs, i, j),
                );
                let tau = if g0 != g1 {
                    (g0 / (g0 - g1)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                if first.is_none_or(|(f, _)| tau < f) {
                    first = Some((tau, i * na + j));
                }
            }
        }
        first
    }
}
