//! The Lyapunov function (14) and its rate along the continuous closed loop, as in the proof of
//! Theorem 5.1.
//!
//! With Property 2.1, d/dt (q_dot^T M q_dot / 2) = q_dot^T (u - rho q_dot), so
//! $$\dot V = \sum_i \dot q_i^T\Big(\sum_{j} \frac{\partial V^a_{ij}(q_i,q_j)}{\partial q_i} +
//! \frac{\partial V^o_i}{\partial q_i} + \frac{u_i - \rho_i\dot q_i}{\bar\mu_i}\Big),$$
//! where u_i is the input the controller actually applies (with the sensed positions). The first
//! sum uses the symmetry V^a_ij = V^a_ji of the proof. The proof shows V_dot <= 0 under (i)-(ii).

use crate::scenario::System;
use crate::vecops;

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
