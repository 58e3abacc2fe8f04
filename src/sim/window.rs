//! Windows of the continuous loop: stretches without interaction integrated across several
//! sampling periods in one go.

use super::closest::closest_in_step;
use super::dp54::Dp54;
use super::engine::Engine;
use super::rhs::{ContinuousRhs, HeldErrors};
use crate::error::SimError;
use crate::vecops;

impl Engine<'_> {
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
    pub(super) fn try_window(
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
        self.stats.integ.rejected_steps += rejected;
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
            self.check_finite(t)?;
            self.pair_pass(t, Some(hh));
            self.stats.note_inputs(self.sys, &rec[2 * dim..], t);
        }
        self.stats.integ.window_periods += periods;
        Ok(true)
    }
}

/// Longest window of [`Engine::try_window`], in sampling periods.
pub(super) const MAX_WINDOW: u64 = 256;

/// Scratch of [`Engine::try_window`]: the state at the window's start, the accepted step sizes,
/// and per step the new state and the input of the last evaluation (3 N n values).
#[derive(Default)]
pub(super) struct WindowBuffer {
    y0: Vec<f64>,
    steps: Vec<f64>,
    states: Vec<f64>,
}
