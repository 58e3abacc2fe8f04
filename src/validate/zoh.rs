//! The exact zero-order-hold solution of the point mass (16), enclosed: with the input u held,
//! m q'' = u - rho q', a = rho / m, over a time tau >= 0,
//!
//! ```math
//! \dot q(\tau) = e^{-a\tau} \dot q(0) + \frac{1 - e^{-a\tau}}{\rho} u, \qquad
//! q(\tau) = q(0) + \frac{1 - e^{-a\tau}}{a} \dot q(0)
//!   + \frac{a\tau - (1 - e^{-a\tau})}{\rho a} u
//! ```
//!
//! (rho = 0: q' grows by u tau / m, q by q'(0) tau + u tau^2 / (2m)). Below x = a tau = 1/2 the
//! two combinations of e^{-x} are summed as their Taylor series to x^16 with the Lagrange
//! remainder (no cancellation); above, from inari's outward-rounded exp. Because the kernels
//! are positive, the same formulas enclose the solution for any input u(s) that stays in an
//! interval box U over [0, tau] (the mean-value theorem for integrals, componentwise).

use super::law::pt;
use inari::{const_interval, Interval};

/// Coefficients of the hold over tau: v' = phi_v v + b_v u, q' = q + phi_q v + b_q u.
#[derive(Debug, Clone, Copy)]
pub(super) struct Hold {
    pub phi_v: Interval,
    pub b_v: Interval,
    pub phi_q: Interval,
    pub b_q: Interval,
}

/// 1 - e^{-x} and x - (1 - e^{-x}) for x >= 0.
fn exp_terms(x: Interval) -> (Interval, Interval) {
    let x = x.intersection(Interval::try_from((0.0, f64::INFINITY)).unwrap());
    if x.sup() < 0.5 {
        // e^{-x} = sum_{k <= K} (-x)^k / k! + R, R between 0 and (-x)^{K+1}/(K+1)! (K = 16).
        const K: i32 = 16;
        let mut term = const_interval!(1.0, 1.0);
        let mut s1 = const_interval!(0.0, 0.0); // sum_{k=1}^{K} (-x)^k/k!
        let mut s2 = const_interval!(0.0, 0.0); // sum_{k=2}^{K} (-x)^k/k!
        for k in 1..=K {
            term = term * (-x) / pt(k as f64);
            s1 += term;
            if k >= 2 {
                s2 += term;
            }
        }
        let last = x.powi(K + 1) / pt((1..=(K + 1) as u64).product::<u64>() as f64);
        // (-x)^{17} <= 0: R in [-x^17/17!, 0].
        let rem = Interval::try_from((-last.sup(), 0.0)).unwrap();
        // 1 - e^{-x} = -(s1 + R); x - (1 - e^{-x}) = s2 + R.
        (-(s1 + rem), s2 + rem)
    } else {
        let one_m_e = const_interval!(1.0, 1.0) - (-x).exp();
        (one_m_e, x - one_m_e)
    }
}

impl Hold {
    /// The hold over tau (an enclosure of the times) for mass m and damping rho.
    pub(super) fn new(mass: f64, damping: f64, tau: Interval) -> Hold {
        let (m, rho) = (pt(mass), pt(damping));
        if damping == 0.0 {
            return Hold {
                phi_v: const_interval!(1.0, 1.0),
                b_v: tau / m,
                phi_q: tau,
                b_q: tau.sqr() / (pt(2.0) * m),
            };
        }
        let a = rho / m;
        let (one_m_e, x_m) = exp_terms(a * tau);
        Hold {
            phi_v: const_interval!(1.0, 1.0) - one_m_e,
            b_v: one_m_e / rho,
            phi_q: one_m_e / a,
            b_q: x_m / (rho * a),
        }
    }

    /// Advance one agent's (q, v) (n values each) with u held (or u(s) in the box u).
    pub(super) fn apply(
        &self,
        q: &[Interval],
        v: &[Interval],
        u: &[Interval],
        q_out: &mut [Interval],
        v_out: &mut [Interval],
    ) {
        for k in 0..q.len() {
            q_out[k] = q[k] + (self.phi_q * v[k] + self.b_q * u[k]);
            v_out[k] = self.phi_v * v[k] + self.b_v * u[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::PointMass;

    #[test]
    fn the_hold_encloses_the_f64_coefficients_on_both_sides_of_the_series_switch() {
        for (m, rho, dt) in [
            (2.0, 0.2, 0.01),
            (0.5, 0.3, 1.17),
            (1.0, 0.0, 0.8),
            (3.0, 5.0, 0.9),
        ] {
            let c = PointMass {
                n: 2,
                mass: m,
                damping: rho,
            }
            .zoh_coefficients(dt);
            let h = Hold::new(m, rho, pt(dt));
            for (e, f) in [
                (h.phi_v, c.phi_v),
                (h.b_v, c.b_v),
                (h.phi_q, c.phi_q),
                (h.b_q, c.b_q),
            ] {
                // The enclosure is a few ulps wide; the f64 coefficient (whose b_q loses digits
                // to cancellation in x - (1 - e^{-x}) just above x = 1e-3) lies near it.
                assert!(
                    e.wid() <= 1e-14 * f.abs().max(1e-300),
                    "{e:?} too wide for {f}"
                );
                assert!((e.mid() - f).abs() <= 1e-9 * f.abs(), "{e:?} vs {f}");
            }
        }
    }
}
