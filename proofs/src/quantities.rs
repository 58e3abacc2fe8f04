//! One named definition per quantity of Theorem 5.1 / Corollary 5.1, in interval arithmetic.
//!
//! The f64 twins live in the core crate (`cavoid::model::theory`, same names), which the fuzz crate
//! and the design synthesis use; `tests/suite/cross_check.rs` checks that every f64 value lies within
//! rounding of its enclosure here, so the two cannot drift. Inputs are the f64 values a design
//! holds, enclosed as point intervals; every derived quantity is computed here from them, never
//! in f64 first.

use crate::bnb::pt;
use inari::Interval;

/// $c(n) = 3 + 2 \sqrt{n - 1}$, the constant of (8), (10) and condition (i).
pub fn c_n(n: usize) -> Interval {
    pt(3.0) + pt(2.0) * pt(n as f64 - 1.0).sqrt()
}

/// The largest $\bar L$ Theorem 5.1 allows: $\varepsilon / ((N - 1) \Delta)$.
pub fn l_bar_max(epsilon: f64, n_agents: usize, delta: f64) -> Interval {
    pt(epsilon) / ((pt(n_agents as f64) - pt(1.0)) * pt(delta))
}

/// $\bar\mu_i = \mu_i / (N - 1 + \varepsilon + \beta_i)$, the definition under (4).
pub fn mu_bar_law_4(mu: f64, n_agents: usize, epsilon: f64, beta: f64) -> Interval {
    pt(mu) / (pt(n_agents as f64) - pt(1.0) + pt(epsilon) + pt(beta))
}

/// $\gamma_i = \varepsilon \bar\mu_i$, the definition under (4), for a stated $\bar\mu_i$.
pub fn gamma_law_4(epsilon: f64, mu_bar: f64) -> Interval {
    pt(epsilon) * pt(mu_bar)
}

/// Lemma 4.1's constants (8)-(10) and (7), returned as `[L1, L2a, L2b, L]`:
///
/// ```math
/// \begin{align}
/// L &= \max\{L_1, \min\{L_{2a}, L_{2b}\}\}, \tag{7} \\
/// L_1 &= \frac{c(n)}{4 (r - \Delta)}, \tag{8} \\
/// L_{2a} &= \frac{1}{h} + \frac{R_\Delta \sqrt{n}}{h (R_\Delta - h)}, \tag{9} \\
/// L_{2b} &= \frac{1}{R_\Delta - h} + \frac{c(n) R_\Delta}{4 h (R_\Delta - h)}, \tag{10}
/// \end{align}
/// ```
///
/// with $c(n) = 3 + 2 \sqrt{n - 1}$ ([`c_n`]).
pub fn lemma_4_1_paper(n: usize, r: f64, delta: f64, h: f64, r_delta: Interval) -> [Interval; 4] {
    let (rd, h) = (r_delta, pt(h));
    let sn = pt(n as f64).sqrt();
    let l1 = c_n(n) / (pt(4.0) * (pt(r) - pt(delta)));
    let l2a = h.recip() + rd * sn / (h * (rd - h));
    let l2b = (rd - h).recip() + c_n(n) * rd / (pt(4.0) * h * (rd - h));
    [l1, l2a, l2b, l1.max(l2a.min(l2b))]
}

/// The tight constant in closed form,
/// $L^\ast = \max\lbrace 1/(r - \Delta), 1/h, 1/(R_\Delta - h) \rbrace$ for $n \ge 2$
/// ($1/(R_\Delta - h)$ for $n = 1$).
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

/// The smallest r of condition (i): $(3 + 2 \sqrt{n - 1}) / (4 \bar L) + \Delta$.
pub fn r_min_paper(n: usize, l_bar: Interval, delta: f64) -> Interval {
    c_n(n) / (pt(4.0) * l_bar) + pt(delta)
}

/// The smallest r of the tight route: $1 / \bar L + \Delta$ (from $1/(r - \Delta) \le \bar L$).
pub fn r_min_tight(l_bar: Interval, delta: f64) -> Interval {
    l_bar.recip() + pt(delta)
}

/// Property 2.2's upper bound $\bar\lambda$ for the built-in models: m for (16); $m + a n$ for
/// the added-mass field $M(q) = m I + a w w^T$, since
/// $\lVert w \rVert^2 = \sum_k \cos^2(\omega q_k) \le n$.
pub fn lambda_max(mass: f64, added_mass: f64, n: usize) -> Interval {
    pt(mass) + pt(added_mass) * pt(n as f64)
}

/// The kinetic term of (iii) / (15) for one agent: $\bar\lambda_i \eta_i^2 / (2 \bar\mu_i)$.
pub fn kinetic_term(lambda_max: Interval, eta: f64, mu_bar: f64) -> Interval {
    lambda_max * pt(eta).sqr() / (pt(2.0) * pt(mu_bar))
}

/// The right side of (iii) / (15),
///
/// ```math
/// \frac{R_\Delta + h}{2} - r - \sum_{i=1}^N \frac{\bar\lambda_i \eta_i^2}{2 \bar\mu_i}
/// ```
///
/// ($R_\Delta = R$ when $\Delta = 0$). $\sum_i \alpha_i$ must be strictly below it.
pub fn alpha_budget(r_delta: Interval, h: f64, r: f64, kinetic_sum: Interval) -> Interval {
    (r_delta + pt(h)) / pt(2.0) - pt(r) - kinetic_sum
}

/// Theta dominance in the proof of Theorem 5.1: the per-pair rate
/// $(L \Delta - \gamma_i / (\bar\mu_i (N - 1))) \lVert \dot q_i \rVert$ is at most 0 iff
/// $\gamma_i / \bar\mu_i - (N - 1) \Delta L \ge 0$; this is that margin.
pub fn theta_dominance_margin(
    gamma: f64,
    mu_bar: f64,
    n_agents: usize,
    delta: f64,
    l: Interval,
) -> Interval {
    pt(gamma) / pt(mu_bar) - (pt(n_agents as f64) - pt(1.0)) * pt(delta) * l
}
