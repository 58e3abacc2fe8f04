//! The objective function (17) of Section VI and its gradient bound $\beta_i$ (Property 4.2).
//!
//! ```math
//! V_i^o(q_i) = \alpha_i \left(1 - \operatorname{sech} \frac{\lVert q_i - q_i^d \rVert}{\sigma_i}
//!   \right)^{\delta_i} \tag{17}
//! ```
//!
//! It satisfies Property 4.1, $0 \le V_i^o \le \alpha_i$, by construction. Its gradient, which
//! the objective control (3) scales by $-\bar\mu_i$, is radial:
//!
//! ```math
//! \frac{\partial V_i^o}{\partial q_i} = \frac{\alpha_i \delta_i}{\sigma_i}
//!   (1 - \operatorname{sech} x)^{\delta_i - 1} \operatorname{sech} x \tanh x \,
//!   \frac{q_i - q_i^d}{\lVert q_i - q_i^d \rVert},
//! \qquad x = \frac{\lVert q_i - q_i^d \rVert}{\sigma_i},
//! ```
//!
//! so its norm depends on x only, and
//! $\beta_i = \sup_{q_i} \lVert \partial V_i^o / \partial q_i \rVert$ is the supremum of a
//! one-dimensional function. $1 - \operatorname{sech} x$ is evaluated as
//! $(1 - e^{-x})^2 / (1 + e^{-2x})$ with `expm1`, which stays accurate near the target where the
//! naive form cancels.

use crate::vecops;

/// Parameters of (17) for one agent. Constructed from a validated scenario ($\alpha > 0$,
/// $\sigma > 0$, $\delta > 1/2$ so that the gradient is continuous at the target).
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    pub alpha: f64,
    pub sigma: f64,
    pub delta: f64,
    pub target: Vec<f64>,
    /// `delta - 1` as an integer when delta is integral (powi is much cheaper than powf).
    int_exp: Option<i32>,
}

/// `(1 - sech x, sech x, tanh x)` for x >= 0, accurate for small x.
#[inline]
fn sech_terms(x: f64) -> (f64, f64, f64) {
    // One transcendental call. For small x, expm1 gives 1 - e^{-x} without cancellation; for
    // larger x, exp gives e^{-x} to full relative accuracy (1 + expm1 would lose it as e -> 0).
    let (e, one_minus_e) = if x < 0.5 {
        let em1 = (-x).exp_m1();
        (1.0 + em1, -em1)
    } else {
        let e = (-x).exp();
        (e, 1.0 - e)
    };
    let e2 = e * e;
    let den = 1.0 + e2;
    let one_minus_sech = one_minus_e * one_minus_e / den;
    let sech = 2.0 * e / den;
    let tanh = one_minus_e * (1.0 + e) / den;
    (one_minus_sech, sech, tanh)
}

impl Objective {
    pub fn new(alpha: f64, sigma: f64, delta: f64, target: Vec<f64>) -> Self {
        let dm1 = delta - 1.0;
        let int_exp = if dm1.fract() == 0.0 && dm1.abs() < 1e6 {
            Some(dm1 as i32)
        } else {
            None
        };
        Objective {
            alpha,
            sigma,
            delta,
            target,
            int_exp,
        }
    }

    #[inline]
    fn pow_dm1(&self, base: f64) -> f64 {
        match self.int_exp {
            Some(k) => base.powi(k),
            None => base.powf(self.delta - 1.0),
        }
    }

    /// $V^o(q)$, equation (17).
    pub fn value(&self, q: &[f64]) -> f64 {
        let x = vecops::dist(q, &self.target) / self.sigma;
        let (oms, _, _) = sech_terms(x);
        self.alpha * oms * self.pow_dm1(oms)
    }

    /// $\lVert \partial V^o / \partial q \rVert$ as a function of
    /// $x = \lVert q - q^d \rVert / \sigma$.
    #[inline]
    pub fn gradient_norm_at(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let (oms, sech, tanh) = sech_terms(x);
        self.alpha * self.delta / self.sigma * self.pow_dm1(oms) * sech * tanh
    }

    /// `out` $= \partial V^o / \partial q$ at q, the gradient used by the objective control (3).
    /// Zero at the target.
    #[inline]
    pub fn gradient(&self, q: &[f64], out: &mut [f64]) {
        self.value_and_gradient(q, out);
    }

    /// $V^o(q)$ (17), with its gradient written to `out`; one evaluation of the sech terms.
    #[inline(always)]
    pub fn value_and_gradient(&self, q: &[f64], out: &mut [f64]) -> f64 {
        let (target, out) = (&self.target[..q.len()], &mut out[..q.len()]);
        let mut d2 = 0.0;
        for k in 0..q.len() {
            let d = q[k] - target[k];
            out[k] = d;
            d2 += d * d;
        }
        let d = d2.sqrt();
        if d == 0.0 {
            out.iter_mut().for_each(|o| *o = 0.0);
            return 0.0;
        }
        let (oms, sech, tanh) = sech_terms(d / self.sigma);
        let p = self.pow_dm1(oms);
        let s = self.alpha * self.delta / self.sigma * p * sech * tanh / d;
        out.iter_mut().for_each(|o| *o *= s);
        self.alpha * oms * p
    }

    /// Numerical estimate of $\beta = \sup_q \lVert \partial V^o / \partial q \rVert$
    /// (Property 4.2), to a relative tolerance of about 1e-12. This is an f64 estimate for design
    /// and display; the certified enclosure is the proofs crate's job. Method: the norm is a
    /// function of $x = \lVert q - q^d \rVert / \sigma \ge 0$ that vanishes at 0 and decays like
    /// $e^{-x}$; a fine grid on $0 \le x \le x_{\max}$ ($x_{\max}$ chosen so that the tail bound
    /// $2 \alpha \delta e^{-x} / \sigma$ is below 1e-18 of the grid maximum) locates the peak, then
    /// golden-section search refines it.
    pub fn beta_estimate(&self) -> BetaEstimate {
        // sup |grad V^o| depends on (alpha, sigma, delta) only, not on the target: a crowd of
        // 1M agents with one objective shape computes it once (memoized per thread; a pure
        // function, so the cache changes no result).
        thread_local! {
            static CACHE: std::cell::RefCell<std::collections::HashMap<[u64; 3], BetaEstimate>> =
                std::cell::RefCell::new(std::collections::HashMap::new());
        }
        let key = [
            self.alpha.to_bits(),
            self.sigma.to_bits(),
            self.delta.to_bits(),
        ];
        if let Some(b) = CACHE.with(|c| c.borrow().get(&key).copied()) {
            return b;
        }
        let b = self.beta_estimate_uncached();
        CACHE.with(|c| {
            let mut c = c.borrow_mut();
            if c.len() >= 4096 {
                c.clear();
            }
            c.insert(key, b);
        });
        b
    }

    fn beta_estimate_uncached(&self) -> BetaEstimate {
        let grid = 2_000usize;
        // Tail: |grad| <= (alpha delta / sigma) * sech x <= 2 (alpha delta / sigma) e^{-x}.
        let mut x_max = 50.0f64.max(4.0 * self.delta);
        let scale = self.alpha * self.delta / self.sigma;
        let mut best = (0.0, 0.0);
        for _ in 0..4 {
            best = (0.0, 0.0);
            for k in 1..=grid {
                let x = x_max * k as f64 / grid as f64;
                let g = self.gradient_norm_at(x);
                if g > best.1 {
                    best = (x, g);
                }
            }
            let tail = 2.0 * scale * (-x_max).exp();
            if tail <= best.1 * 1e-18 {
                break;
            }
            x_max *= 2.0;
        }
        let hstep = x_max / grid as f64;
        let (mut a, mut b) = ((best.0 - hstep).max(0.0), best.0 + hstep);
        let phi = 0.5 * (5f64.sqrt() - 1.0);
        let mut c = b - phi * (b - a);
        let mut d = a + phi * (b - a);
        for _ in 0..200 {
            if (b - a) <= 1e-14 * b.max(1.0) {
                break;
            }
            if self.gradient_norm_at(c) > self.gradient_norm_at(d) {
                b = d;
            } else {
                a = c;
            }
            c = b - phi * (b - a);
            d = a + phi * (b - a);
        }
        let x = 0.5 * (a + b);
        let value = self.gradient_norm_at(x).max(best.1);
        BetaEstimate {
            value,
            argmax_distance: x * self.sigma,
            relative_tolerance: 1e-12,
        }
    }
}

/// Result of [`Objective::beta_estimate`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BetaEstimate {
    /// Estimated sup |grad V^o|.
    pub value: f64,
    /// The distance |q - q^d| at which it is attained.
    pub argmax_distance: f64,
    /// Stated relative accuracy of `value` (f64 estimate, not a certificate).
    pub relative_tolerance: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_minus_sech_is_accurate_near_zero() {
        // 1 - sech x = x^2/2 - 5x^4/24 + ...
        let x = 1e-6;
        let (oms, sech, tanh) = sech_terms(x);
        assert!((oms - x * x / 2.0).abs() <= 1e-12 * x * x);
        assert!((sech - 1.0).abs() < 1e-11);
        assert!((tanh - x).abs() < 1e-15);
    }

    #[test]
    fn gradient_matches_finite_difference() {
        let o = Objective::new(3.0, 5.0, 7.0, vec![-15.0, 15.0]);
        let q = [3.0, -4.0];
        let mut g = [0.0; 2];
        o.gradient(&q, &mut g);
        for k in 0..2 {
            let hh = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[k] += hh;
            qm[k] -= hh;
            let fd = (o.value(&qp) - o.value(&qm)) / (2.0 * hh);
            assert!((fd - g[k]).abs() < 1e-8, "{fd} vs {}", g[k]);
        }
    }

    #[test]
    fn beta_estimate_of_example_a_agents_exceeds_printed_value() {
        // Hand check (dense grid in Python, step 1e-4): 0.2355437844 for alpha=3, sigma=5, delta=7.
        let o = Objective::new(3.0, 5.0, 7.0, vec![0.0, 0.0]);
        let b = o.beta_estimate();
        assert!((b.value - 0.235_543_784_4).abs() < 1e-9, "{}", b.value);
    }
}
