//! `cavoid check`: numeric (f64) evaluation of the design conditions of Theorem 5.1 / Corollary 5.1 and of the
//! theorem's hypotheses on the initial state, for display and for building test cases.
//!
//! **These are float evaluations, not certificates.** A verdict here can be wrong by rounding
//! when a margin is within a few ulps of zero; certified verdicts come from `cavoid-proofs`.
//! Every check reports its margin (positive = holds) so that a reader can see how close it is.
//!
//! Formulas, with $\bar L = \varepsilon/((N-1)\Delta)$ the largest value Theorem 5.1 allows
//! ([`crate::model::theory`] states the theorem):
//! (i) $r^\ast \le (3+2\sqrt{n-1})/(4\bar L) + \Delta \le r < R_\Delta$;
//! (ii) $r < \underline h \le h \le \bar h < R_\Delta$ with the printed closed forms (the
//! printed denominator "2L" is read as $2\bar L$); (iii)
//! $\sum\alpha_i < (R_\Delta + h)/2 - r - \sum\bar\lambda_i\eta_i^2/(2\bar\mu_i)$; for
//! $\Delta = 0$, Corollary 5.1's (15) with $R$ in place of $R_\Delta$ and $\varepsilon = 0$.

use crate::model::theory;
use crate::scenario::System;
use crate::vecops;
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    pub id: String,
    pub claim: String,
    pub holds: bool,
    /// Positive when the claim holds (how much slack), negative by how much it fails; -inf when
    /// the bound it compares with is undefined (serialized as the string "-inf", never null).
    #[serde(serialize_with = "ser_margin")]
    pub margin: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub agent: Option<usize>,
}

/// Finite margins as numbers; non-finite ones as "inf" / "-inf" / "undefined" (as `certify`).
fn ser_margin<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else if x.is_nan() {
        s.serialize_str("undefined")
    } else if *x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

fn check(id: &str, claim: String, margin: f64, agent: Option<usize>) -> Check {
    Check {
        id: id.into(),
        claim,
        holds: margin >= 0.0 && margin.is_finite(),
        margin,
        agent,
    }
}

pub use crate::model::theory::printed_h_bounds;

/// Evaluate every condition in f64.
pub fn numeric_checks(sys: &System) -> Vec<Check> {
    let n = sys.n();
    let na = sys.n_agents();
    let nm1 = na as f64 - 1.0;
    let (r, r_star, big_r, h, delta, eps) = (
        sys.regions().r,
        sys.regions().r_star,
        sys.regions().big_r,
        sys.h(),
        sys.delta(),
        sys.law().epsilon,
    );
    let rd = sys.r_delta();
    let mut out = Vec::new();

    // Hypotheses on the initial state.
    let min_sep = crate::sim::neighbors::closest_pair(na, |i| &sys.agents()[i].q0)
        .map_or(f64::INFINITY, |c| c.0);
    out.push(check(
        "initial_separation",
        format!("|q_i(0) - q_j(0)| >= R = {big_r} for all pairs (min {min_sep:.6})"),
        min_sep - big_r,
        None,
    ));
    for (i, a) in sys.agents().iter().enumerate() {
        let k = i + 1;
        let s = vecops::norm(&a.qd0);
        out.push(check(
            "initial_speed",
            format!("|q_dot_{k}(0)| = {s:.6} <= eta_{k} = {}", a.eta),
            a.eta - s,
            Some(i),
        ));
    }
    // Property 4.2 and the input bound.
    for (i, a) in sys.agents().iter().enumerate() {
        let k = i + 1;
        let b = a.objective.beta_estimate().value;
        out.push(check(
            "objective_gradient_bound",
            format!(
                "sup |grad V^o_{k}| ~ {b:.9} <= beta_{k} = {} (f64 estimate)",
                a.gains.beta
            ),
            a.gains.beta - b,
            Some(i),
        ));
        let need = a.gains.mu_bar * (nm1 + b) + a.gains.gamma;
        out.push(check(
            "input_bound",
            format!(
                "mu_bar_{k} (N-1+beta~) + gamma_{k} = {need:.6} <= mu_{k} = {}",
                a.gains.mu
            ),
            a.gains.mu - need,
            Some(i),
        ));
    }
    // (iii) / (15).
    let kinetic: f64 = sys
        .agents()
        .iter()
        .map(|a| {
            theory::kinetic_term(
                a.dynamics.inertia_bounds().lambda_max,
                a.eta,
                a.gains.mu_bar,
            )
        })
        .sum();
    let alphas: f64 = sys.agents().iter().map(|a| a.objective.alpha).sum();
    if delta == 0.0 {
        let budget = theory::alpha_budget(rd, h, r, kinetic);
        out.push(check("corollary_5_1", format!("eps = 0 and sum alpha = {alphas} < (R+h)/2 - r - sum lambda eta^2/(2 mu_bar) = {budget:.6}"), if eps == 0.0 { budget - alphas } else { -eps }, None));
    } else {
        let l_bar = sys.l_bar().unwrap_or(theory::l_bar_max(eps, na, delta));
        let r_min = theory::r_min_paper(n, l_bar, delta);
        out.push(if r_min.is_finite() {
            check(
                "theorem_5_1_i",
                format!("r* = {r_star} <= (3+2sqrt(n-1))/(4 L_bar) + Delta = {r_min:.6} <= r = {r} < R_Delta = {rd}"),
                (r_min - r_star).min(r - r_min).min(rd - r),
                None,
            )
        } else {
            check(
                "theorem_5_1_i",
                format!("r* <= (3+2sqrt(n-1))/(4 L_bar) + Delta <= r: undefined, L_bar = eps/((N-1) Delta) = {l_bar} with eps = {eps} (Theorem 5.1 needs eps > 0 when Delta > 0)"),
                f64::NEG_INFINITY,
                None,
            )
        });
        let m = match printed_h_bounds(l_bar, rd, n) {
            Some((lo, hi)) => (lo - r).min(h - lo).min(hi - h).min(rd - hi),
            None => f64::NEG_INFINITY,
        };
        let hb = printed_h_bounds(l_bar, rd, n)
            .map(|(a, b)| format!("[{a:.6}, {b:.6}]"))
            .unwrap_or_else(|| "undefined (both discriminants negative)".into());
        out.push(check("theorem_5_1_ii", format!("r < h_lower <= h = {h} <= h_upper < R_Delta, printed (h_lower, h_upper) = {hb}, L_bar = {l_bar:.6}"), m, None));
        for (i, a) in sys.agents().iter().enumerate() {
            let k = i + 1;
            let l1 = theory::l1_paper(n, r, delta);
            out.push(check(
                "theta_dominance",
                format!(
                    "gamma_{k}/mu_bar_{k} >= (N-1) Delta L_bar (L_bar = {l_bar:.6}; L1 = {l1:.6})"
                ),
                theory::theta_dominance_margin(a.gains.gamma, a.gains.mu_bar, na, delta, l_bar),
                Some(i),
            ));
        }
        let budget = theory::alpha_budget(rd, h, r, kinetic);
        out.push(check("theorem_5_1_iii", format!("sum alpha = {alphas} < (R_Delta+h)/2 - r - sum lambda eta^2/(2 mu_bar) = {budget:.6}"), budget - alphas, None));
    }
    out
}
