//! The isolation certificate: a proof, from the state at one instant, that no pair can come
//! within R before the horizon (what lets a verdict-only run end early).

use crate::model::dynamics::Dynamics;
use crate::scenario::System;
use crate::vecops;

/// The proved invariant behind [`RunOptions::verdict_only`](super::RunOptions::verdict_only) ("isolated until the horizon").
///
/// **Claim** (checked for N <= 64 agents; larger systems are never stopped early). Let every
/// agent be a point mass (16) with damping c_i >= 0 and an objective (17)
/// with delta_i >= 1 and mu_bar_i alpha_i delta_i / (2 sigma_i) <= mu_i. Let, at time t0,
/// E_i = m_i |q_dot_i|^2 / 2 + mu_bar_i V^o_i(q_i), s_i = sqrt(2 E_i / m_i), and for every pair
/// |q_i - q_j| - (s_i + s_j)(T - t0) > R, with T the horizon. Then on [t0, T]:
/// (a) every pair stays farther apart than R (so farther than r and r*);
/// (b) |u_i| <= mu_bar_i alpha_i delta_i / (2 sigma_i) <= mu_i;
/// (c) V (14) is non-increasing; (d) the state stays bounded.
/// So no violation the oracle checks (separation, collision, input bound, V increase,
/// non-finite state) can occur after t0, and the run's verdict is decided at t0.
///
/// **Proof.** While no pair is within R, agent i has no neighbour: no avoidance term, no theta
/// term (2)-(4), so u_i = -mu_bar_i grad V^o_i(q_i) and, for (16),
/// dE_i/dt = q_dot_i . (u_i - c_i q_dot_i) + mu_bar_i grad V^o_i . q_dot_i = -c_i |q_dot_i|^2 <= 0.
/// As V^o_i >= 0 (Property 4.1), m_i |q_dot_i|^2 / 2 <= E_i(t0), i.e. |q_dot_i| <= s_i, and
/// |q_i(t) - q_j(t)| >= |q_i(t0) - q_j(t0)| - (s_i + s_j)(t - t0). Let t* be the first time
/// after t0 at which some pair is within R. If t* <= T, the bound holds on [t0, t*) and, by
/// continuity, at t*, where it gives a distance > R: a contradiction. Hence (a). For (b):
/// |grad V^o| = (alpha delta / sigma) (1 - sech x)^(delta-1) sech x tanh x with
/// (1 - sech x)^(delta-1) <= 1 for delta >= 1 and sech x tanh x = sinh x / cosh^2 x <= 1/2
/// (cosh^2 x - 2 sinh x = (sinh x - 1)^2 >= 0). For (c): with no pair within R_Delta < R every V^a
/// term vanishes and V = sum_i E_i / mu_bar_i. (d) follows from |q_dot_i| <= s_i.
///
/// The test is evaluated in f64 with relative margins of 1e-9 (s_i is inflated, the distances
/// deflated), far above the rounding of these few operations. The statistics of the summary
/// (closest approach beyond R, V's slowest fall, final distances to the targets) are those of
/// [0, t0]; the verdict is the same as at the horizon (`tests/suite/simulator.rs` checks both on
/// fuzz-decoded cases of every mode, and that no pair of the full run comes within R after t0).
pub fn isolation_certificate(sys: &System, q: &[f64], qd: &[f64], t0: f64) -> bool {
    let (n, na) = (sys.n(), sys.n_agents());
    // The loop runs to steps * T_s, which may lie (by up to T_s / 2) beyond the stated horizon.
    let tau = (sys.steps() as f64 * sys.step()).max(sys.horizon()) - t0;
    if !(tau > 0.0) {
        return true;
    }
    let mut speed = [0.0f64; 64];
    if na > speed.len() || !sys.controller().alone_is_objective_control() {
        return false;
    }
    for (i, a) in sys.agents().iter().enumerate() {
        let Dynamics::PointMass(p) = a.dynamics else {
            return false;
        };
        let o = &a.objective;
        if !(p.damping >= 0.0 && p.mass > 0.0 && o.delta >= 1.0) {
            return false;
        }
        if !(a.gains.mu_bar * o.alpha * o.delta / (2.0 * o.sigma) <= a.gains.mu * (1.0 - 1e-9)) {
            return false;
        }
        let (qi, qdi) = (&q[i * n..(i + 1) * n], &qd[i * n..(i + 1) * n]);
        let e = 0.5 * p.mass * vecops::norm2(qdi) + a.gains.mu_bar * o.value(qi);
        speed[i] = (2.0 * e / p.mass).sqrt() * (1.0 + 1e-9);
        if !speed[i].is_finite() {
            return false;
        }
    }
    let big_r = sys.law().big_r;
    for i in 0..na {
        for j in i + 1..na {
            let d = vecops::dist(&q[i * n..(i + 1) * n], &q[j * n..(j + 1) * n]);
            if !(d * (1.0 - 1e-9) - (speed[i] + speed[j]) * tau * (1.0 + 1e-9) > big_r) {
                return false;
            }
        }
    }
    true
}
