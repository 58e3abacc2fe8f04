//! A control-barrier-function safety filter, a peer of the paper's law.
//!
//! For each neighbour j of agent i the barrier is h_ij = |z|^2 - r_c^2 with z = q_i - q^_j the
//! sensed relative position (r_c = `radius`, by default the avoidance radius r). For double
//! integrators h has relative degree two, and the exponential CBF condition (Nguyen and Sreenath
//! 2016; used for multi-robot collision avoidance by Wang, Ames and Egerstedt 2017) asks
//!
//! ```text
//! h_ddot + k1 h_dot + k0 h >= 0,   h_dot = 2 z.z_dot,   h_ddot = 2 |z_dot|^2 + 2 z.(a_i - a_j),
//! ```
//!
//! with k1, k0 > 0 such that s^2 + k1 s + k0 is Hurwitz. Decentralized as in Wang et al., each
//! agent of a pair takes half of the condition (the two halves add up to it when both apply it):
//!
//! ```text
//! 2 z.a_i >= -(2 |z_dot|^2 + k1 h_dot + k0 h) / 2.
//! ```
//!
//! The acceleration is affine in the input for any Lagrangian model (1): a_i = a0 + B u_i with
//! a0 = M^{-1}(-C q_dot - rho q_dot) and B = M(q)^{-1}, both obtained from the model's own
//! `acceleration` (so the filter works for every [`crate::model::dynamics::Dynamics`]). The filter is
//! the min-norm QP around the objective control (3), u_nom = -mu_bar_i dV^o_i/dq_i:
//!
//! ```text
//! minimize |u - u_nom|^2 + w s^2   subject to   g_j.u / |g_j| + s >= c_j / |g_j| (every j),  s >= 0,  |u| <= mu_i,
//! ```
//!
//! with g_j = 2 B^T z and c_j = -(2|z_dot|^2 + k1 h_dot + k0 h)/2 - 2 z.a0. The slack s
//! (weight w, large) keeps the QP feasible when the input bound and the barrier conditions
//! conflict; with the rows normalized, a single active row is missed by 1/(1 + w) of the
//! correction it asks for, at any scale. |u| <= mu_i is a second-order cone. It is solved by Clarabel (an interior-point conic solver). When u_nom
//! already satisfies every condition and the bound it is the QP's solution and no QP is solved.
//! Neighbours' velocities are exact; their positions carry the sensing error.

use super::{AgentView, Controller, Law, LawContext, Neighbours, Output};
use crate::error::{num, ScenarioError};
use crate::limits::MIN_POSITIVE_MAGNITUDE;
use crate::vecops;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT,
};
use serde::{Deserialize, Serialize};

/// The CBF filter's parameters (validated by the scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct Cbf {
    /// r_c of h_ij = |z|^2 - r_c^2.
    pub radius: f64,
    /// k1 > 0 (h_dot gain).
    pub k1: f64,
    /// k0 > 0 (h gain).
    pub k0: f64,
    /// w > 0, the weight of the slack's square.
    pub slack_weight: f64,
}

/// Largest n of the stack scratch.
const N_MAX: usize = crate::limits::MAX_DIMENSION;

impl Cbf {
    /// The barrier condition's row for one neighbour: (g, c) with g.u >= c (before the slack).
    #[inline]
    fn row(&self, z: &[f64], zd: &[f64], a0: &[f64], b: &[f64], n: usize, g: &mut [f64]) -> f64 {
        let h = vecops::norm2(z) - self.radius * self.radius;
        let hd = 2.0 * vecops::dot(z, zd);
        // g = 2 B^T z (B is n x n, row-major).
        for c in 0..n {
            let mut s = 0.0;
            for r in 0..n {
                s += b[r * n + c] * z[r];
            }
            g[c] = 2.0 * s;
        }
        -(2.0 * vecops::norm2(zd) + self.k1 * hd + self.k0 * h) / 2.0 - 2.0 * vecops::dot(z, a0)
    }
}

impl Controller for Cbf {
    fn name(&self) -> &str {
        "cbf"
    }

    /// With no neighbour there is no barrier row: u_nom is returned when |u_nom| <= mu_i (the
    /// isolation certificate checks that bound for the objective control).
    fn alone_is_objective_control(&self) -> bool {
        true
    }

    fn input(&self, me: &AgentView<'_>, nb: &Neighbours<'_>, u: &mut [f64]) -> Output {
        let a = me.agent;
        let n = me.q.len();
        // (3): u_nom = -mu_bar grad V^o.
        let objective_value = a.objective.value_and_gradient(me.q, u);
        for x in u.iter_mut() {
            *x *= -a.gains.mu_bar;
        }
        let mu = a.gains.mu;
        let out = Output {
            coulomb: 0.0,
            objective_value: Some(objective_value),
        };
        // a0 = acceleration at u = 0, B e_k = acceleration at u = e_k minus a0.
        let mut a0 = [0.0f64; N_MAX];
        let mut b = [0.0f64; N_MAX * N_MAX];
        let mut e = [0.0f64; N_MAX];
        let mut col = [0.0f64; N_MAX];
        a.dynamics.acceleration(me.q, me.qd, &e[..n], &mut a0[..n]);
        for k in 0..n {
            e[k] = 1.0;
            a.dynamics.acceleration(me.q, me.qd, &e[..n], &mut col[..n]);
            e[k] = 0.0;
            for r in 0..n {
                b[r * n + k] = col[r] - a0[r];
            }
        }
        let (a0, b) = (&a0[..n], &b[..n * n]);
        // Is u_nom feasible? Then it is the QP's solution.
        let mut zd = [0.0f64; N_MAX];
        let mut g = [0.0f64; N_MAX];
        let mut feasible = vecops::norm(u) <= mu;
        for k in 0..nb.len() {
            if !feasible {
                break;
            }
            vecops::sub(me.qd, nb.velocity(k), &mut zd[..n]);
            let c = self.row(nb.sensed(k), &zd[..n], a0, b, n, &mut g[..n]);
            feasible = vecops::dot(&g[..n], u) >= c;
        }
        if feasible {
            return out;
        }
        // x = (u, s). Rows: m barrier rows, s >= 0, then the cone (mu, u).
        let m = nb.len();
        let nx = n + 1;
        let mut dense = vec![vec![0.0; nx]; m + 1 + n + 1];
        let mut rhs = vec![0.0; m + 1 + n + 1];
        for k in 0..m {
            vecops::sub(me.qd, nb.velocity(k), &mut zd[..n]);
            let c = self.row(nb.sensed(k), &zd[..n], a0, b, n, &mut g[..n]);
            // The row normalized, (g/|g|).u + s >= c/|g|, so that the slack's weight means the
            // same at every scale: -(g.u)/|g| - s + slack_var = -c/|g|, slack_var >= 0.
            let gn = vecops::norm(&g[..n]);
            let scale = if gn > 0.0 { 1.0 / gn } else { 1.0 };
            for cc in 0..n {
                dense[k][cc] = -g[cc] * scale;
            }
            dense[k][n] = -1.0;
            rhs[k] = -c * scale;
        }
        dense[m][n] = -1.0; // -s + slack = 0: s >= 0
        rhs[m] = 0.0;
        // SOC: (mu, u): row m+1 is 0.x + s0 = mu, rows m+2.. are -u + s = 0.
        rhs[m + 1] = mu;
        for cc in 0..n {
            dense[m + 2 + cc][cc] = -1.0;
        }
        // Rows the solver cannot take (inf/NaN from extreme gains or states): brake instead.
        if !rhs.iter().all(|x| x.is_finite()) {
            brake(me.qd, mu, u);
            return out;
        }
        let a_mat = CscMatrix::from(&dense);
        let mut p_dense = vec![vec![0.0; nx]; nx];
        for cc in 0..n {
            p_dense[cc][cc] = 2.0;
        }
        p_dense[n][n] = 2.0 * self.slack_weight;
        let p = CscMatrix::from(&p_dense);
        let mut q = vec![0.0; nx];
        for cc in 0..n {
            q[cc] = -2.0 * u[cc];
        }
        let cones: [SupportedConeT<f64>; 2] = [NonnegativeConeT(m + 1), SecondOrderConeT(n + 1)];
        // No equilibration: the rows are normalized already, and Clarabel's equilibration of
        // the cone's constant row (0.x + s0 = mu) stalls it at its iteration limit on feasible
        // problems (measured: 200 iterations vs 10 without).
        let settings = DefaultSettings {
            verbose: false,
            equilibrate_enable: false,
            ..DefaultSettings::default()
        };
        let solved = DefaultSolver::new(&p, &q, &a_mat, &rhs, &cones, settings)
            .ok()
            .and_then(|mut solver| {
                solver.solve();
                match solver.solution.status {
                    SolverStatus::Solved | SolverStatus::AlmostSolved => {
                        Some(solver.solution.x[..n].to_vec())
                    }
                    _ => None,
                }
            });
        match solved {
            Some(x) => {
                u.copy_from_slice(&x);
                // The interior-point solution may sit a hair outside the cone: project.
                super::saturate(u, mu);
            }
            // No solution (numerically): brake, the safe fallback of a filter.
            None => brake(me.qd, mu, u),
        }
        out
    }
}

/// Full input against the velocity (0 at rest), |u| <= mu.
fn brake(qd: &[f64], mu: f64, u: &mut [f64]) {
    let v = vecops::norm(qd);
    for (x, q) in u.iter_mut().zip(qd) {
        *x = if v > 0.0 { -mu * q / v } else { 0.0 };
    }
    super::saturate(u, mu);
}

/// The parameters of `"law": "cbf"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct CbfSpec {
    /// r_c of h_ij = |q_i - q^_j|^2 - r_c^2; default r.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub radius: Option<f64>,
    /// k1 > 0; default 2 p with p = sqrt(min_i mu_i / (max_i lambda_max_i R)). In mode
    /// "continuous" max(k1, sqrt(k0)) x step is at most [`MAX_STIFFNESS_PER_STEP`](crate::limits::MAX_STIFFNESS_PER_STEP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub k1: Option<f64>,
    /// k0 > 0; default p^2 (a double pole at -p); s^2 + k1 s + k0 must be Hurwitz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub k0: Option<f64>,
    /// Weight of the slack's square in the QP (the barrier rows are normalized, so a row is
    /// missed by at most 1/(1 + w) of the correction it asks for); default 1e6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub slack_weight: Option<f64>,
}

impl Law for Cbf {
    const NAME: &'static str = "cbf";
    type Spec = CbfSpec;

    /// The defaults of [`CbfSpec`]; refused: r_c >= R - Delta, a slack weight above 1e12, a
    /// non-positive or non-finite derived gain, a barrier too stiff for the continuous loop.
    fn build(spec: &CbfSpec, ctx: &LawContext<'_>) -> Result<Cbf, ScenarioError> {
        let CbfSpec {
            radius,
            k1,
            k0,
            slack_weight,
        } = spec;
        let LawContext {
            big_r,
            delta,
            r,
            agents,
            ..
        } = *ctx;
        let radius = ctx.positive("radius", *radius)?.unwrap_or(r);
        if !(radius < big_r - delta) {
            return Err(ScenarioError::invalid(
                "controller.radius",
                format!("< detection_radius - sensing_error_bound ({}) (beyond it a neighbour enters already violating the barrier)", big_r - delta),
                num(radius),
            ));
        }
        let mu_min = agents
            .iter()
            .map(|a| a.gains.mu)
            .fold(f64::INFINITY, f64::min);
        let lambda = agents
            .iter()
            .map(|a| a.dynamics.inertia_bounds().lambda_max)
            .fold(0.0, f64::max);
        let p = (mu_min / (lambda * big_r)).sqrt();
        let (k1_stated, k0_stated) = (k1.is_some(), k0.is_some());
        let k1 = ctx.positive("k1", *k1)?.unwrap_or(2.0 * p);
        let k0 = ctx.positive("k0", *k0)?.unwrap_or(p * p);
        let slack_weight = ctx.positive("slack_weight", *slack_weight)?.unwrap_or(1e6);
        if slack_weight > 1e12 {
            return Err(ScenarioError::invalid(
                "controller.slack_weight",
                "<= 1e12 (the QP's conditioning)",
                num(slack_weight),
            ));
        }
        for (field, x) in [("k1", k1), ("k0", k0)] {
            if !(x.is_finite() && x >= MIN_POSITIVE_MAGNITUDE) {
                return Err(ScenarioError::invalid(
                    format!("controller.{field}"),
                    "a positive finite value (the default derived from the scenario is not; state it)",
                    num(x),
                ));
            }
        }
        let (field, got, stated) = if k1 >= k0.sqrt() {
            ("k1", k1, k1_stated)
        } else {
            ("k0", k0, k0_stated)
        };
        let rate = k1.max(k0.sqrt());
        ctx.stiffness(
            field,
            got,
            stated,
            rate,
            "the barrier's fastest rate max(k1, sqrt(k0))",
        )?;
        Ok(Cbf {
            radius,
            k1,
            k0,
            slack_weight,
        })
    }
}
