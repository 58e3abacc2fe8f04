//! The continuous loop (the paper's setting): the closed loop integrated by Dormand-Prince 5(4)
//! with the sensing errors held over each period, the Filippov treatment of theta and the
//! location of theta-mode switches (see the module docs of `sim`), one sample instant (or one
//! hold of several) at a time.

use super::dp54::Dp54;
use super::integrator::Integrator;
use super::window::{Windows, MAX_WINDOW};
use super::Engine;
use super::{isolation_certificate, RunOptions, MAX_TRIALS_PER_PERIOD};
use crate::error::SimError;
use crate::vecops;

/// Theta-mode switches of one ordered pair within one sampling period in the continuous loop
/// after which that pair's further switches in the period are applied at step ends instead of
/// located (see the module docs of `sim`: chattering at a surface where the switching rate
/// vanishes). A pair that crosses R ordinarily switches once or twice per period.
pub const MAX_SWITCHES_PER_PAIR: u32 = 32;

/// Locations of one switch before it is applied where the step ends anyway.
const MAX_LOCATE_ITERS: u32 = 40;

/// Velocity-reversal shortenings per hold after which reversals are no longer located.
const MAX_SHORTENINGS: u32 = 10_000;

/// The progress of one hold [t_k, t_{k+hold}] of the continuous loop.
struct Hold {
    /// The sample instant t_k the hold starts at, the time reached, and the hold's end.
    t0: f64,
    t: f64,
    t_end: f64,
    periods: u64,
    /// Trial steps so far (bounded by [`MAX_TRIALS_PER_PERIOD`] per period) and the counter
    /// of the deadline checks inside.
    trials: u64,
    inner: u32,
    /// Steps shortened to a velocity reversal.
    shortenings: u32,
    /// Steps shortened so far to locate the current theta switch, and the step size of the
    /// smooth stretch before it.
    locate_iters: u32,
    h_smooth: f64,
}

impl Hold {
    /// A law too stiff for the explicit integrator, or one that switches without end, takes
    /// ever more trial steps: bounded per sampling period (exit 3), not a run without end.
    #[inline]
    fn count_trial(&mut self, h: f64) -> Result<(), SimError> {
        self.trials += 1;
        if self.trials > MAX_TRIALS_PER_PERIOD * self.periods {
            return Err(SimError::NoProgress {
                start: self.t0,
                time: self.t,
                step: h,
                trials: self.trials - 1,
            });
        }
        Ok(())
    }

    /// A chattering interval can take many steps: the deadline is checked inside it too (every
    /// 1024 attempts).
    #[inline]
    fn deadline_passed(&mut self, opts: &RunOptions<'_>) -> bool {
        self.inner = self.inner.wrapping_add(1);
        if self.inner.is_multiple_of(1024) {
            if crate::interrupt::requested() {
                return true;
            }
            if let Some(d) = opts.deadline {
                if std::time::Instant::now() >= d {
                    return true;
                }
            }
        }
        false
    }
}

/// Switches applied per ordered pair in the current sampling period (see
/// [`MAX_SWITCHES_PER_PAIR`]), and the period they count for.
#[derive(Default)]
struct SwitchCounts {
    period: u64,
    counts: Vec<(usize, u32)>,
}

impl SwitchCounts {
    /// A new hold: the counts start again.
    fn reset(&mut self) {
        self.counts.clear();
        self.period = 0;
    }

    /// The ordered pair has switched [`MAX_SWITCHES_PER_PAIR`] times in `period` (a period
    /// inside the hold; a new one starts the counts again).
    fn chattering(&mut self, period: u64, pair: usize) -> bool {
        if period != self.period {
            self.period = period;
            self.counts.clear();
        }
        self.counts
            .iter()
            .any(|&(p, c)| p == pair && c >= MAX_SWITCHES_PER_PAIR)
    }

    /// One more switch of the pair; true when it reaches [`MAX_SWITCHES_PER_PAIR`].
    fn count(&mut self, pair: usize) -> bool {
        match self.counts.iter_mut().find(|(p, _)| *p == pair) {
            Some((_, c)) => {
                *c += 1;
                *c == MAX_SWITCHES_PER_PAIR
            }
            None => {
                self.counts.push((pair, 1));
                false
            }
        }
    }
}

/// What a trial step found of the theta modes.
enum ModeSwitch {
    /// No mode switches in the step.
    None,
    /// The step was shortened towards the switching point: try again.
    Located,
    /// This ordered pair's mode switches at the step's end.
    AtEnd(usize),
}

impl Engine<'_> {
    pub(super) fn run_continuous(&mut self, opts: &mut RunOptions<'_>) -> Result<(), SimError> {
        let sys = self.sys;
        let (ts, steps) = (sys.step(), sys.steps());
        let mut it = Integrator::new(sys, &self.q, &self.qd);
        self.pair_pass(0.0, None);
        let mut windows = Windows::new(sys, opts, &self.sensor);
        let mut switches = SwitchCounts::default();
        let mut k: u64 = 0;
        let mut next_exit_check: u64 = 0;
        while k <= steps {
            let t0 = k as f64 * ts;
            let hold = self.hold_at(opts, k);
            self.sample_errors(&mut it, k, hold);
            self.input_at_sample(&mut it, t0);
            if self.at_sample(opts, k, t0) {
                break;
            }
            // Every 8 samples or more: stop once no pair can come within R before the horizon.
            if opts.verdict_only && k >= next_exit_check {
                next_exit_check = k + 8;
                let dim = self.na * self.n;
                if isolation_certificate(sys, &it.y[..dim], &it.y[dim..], t0) {
                    self.end.stopped_at = Some(t0);
                    break;
                }
            }
            if let Some(periods) = self.window_at(&mut it, &mut windows, opts, k, hold)? {
                k += periods;
                continue;
            }
            if !self.integrate_hold(&mut it, &mut switches, opts, k, hold)? {
                return Ok(());
            }
            self.stats.integ.window_periods += hold - 1;
            k += hold;
        }
        Ok(())
    }

    /// The sampling periods of the hold from sample k. In verdict-only runs, those over which
    /// the held errors stay the same (static sensors: none, bias, a sequence between knots):
    /// the right-hand side does not change at those instants, so the integrator steps across
    /// them; else one. With a recorder the hold ends at the next recorded sample.
    fn hold_at(&mut self, opts: &RunOptions<'_>, k: u64) -> u64 {
        let steps = self.sys.steps();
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
        hold.max(1)
    }

    /// Sample the sensors and hold the errors over [t_k, t_{k+hold}): now for the pairs that
    /// can come within R during that time; any other pair that does gets its error (from the
    /// same state at t_k) when an accepted step first brings it within R, and that step is
    /// redone. The sensing-error statistic is taken over the neighbours at t_k.
    fn sample_errors(&mut self, it: &mut Integrator<'_>, k: u64, hold: u64) {
        let sys = self.sys;
        let (n, na) = (self.n, self.na);
        let errs = &mut it.errs;
        errs.q_k.copy_from_slice(&self.q);
        errs.qd_k.copy_from_slice(&self.qd);
        self.sensor.begin_sample(k, &errs.q_k);
        errs.valid.iter_mut().for_each(|v| *v = false);
        errs.fill(&mut self.sensor, sys, hold as f64 * sys.step());
        for i in 0..na {
            for &j in self.pairs.of(i) {
                let j = j as usize;
                let e = vecops::norm(&errs.d[(i * na + j) * n..(i * na + j + 1) * n]);
                self.stats.max_sensing_error = self.stats.max_sensing_error.max(e);
            }
        }
    }

    /// The input at t_k, for the record and the input-bound statistic. (Every pair within R
    /// now is within reach, so it has its error.) Its evaluation is the next step's first stage.
    fn input_at_sample(&mut self, it: &mut Integrator<'_>, t0: f64) {
        it.restart();
        self.u.copy_from_slice(&it.rhs.u);
        self.stats.note_inputs(self.sys, &it.rhs.u, t0);
    }

    /// Integrate the hold [t_k, t_{k+hold}] step by step, each step ending at a located event
    /// (a theta switch, a velocity reversal) or where the error control puts it; false when the
    /// deadline passed inside.
    fn integrate_hold(
        &mut self,
        it: &mut Integrator<'_>,
        switches: &mut SwitchCounts,
        opts: &RunOptions<'_>,
        k: u64,
        hold: u64,
    ) -> Result<bool, SimError> {
        let ts = self.sys.step();
        let t0 = k as f64 * ts;
        let mut p = Hold {
            t0,
            t: t0,
            t_end: (k + hold) as f64 * ts,
            periods: hold,
            trials: 0,
            inner: 0,
            shortenings: 0,
            locate_iters: 0,
            h_smooth: it.h,
        };
        switches.reset();
        while p.t < p.t_end {
            p.count_trial(it.h)?;
            if p.deadline_passed(opts) {
                self.end.interrupted = Some(p.t);
                return Ok(false);
            }
            let remaining = p.t_end - p.t;
            let last = it.h >= remaining;
            let hh = if last { remaining } else { it.h };
            let err = it.try_step(hh, self.sys.tolerance());
            if err > 1.0 {
                self.reject(it, &p, hh, err)?;
                continue;
            }
            if self.late_errors(it, hh) {
                continue;
            }
            let switch_now = match self.locate_switch(it, &mut p, switches, hh) {
                ModeSwitch::Located => continue,
                ModeSwitch::AtEnd(pair) => Some(pair),
                ModeSwitch::None => None,
            };
            if self.shorten_at_reversal(it, &mut p, hh) {
                continue;
            }
            self.accept(it, &mut p, hh, last, err);
            if let Some(pair) = switch_now {
                self.apply_switch(it, switches, pair);
            }
            if p.locate_iters > 0 && (switch_now.is_some() || p.locate_iters >= MAX_LOCATE_ITERS) {
                // Back to the step size of the smooth stretch before the switch.
                it.h = it.h.max(p.h_smooth);
                p.locate_iters = 0;
            }
            let dim = self.na * self.n;
            self.q.copy_from_slice(&it.y[..dim]);
            self.qd.copy_from_slice(&it.y[dim..]);
            self.end_of_step(p.t, hh, &it.rhs.u)?;
        }
        Ok(true)
    }

    /// A step whose error is too large: try again with the step the error control proposes.
    fn reject(
        &mut self,
        it: &mut Integrator<'_>,
        p: &Hold,
        hh: f64,
        err: f64,
    ) -> Result<(), SimError> {
        self.stats.integ.rejected_steps += 1;
        it.h = hh * Dp54::factor(err);
        if it.h < 1e-14 * self.sys.step() {
            return Err(SimError::StepUnderflow {
                time: p.t,
                step: it.h,
            });
        }
        Ok(())
    }

    /// A pair without an error that came within R in this step: give it its error and redo the
    /// step (true).
    fn late_errors(&mut self, it: &mut Integrator<'_>, hh: f64) -> bool {
        let sys = self.sys;
        let errs = &mut it.errs;
        if !errs.all_valid && errs.invalid_pairs_within(sys, &it.y, &it.dp.y_new, hh) {
            self.stats.integ.late_errors += 1;
            let pairs = std::mem::take(&mut errs.pending);
            errs.fill_pairs(&mut self.sensor, sys, &pairs);
            errs.pending = pairs;
            it.rhs.set_modes(&it.y, &it.errs);
            it.dp.invalidate();
            return true;
        }
        false
    }

    /// A theta mode switches inside the step (a pair's sensed or true distance crosses R):
    /// locate the switching point, stepping to just past it (the right-hand side is smooth
    /// within each step because the modes are frozen); a chattering pair, or a point in the
    /// last 1e-6 T_s of the step, switches at the step's end.
    fn locate_switch(
        &mut self,
        it: &mut Integrator<'_>,
        p: &mut Hold,
        switches: &mut SwitchCounts,
        hh: f64,
    ) -> ModeSwitch {
        if !it.rhs.locking {
            return ModeSwitch::None;
        }
        let Some((tau, pair)) = it.rhs.first_switch(&it.y, &it.dp.y_new, &it.errs) else {
            return ModeSwitch::None;
        };
        let ts = self.sys.step();
        let chattering = switches.chattering(((p.t - p.t0) / ts) as u64, pair);
        if (1.0 - tau) * hh > 1e-6 * ts && p.locate_iters < MAX_LOCATE_ITERS && !chattering {
            if p.locate_iters == 0 {
                p.h_smooth = it.h;
            }
            p.locate_iters += 1;
            self.stats.integ.rejected_steps += 1;
            self.stats.integ.theta_switch_locations += 1;
            let h_new = (tau * hh * (1.0 + 1e-7)).max(1e-15 * ts);
            if h_new < hh {
                it.h = h_new;
                return ModeSwitch::Located;
            }
        }
        ModeSwitch::AtEnd(pair)
    }

    /// Velocity reversal inside the step: shorten it to end near the zero crossing (true).
    fn shorten_at_reversal(&mut self, it: &mut Integrator<'_>, p: &mut Hold, hh: f64) -> bool {
        let (n, na) = (self.n, self.na);
        let dim = na * n;
        let v_band = it.rhs.v_band;
        let mut h_event = f64::INFINITY;
        if p.shortenings < MAX_SHORTENINGS {
            for i in 0..na {
                let v0 = &it.y[dim + i * n..dim + (i + 1) * n];
                let v1 = &it.dp.y_new[dim + i * n..dim + (i + 1) * n];
                let p0 = vecops::norm2(v0);
                let p1 = vecops::dot(v0, v1);
                if p0.sqrt() > v_band && p1 < 0.0 {
                    h_event = h_event.min(0.999 * hh * p0 / (p0 - p1));
                }
            }
        }
        if h_event < hh {
            p.shortenings += 1;
            self.stats.integ.rejected_steps += 1;
            self.stats.integ.reversal_shortenings += 1;
            it.h = h_event.max(1e-15 * self.sys.step());
            return true;
        }
        false
    }

    /// Accept the trial step: its start becomes the previous state, the step size for the next
    /// one is proposed, and agents slow enough for theta to hold them stick.
    fn accept(&mut self, it: &mut Integrator<'_>, p: &mut Hold, hh: f64, last: bool, err: f64) {
        let dim = self.na * self.n;
        self.q_prev.copy_from_slice(&it.y[..dim]);
        self.qd_prev.copy_from_slice(&it.y[dim..]);
        it.dp.accept(&mut it.y);
        self.stats.integ.accepted_steps += 1;
        p.t = if last { p.t_end } else { p.t + hh };
        if !last {
            it.h = hh * Dp54::factor(err);
        }
        self.stick(it);
    }

    /// Filippov sticking (the last right-hand-side evaluation was at the new state): an agent
    /// within the velocity band whose theta terms can hold it (|F_i| <= f_i) stops exactly.
    fn stick(&mut self, it: &mut Integrator<'_>) {
        let (n, na) = (self.n, self.na);
        let dim = na * n;
        let rhs = &it.rhs;
        let mut snapped = false;
        for i in 0..na {
            let v = &mut it.y[dim + i * n..dim + (i + 1) * n];
            let sp = vecops::norm(v);
            if rhs.friction[i] > 0.0
                && sp > 0.0
                && sp <= rhs.v_band
                && rhs.force_norm[i] <= rhs.friction[i]
            {
                v.iter_mut().for_each(|x| *x = 0.0);
                snapped = true;
                self.stats.integ.stick_events += 1;
            }
        }
        if snapped {
            it.dp.invalidate();
        }
    }

    /// Switch the pair's mode at the accepted step's end, and evaluate the new right-hand side
    /// here: it is the next step's first stage, and its input is the one noted for this instant.
    fn apply_switch(&mut self, it: &mut Integrator<'_>, switches: &mut SwitchCounts, pair: usize) {
        if switches.count(pair) {
            self.stats.integ.theta_chatter_periods += 1;
        }
        it.restart();
        self.stats.integ.theta_switches += 1;
    }

    /// The bookkeeping of an accepted step [t - dt, t] whose end state is in (q, q_dot): a
    /// finite state, the pair pass (distances, closest approach inside, V) and the input-bound
    /// statistic for the input `u` of the last evaluation.
    pub(super) fn end_of_step(&mut self, t: f64, dt: f64, u: &[f64]) -> Result<(), SimError> {
        self.check_finite(t)?;
        self.pair_pass(t, Some(dt));
        self.stats.note_inputs(self.sys, u, t);
        Ok(())
    }
}
