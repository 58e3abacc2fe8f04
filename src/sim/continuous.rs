//! The continuous loop (the paper's setting): the closed loop integrated by Dormand-Prince 5(4)
//! with the sensing errors held over each period.

use super::dp54::Dp54;
use super::engine::Engine;
use super::rhs::{ContinuousRhs, HeldErrors};
use super::window::{WindowBuffer, MAX_WINDOW};
use super::{isolation_certificate, RunOptions, MAX_TRIALS_PER_PERIOD};
use crate::error::SimError;
use crate::vecops;

/// Theta-mode switches of one ordered pair within one sampling period in the continuous loop
/// after which that pair's further switches in the period are applied at step ends instead of
/// located (see the module docs: chattering at a surface where the switching rate vanishes). A
/// pair that crosses R ordinarily switches once or twice per period.
pub const MAX_SWITCHES_PER_PAIR: u32 = 32;

impl Engine<'_> {
    pub(super) fn run_continuous(&mut self, opts: &mut RunOptions<'_>) -> Result<(), SimError> {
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
                for &j in self.pairs.of(i) {
                    let j = j as usize;
                    let e = vecops::norm(&errs.d[(i * na + j) * n..(i * na + j + 1) * n]);
                    self.stats.max_sensing_error = self.stats.max_sensing_error.max(e);
                }
            }
            // The input at t_k, for the record and the input-bound statistic.
            rhs.set_modes(&y, &errs);
            // (Every pair within R now is within reach, so it has its error.) This is also the
            // first stage of the next step (FSAL slot), which is therefore not evaluated again.
            rhs.eval(&y, &mut scratch, &errs);
            dp.set_first_derivative(&scratch);
            self.u.copy_from_slice(&rhs.u);
            self.stats.note_inputs(self.sys, &rhs.u, t0);
            if self.at_sample(opts, k, t0) {
                break;
            }
            // Every 8 samples or more: stop once no pair can come within R before the horizon.
            if opts.verdict_only && k >= next_exit_check {
                next_exit_check = k + 8;
                if isolation_certificate(sys, &y[..dim], &y[dim..], t0) {
                    self.end.stopped_at = Some(t0);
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
                            self.end.interrupted = Some(t);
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
                    self.stats.integ.rejected_steps += 1;
                    h = hh * Dp54::factor(err);
                    if h < 1e-14 * ts {
                        return Err(SimError::StepUnderflow { time: t, step: h });
                    }
                    continue;
                }
                // A pair without an error that came within R in this step: give it its error and
                // redo the step.
                if !errs.all_valid && errs.invalid_pairs_within(sys, &y, &dp.y_new, hh) {
                    self.stats.integ.late_errors += 1;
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
                            self.stats.integ.rejected_steps += 1;
                            self.stats.integ.theta_switch_locations += 1;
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
                    self.stats.integ.rejected_steps += 1;
                    self.stats.integ.reversal_shortenings += 1;
                    h = h_event.max(1e-15 * ts);
                    continue;
                }
                self.q_prev.copy_from_slice(&y[..dim]);
                self.qd_prev.copy_from_slice(&y[dim..]);
                dp.accept(&mut y);
                self.stats.integ.accepted_steps += 1;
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
                        self.stats.integ.stick_events += 1;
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
                                self.stats.integ.theta_chatter_periods += 1;
                            }
                        }
                        None => period_switches.push((pair, 1)),
                    }
                    // Switch, and evaluate the new right-hand side here: it is the next step's
                    // first stage, and its input is the one noted for this instant.
                    rhs.set_modes(&y, &errs);
                    rhs.eval(&y, &mut scratch, &errs);
                    dp.set_first_derivative(&scratch);
                    self.stats.integ.theta_switches += 1;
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
                self.stats.note_inputs(self.sys, &rhs.u, t);
            }
            self.stats.integ.window_periods += hold - 1;
            k += hold;
        }
        Ok(())
    }
}

/// Full runs (not verdict-only) of up to this many agents integrate interaction-free stretches
/// in windows ([`Engine::try_window`]); larger ones step period by period.
pub(super) const FULL_RUN_WINDOW_AGENTS: usize = 64;
