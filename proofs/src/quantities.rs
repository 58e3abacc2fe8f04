//! One named definition per quantity of Theorem 5.1 / Corollary 5.1, in interval arithmetic.
//!
//! The f64 twins live in the core crate (`cavoid::theory`, same names), which the fuzz crate
//! and the design synthesis use; `tests/cross_check.rs` checks that every f64 value lies within
//! rounding of its enclosure here, so the two cannot drift. Inputs are the f64 values a design
//! holds, enclosed as point intervals; every derived quantity is computed here from them, never
//! in f64 first.

use crate::bnb::pt;
use inari::Interval;

/// c(n) = 3 + 2 sqrt(n - 1), the constant of (8), (10) and condition (i).
pub fn c_n(n: usize) -> Interval {
    pt(3.0) + pt(2.0) * pt(n as f64 - 1.0).sqrt()
}

/// The largest L_bar Theorem 5.1 allows: eps / ((N - 1) Delta).
pub fn l_bar_max(epsilon: f64, n_agents: usize, delta: f64) -> Interval {
    pt(epsilon) / ((pt(n_agents as f64) - pt(1.0)) * pt(delta))
}

/// mu_bar_i = mu_i / (N - 1 + eps + beta_i), the definition under (4).
pub fn mu_bar_law_4(mu: f64, n_agents: usize, epsilon: f64, beta: f64) -> Interval {
    pt(mu) / (pt(n_agents as f64) - pt(1.0) + pt(epsilon) + pt(beta))
}

/// gamma_i = eps mu_bar_i, the definition under (4), for a stated mu_bar_i.
pub fn gamma_law_4(epsilon: f64, mu_bar: f64) -> Interval {
    pt(epsilon) * pt(mu_bar)
}

/// The smallest r of condition (i): (3 + 2 sqrt(n - 1)) / (4 L_bar) + Delta.
pub fn r_min_paper(n: usize, l_bar: Interval, delta: f64) -> Interval {
    c_n(n) / (pt(4.0) * l_bar) + pt(delta)
}

/// The smallest r of the tight route: 1 / L_bar + Delta (from 1/(r - Delta) <= L_bar).
pub fn r_min_tight(l_bar: Interval, delta: f64) -> Interval {
    l_bar.recip() + pt(delta)
}

/// Property 2.2's upper bound lambda_bar for the built-in models: m for (16); m + a n for the
/// added-mass field M(q) = m I + a w w^T, |w|^2 = sum_k cos^2(omega q_k) <= n.
pub fn lambda_max(mass: f64, added_mass: f64, n: usize) -> Interval {
    pt(mass) + pt(added_mass) * pt(n as f64)
}

/// The kinetic term of (iii) / (15) for one agent: lambda_bar_i eta_i^2 / (2 mu_bar_i).
pub fn kinetic_term(lambda_max: Interval, eta: f64, mu_bar: f64) -> Interval {
    lambda_max * pt(eta).sqr() / (pt(2.0) * pt(mu_bar))
}

/// The right side of (iii) / (15): (R_Delta + h)/2 - r - sum_i lambda_bar_i eta_i^2/(2 mu_bar_i)
/// (R_Delta = R when Delta = 0). sum_i alpha_i must be strictly below it.
pub fn alpha_budget(r_delta: Interval, h: f64, r: f64, kinetic_sum: Interval) -> Interval {
    (r_delta + pt(h)) / pt(2.0) - pt(r) - kinetic_sum
}

/// Theta dominance in the proof of Theorem 5.1: the per-pair rate (L Delta - gamma_i/(mu_bar_i
/// (N - 1))) |q_dot_i| is <= 0 iff gamma_i / mu_bar_i - (N - 1) Delta L >= 0; this is that margin.
pub fn theta_dominance_margin(
    gamma: f64,
    mu_bar: f64,
    n_agents: usize,
    delta: f64,
    l: Interval,
) -> Interval {
    pt(gamma) / pt(mu_bar) - (pt(n_agents as f64) - pt(1.0)) * pt(delta) * l
}
