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

use crate::scenario::System;
use crate::vecops;

/// V (14) at (q, q_dot) from its avoidance part `avoidance_sum` = sum_{i<j} V^a_ij and its
/// objective part `objective_sum` = sum_i V^o_i(q_i), summed in this order:
/// (sum V^a + sum_i q_dot_i^T M_i q_dot_i / (2 mu_bar_i)) + sum V^o.
#[inline]
pub fn value(sys: &System, q: &[f64], qd: &[f64], avoidance_sum: f64, objective_sum: f64) -> f64 {
    let n = sys.n;
    let mut v = avoidance_sum;
    for (i, a) in sys.agents.iter().enumerate() {
        let r = i * n..(i + 1) * n;
        v += a.dynamics.kinetic_energy(&q[r.clone()], &qd[r]) / a.gains.mu_bar;
    }
    v + objective_sum
}

/// The objective part of V (14): sum_i V^o_i(q_i), with V^o_i the objective function (17).
#[inline]
pub fn objective_sum(sys: &System, q: &[f64]) -> f64 {
    let n = sys.n;
    sys.agents
        .iter()
        .enumerate()
        .map(|(i, a)| a.objective.value(&q[i * n..(i + 1) * n]))
        .sum()
}

/// The first agent whose own terms of V (14), q_dot_i^T M_i q_dot_i / (2 mu_bar_i) or V^o_i, are
/// not finite at (q, q_dot) (None: only the avoidance part can have left f64).
pub fn nonfinite_agent_term(sys: &System, q: &[f64], qd: &[f64]) -> Option<usize> {
    let n = sys.n;
    sys.agents.iter().enumerate().position(|(i, a)| {
        let (q, qd) = (&q[i * n..(i + 1) * n], &qd[i * n..(i + 1) * n]);
        !(a.dynamics.kinetic_energy(q, qd) / a.gains.mu_bar).is_finite()
            || !a.objective.value(q).is_finite()
    })
}

/// V_dot at a state (q, q_dot) with sensing errors `d` (N*N*n, d[(i*N+j)*n..] = d_ij) for the
/// paper's control law (theta = 0 at q_dot = 0, as printed). Neighbours: true distance <= R.
pub fn rate(sys: &System, q: &[f64], qd: &[f64], d: &[f64]) -> f64 {
    let (n, na) = (sys.n, sys.n_agents());
    let mut total = 0.0;
    let mut zh = vec![0.0; na * n];
    let mut u = vec![0.0; n];
    let mut g = vec![0.0; n];
    for i in 0..na {
        let qi = &q[i * n..(i + 1) * n];
        let qdi = &qd[i * n..(i + 1) * n];
        let a = &sys.agents[i];
        // sum_j dV^a(q_i, q_j)/dq_i (true positions) + grad V^o
        let mut s = vec![0.0; n];
        a.objective.gradient(qi, &mut s);
        let mut m = 0;
        for j in 0..na {
            if j == i {
                continue;
            }
            let qj = &q[j * n..(j + 1) * n];
            if vecops::dist(qi, qj) > sys.law.big_r {
                continue;
            }
            let mut z = vec![0.0; n];
            vecops::sub(qi, qj, &mut z);
            sys.law.avoidance.gradient(&z, &mut g);
            vecops::axpy(1.0, &g, &mut s);
            let dij = &d[(i * na + j) * n..(i * na + j + 1) * n];
            for c in 0..n {
                zh[m * n + c] = z[c] - dij[c];
            }
            m += 1;
        }
        sys.law.control(
            &a.gains,
            &a.objective,
            qi,
            qdi,
            zh[..m * n].chunks_exact(n),
            &mut u,
        );
        let rho = a.dynamics.as_lagrangian().dissipation();
        for c in 0..n {
            s[c] += (u[c] - rho * qdi[c]) / a.gains.mu_bar;
        }
        total += vecops::dot(qdi, &s);
    }
    total
}
