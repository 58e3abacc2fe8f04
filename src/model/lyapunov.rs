//! The Lyapunov function (14) and its rate along the continuous closed loop, as in the proof of
//! Theorem 5.1.
//!
//! $$V = \sum_{i<j} V^a_{ij} + \sum_i V^o_i(q_i) + \sum_i \frac{\dot q_i^T M_i(q_i) \dot q_i}{2\bar\mu_i}.$$
//! The simulator sums V^a over the pairs its pair pass visits (only pairs within R_Delta have a
//! term) and takes the V^o_i from the control pass where the law evaluates (17) anyway; [`value`]
//! adds the kinetic part and the two sums in one fixed order.
//!
//! With Property 2.1, d/dt (q_dot^T M q_dot / 2) = q_dot^T (u - rho q_dot), so
//! $$\dot V = \sum_i \dot q_i^T\Big(\sum_{j} \frac{\partial V^a_{ij}(q_i,q_j)}{\partial q_i} +
//! \frac{\partial V^o_i}{\partial q_i} + \frac{u_i - \rho_i\dot q_i}{\bar\mu_i}\Big),$$
//! where u_i is the input the controller actually applies (with the sensed positions). The first
//! sum uses the symmetry V^a_ij = V^a_ji of the proof. The proof shows V_dot <= 0 under (i)-(ii).

use crate::model::agent::Agent;
use crate::model::avoidance::AvoidanceFunction;
use crate::vecops;

/// V (14) at (q, q_dot) from its avoidance part `avoidance_sum` = sum_{i<j} V^a_ij and its
/// objective part `objective_sum` = sum_i V^o_i(q_i), summed in this order:
/// (sum V^a + sum_i q_dot_i^T M_i q_dot_i / (2 mu_bar_i)) + sum V^o.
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

/// The objective part of V (14): sum_i V^o_i(q_i), with V^o_i the objective function (17).
#[inline]
pub fn objective_sum(n: usize, agents: &[Agent], q: &[f64]) -> f64 {
    agents
        .iter()
        .enumerate()
        .map(|(i, a)| a.objective.value(&q[i * n..(i + 1) * n]))
        .sum()
}

/// The first agent whose own terms of V (14), q_dot_i^T M_i q_dot_i / (2 mu_bar_i) or V^o_i, are
/// not finite at (q, q_dot) (None: only the avoidance part can have left f64).
pub fn nonfinite_agent_term(n: usize, agents: &[Agent], q: &[f64], qd: &[f64]) -> Option<usize> {
    agents.iter().enumerate().position(|(i, a)| {
        let (q, qd) = (&q[i * n..(i + 1) * n], &qd[i * n..(i + 1) * n]);
        !(a.dynamics.kinetic_energy(q, qd) / a.gains.mu_bar).is_finite()
            || !a.objective.value(q).is_finite()
    })
}

/// V_dot at a state (q, q_dot) of agents in dimension n whose inputs are `u` (N n values,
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
