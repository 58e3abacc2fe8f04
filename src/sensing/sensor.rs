//! The runtime state of a sensing model over one run (the delay's history, the adversary's
//! direction set, the sample counter) and d_ij at each sample.

use super::adversary::{ascent_fixed, direction_set, Adversary};
use super::rng::{uniform_in_ball, PairRng};
use super::{SenseContext, SensingModel};
use crate::vecops;

/// Runtime state of a sensing model (history for the delay model, direction sets for the
/// adversary). Created once per run; [`Sensor::begin_sample`] is called at every sample.
#[derive(Debug, Clone)]
pub struct Sensor {
    model: SensingModel,
    seed: u64,
    n: usize,
    /// Delay: ring buffer of (samples + 1) position snapshots.
    history: Vec<f64>,
    history_len: usize,
    sample: u64,
    /// Adversary: unit directions to try.
    directions: Vec<f64>,
    period_samples: f64,
    scratch: Vec<f64>,
}

impl Sensor {
    pub fn new(model: SensingModel, seed: u64, n: usize, n_agents: usize, step: f64) -> Self {
        let (history, history_len) = match &model {
            SensingModel::Delay { samples } => {
                (vec![0.0; (samples + 1) * n_agents * n], samples + 1)
            }
            _ => (Vec::new(), 0),
        };
        let directions = match &model {
            SensingModel::Adversary { .. } => direction_set(n),
            _ => Vec::new(),
        };
        let period_samples = match &model {
            SensingModel::Sequence { period, .. } => period / step,
            _ => 1.0,
        };
        Sensor {
            model,
            seed,
            n,
            history,
            history_len,
            sample: 0,
            directions,
            period_samples,
            scratch: vec![0.0; 3 * n],
        }
    }

    pub fn model(&self) -> &SensingModel {
        &self.model
    }

    /// Called at every sample instant t_k = k T_s with the true positions.
    /// True when an error depends on earlier samples (a delay): the simulator must then hand
    /// [`Sensor::begin_sample`] the state at every sample instant.
    pub fn has_memory(&self) -> bool {
        self.history_len > 0
    }

    /// The last sample k' >= k whose errors are those of sample k for every pair, whatever the
    /// state: k itself for state-dependent or random models, u64::MAX for constant ones, the last
    /// sample of the current knot for a sequence.
    pub fn unchanged_through(&self, k: u64) -> u64 {
        match &self.model {
            SensingModel::None | SensingModel::Bias { .. } => u64::MAX,
            SensingModel::Sequence { knots, .. } => {
                let knot =
                    |s: u64| ((s as f64 / self.period_samples).floor() as usize).min(knots - 1);
                let m = knot(k);
                if m + 1 >= *knots {
                    return u64::MAX;
                }
                // First sample of the next knot: a guess from the period, then the exact test.
                let mut next = (((m + 1) as f64) * self.period_samples)
                    .ceil()
                    .max(k as f64 + 1.0) as u64;
                while next > k + 1 && knot(next - 1) != m {
                    next -= 1;
                }
                while knot(next) == m {
                    next += 1;
                }
                next - 1
            }
            _ => k,
        }
    }

    pub fn begin_sample(&mut self, k: u64, q: &[f64]) {
        self.sample = k;
        if self.history_len > 0 {
            let slot = (k as usize) % self.history_len;
            let len = q.len();
            if k == 0 {
                for s in 0..self.history_len {
                    self.history[s * len..(s + 1) * len].copy_from_slice(q);
                }
            } else {
                self.history[slot * len..(slot + 1) * len].copy_from_slice(q);
            }
        }
    }

    /// d_ij at the current sample, written to `out` (length n).
    #[inline]
    pub fn error(&mut self, ctx: &SenseContext, i: usize, j: usize, out: &mut [f64]) {
        let n = self.n;
        match &self.model {
            SensingModel::None => out.iter_mut().for_each(|o| *o = 0.0),
            SensingModel::UniformBall { radius } => {
                let mut rng = PairRng::new(self.seed, self.sample, i, j);
                uniform_in_ball(&mut rng, *radius, out);
            }
            SensingModel::Bias { vector } => out.copy_from_slice(vector),
            SensingModel::Delay { samples } => {
                let len = ctx.q.len();
                let k = self.sample as usize;
                let past = k.saturating_sub(*samples) % self.history_len;
                let old = &self.history[past * len + j * n..past * len + (j + 1) * n];
                vecops::sub(old, &ctx.q[j * n..(j + 1) * n], out);
            }
            SensingModel::Quantization { step } => {
                let qi = &ctx.q[i * n..(i + 1) * n];
                let qj = &ctx.q[j * n..(j + 1) * n];
                for k in 0..n {
                    let rel = qj[k] - qi[k];
                    out[k] = (rel / step).round() * step - rel;
                }
            }
            SensingModel::Sequence { knots, values, .. } => {
                let m =
                    ((self.sample as f64 / self.period_samples).floor() as usize).min(knots - 1);
                let base = ((i * ctx.n_agents + j) * knots + m) * n;
                out.copy_from_slice(&values[base..base + n]);
            }
            SensingModel::Adversary { kind, radius } => {
                self.adversary(*kind, *radius, ctx, i, j, out, true)
            }
            SensingModel::Custom(m) => m.0.error(self.sample, ctx, i, j, out),
        }
    }

    /// `fixed`: use the fixed-size search for n = 2, 3 (always, except in the test that compares
    /// it with the slice search).
    #[allow(clippy::too_many_arguments)]
    fn adversary(
        &mut self,
        kind: Adversary,
        radius: f64,
        ctx: &SenseContext,
        i: usize,
        j: usize,
        out: &mut [f64],
        fixed: bool,
    ) {
        let n = self.n;
        let qi = &ctx.q[i * n..(i + 1) * n];
        let qj = &ctx.q[j * n..(j + 1) * n];
        let qdi = &ctx.qd[i * n..(i + 1) * n];
        // Scratch: z = q_i - q_j (the sensed relative position is z - d), best and trial directions.
        let (z, rest) = self.scratch.split_at_mut(n);
        let (bdir, trial) = rest.split_at_mut(n);
        vecops::sub(qi, qj, z);
        let dz = vecops::norm(z);
        match kind {
            Adversary::Farther => {
                if dz == 0.0 {
                    out.iter_mut().for_each(|o| *o = 0.0);
                } else {
                    // along q_j - q_i = -z
                    for k in 0..n {
                        out[k] = -radius * z[k] / dz;
                    }
                }
            }
            Adversary::LyapunovAscent => {
                // Every trial direction d (|d| = radius) leaves the sensed distance |z - d| >=
                // |z| - radius > R > R_Delta: no avoidance and no theta term, so every score is 0
                // and the search below keeps its first direction. Skip it (same result).
                if dz - radius * (1.0 + 1e-9) > ctx.big_r * (1.0 + 1e-9) {
                    for k in 0..n {
                        out[k] = radius * self.directions[k];
                    }
                    return;
                }
                let speed = vecops::norm(qdi);
                let theta_w = ctx.epsilon / (ctx.n_agents as f64 - 1.0) * speed;
                // The same search on fixed-size arrays for n = 2, 3 (bit-identical: the same
                // operations in the same order, without the slices' memory traffic).
                let fixed = match n {
                    _ if !fixed => false,
                    2 => ascent_fixed::<2>(&self.directions, z, qdi, radius, theta_w, ctx, out),
                    3 => ascent_fixed::<3>(&self.directions, z, qdi, radius, theta_w, ctx, out),
                    _ => false,
                };
                if fixed {
                    return;
                }
                // score(d) = -grad V^a(z - d) . q_dot_i - theta_w [ |z - d| <= R ]
                let z: &[f64] = z;
                let score = |dir: &[f64]| -> f64 {
                    let mut zz2 = 0.0;
                    let mut gq = 0.0;
                    for k in 0..n {
                        let zk = z[k] - radius * dir[k];
                        zz2 += zk * zk;
                        gq += zk * qdi[k];
                    }
                    let d = zz2.sqrt();
                    let s = ctx.avoidance.gradient_factor(d);
                    let theta = if d <= ctx.big_r { theta_w } else { 0.0 };
                    -s * gq - theta
                };
                let mut best = f64::NEG_INFINITY;
                for dir in self.directions.chunks(n) {
                    let s = score(dir);
                    if s > best {
                        best = s;
                        bdir.copy_from_slice(dir);
                    }
                }
                // Deterministic pattern search on the sphere around the best direction.
                let mut step = 0.1;
                for _ in 0..12 {
                    let mut improved = false;
                    for k in 0..n {
                        for sgn in [1.0, -1.0] {
                            trial.copy_from_slice(bdir);
                            trial[k] += sgn * step;
                            let nt = vecops::norm(trial);
                            trial.iter_mut().for_each(|t| *t /= nt);
                            let s = score(trial);
                            if s > best {
                                best = s;
                                bdir.copy_from_slice(trial);
                                improved = true;
                            }
                        }
                    }
                    if !improved {
                        step *= 0.5;
                    }
                }
                for k in 0..n {
                    out[k] = radius * bdir[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensing::{PairRng, SenseContext};
    use rand::RngCore;

    /// The fixed-size search gives the slice search's result bit for bit.
    #[test]
    fn ascent_fixed_matches_the_general_search() {
        use crate::model::avoidance::AvoidanceFunction;
        for n in [2usize, 3] {
            for k in 0..300u64 {
                let mut rng = PairRng::new(5, k, n, 0);
                let mut v = vec![0.0; 4 * n];
                for x in v.iter_mut() {
                    *x = (rng.next_u64() as f64 / u64::MAX as f64 - 0.5) * 12.0;
                }
                let q = v[..2 * n].to_vec();
                let qd = v[2 * n..].to_vec();
                let ctx = SenseContext {
                    n,
                    n_agents: 2,
                    q: &q,
                    qd: &qd,
                    avoidance: AvoidanceFunction::new(1.5, 4.8),
                    big_r: 5.0,
                    epsilon: 0.6,
                };
                let model = SensingModel::Adversary {
                    kind: Adversary::LyapunovAscent,
                    radius: 0.2,
                };
                let mut s = Sensor::new(model, 1, n, 2, 0.01);
                let mut fast = vec![0.0; n];
                s.error(&ctx, 0, 1, &mut fast);
                // The slice search, with the fixed-size path switched off.
                let mut slow = vec![0.0; n];
                s.adversary(Adversary::LyapunovAscent, 0.2, &ctx, 0, 1, &mut slow, false);
                assert_eq!(
                    fast.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    slow.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    "n = {n}, k = {k}"
                );
            }
        }
    }
}
