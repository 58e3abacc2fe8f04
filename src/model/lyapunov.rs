//! The Lyapunov function (14) and its rate along the continuous closed loop, as in the proof of
//! Theorem 5.1.
//!
//! ```math
//! V = \frac{1}{2} \sum_{i=1}^N \sum_{j \in \mathcal N_i} V^a_{ij}(q_i, q_j)
//!   + \sum_{i=1}^N V_i^o(q_i)
//!   + \frac{1}{2} \sum_{i=1}^N \frac{1}{\bar\mu_i} \dot q_i^T M_i(q_i) \dot q_i \tag{14}
//! ```
//!
//! $V^a_{ij} = V^a_{ji}$ (one h and one $R_\Delta$ for the group), so the first sum is
//! $\sum_{i < j} V^a_{ij}$. The simulator sums $V^a$ over the pairs its pair pass visits (only
//! pairs within $R_\Delta$ have a term) and takes the $V_i^o$ from the control pass where the law
//! evaluates (17) anyway; [`value`] adds the kinetic part and the two sums in one fixed order.
//!
//! With Property 2.1 ($\dot M_i = C_i + C_i^T$) the dynamics (1), with the dissipation of (16),
//! give $\frac{d}{dt} \bigl( \frac{1}{2} \dot q_i^T M_i \dot q_i \bigr) =
//! \dot q_i^T (u_i - \rho_i \dot q_i)$, so
//!
//! ```math
//! \dot V = \sum_{i=1}^N \dot q_i^T \Bigl( \sum_{j \in \mathcal N_i}
//!   \frac{\partial V^a_{ij}(q_i, q_j)}{\partial q_i} + \frac{\partial V_i^o(q_i)}{\partial q_i}
//!   + \frac{u_i - \rho_i \dot q_i}{\bar\mu_i} \Bigr),
//! ```
//!
//! where $u_i$ is the input the controller actually applies (with the sensed positions
//! $\hat q^i_j$) and the first sum uses the symmetry $V^a_{ij} = V^a_{ji}$. With the law (2)-(6)
//! and Lemma 4.1's Lipschitz constant L, the proof bounds it by
//!
//! ```math
//! \dot V \le \sum_{i=1}^N \sum_{j \in \mathcal N_i}
//!   \Bigl( L \Delta - \frac{\gamma_i}{\bar\mu_i (N - 1)} \Bigr) \lVert \dot q_i \rVert
//!   - \sum_{i=1}^N \frac{\rho_i}{\bar\mu_i} \lVert \dot q_i \rVert^2,
//! ```
//!
//! which is at most 0 under (i)-(ii), where $L \le \bar L \le \varepsilon / ((N - 1) \Delta)$
//! and $\gamma_i / \bar\mu_i = \varepsilon$.

use crate::model::agent::Agent;
use crate::model::avoidance::AvoidanceFunction;
use crate::vecops;

/// V (14) at $(q, \dot q)$ from its avoidance part `avoidance_sum` $= \sum_{i<j} V^a_{ij}$ and its
/// objective part `objective_sum` $= \sum_i V_i^o(q_i)$, summed in this order:
/// $\bigl(\sum V^a + \sum_i \dot q_i^T M_i \dot q_i / (2 \bar\mu_i)\bigr) + \sum V^o$.
#[inline]
pub fn value(
    n: usize,
    agents: &[Agent],
    q: &[f64],
    qd: &[f64],
    avoidance_sum: f64,
    objective_sum: f64,
) -> f64 {
    let mut v = avoidance_sum;
    for (i, a) in agents.iter().enumerate() {
        let r = i * n..(i + 1) * n;
        v += a.dynamics.kinetic_energy(&q[r.clone()], &qd[r]) / a.gains.mu_bar;
    }
    v + objective_sum
}

/// The objective part of V (14): $\sum_i V_i^o(q_i)$, with $V_i^o$ the objective function (17).
#[inline]
pub fn objective_sum(n: usize, agents: &[Agent], q: &[f64]) -> f64 {
    agents
        .iter()
        .enumerate()
        .map(|(i, a)| a.objective.value(&q[i * n..(i + 1) * n]))
        .sum()
}

/// The first agent whose own terms of V (14), $\dot q_i^T M_i \dot q_i / (2 \bar\mu_i)$ or
/// $V_i^o$, are not finite at $(q, \dot q)$ (None: only the avoidance part can have left f64).
pub fn nonfinite_agent_term(n: usize, agents: &[Agent], q: &[f64], qd: &[f64]) -> Option<usize> {
    agents.iter().enumerate().position(|(i, a)| {
        let (q, qd) = (&q[i * n..(i + 1) * n], &qd[i * n..(i + 1) * n]);
        !(a.dynamics.kinetic_energy(q, qd) / a.gains.mu_bar).is_finite()
            || !a.objective.value(q).is_finite()
    })
}

/// $\dot V$ at a state $(q, \dot q)$ of agents in dimension n whose inputs are `u` (N n values,
/// the inputs the controller applies, with the sensed positions); the avoidance terms of the
/// pairs within the detection radius `big_r` (true distance), with the avoidance function (5).
pub fn rate(
    n: usize,
    agents: &[Agent],
    avoidance: &AvoidanceFunction,
    big_r: f64,
    q: &[f64],
    qd: &[f64],
    u: &[f64],
) -> f64 {
    let na = agents.len();
    let mut total = 0.0;
    let mut g = vec![0.0; n];
    for i in 0..na {
        let qi = &q[i * n..(i + 1) * n];
        let qdi = &qd[i * n..(i + 1) * n];
        let ui = &u[i * n..(i + 1) * n];
        let a = &agents[i];
        // sum_j dV^a(q_i, q_j)/dq_i (true positions) + grad V^o
        let mut s = vec![0.0; n];
        a.objective.gradient(qi, &mut s);
        for j in 0..na {
            if j == i {
                continue;
            }
            let qj = &q[j * n..(j + 1) * n];
            if vecops::dist(qi, qj) > big_r {
                continue;
            }
            let mut z = vec![0.0; n];
            vecops::sub(qi, qj, &mut z);
            avoidance.gradient(&z, &mut g);
            vecops::axpy(1.0, &g, &mut s);
        }
        let rho = a.dynamics.as_lagrangian().dissipation();
        for c in 0..n {
            s[c] += (ui[c] - rho * qdi[c]) / a.gains.mu_bar;
        }
        total += vecops::dot(qdi, &s);
    }
    total
}
