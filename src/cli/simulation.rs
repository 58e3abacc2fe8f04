//! One simulation as `audit` and `simulate` run it: a progress bar, and a recorder that keeps
//! in memory what the figures need and streams every sample to the CSV trace.

use super::exit::{simulation_failed, Failure};
use super::figures::FIGURE_MAX_AGENTS;
use super::output;
use crate::scenario::System;
use crate::sim::{self, Frame, MemoryTrace, Recorder, RunOptions, Summary};
use std::io::IsTerminal;

/// What the figures need in memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Keep {
    /// No figure is drawn: nothing is kept (a run of 1M agents streams).
    Nothing,
    /// Only t and V, for lyapunov.svg (more than 64 agents: no trajectory figures).
    Lyapunov,
    /// Whole frames, for the trajectory and distance figures.
    Full,
}

impl Keep {
    fn for_figures(figures: bool, sys: &System) -> Keep {
        match (figures, sys.n_agents() <= FIGURE_MAX_AGENTS) {
            (false, _) => Keep::Nothing,
            (true, true) => Keep::Full,
            (true, false) => Keep::Lyapunov,
        }
    }
}

/// Records into memory every `every`-th frame (as much of it as `keep` says) and optionally all
/// frames into a CSV file.
struct Tee<'a> {
    memory: &'a mut MemoryTrace,
    keep: Keep,
    every: u64,
    count: u64,
    /// The latest frame that was not kept, so the final state always reaches the figures.
    skipped: MemoryTrace,
    csv: Option<&'a mut output::CsvTrace>,
}

impl Tee<'_> {
    fn finish(&mut self) {
        if let Some(f) = self.skipped.frames.pop() {
            self.memory.frames.push(f);
        }
    }
}

fn keep_frame(keep: Keep, into: &mut MemoryTrace, f: &Frame<'_>) {
    match keep {
        Keep::Nothing => {}
        Keep::Full => into.frame(f),
        Keep::Lyapunov => into.frames.push(sim::OwnedFrame {
            t: f.t,
            q: Vec::new(),
            qd: Vec::new(),
            u: Vec::new(),
            lyapunov: f.lyapunov,
            pair_distances: Vec::new(),
        }),
    }
}

impl Recorder for Tee<'_> {
    fn frame(&mut self, f: &Frame<'_>) {
        if self.count.is_multiple_of(self.every) {
            keep_frame(self.keep, self.memory, f);
            self.skipped.frames.clear();
        } else {
            self.skipped.frames.clear();
            keep_frame(self.keep, &mut self.skipped, f);
        }
        self.count += 1;
        if let Some(c) = self.csv.as_deref_mut() {
            c.frame(f);
        }
    }
}

/// A finished run: its summary and the frames kept for the figures.
pub(crate) struct Run {
    pub(crate) summary: Summary,
    pub(crate) frames: MemoryTrace,
}

/// Simulate `sys`, streaming every `trace_every`-th sample (and the last) into `csv` and
/// keeping what the figures need when `figures` (see [`Keep`]).
pub(crate) fn run(
    sys: &System,
    csv: Option<&mut output::CsvTrace>,
    trace_every: u64,
    figures: bool,
) -> Result<Run, Failure> {
    // Figures need about 20 frames per second of simulated time, at most ~6000 frames.
    let every_mem = sim::figure_record_every(sys);
    let mut memory = MemoryTrace::default();
    let (record_every, tee_every) = if csv.is_some() {
        let k = trace_every.max(1);
        (k, (every_mem / k).max(1))
    } else {
        (every_mem, 1)
    };
    let show = std::io::stdout().is_terminal() && std::io::stderr().is_terminal();
    let bar = if show {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let mut progress = |f: f64| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let keep = Keep::for_figures(figures, sys);
    // A recorder that keeps nothing is not attached in the sampled loop, whose steps (exact ZOH
    // steps of one period) and results do not depend on it (a frame only borrows the state, so
    // this saves little). In the continuous loop every recorded sample ends a step, so it
    // stays: `--json` and `--out` then give the same bits.
    let attach =
        csv.is_some() || keep != Keep::Nothing || sys.mode() != crate::scenario::Mode::Sampled;
    let summary = {
        let mut tee = Tee {
            memory: &mut memory,
            keep,
            every: tee_every,
            count: 0,
            skipped: MemoryTrace::default(),
            csv,
        };
        let s = sim::simulate_with(
            sys,
            RunOptions {
                recorder: if attach {
                    Some(&mut tee as &mut dyn Recorder)
                } else {
                    None
                },
                record_every,
                progress: Some(&mut progress),
                ..Default::default()
            },
        )
        .map_err(simulation_failed)?;
        tee.finish();
        s
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(Run {
        summary,
        frames: memory,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without figures nothing is kept in memory (a 1M-agent run streams); with figures for
    /// more than 64 agents only (t, V) is.
    #[test]
    fn frames_are_kept_only_as_far_as_the_figures_need_them() {
        let mut s = crate::generators::crowd(100, 2, 6.0, 1);
        s.simulation.horizon = 0.5;
        let sys = s.validate().unwrap();
        let none = run(&sys, None, 1, false).unwrap();
        assert!(none.frames.frames.is_empty());
        let v = run(&sys, None, 1, true).unwrap();
        assert!(!v.frames.frames.is_empty());
        assert!(v
            .frames
            .frames
            .iter()
            .all(|f| f.q.is_empty() && f.u.is_empty()));
        assert_eq!(
            none.summary.lyapunov.last.to_bits(),
            v.summary.lyapunov.last.to_bits()
        );
        let mut s = crate::generators::crowd(10, 2, 6.0, 1);
        s.simulation.horizon = 0.5;
        let sys = s.validate().unwrap();
        let full = run(&sys, None, 1, true).unwrap();
        assert!(full.frames.frames.iter().all(|f| f.q.len() == 20));
    }
}
