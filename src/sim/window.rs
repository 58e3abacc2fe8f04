//! Windows of the continuous loop: stretches without interaction integrated across several
//! sampling periods in one go, when one is tried and how it is integrated and committed.
//!
//! While no pair is within R, no agent has a neighbour: the right-hand side has no avoidance
//! and no theta term, depends neither on the held sensing errors nor on t, and is smooth. The
//! sample instants inside the window are then no discontinuities, so the integrator need not
//! stop at them (nor restart its FSAL derivative there), and the errors of those samples are
//! never used. A window is tried only when every pair is farther apart than
//! 1.05 R + 2 (window length)(|v_i| + |v_j|); it is integrated into a buffer, and it is
//! discarded (the loop redoes the period the ordinary way) as soon as any right-hand-side
//! evaluation meets a pair within R, any accepted step's end or closest approach inside (the
//! Hermite interpolant of [`closest_in_step`]) is within 1.01 R, or the step size collapses.
//! Only then are the steps committed: the same bookkeeping (pair pass, V, input ratio) as for
//! ordinary steps. Not used with a delay sensor; with a recorder windows end at recorded
//! samples.

use super::closest::closest_in_step;
use super::dp54::Dp54;
use super::integrator::Integrator;
use super::Engine;
use super::RunOptions;
use crate::error::SimError;
use crate::scenario::System;
use crate::sensing::Sensor;
use crate::vecops;

/// Full runs (not verdict-only) of up to this many agents integrate interaction-free stretches
/// in windows; larger ones step period by period.
const FULL_RUN_WINDOW_AGENTS: usize = 64;

/// Longest window, in sampling periods.
pub(super) const MAX_WINDOW: u64 = 256;

/// When windows are tried: their next length (doubled after each one that held, up to
/// [`MAX_WINDOW`]) and the sample instants to wait after one that did not.
pub(super) struct Windows {
    enabled: bool,
    length: u64,
    backoff: u64,
    buf: WindowBuffer,
}

impl Windows {
    /// Windows in verdict-only runs of any size, and in full runs of up to
    /// `FULL_RUN_WINDOW_AGENTS` agents (its pair tests are O(N^2)) whose law declares that an
    /// agent without neighbours gets the objective control (3) alone (smooth, no Coulomb-like
    /// term: no velocity reversal or stick to locate); never for sensors with memory (a delay
    /// needs the state at every sample instant).
    pub(super) fn new(sys: &System, opts: &RunOptions<'_>, sensor: &Sensor) -> Self {
        let full_run_windows = sys.n_agents() <= FULL_RUN_WINDOW_AGENTS
            && sys.controller().alone_is_objective_control();
        Windows {
            enabled: (opts.verdict_only || full_run_windows) && !sensor.has_memory(),
            length: 2,
            backoff: 0,
            buf: WindowBuffer::default(),
        }
    }
}

/// Scratch of a window: the state at the window's start, the accepted step sizes, and per step
/// the new state and the input of the last evaluation (3 N n values).
#[derive(Default)]
struct WindowBuffer {
    y0: Vec<f64>,
    steps: Vec<f64>,
    states: Vec<f64>,
}

impl Engine<'_> {
    /// A window from sample k (whose hold is one period) if one is due and no pair comes within
    /// R during it: the sampling periods it covered, its steps committed. None: integrate the
    /// period the ordinary way.
    pub(super) fn window_at(
        &mut self,
        it: &mut Integrator<'_>,
        w: &mut Windows,
        opts: &RunOptions<'_>,
        k: u64,
        hold: u64,
    ) -> Result<Option<u64>, SimError> {
        if w.enabled && hold == 1 && w.backoff == 0 {
            let mut periods = w.length.min(self.sys.steps() - k);
            if opts.recorder.is_some() {
                // Frames are recorded at multiples of record_every: end the window there.
                let every = opts.record_every.max(1);
                periods = periods.min(every - k % every);
            }
            if periods >= 2 {
                if self.try_window(it, &mut w.buf, k, periods)? {
                    w.length = (2 * w.length).min(MAX_WINDOW);
                    return Ok(Some(periods));
                }
                w.length = 2;
                w.backoff = 8;
            }
        } else {
            w.backoff = w.backoff.saturating_sub(1);
        }
        Ok(None)
    }

    /// Integrate over `periods` sampling periods from sample k in one go, if no pair comes within
    /// R during them; returns false (state untouched) otherwise.
    fn try_window(
        &mut self,
        it: &mut Integrator<'_>,
        buf: &mut WindowBuffer,
        k: u64,
        periods: u64,
    ) -> Result<bool, SimError> {
        let ts = self.sys.step();
        let t_start = k as f64 * ts;
        let t_end = (k + periods) as f64 * ts;
        if !self.far_apart(&it.y, t_end - t_start) {
            return Ok(false);
        }
        buf.y0.clear();
        buf.y0.extend_from_slice(&it.y);
        buf.steps.clear();
        buf.states.clear();
        let h0 = it.h;
        let Some(rejected) = self.integrate_window(it, buf, t_start, t_end) else {
            it.y.copy_from_slice(&buf.y0);
            it.h = h0;
            it.dp.invalidate();
            return Ok(false);
        };
        self.stats.integ.rejected_steps += rejected;
        self.commit_window(buf, t_start, t_end)?;
        self.stats.integ.window_periods += periods;
        Ok(true)
    }

    /// Cheap pre-check from the state at t_k: every pair farther apart than
    /// 1.05 R + 2 span (|v_i| + |v_j|).
    fn far_apart(&self, y: &[f64], span: f64) -> bool {
        let (n, na) = (self.n, self.na);
        let dim = na * n;
        let big_r = self.sys.law().big_r;
        for i in 0..na {
            let vi = vecops::norm(&y[dim + i * n..dim + (i + 1) * n]);
            for j in i + 1..na {
                let vj = vecops::norm(&y[dim + j * n..dim + (j + 1) * n]);
                let reach = 1.05 * big_r + 2.0 * span * (vi + vj);
                if vecops::dist(&y[i * n..(i + 1) * n], &y[j * n..(j + 1) * n]) <= reach {
                    return false;
                }
            }
        }
        true
    }

    /// The window's steps into the buffer; the rejected steps, or None as soon as a pair comes
    /// near R or the step size collapses.
    fn integrate_window(
        &self,
        it: &mut Integrator<'_>,
        buf: &mut WindowBuffer,
        t_start: f64,
        t_end: f64,
    ) -> Option<u64> {
        let sys = self.sys;
        let (n, na, ts) = (self.n, self.na, sys.step());
        let dim = na * n;
        // Accepted steps here can be much longer than a period: keep a margin of 1% of R between
        // any pair and R along the step (the Hermite interpolant's error over such a step is far
        // below that for the smooth, interaction-free motion).
        let clear = sys.law().big_r * 1.01;
        let mut rejected = 0u64;
        let mut t = t_start;
        it.rhs.neighbours_seen = false;
        loop {
            if t >= t_end {
                return Some(rejected);
            }
            let remaining = t_end - t;
            let last = it.h >= remaining;
            let hh = if last { remaining } else { it.h };
            let err = it.try_step(hh, sys.tolerance());
            if it.rhs.neighbours_seen {
                return None;
            }
            if err > 1.0 {
                rejected += 1;
                it.h = hh * Dp54::factor(err);
                if it.h < 1e-6 * ts {
                    return None;
                }
                continue;
            }
            let (q0, qd0) = it.y.split_at(dim);
            let (q1, qd1) = it.dp.y_new.split_at(dim);
            for i in 0..na {
                for j in i + 1..na {
                    let d1 = vecops::dist(&q1[i * n..(i + 1) * n], &q1[j * n..(j + 1) * n]);
                    let (dm, _) = closest_in_step(n, [q0, qd0, q1, qd1], i, j, d1, t + hh, hh);
                    if !(dm > clear) {
                        return None;
                    }
                }
            }
            buf.steps.push(hh);
            buf.states.extend_from_slice(&it.dp.y_new);
            buf.states.extend_from_slice(&it.rhs.u);
            it.dp.accept(&mut it.y);
            t = if last { t_end } else { t + hh };
            if !last {
                it.h = hh * Dp54::factor(err);
            }
        }
    }

    /// Commit the window: the bookkeeping of each accepted step, in order.
    fn commit_window(
        &mut self,
        buf: &WindowBuffer,
        t_start: f64,
        t_end: f64,
    ) -> Result<(), SimError> {
        let dim = self.na * self.n;
        let mut t = t_start;
        let stride = 3 * dim;
        for (s, &hh) in buf.steps.iter().enumerate() {
            let rec = &buf.states[s * stride..(s + 1) * stride];
            self.q_prev.copy_from_slice(&self.q);
            self.qd_prev.copy_from_slice(&self.qd);
            self.q.copy_from_slice(&rec[..dim]);
            self.qd.copy_from_slice(&rec[dim..2 * dim]);
            self.stats.integ.accepted_steps += 1;
            t = if s + 1 == buf.steps.len() {
                t_end
            } else {
                t + hh
            };
            self.end_of_step(t, hh, &rec[2 * dim..])?;
        }
        Ok(())
    }
}
