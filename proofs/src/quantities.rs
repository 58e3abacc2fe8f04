//! One named definition per quantity of Theorem 5.1 / Corollary 5.1, in interval arithmetic.
//!
//! The f64 twins live in the core crate (`cavoid::theory`, same names), which the fuzz crate
//! and the design synthesis use; `tests/suite/cross_check.rs` checks that every f64 value lies within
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

/// Lemma 4.1's constants (8)-(10) and (7): [L1, L2a, L2b, L] with L1 = c(n) / (4 (r - Delta)),
/// L2a = 1/h + R_Delta sqrt(n) / (h (R_Delta - h)), L2b = 1/(R_Delta - h) + c(n) R_Delta /
/// (4 h (R_Delta - h)) and L = max(L1, min(L2a, L2b)).
pub fn lemma_4_1_paper(n: usize, r: f64, delta: f64, h: f64, r_delta: Interval) -> [Interval; 4] {
    let (rd, h) = (r_delta, pt(h));
    let sn = pt(n as f64).sqrt();
    let l1 = c_n(n) / (pt(4.0) * (pt(r) - pt(delta)));
    let l2a = h.recip() + rd * sn / (h * (rd - h));
    let l2b = (rd - h).recip() + c_n(n) * rd / (pt(4.0) * h * (rd - h));
    [l1, l2a, l2b, l1.max(l2a.min(l2b))]
}

/// The tight constant in closed form, L* = max(1/(r - Delta), 1/h, 1/(R_Delta - h)) for n >= 2
/// (1/(R_Delta - h) for n = 1).
pub fn lemma_4_1_tight(n: usize, r: f64, delta: f64, h: f64, r_delta: Interval) -> Interval {
    let a = (pt(r) - pt(delta)).recip();
    let b = pt(h).recip();
    let c = (r_delta - pt(h)).recip();
    if n >= 2 {
        a.max(b).max(c)
    } else {
        c
    }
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
