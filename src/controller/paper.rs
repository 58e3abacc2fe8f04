//! The paper's cooperative avoidance control law, equations (2)-(6), in one file, behind the
//! [`Controller`] trait.
//!
//! Agent i senses each neighbour $j \in \mathcal N_i$ at $\hat q^i_j = q_j + d_{ij}$ and applies
//!
//! ```math
//! \begin{align}
//! u_i &= u_i^o + u_i^a, \qquad \lVert u_i \rVert \le \mu_i, \tag{2} \\
//! u_i^o &= -\bar\mu_i \frac{\partial V_i^o(q_i)}{\partial q_i}, \tag{3} \\
//! u_i^a &= -\bar\mu_i \sum_{j \in \mathcal N_i}
//!     \frac{\partial V^a_{ij}(q_i, \hat q^i_j)}{\partial q_i}
//!   - \sum_{j \in \mathcal N_i} \gamma_i \, \theta_{ij}(\dot q_i, q_i, \hat q^i_j), \tag{4}
//! \end{align}
//! ```
//!
//! with the gains and the switched damping term of (4), for some $\varepsilon \in [0, 1)$,
//!
//! ```math
//! \bar\mu_i = \frac{\mu_i}{N - 1 + \varepsilon + \beta_i}, \qquad
//! \gamma_i = \varepsilon \bar\mu_i, \qquad
//! \theta_{ij} = \begin{cases}
//!   \dfrac{\dot q_i}{(N - 1) \lVert \dot q_i \rVert}
//!     & \text{if } \lVert \dot q_i \rVert > 0
//!       \text{ and } \lVert q_i - \hat q^i_j \rVert \le R, \\
//!   0 & \text{otherwise,}
//! \end{cases}
//! ```
//!
//! where $\beta_i$ bounds $\lVert \partial V_i^o / \partial q_i \rVert$ (Property 4.2). The
//! avoidance function and its gradient, with $R_\Delta = R - \Delta$ and
//! $h = \bar r + \Delta < R_\Delta$ ([`AvoidanceFunction`]):
//!
//! ```math
//! V^a_{ij}(q_i, q_j) = \begin{cases}
//!   0 & \text{if } \lVert q_i - q_j \rVert \ge R_\Delta, \\
//!   \dfrac{R_\Delta + h}{2} - \lVert q_i - q_j \rVert & \text{if } \lVert q_i - q_j \rVert < h, \\
//!   \dfrac{(\lVert q_i - q_j \rVert - R_\Delta)^2}{2 (R_\Delta - h)} & \text{otherwise,}
//! \end{cases} \tag{5}
//! ```
//!
//! ```math
//! \frac{\partial V^a_{ij}(q_i, q_j)}{\partial q_i} = \begin{cases}
//!   0 & \text{if } \lVert q_i - q_j \rVert \ge R_\Delta, \\
//!   \text{not defined} & \text{if } \lVert q_i - q_j \rVert = 0, \\
//!   -\dfrac{q_i - q_j}{\lVert q_i - q_j \rVert} & \text{if } 0 < \lVert q_i - q_j \rVert < h, \\
//!   \Bigl(1 - \dfrac{R_\Delta}{\lVert q_i - q_j \rVert}\Bigr) \dfrac{q_i - q_j}{R_\Delta - h}
//!     & \text{otherwise.}
//! \end{cases} \tag{6}
//! ```
//!
//! The gains make the bound of (2) hold by construction: the gradient (6) has norm at most 1 and
//! there are at most $N - 1$ neighbours, so
//! $\lVert u_i \rVert \le \bar\mu_i (\beta_i + N - 1) + \gamma_i = \mu_i$.
//!
//! Everything here is a function of the relative position $z = q_i - q_j$ (or its sensed
//! counterpart $\hat z = q_i - \hat q^i_j$): the gradient (6) is $s(\lVert z \rVert) z$ with the
//! scalar factor returned by [`AvoidanceFunction::gradient_factor`].

use super::{AgentView, Controller, Neighbours, Output};
use crate::model::agent::Agent;
use crate::model::agent::Gains;
use crate::model::avoidance::AvoidanceFunction;
use crate::model::objective::Objective;
use crate::vecops;

/// The group-wide part of the law: N, R, epsilon and the avoidance function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLaw {
    pub n_agents: usize,
    /// Detection radius R (theta's switching radius in (4)).
    pub big_r: f64,
    pub epsilon: f64,
    pub avoidance: AvoidanceFunction,
}

/// What [`ControlLaw::smooth_part`] reports besides the input: the number of neighbours for
/// which $\theta_{ij}$ is switched on (sensed distance at most R), and $V_i^o$.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlTerms {
    /// Number of j with $\lVert q_i - \hat q^i_j \rVert \le R$ (the theta terms of (4)).
    pub theta_count: usize,
    /// $V_i^o(q_i)$, computed alongside its gradient (the simulator's Lyapunov function needs it).
    pub objective_value: f64,
}

impl ControlLaw {
    /// Theorem 5.1: $\dot V \le 0$ under (i)-(iii).
    pub const CLAIMS_LYAPUNOV: bool = true;
    /// No neighbour: no avoidance sum, no theta (4), so u = (3).
    pub const ALONE_IS_OBJECTIVE_CONTROL: bool = true;

    /// Magnitude of the theta term of (4) for `theta_count` $= k_i$ active neighbours:
    /// $\lVert \sum_j \gamma_i \theta_{ij} \rVert = \gamma_i k_i / (N - 1)$ when
    /// $\lVert \dot q_i \rVert > 0$.
    #[inline]
    pub fn theta_magnitude(&self, gains: &Gains, theta_count: usize) -> f64 {
        gains.gamma * theta_count as f64 / (self.n_agents as f64 - 1.0)
    }

    /// Objective control (3) plus the gradient part of the avoidance control (4), written to
    /// `out`; the theta part is left to [`ControlLaw::add_theta`] (or to the simulator's Filippov
    /// treatment at $\dot q_i = 0$). `sensed_rel` yields $\hat z_j = q_i - \hat q^i_j$ for
    /// $j \in \mathcal N_i$.
    #[inline(always)]
    pub fn smooth_part<'a>(
        &self,
        gains: &Gains,
        objective: &Objective,
        q_i: &[f64],
        sensed_rel: impl Iterator<Item = &'a [f64]>,
        out: &mut [f64],
    ) -> ControlTerms {
        // (3): u^o = -mu_bar dV^o/dq_i
        let objective_value = objective.value_and_gradient(q_i, out);
        let mut theta_count = 0;
        // (4), first sum: -mu_bar sum_j dV^a(q_i, q^_j)/dq_i, with (6) = s(|z^|) z^.
        for zh in sensed_rel {
            let d = vecops::norm(zh);
            let s = self.avoidance.gradient_factor(d);
            if s != 0.0 {
                vecops::axpy(s, zh, out);
            }
            if d <= self.big_r {
                theta_count += 1;
            }
        }
        for o in out.iter_mut() {
            *o *= -gains.mu_bar;
        }
        ControlTerms {
            theta_count,
            objective_value,
        }
    }

    /// (4), second sum: $u_i \leftarrow u_i - \gamma_i \sum_j \theta_{ij}$, with
    /// $\theta_{ij} = \dot q_i / ((N - 1) \lVert \dot q_i \rVert)$ when
    /// $\lVert \dot q_i \rVert > 0$ (and 0 otherwise, as printed).
    #[inline]
    pub fn add_theta(&self, gains: &Gains, terms: ControlTerms, qd_i: &[f64], u: &mut [f64]) {
        let v = vecops::norm(qd_i);
        if v > 0.0 && terms.theta_count > 0 && gains.gamma != 0.0 {
            let c = self.theta_magnitude(gains, terms.theta_count) / v;
            vecops::axpy(-c, qd_i, u);
        }
    }

    /// The complete input (2) = (3) + (4) for agent i, as the paper states it.
    pub fn control<'a>(
        &self,
        gains: &Gains,
        objective: &Objective,
        q_i: &[f64],
        qd_i: &[f64],
        sensed_rel: impl Iterator<Item = &'a [f64]>,
        u: &mut [f64],
    ) -> ControlTerms {
        let t = self.smooth_part(gains, objective, q_i, sensed_rel, u);
        self.add_theta(gains, t, qd_i, u);
        t
    }
}

/// The paper's law as a [`Controller`]: (3) plus the gradient sum of (4) into `u`, and theta's
/// magnitude $\gamma_i k_i / (N - 1)$ declared as the Coulomb-like part, with $k_i$ the
/// neighbours whose $\theta_{ij}$ is on (sensed distance at most R; the frozen modes in the
/// continuous loop).
impl Controller for ControlLaw {
    fn name(&self) -> &str {
        "paper"
    }

    #[inline(always)]
    fn input(&self, me: &AgentView<'_>, neighbours: &Neighbours<'_>, u: &mut [f64]) -> Output {
        let a = me.agent;
        let terms = self.smooth_part(&a.gains, &a.objective, me.q, neighbours.sensed_iter(), u);
        let count = match neighbours.modes {
            Some(m) => m.iter().filter(|&&on| on).count(),
            None => terms.theta_count,
        };
        Output {
            coulomb: self.theta_magnitude(&a.gains, count),
            objective_value: Some(terms.objective_value),
        }
    }

    fn claims_lyapunov(&self) -> bool {
        Self::CLAIMS_LYAPUNOV
    }

    fn alone_is_objective_control(&self) -> bool {
        Self::ALONE_IS_OBJECTIVE_CONTROL
    }

    /// theta's neighbour count switches at R; nothing to lock when every gamma_i = 0.
    fn locks_neighbour_modes(&self, agents: &[Agent]) -> bool {
        agents.iter().any(|a| a.gains.gamma != 0.0)
    }
}

impl ControlLaw {
    /// Every agent's input (2) at a state (q, q_dot) with sensing errors `d` (N N n values,
    /// d[(i N + j) n..] = d_ij), written to `u` (N n values); neighbours: true distance <= R,
    /// theta = 0 at q_dot = 0 as printed (the fuzz target `lyapunov_rate` checks V_dot (14)
    /// with these inputs).
    pub fn inputs_with_errors(
        &self,
        agents: &[Agent],
        n: usize,
        q: &[f64],
        qd: &[f64],
        d: &[f64],
        u: &mut [f64],
    ) {
        let na = agents.len();
        let mut zh = vec![0.0; na * n];
        for i in 0..na {
            let qi = &q[i * n..(i + 1) * n];
            let qdi = &qd[i * n..(i + 1) * n];
            let a = &agents[i];
            let mut m = 0;
            for j in 0..na {
                if j == i {
                    continue;
                }
                let qj = &q[j * n..(j + 1) * n];
                if vecops::dist(qi, qj) > self.big_r {
                    continue;
                }
                let dij = &d[(i * na + j) * n..(i * na + j + 1) * n];
                for c in 0..n {
                    zh[m * n + c] = (qi[c] - qj[c]) - dij[c];
                }
                m += 1;
            }
            self.control(
                &a.gains,
                &a.objective,
                qi,
                qdi,
                zh[..m * n].chunks_exact(n),
                &mut u[i * n..(i + 1) * n],
            );
        }
    }
}
