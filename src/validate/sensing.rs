//! The sensing errors of a validated replay: the f64 values an f64 replay of the same run
//! produced (knots, seeded draws, a bias, an adversary's choice at the recorded state) taken as
//! exact points and each checked exactly to lie in the model's ball; a delay or a quantization
//! replayed as it is defined, on the enclosures themselves.

use super::law::pt;
use crate::scenario::System;
use crate::sensing::{SenseContext, SensingModel, Sensor};
use crate::sim::OwnedFrame;
use cavoid_proofs::exact::norm_le;
use cavoid_proofs::Verdict;
use inari::Interval;
use serde::{Deserialize, Serialize};

/// What the replay found about the sensing errors it used.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SensingCheck {
    /// The model ("none", "sequence", "adversary", ...).
    pub model: String,
    /// The radius of the ball each error was checked against: the scenario's Delta, or the
    /// model's declared bound where that is larger (a stress test).
    pub ball: Option<f64>,
    /// Point errors taken from the f64 replay.
    pub errors: u64,
    /// Errors one rounding outside the ball, pulled inside by a relative 2^-50 step (the replay
    /// then uses the pulled value, an admissible error within 1e-15 of the f64 one).
    pub pulled_in: u64,
    /// Errors not certified to have |d_ij| <= Delta (the scenario's bound); 0 means every error
    /// of the replay is admissible for Theorem 5.1. For a delay or a quantization, whose errors
    /// are enclosures, an error counts unless the whole enclosure of |d_ij| is at most Delta.
    pub above_delta: u64,
    /// Point errors still outside the ball after the pulls (the replay is then undecided).
    #[serde(default)]
    pub outside_ball: u64,
}

enum Kind {
    Point,
    Delay(usize),
    Quantization(f64),
}

/// The sensing side of a replay, advanced sample by sample.
pub(super) struct Errors<'a> {
    sys: &'a System,
    frames: &'a [OwnedFrame],
    sensor: Sensor,
    kind: Kind,
    ball: f64,
    /// Delay: the position enclosures at every sample so far.
    history: Vec<Vec<Interval>>,
    pub check: SensingCheck,
    scratch: Vec<f64>,
}

impl<'a> Errors<'a> {
    pub(super) fn new(sys: &'a System, frames: &'a [OwnedFrame]) -> Errors<'a> {
        let n = sys.n();
        let model = sys.sensing().clone();
        let declared = model.declared_bound(n);
        let ball = declared.map_or(sys.delta(), |b| b.max(sys.delta()));
        let kind = match &model {
            SensingModel::Delay { samples } => Kind::Delay(*samples),
            SensingModel::Quantization { step } => Kind::Quantization(*step),
            _ => Kind::Point,
        };
        Errors {
            sys,
            frames,
            sensor: Sensor::new(model.clone(), sys.seed(), n, sys.n_agents(), sys.step()),
            kind,
            ball,
            history: Vec::new(),
            check: SensingCheck {
                model: model_name(&model).into(),
                ball: matches!(
                    model,
                    SensingModel::None
                        | SensingModel::UniformBall { .. }
                        | SensingModel::Bias { .. }
                        | SensingModel::Sequence { .. }
                        | SensingModel::Adversary { .. }
                )
                .then_some(ball),
                ..Default::default()
            },
            scratch: vec![0.0; n],
        }
    }

    /// Sample k, with the position enclosures q at t_k. Err: the f64 replay has no frame there.
    pub(super) fn begin(&mut self, k: u64, q: &[Interval]) -> Result<(), String> {
        match self.kind {
            Kind::Delay(_) => self.history.push(q.to_vec()),
            Kind::Quantization(_) => {}
            Kind::Point => {
                let f = self
                    .frames
                    .get(k as usize)
                    .ok_or_else(|| format!("the f64 replay recorded no state at sample {k}"))?;
                self.sensor.begin_sample(k, &f.q);
            }
        }
        Ok(())
    }

    /// d_ij at the current sample (n intervals; held until the next sample), from the position
    /// enclosures q at t_k: agent i senses j at q_j + d_ij.
    pub(super) fn error(&mut self, k: u64, i: usize, j: usize, q: &[Interval]) -> Vec<Interval> {
        let n = self.sys.n();
        let qj = &q[j * n..(j + 1) * n];
        match self.kind {
            Kind::Delay(s) => {
                // d = q_j(t_{k-s}) - q_j(t_k) (the initial position before t = 0).
                let past = (k as usize).saturating_sub(s);
                let old = &self.history[past][j * n..(j + 1) * n];
                let d: Vec<Interval> = (0..n).map(|c| old[c] - qj[c]).collect();
                self.count_enclosed(&d);
                d
            }
            Kind::Quantization(step) => {
                // d = round((q_j - q_i) / step) step - (q_j - q_i), the rounding monotone.
                let qi = &q[i * n..(i + 1) * n];
                let st = pt(step);
                let d: Vec<Interval> = (0..n)
                    .map(|c| {
                        let rel = qj[c] - qi[c];
                        let w = rel / st;
                        let (lo, hi) = (w.inf().round(), w.sup().round());
                        let m = Interval::try_from((lo, hi)).unwrap_or(Interval::ENTIRE);
                        m * st - rel
                    })
                    .collect();
                self.count_enclosed(&d);
                d
            }
            Kind::Point => {
                let f = &self.frames[k as usize];
                let law = self.sys.law();
                let ctx = SenseContext {
                    n,
                    n_agents: self.sys.n_agents(),
                    q: &f.q,
                    qd: &f.qd,
                    avoidance: law.avoidance,
                    big_r: law.big_r,
                    epsilon: law.epsilon,
                };
                let d = &mut self.scratch;
                self.sensor.error(&ctx, i, j, d);
                self.check.errors += 1;
                let mut pulls = 0;
                while norm_le(d, self.ball) == Some(Verdict::Fails) && pulls < 8 {
                    d.iter_mut().for_each(|x| *x *= 1.0 - 2f64.powi(-50));
                    pulls += 1;
                }
                if pulls > 0 {
                    self.check.pulled_in += 1;
                }
                if norm_le(d, self.ball) != Some(Verdict::Holds) {
                    self.check.outside_ball += 1;
                }
                if norm_le(d, self.sys.delta()) != Some(Verdict::Holds) {
                    self.check.above_delta += 1;
                }
                d.iter().map(|&x| pt(x)).collect()
            }
        }
    }
}

impl Errors<'_> {
    /// Count an enclosed error (delay, quantization) against Delta.
    fn count_enclosed(&mut self, d: &[Interval]) {
        self.check.errors += 1;
        if !(super::ivec::norm(d).sup() <= self.sys.delta()) {
            self.check.above_delta += 1;
        }
    }
}

fn model_name(m: &SensingModel) -> &'static str {
    match m {
        SensingModel::None => "none",
        SensingModel::UniformBall { .. } => "uniform_ball",
        SensingModel::Bias { .. } => "bias",
        SensingModel::Delay { .. } => "delay",
        SensingModel::Quantization { .. } => "quantization",
        SensingModel::Sequence { .. } => "sequence",
        SensingModel::Adversary { .. } => "adversary",
        SensingModel::Custom(_) => "custom",
    }
}
