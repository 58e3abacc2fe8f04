//! A validated agent: its dynamics (1), its gains of law (3)-(4), its speed bound eta and its
//! objective (17), with where each gain came from.

use crate::model::dynamics::Dynamics;
use crate::model::objective::Objective;
use serde::Serialize;

/// Per-agent gains of (3)-(4): the input bound $\mu_i$, $\beta_i$ (Property 4.2), $\bar\mu_i$ and
/// $\gamma_i$.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Gains {
    pub mu: f64,
    pub beta: f64,
    pub mu_bar: f64,
    pub gamma: f64,
}

impl Gains {
    /// $\bar\mu = \mu / (N - 1 + \varepsilon + \beta)$, $\gamma = \varepsilon \bar\mu$ (the
    /// definitions under (4)).
    pub fn derived(mu: f64, beta: f64, n_agents: usize, epsilon: f64) -> Self {
        let mu_bar = crate::model::theory::mu_bar_law_4(mu, n_agents, epsilon, beta);
        Gains {
            mu,
            beta,
            mu_bar,
            gamma: crate::model::theory::gamma_law_4(epsilon, mu_bar),
        }
    }
}

/// Where a gain came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    Stated,
    Derived,
}

/// A validated agent.
#[derive(Debug, Clone, PartialEq)]
pub struct Agent {
    pub dynamics: Dynamics,
    pub gains: Gains,
    pub eta: f64,
    pub objective: Objective,
    pub q0: Vec<f64>,
    pub qd0: Vec<f64>,
    pub beta_origin: Origin,
    pub mu_bar_origin: Origin,
    pub gamma_origin: Origin,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mu_bar_and_gamma_reproduce_example_a_rounding() {
        let g = Gains::derived(100.0, 0.234, 4, 0.16);
        assert!((g.mu_bar - 29.46).abs() < 0.005);
        assert!((g.gamma - 4.71).abs() < 0.005);
        let g = Gains::derived(100.0, 0.15, 3, 0.0);
        assert!((g.mu_bar - 46.51).abs() < 0.005);
        assert_eq!(g.gamma, 0.0);
    }
}
