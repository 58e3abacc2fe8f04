//! What a caller asks of a run besides the scenario: a recorder and its cadence, progress
//! reports, a verdict-only run, a deadline.

use super::Engine;
use super::Recorder;

/// Options of [`simulate_with`](super::simulate_with).
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Frames go here, every `record_every` samples (and always the last one).
    pub recorder: Option<&'a mut dyn Recorder>,
    pub record_every: u64,
    /// Called with the fraction done, about 200 times per run (at the first sample reached at
    /// or after each 1/200 of the horizon).
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// The run is for its verdict (the fuzz oracle): in the continuous loop it may end as soon
    /// as [`isolation_certificate`](super::isolation_certificate) proves that no pair can come
    /// within R before the horizon, it steps across sample instants at which the right-hand
    /// side does not change (holds of a static sensing model), and it uses windows without
    /// interaction (see the module docs of [`sim`](super)) at any N. The verdict is that of the full run; the trajectory
    /// agrees with it to integration accuracy, not bit for bit, and the statistics are those of
    /// the simulated part. Off by default: `simulate` integrates to the horizon and stops at
    /// every sample instant at which some pair may interact; only stretches without
    /// interaction (no pair within R, where the right-hand side depends neither on the sensing
    /// errors nor on t) are integrated across sample instants, in runs of up to 64 agents with
    /// a law whose lone agent gets the objective control. With a recorder, every recorded
    /// sample is a step end, so the record cadence shapes the steps: results agree across
    /// cadences to integration accuracy, not bit for bit. Inside a window the input-bound
    /// statistic and V are taken at the window's step ends, not at each sample instant.
    pub verdict_only: bool,
    /// Give up at the first sample instant after this moment (checked every 16 sample instants
    /// the loop stops at; a window or hold counts as one) with
    /// [`SimError::Interrupted`](crate::error::SimError::Interrupted): how `falsify --time-limit` bounds one long simulation.
    pub deadline: Option<std::time::Instant>,
}

/// The cadence at which `cavoid simulate` and `cavoid audit` record when they keep frames for
/// figures and write no trace (about 20 frames per simulated second, at most about 6000
/// frames). In the continuous loop every recorded sample ends a step, so a run that is to give
/// the bits of `cavoid simulate --json` records at this cadence.
pub fn figure_record_every(sys: &crate::scenario::System) -> u64 {
    let per_frame = (sys.horizon() / 6000.0).max(0.05);
    ((per_frame / sys.step()).round() as u64).max(1)
}

/// When the loops next serve the options: the next sample that can be recorded or reported, and
/// the sample instants left before the deadline is checked again.
#[derive(Default)]
pub(super) struct Cadence {
    next_record: u64,
    next_progress: u64,
    deadline_countdown: u32,
}

impl Engine<'_> {
    /// Record sample k (every `record_every` samples, and the last) and report progress about
    /// 200 times per run; true at the last sample.
    pub(super) fn at_sample(&mut self, opts: &mut RunOptions<'_>, k: u64, t: f64) -> bool {
        let steps = self.sys.steps();
        // Sample k is recorded iff it is a multiple of `record_every` (or the last). The
        // divisions run only from the next multiple after the last sample tested on (samples
        // come in increasing order), not at every sample.
        if k >= self.cadence.next_record || k == steps {
            let every = opts.record_every.max(1);
            if k.is_multiple_of(every) || k == steps {
                self.record(opts, t);
            }
            self.cadence.next_record = (k / every).saturating_add(1).saturating_mul(every);
        }
        if k == steps || self.end.overflow.is_some() {
            return true;
        }
        // The deadline and an interrupt request (crate::interrupt) every 16 sample instants.
        if self.cadence.deadline_countdown == 0 {
            self.cadence.deadline_countdown = 16;
            if crate::interrupt::requested()
                || opts
                    .deadline
                    .is_some_and(|d| std::time::Instant::now() >= d)
            {
                self.end.interrupted = Some(t);
                return true;
            }
        }
        self.cadence.deadline_countdown -= 1;
        if let Some(p) = opts.progress.as_deref_mut() {
            // At the first sample reached at or after each multiple of steps / 200 (windows
            // and holds may step over the multiple itself).
            if k >= self.cadence.next_progress {
                let stride = (steps / 200).max(1);
                p(k as f64 / steps as f64);
                self.cadence.next_progress = (k / stride).saturating_add(1).saturating_mul(stride);
            }
        }
        false
    }
}
