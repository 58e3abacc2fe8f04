//! One named definition per quantity of Theorem 5.1 / Corollary 5.1, in f64.
//!
//! These are the f64 twins of `cavoid_proofs::quantities` (same names, same formulas), used
//! where no interval arithmetic is available or wanted: the f64 checks of `cavoid check`
//! ([`crate::check`]), the design synthesis ([`crate::design`]) and the fuzz suite's theorem-mode
//! designs. `tests/suite/cross_check.rs` checks every one against its certified enclosure, so the
//! formulas cannot drift apart. **Values here are not certificates.**
//!
//! Theorem 5.1: consider the agents (1) under the law (2)-(6), with $\lVert d_{ij}(t) \rVert \le
//! \Delta$, $\lVert \dot q_i(0) \rVert \le \eta_i$ and $\lVert q_i(0) - q_j(0) \rVert \ge R$ for
//! all $i \ne j$. Let $\varepsilon \in [0, 1)$, $\bar L \in (0, \varepsilon / ((N - 1) \Delta)]$
//! ([`l_bar_max`]), and choose r, h and $\alpha_i$ such that
//!
//! ```math
//! \begin{align}
//! & r^\ast \le \frac{3 + 2 \sqrt{n - 1}}{4 \bar L} + \Delta \le r < R_\Delta, \tag{i} \\
//! & r < \underline h \le h \le \bar h < R_\Delta, \tag{ii} \\
//! & \sum_{i=1}^N \alpha_i < \frac{R_\Delta + h}{2} - r
//!   - \sum_{i=1}^N \frac{\bar\lambda_i \eta_i^2}{2 \bar\mu_i}, \tag{iii}
//! \end{align}
//! ```
//!
//! with $\underline h$ and $\bar h$ the closed forms of [`printed_h_bounds`] and $\bar\lambda_i$
//! the upper bound of Property 2.2. Then $\lVert q_i(t) - q_j(t) \rVert > r$ for all $i \ne j$
//! and $t \ge 0$. The printed (i) and (ii) have L in the denominators; they are read as
//! $\bar L$. Corollary 5.1 is the case $\Delta = 0$, $\varepsilon = 0$: with $r \ge r^\ast$ and
//! $h < R$, the one condition is (15), (iii) with R in place of $R_\Delta$.

/// $R_\Delta$ as the controller holds it: the largest f64 not above the real $R - \Delta$.
///
/// Rounding to nearest may land above $R - \Delta$; the proof of Theorem 5.1 needs
/// $R_\Delta + \Delta \le R$ ($\theta_{ij}$ must be on wherever (6) is nonzero, see the ledger
/// entry `theta_covers_avoidance`), so the controller rounds down. The error of the subtraction
/// is exact (Fast2Sum, $R > \Delta \ge 0$).
pub fn r_delta(big_r: f64, delta: f64) -> f64 {
    let s = big_r - delta;
    let e = (-delta) - (s - big_r);
    if e < 0.0 {
        next_down(s)
    } else {
        s
    }
}

/// The next f64 below x (x finite).
pub fn next_down(x: f64) -> f64 {
    if x == 0.0 {
        -f64::from_bits(1)
    } else if x > 0.0 {
        f64::from_bits(x.to_bits() - 1)
    } else {
        f64::from_bits(x.to_bits() + 1)
    }
}

/// The next f64 above x (x finite).
pub fn next_up(x: f64) -> f64 {
    -next_down(-x)
}

/// $c(n) = 3 + 2 \sqrt{n - 1}$, the constant of (8), (10) and condition (i).
pub fn c_n(n: usize) -> f64 {
    3.0 + 2.0 * (n as f64 - 1.0).sqrt()
}

/// $L_1 = c(n) / (4 (r - \Delta))$, Lemma 4.1's (8), the first term of (7).
pub fn l1_paper(n: usize, r: f64, delta: f64) -> f64 {
    c_n(n) / (4.0 * (r - delta))
}

/// Lemma 4.1's constants (8)-(10) and (7), returned as `[L1, L2a, L2b, L]`
/// (`cavoid_proofs::quantities::lemma_4_1_paper` in intervals):
///
/// ```math
/// \begin{align}
/// L &= \max\{L_1, \min\{L_{2a}, L_{2b}\}\}, \tag{7} \\
/// L_1 &= \frac{3 + 2 \sqrt{n - 1}}{4 (r - \Delta)}, \tag{8} \\
/// L_{2a} &= \frac{1}{h} + \frac{R_\Delta \sqrt{n}}{h (R_\Delta - h)}, \tag{9} \\
/// L_{2b} &= \frac{1}{R_\Delta - h}
///   + \frac{(3 + 2 \sqrt{n - 1}) R_\Delta}{4 h (R_\Delta - h)}. \tag{10}
/// \end{align}
/// ```
///
/// L is a Lipschitz constant of (6) in $q_j$ on $\mathcal Y = \lbrace \lVert q_i - q_j \rVert \ge
/// r - \Delta \rbrace$.
pub fn lemma_4_1_paper(n: usize, r: f64, delta: f64, h: f64, r_delta: f64) -> [f64; 4] {
    let rd = r_delta;
    let sn = (n as f64).sqrt();
    let l1 = l1_paper(n, r, delta);
    let l2a = 1.0 / h + rd * sn / (h * (rd - h));
    let l2b = 1.0 / (rd - h) + c_n(n) * rd / (4.0 * h * (rd - h));
    [l1, l2a, l2b, l1.max(l2a.min(l2b))]
}

/// $L^\ast = \max\lbrace 1/(r - \Delta), 1/h, 1/(R_\Delta - h) \rbrace$ for $n \ge 2$
/// ($1/(R_\Delta - h)$ for $n = 1$), the tight Lipschitz constant of (6) on Lemma 4.1's domain.
pub fn lemma_4_1_tight(n: usize, r: f64, delta: f64, h: f64, r_delta: f64) -> f64 {
    let c = 1.0 / (r_delta - h);
    if n >= 2 {
        (1.0 / (r - delta)).max(1.0 / h).max(c)
    } else {
        c
    }
}

/// The largest $\bar L$ Theorem 5.1 allows: $\varepsilon / ((N - 1) \Delta)$.
pub fn l_bar_max(epsilon: f64, n_agents: usize, delta: f64) -> f64 {
    epsilon / ((n_agents as f64 - 1.0) * delta)
}

/// $\bar\mu_i = \mu_i / (N - 1 + \varepsilon + \beta_i)$, the definition under (4).
pub fn mu_bar_law_4(mu: f64, n_agents: usize, epsilon: f64, beta: f64) -> f64 {
    mu / ((n_agents as f64 - 1.0) + epsilon + beta)
}

/// $\gamma_i = \varepsilon \bar\mu_i$, the definition under (4).
pub fn gamma_law_4(epsilon: f64, mu_bar: f64) -> f64 {
    epsilon * mu_bar
}

/// The smallest r of condition (i): $(3 + 2 \sqrt{n - 1}) / (4 \bar L) + \Delta$.
pub fn r_min_paper(n: usize, l_bar: f64, delta: f64) -> f64 {
    c_n(n) / (4.0 * l_bar) + delta
}

/// The smallest r of the tight route: $1 / \bar L + \Delta$ (from $1/(r - \Delta) \le \bar L$).
pub fn r_min_tight(l_bar: f64, delta: f64) -> f64 {
    1.0 / l_bar + delta
}

/// Property 2.2's $\bar\lambda$ for the built-in models: m for (16), $m + a n$ for the added-mass
/// field.
pub fn lambda_max(mass: f64, added_mass: f64, n: usize) -> f64 {
    mass + added_mass * n as f64
}

/// The kinetic term of (iii) / (15) for one agent: $\bar\lambda_i \eta_i^2 / (2 \bar\mu_i)$.
pub fn kinetic_term(lambda_max: f64, eta: f64, mu_bar: f64) -> f64 {
    lambda_max * eta * eta / (2.0 * mu_bar)
}

/// The right side of (iii) / (15):
/// $(R_\Delta + h)/2 - r - \sum_i \bar\lambda_i \eta_i^2 / (2 \bar\mu_i)$ (R in place of
/// $R_\Delta$ for (15)); $\sum_i \alpha_i$ must be strictly below it.
pub fn alpha_budget(r_delta: f64, h: f64, r: f64, kinetic_sum: f64) -> f64 {
    (r_delta + h) / 2.0 - r - kinetic_sum
}

/// $\gamma_i / \bar\mu_i - (N - 1) \Delta L$: $\ge 0$ is the theta dominance of Theorem 5.1's
/// proof, where each pair's term
/// $(L \Delta - \gamma_i / (\bar\mu_i (N - 1))) \lVert \dot q_i \rVert$ of the bound on $\dot V$
/// is at most 0.
pub fn theta_dominance_margin(gamma: f64, mu_bar: f64, n_agents: usize, delta: f64, l: f64) -> f64 {
    gamma / mu_bar - (n_agents as f64 - 1.0) * delta * l
}

/// The printed h-bounds of condition (ii), $(\underline h, \bar h)$, as the min and max over the
/// two branches (the roots of $L_{2a} = \bar L$ and $L_{2b} = \bar L$; the printed "2L" read as
/// $2 \bar L$):
///
/// ```math
/// \begin{aligned}
/// \underline h &= \min\Bigl\{ \frac{\bar L R_\Delta + 1 - \sqrt{D_a}}{2 \bar L},
///   \frac{\bar L R_\Delta - 1 - \sqrt{D_b}}{2 \bar L} \Bigr\}, \\
/// \bar h &= \max\Bigl\{ \frac{\bar L R_\Delta + 1 + \sqrt{D_a}}{2 \bar L},
///   \frac{\bar L R_\Delta - 1 + \sqrt{D_b}}{2 \bar L} \Bigr\}, \\
/// D_a &= 1 + \bar L^2 R_\Delta^2 - 2 \bar L R_\Delta (1 + 2 \sqrt{n}), \qquad
/// D_b = 1 + \bar L^2 R_\Delta^2 - \bar L R_\Delta (5 + 2 \sqrt{n - 1}).
/// \end{aligned}
/// ```
///
/// A branch whose discriminant ($D_a$ or $D_b$) is negative has no real roots and is left out;
/// None if both are.
pub fn printed_h_bounds(l_bar: f64, r_delta: f64, n: usize) -> Option<(f64, f64)> {
    let nf = n as f64;
    let x = l_bar * r_delta;
    let disc_a = 1.0 + x * x - 2.0 * x * (1.0 + 2.0 * nf.sqrt());
    let disc_b = 1.0 + x * x - x * (5.0 + 2.0 * (nf - 1.0).sqrt());
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    if disc_a >= 0.0 {
        let sa = disc_a.sqrt();
        lo = lo.min((x + 1.0 - sa) / (2.0 * l_bar));
        hi = hi.max((x + 1.0 + sa) / (2.0 * l_bar));
    }
    if disc_b >= 0.0 {
        let sb = disc_b.sqrt();
        lo = lo.min((x - 1.0 - sb) / (2.0 * l_bar));
        hi = hi.max((x - 1.0 + sb) / (2.0 * l_bar));
    }
    if lo.is_finite() && hi.is_finite() {
        Some((lo, hi))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r_delta_never_rounds_above_r_minus_delta() {
        // Example A: fl(20 - 0.15) = 19.850000000000001 lies above the real 20 - 0.15 (by
        // 1.4e-15), so the controller holds the f64 below it. The residuals are exact (Sterbenz).
        assert!(
            (-0.15) - ((20.0 - 0.15) - 20.0) < 0.0,
            "round to nearest goes up here"
        );
        assert_eq!(r_delta(20.0, 0.15), next_down(20.0 - 0.15));
        for (r, d) in [
            (20.0, 0.15),
            (1.0, 0.1),
            (10.0, 0.3),
            (3.0, 1e-17),
            (7.0, 0.0),
            (1.5, 0.75),
        ] {
            let s = r_delta(r, d);
            assert!(
                (-d) - (s - r) >= 0.0,
                "R_Delta = {s} above R - Delta for R = {r}, Delta = {d}"
            );
            assert!(
                (-d) - (next_up(s) - r) < 0.0,
                "R_Delta = {s} not the largest for R = {r}, Delta = {d}"
            );
        }
        assert_eq!(r_delta(10.0, 0.0), 10.0);
    }
}
