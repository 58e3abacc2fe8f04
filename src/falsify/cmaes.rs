//! CMA-ES, (mu/mu_w, lambda) with cumulative step-size adaptation, rank-one and rank-mu updates,
//! as in N. Hansen, "The CMA Evolution Strategy: A Tutorial" (arXiv:1604.00772), Table 1 and
//! eqs. (39)-(47) (default parameters, no active update). Written as ask/tell so that the caller
//! evaluates a generation in parallel and draws every sample from its own counter-based stream
//! (results do not depend on the number of threads).

use crate::sensing::PairRng;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::RngCore;

/// A standard normal deviate from the stream (Box-Muller on two 53-bit uniforms).
pub fn gaussian(rng: &mut PairRng) -> f64 {
    let u = |r: &mut PairRng| ((r.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (a, b) = (u(rng), u(rng));
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

#[derive(Debug, Clone)]
pub struct Cmaes {
    n: usize,
    pub lambda: usize,
    mu: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    pub mean: DVector<f64>,
    pub sigma: f64,
    pc: DVector<f64>,
    ps: DVector<f64>,
    c: DMatrix<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    evals_at_eigen: u64,
    pub evals: u64,
    pub generation: u64,
}

impl Cmaes {
    /// The default population 4 + floor(3 ln n).
    pub fn default_lambda(n: usize) -> usize {
        4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize
    }

    /// Start at `mean` with step size `sigma`; `lambda` = None: [`Cmaes::default_lambda`].
    pub fn new(mean: DVector<f64>, sigma: f64, lambda: Option<usize>) -> Cmaes {
        let n = mean.len();
        let nf = n as f64;
        let lambda = lambda.unwrap_or(Cmaes::default_lambda(n)).max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Cmaes {
            n,
            lambda,
            mu,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean,
            sigma,
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            c: DMatrix::identity(n, n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            evals_at_eigen: 0,
            evals: 0,
            generation: 0,
        }
    }

    /// Sample k of the current generation: x = m + sigma B D z, z from stream (seed, generation, k).
    pub fn sample(&self, seed: u64, stream: usize, k: usize) -> DVector<f64> {
        let mut rng = PairRng::new(seed, self.generation, stream, k);
        let z = DVector::from_fn(self.n, |_, _| gaussian(&mut rng));
        let y = &self.b * self.d.component_mul(&z);
        &self.mean + y * self.sigma
    }

    /// Update from a generation of samples and their values (smaller is better).
    pub fn tell(&mut self, xs: &[DVector<f64>], f: &[f64]) {
        assert_eq!(xs.len(), f.len());
        let nf = self.n as f64;
        let mut order: Vec<usize> = (0..xs.len()).collect();
        order.sort_by(|&a, &b| f[a].total_cmp(&f[b]).then(a.cmp(&b)));
        let old = self.mean.clone();
        let mut mean = DVector::zeros(self.n);
        for (w, &k) in self.weights.iter().zip(&order[..self.mu]) {
            mean += &xs[k] * *w;
        }
        self.mean = mean;
        self.evals += xs.len() as u64;
        let y_w = (&self.mean - &old) / self.sigma;
        // C^{-1/2} y_w = B D^{-1} B^T y_w.
        let inv_sqrt = &self.b * self.b.tr_mul(&y_w).component_div(&self.d);
        self.ps =
            &self.ps * (1.0 - self.cs) + inv_sqrt * (self.cs * (2.0 - self.cs) * self.mueff).sqrt();
        let gen = (self.generation + 1) as f64;
        let ps_norm = self.ps.norm();
        let hsig = ps_norm / (1.0 - (1.0 - self.cs).powf(2.0 * gen)).sqrt() / self.chi_n
            < 1.4 + 2.0 / (nf + 1.0);
        let hs = if hsig { 1.0 } else { 0.0 };
        self.pc = &self.pc * (1.0 - self.cc)
            + &y_w * (hs * (self.cc * (2.0 - self.cc) * self.mueff).sqrt());
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, &k) in self.weights.iter().zip(&order[..self.mu]) {
            let y = (&xs[k] - &old) / self.sigma;
            rank_mu += &y * y.transpose() * *w;
        }
        let delta_hs = (1.0 - hs) * self.cc * (2.0 - self.cc);
        self.c = &self.c * (1.0 - self.c1 - self.cmu + self.c1 * delta_hs)
            + &self.pc * self.pc.transpose() * self.c1
            + rank_mu * self.cmu;
        self.sigma *= ((self.cs / self.damps) * (ps_norm / self.chi_n - 1.0)).exp();
        self.generation += 1;
        // Eigen decomposition every lambda / (10 n (c1 + cmu)) evaluations (O(n^2) per eval).
        let every = (self.lambda as f64 / ((self.c1 + self.cmu) * nf * 10.0)).max(1.0) as u64;
        if self.evals - self.evals_at_eigen >= every {
            self.evals_at_eigen = self.evals;
            let sym = (&self.c + self.c.transpose()) * 0.5;
            let eig = SymmetricEigen::new(sym);
            self.b = eig.eigenvectors;
            self.d = eig.eigenvalues.map(|v| v.max(1e-300).sqrt());
            self.c = &self.b * DMatrix::from_diagonal(&self.d.map(|v| v * v)) * self.b.transpose();
        }
    }

    /// The search has collapsed (step below `tol` in every direction) or is ill-conditioned.
    pub fn stalled(&self, tol: f64) -> bool {
        let dmax = self.d.max();
        let dmin = self.d.min();
        self.sigma * dmax < tol || dmax / dmin > 1e7 || !self.sigma.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn minimize(f: impl Fn(&DVector<f64>) -> f64, n: usize, gens: usize) -> f64 {
        let mut es = Cmaes::new(DVector::from_element(n, 3.0), 1.0, None);
        let mut best = f64::INFINITY;
        for _ in 0..gens {
            let xs: Vec<_> = (0..es.lambda).map(|k| es.sample(7, 0, k)).collect();
            let fs: Vec<f64> = xs.iter().map(&f).collect();
            best = fs.iter().copied().fold(best, f64::min);
            es.tell(&xs, &fs);
        }
        best
    }

    #[test]
    fn converges_on_sphere_and_ellipsoid() {
        assert!(minimize(|x| x.norm_squared(), 10, 300) < 1e-12);
        // Ill-conditioned ellipsoid (condition 1e6): needs the covariance to adapt.
        let ell = |x: &DVector<f64>| {
            x.iter()
                .enumerate()
                .map(|(i, v)| 1e6f64.powf(i as f64 / 9.0) * v * v)
                .sum::<f64>()
        };
        // Hansen's reference runs need about 6,000 evaluations to 1e-10 on this function in 10-D
        // (lambda = 10): 1,000 generations.
        assert!(minimize(ell, 10, 1000) < 1e-10);
    }

    #[test]
    fn gaussian_moments() {
        let mut rng = PairRng::new(1, 2, 3, 4);
        let xs: Vec<f64> = (0..200_000).map(|_| gaussian(&mut rng)).collect();
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(m.abs() < 0.01 && (v - 1.0).abs() < 0.01, "{m} {v}");
    }
}
