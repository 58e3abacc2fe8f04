//! Pre-selection of CMA-ES's proposals by a linear surrogate (metamodel-assisted evolution
//! strategies: M. Emmerich, A. Giotis, M. Özdemir, T. Bäck, K. Giannakoglou, "Metamodel-assisted
//! evolution strategies", PPSN VII, 2002; the linear global model of lq-CMA-ES: N. Hansen, "A
//! global surrogate assisted CMA-ES", GECCO 2019).
//!
//! Each generation CMA-ES proposes [`SCREEN_FACTOR`] x lambda candidates; a ridge regression of
//! the *ranks* of the last [`window`] simulated candidates on their coordinates predicts which
//! lambda of them are least robust, and only those are simulated. Ranks, not values, because
//! robustness spans orders of magnitude (a violation scores -1e3, the Lyapunov requirement
//! before V rises differs from 1 in the fifth decimal); the model only has to order candidates.
//! A simulation is the unit of cost; the model costs O(window d^2 + d^3) floating-point
//! operations per generation (see [`MAX_DIM`]).

use nalgebra::{DMatrix, DVector};

/// Proposals per simulated candidate. 2, not 4: with 4 the search needed fewer simulations on
/// some planted instances and more on others (hard/eps_zero_with_noise 1.2-1.4x,
/// hard/separation_below_r 1.4x, tuning seeds 301-460); with 2 none was worse beyond noise
/// (the planted-defect benchmark, `benches/results/2026-12-14-falsify-tuning.md`).
pub const SCREEN_FACTOR: usize = 2;

/// The largest search space screened (larger ones run plain CMA-ES). A fit costs
/// O(window d^2 + d^3) per generation; measured on a 2-core VM (release build,
/// a throwaway timing loop over `Linear::fit` with window 2d): 0.08 ms at d = 54, 3.4 ms at
/// 200, 36 ms at 400, 340 ms at 800, against lambda = 4 + 3 ln d simulations of one or more
/// milliseconds each at such sizes.
pub const MAX_DIM: usize = 400;

/// The number of most recent simulated candidates the model is fitted to: 2 d.
pub fn window(d: usize) -> usize {
    2 * d
}

/// A ridge regression of the ranks of simulated candidates' values on their coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    mean: DVector<f64>,
    w: DVector<f64>,
}

impl Linear {
    /// Fit to `archive` (x, f). None with fewer than 4 points, points of different lengths, or a
    /// system that cannot be solved.
    pub fn fit(archive: &[(Vec<f64>, f64)]) -> Option<Linear> {
        let m = archive.len();
        let d = archive.first()?.0.len();
        if m < 4 || archive.iter().any(|(x, _)| x.len() != d) {
            return None;
        }
        // Ranks in [0, 1) (ties in archive order), centred.
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&i, &j| archive[i].1.total_cmp(&archive[j].1).then(i.cmp(&j)));
        let mut y = DVector::zeros(m);
        for (r, &i) in order.iter().enumerate() {
            y[i] = r as f64 / m as f64;
        }
        let y = y.add_scalar(-y.mean());
        let mean = DVector::from_fn(d, |j, _| {
            archive.iter().map(|(x, _)| x[j]).sum::<f64>() / m as f64
        });
        let xc = DMatrix::from_fn(m, d, |i, j| archive[i].0[j] - mean[j]);
        // (Xc^T Xc + a I) w = Xc^T y with a = 1% of the mean variance: with m < d (early
        // generations) the system is underdetermined and the ridge picks the least-norm fit.
        let mut g = xc.tr_mul(&xc);
        let a = 1e-2 * g.trace() / d as f64 + 1e-300;
        for j in 0..d {
            g[(j, j)] += a;
        }
        let w = g.cholesky()?.solve(&xc.tr_mul(&y));
        w.iter()
            .all(|v| v.is_finite())
            .then_some(Linear { mean, w })
    }

    /// The predicted rank (centred; lower is less robust) of x.
    pub fn predict(&self, x: &[f64]) -> f64 {
        x.iter()
            .zip(self.mean.iter())
            .zip(self.w.iter())
            .map(|((v, c), wj)| (v - c) * wj)
            .sum()
    }
}

/// Indices (ascending) of the `keep` candidates of `xs` the model predicts lowest (ties: lower
/// index); without a model, the first `keep`.
pub fn select(model: Option<&Linear>, xs: &[Vec<f64>], keep: usize) -> Vec<usize> {
    let keep = keep.min(xs.len());
    let Some(model) = model else {
        return (0..keep).collect();
    };
    let mut pred: Vec<(f64, usize)> = xs
        .iter()
        .enumerate()
        .map(|(k, x)| (model.predict(x), k))
        .collect();
    pred.sort_by(|p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
    let mut pick: Vec<usize> = pred[..keep].iter().map(|p| p.1).collect();
    pick.sort_unstable();
    pick
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_descent_of_a_linear_function() {
        // f = 3 x0 - x1 on a 2-D grid: the model's ranking of new points follows f.
        let archive: Vec<(Vec<f64>, f64)> = (0..5)
            .flat_map(|i| (0..5).map(move |j| (i as f64 / 4.0, j as f64 / 4.0)))
            .map(|(a, b)| (vec![a, b], 3.0 * a - b))
            .collect();
        let xs = vec![
            vec![0.9, 0.1], // f = 2.6
            vec![0.1, 0.9], // f = -0.6 (lowest)
            vec![0.5, 0.5], // f = 1.0
            vec![0.2, 0.6], // f = 0.0 (second)
        ];
        let m = Linear::fit(&archive).unwrap();
        assert_eq!(select(Some(&m), &xs, 2), vec![1, 3]);
        assert_eq!(select(Some(&m), &xs, 1), vec![1]);
        // Its predictions order the new points as f does.
        let p: Vec<f64> = xs.iter().map(|x| m.predict(x)).collect();
        assert!(p[1] < p[3] && p[3] < p[2] && p[2] < p[0], "{p:?}");
    }

    #[test]
    fn no_screening_without_data() {
        let xs = vec![vec![0.0], vec![1.0], vec![2.0]];
        assert_eq!(Linear::fit(&[]), None);
        assert_eq!(Linear::fit(&[(vec![0.0], 1.0)]), None);
        assert_eq!(select(None, &xs, 2), vec![0, 1]);
        assert_eq!(select(None, &[], 2), Vec::<usize>::new());
        assert_eq!(select(None, &xs, 5), vec![0, 1, 2]);
    }

    #[test]
    fn robust_to_huge_values() {
        // Ranks, not values: one violation at -1e300 does not break the fit.
        let mut archive: Vec<(Vec<f64>, f64)> =
            (0..10).map(|i| (vec![i as f64 / 9.0], i as f64)).collect();
        archive[0].1 = -1e300;
        let m = Linear::fit(&archive).unwrap();
        assert_eq!(select(Some(&m), &[vec![0.8], vec![0.1]], 1), vec![1]);
    }
}
