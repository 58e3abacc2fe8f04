//! Sensing-error models: agent i senses agent j at $\hat q^i_j(t) = q_j(t) + d_{ij}(t)$ with
//! $\|d_{ij}(t)\| \le \Delta$ (Section II). Every model produces $d_{ij}$ at the sensing sample
//! instants $t_k = k\,T_s$ from the state at $t_k$; the error is held until the next sample.
//!
//! Each model declares the largest error it can produce ([`SensingModel::declared_bound`]);
//! scenario validation rejects a model whose bound exceeds the scenario's Delta unless the
//! scenario opts into it (a stress test). The delay model has no a-priori bound: the simulator
//! reports the largest error every model actually produced.
//!
//! Random models use a counter-based generator keyed by (seed, k, i, j), so the error of a pair
//! at a sample does not depend on the order in which pairs are visited, on the neighbour
//! search, or on threads: same scenario and seed give bit-identical runs.

use crate::model::avoidance::AvoidanceFunction;
use crate::vecops;
use rand::{Rng, RngCore};

/// The closed-loop worst-case adversaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Adversary {
    /// d_ij = radius * (q_j - q_i)/|q_j - q_i|: every neighbour looks `radius` farther away,
    /// which weakens the repulsion (6) as much as a bounded error can along the line of sight.
    Farther,
    /// d_ij on the sphere |d| = radius that maximizes agent i's pair term of the Lyapunov rate
    /// in the proof of Theorem 5.1:
    /// (dV^a(q_i,q_j)/dq_i - dV^a(q_i,q^_j)/dq_i) q_dot_i - (eps/(N-1)) |q_dot_i| [theta_ij on].
    /// Maximized over a fixed set of directions followed by a deterministic pattern search.
    LyapunovAscent,
}

/// A sensing-error model (validated form; see `scenario::SensingSpec` for the JSON).
#[derive(Debug, Clone, PartialEq)]
pub enum SensingModel {
    /// d = 0.
    None,
    /// d uniform in the ball of the given radius, redrawn every sample (Section VI.A).
    UniformBall { radius: f64 },
    /// The same constant vector for every measurement (a calibration offset).
    Bias { vector: Vec<f64> },
    /// q^_j(t_k) = q_j(t_{k - samples}); before t = 0 the initial position is used.
    Delay { samples: usize },
    /// The relative position q_j - q_i is rounded componentwise to multiples of `step`:
    /// |d| <= step sqrt(n) / 2.
    Quantization { step: f64 },
    /// Piecewise-constant errors: `values[((i * N + j) * knots + m) * n ..]` holds d_ij on
    /// [m * period, (m + 1) * period); the last knot is held after the end.
    Sequence {
        period: f64,
        knots: usize,
        values: Vec<f64>,
    },
    /// A closed-loop adversary with errors on the sphere of the given radius.
    Adversary { kind: Adversary, radius: f64 },
    /// An error model of your own (not selectable from JSON).
    Custom(CustomModel),
}

/// A sensing-error model of your own: d_ij at each sample, with its declared bound.
///
/// The simulator calls [`ErrorModel::error`] at the sample instants t_k = k T_s for the pairs
/// that may be within R (the error is held until the next sample, as for the built-in models),
/// so it must be a deterministic function of its arguments (derive randomness from the sample
/// index and the pair, e.g. with [`PairRng`]).
pub trait ErrorModel: Send + Sync + std::fmt::Debug {
    /// A short name.
    fn name(&self) -> &str;
    /// The largest |d_ij| the model can produce in dimension n, if it knows one. `certify`
    /// treats it as the model's claim, not as a checked fact (the sensing hypothesis is then
    /// undecided).
    fn declared_bound(&self, n: usize) -> Option<f64>;
    /// d_ij at sample k (the sensed position of j seen by i is q_j + d_ij), written to `out`.
    fn error(&self, k: u64, ctx: &SenseContext, i: usize, j: usize, out: &mut [f64]);
}

/// A user's [`ErrorModel`] (compared by identity).
#[derive(Debug, Clone)]
pub struct CustomModel(pub std::sync::Arc<dyn ErrorModel>);

impl PartialEq for CustomModel {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl SensingModel {
    /// The largest |d_ij| the model can produce in dimension n, if known a priori.
    pub fn declared_bound(&self, n: usize) -> Option<f64> {
        match self {
            SensingModel::None => Some(0.0),
            SensingModel::UniformBall { radius } => Some(*radius),
            SensingModel::Bias { vector } => Some(vecops::norm(vector)),
            SensingModel::Delay { samples } => {
                if *samples == 0 {
                    Some(0.0)
                } else {
                    None
                }
            }
            SensingModel::Quantization { step } => Some(step * (n as f64).sqrt() / 2.0),
            SensingModel::Sequence { values, .. } => {
                Some(values.chunks(n).map(vecops::norm).fold(0.0, f64::max))
            }
            SensingModel::Adversary { radius, .. } => Some(*radius),
            SensingModel::Custom(m) => m.0.declared_bound(n),
        }
    }
}

/// What a closed-loop model may look at when it picks an error.
pub struct SenseContext<'a> {
    pub n: usize,
    pub n_agents: usize,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub avoidance: AvoidanceFunction,
    pub big_r: f64,
    pub epsilon: f64,
}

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

/// SplitMix64 finalizer.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A small counter-based random stream: SplitMix64 started from a hash of (seed, k, i, j).
#[derive(Debug, Clone)]
pub struct PairRng {
    state: u64,
}

impl PairRng {
    #[inline]
    pub fn new(seed: u64, k: u64, i: usize, j: usize) -> Self {
        let s = mix64(seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x6a09_e667_f3bc_c909);
        PairRng {
            state: mix64(s ^ ((i as u64) << 32 | j as u64)),
        }
    }
}

impl RngCore for PairRng {
    #[inline]
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }
    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.state)
    }
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        for chunk in dst.chunks_mut(8) {
            let v = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
    }
}

/// A point uniformly distributed in the ball of radius `radius` in R^n.
/// n <= 3: rejection from the cube (acceptance pi/4 resp. pi/6); larger n: Gaussian direction
/// (Box-Muller) and radius U^{1/n}.
#[inline]
pub fn uniform_in_ball(rng: &mut impl Rng, radius: f64, out: &mut [f64]) {
    let n = out.len();
    if n <= 3 {
        loop {
            let mut s = 0.0;
            for o in out.iter_mut() {
                let x = 2.0 * rng.random::<f64>() - 1.0;
                *o = x;
                s += x * x;
            }
            if s <= 1.0 {
                break;
            }
        }
        out.iter_mut().for_each(|o| *o *= radius);
    } else {
        let mut s = 0.0;
        let mut k = 0;
        while k < n {
            let u1 = 1.0 - rng.random::<f64>(); // (0, 1]
            let u2 = rng.random::<f64>();
            let rr = (-2.0 * u1.ln()).sqrt();
            let (sn, cs) = (std::f64::consts::TAU * u2).sin_cos();
            out[k] = rr * cs;
            s += out[k] * out[k];
            if k + 1 < n {
                out[k + 1] = rr * sn;
                s += out[k + 1] * out[k + 1];
            }
            k += 2;
        }
        let rad =
            radius * rng.random::<f64>().powf(1.0 / n as f64) / s.sqrt().max(f64::MIN_POSITIVE);
        out.iter_mut().for_each(|o| *o *= rad);
    }
}

/// Deterministic unit directions: 64 angles for n = 2, a 128-point Fibonacci sphere for n = 3,
/// +-e_k and the 2^n diagonals (capped) otherwise.
fn direction_set(n: usize) -> Vec<f64> {
    let mut v = Vec::new();
    match n {
        1 => v.extend_from_slice(&[1.0, -1.0]),
        2 => {
            for k in 0..64 {
                let a = std::f64::consts::TAU * k as f64 / 64.0;
                v.extend_from_slice(&[a.cos(), a.sin()]);
            }
        }
        3 => {
            let m = 128;
            let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            for k in 0..m {
                let y = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
                let rr = (1.0 - y * y).sqrt();
                let th = golden * k as f64;
                v.extend_from_slice(&[rr * th.cos(), y, rr * th.sin()]);
            }
        }
        _ => {
            for k in 0..n {
                for s in [1.0, -1.0] {
                    let mut e = vec![0.0; n];
                    e[k] = s;
                    v.extend_from_slice(&e);
                }
            }
            let diag = (1usize << n.min(8)).min(256);
            let inv = 1.0 / (n as f64).sqrt();
            for b in 0..diag {
                for k in 0..n {
                    v.push(if (b >> (k % 8)) & 1 == 1 { inv } else { -inv });
                }
            }
        }
    }
    v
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

/// The `lyapunov_ascent` search of [`Sensor::adversary`] for dimension N (see there); writes
/// `out` and returns true.
fn ascent_fixed<const N: usize>(
    directions: &[f64],
    z: &[f64],
    qdi: &[f64],
    radius: f64,
    theta_w: f64,
    ctx: &SenseContext,
    out: &mut [f64],
) -> bool {
    let (Ok(z), Ok(qdi)) = (<[f64; N]>::try_from(z), <[f64; N]>::try_from(qdi)) else {
        return false;
    };
    let (avoidance, big_r) = (ctx.avoidance, ctx.big_r);
    let score = |dir: &[f64; N]| -> f64 {
        let mut zz2 = 0.0;
        let mut gq = 0.0;
        for k in 0..N {
            let zk = z[k] - radius * dir[k];
            zz2 += zk * zk;
            gq += zk * qdi[k];
        }
        let d = zz2.sqrt();
        let s = avoidance.gradient_factor(d);
        let theta = if d <= big_r { theta_w } else { 0.0 };
        -s * gq - theta
    };
    let mut best = f64::NEG_INFINITY;
    let mut bdir = [0.0f64; N];
    for dir in directions.chunks_exact(N) {
        let Ok(dir) = <[f64; N]>::try_from(dir) else {
            return false;
        };
        let s = score(&dir);
        if s > best {
            best = s;
            bdir = dir;
        }
    }
    let mut step = 0.1;
    for _ in 0..12 {
        let mut improved = false;
        for k in 0..N {
            for sgn in [1.0, -1.0] {
                let mut trial = bdir;
                trial[k] += sgn * step;
                let mut nt2 = 0.0;
                for t in &trial {
                    nt2 += t * t;
                }
                let nt = nt2.sqrt();
                trial.iter_mut().for_each(|t| *t /= nt);
                let s = score(&trial);
                if s > best {
                    best = s;
                    bdir = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    for k in 0..N {
        out[k] = radius * bdir[k];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn uniform_ball_stays_in_ball_and_fills_it() {
        for n in 1..=5 {
            let mut inside_half = 0;
            let m = 20_000;
            for k in 0..m {
                let mut rng = PairRng::new(7, k, 1, 2);
                let mut d = vec![0.0; n];
                uniform_in_ball(&mut rng, 0.15, &mut d);
                let r = vecops::norm(&d);
                assert!(r <= 0.15 * (1.0 + 1e-15));
                if r <= 0.075 {
                    inside_half += 1;
                }
            }
            // P(|d| <= R/2) = 2^-n for a uniform distribution in the ball.
            let p = inside_half as f64 / m as f64;
            let expect = 0.5f64.powi(n as i32);
            assert!((p - expect).abs() < 0.02, "n={n}: {p} vs {expect}");
        }
    }

    #[test]
    fn pair_rng_is_a_pure_function_of_its_key() {
        let a: Vec<u64> = (0..4)
            .map(|_| PairRng::new(1, 2, 3, 4).next_u64())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(
            PairRng::new(1, 2, 3, 4).next_u64(),
            PairRng::new(1, 2, 4, 3).next_u64()
        );
    }
}
