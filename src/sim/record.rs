//! What a run hands to an observer: the frames it records (state, input, V (14), pair
//! distances), the [`Recorder`] that receives them, and an in-memory trace.

use super::Engine;
use super::RunOptions;

/// One recorded instant.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    pub t: f64,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    /// The input evaluated at this state (held over the next period in sampled mode).
    pub u: &'a [f64],
    /// V(t), the Lyapunov function (14).
    pub lyapunov: f64,
    /// Distances of all unordered pairs (i < j, row-major), when per-pair statistics are kept.
    pub pair_distances: Option<&'a [f64]>,
}

/// Receives frames during a run (a CSV writer, an in-memory trace for figures, ...).
pub trait Recorder {
    fn frame(&mut self, f: &Frame<'_>);
}

/// An owned copy of a frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OwnedFrame {
    pub t: f64,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub u: Vec<f64>,
    pub lyapunov: f64,
    pub pair_distances: Vec<f64>,
}

/// Keeps every frame it is given in memory.
#[derive(Debug, Clone, Default)]
pub struct MemoryTrace {
    pub frames: Vec<OwnedFrame>,
}

impl Recorder for MemoryTrace {
    fn frame(&mut self, f: &Frame<'_>) {
        self.frames.push(OwnedFrame {
            t: f.t,
            q: f.q.to_vec(),
            qd: f.qd.to_vec(),
            u: f.u.to_vec(),
            lyapunov: f.lyapunov,
            pair_distances: f.pair_distances.map(|d| d.to_vec()).unwrap_or_default(),
        });
    }
}

impl Engine<'_> {
    /// Hand the current frame to the recorder, if there is one.
    pub(super) fn record(&mut self, opts: &mut RunOptions<'_>, t: f64) {
        if let Some(rec) = opts.recorder.as_deref_mut() {
            rec.frame(&Frame {
                t,
                q: &self.q,
                qd: &self.qd,
                u: &self.u,
                lyapunov: self.stats.lyapunov.now,
                pair_distances: if self.stats.dense {
                    Some(&self.stats.pair_dist)
                } else {
                    None
                },
            });
        }
    }
}
