//! `cavoid design`: a design specification (the physical part of a scenario) becomes a scenario
//! whose parameters satisfy Theorem 5.1 (or Corollary 5.1 when Delta = 0) with a certified
//! margin, checked by certifying the result.

use crate::certify::certify;
use crate::error::ScenarioError;
use crate::model::theory;
use crate::scenario::{AddedMassFieldSpec, PointMassSpec};
use crate::scenario::{
    AgentSpec, DynamicsSpec, InitialVelocity, ObjectiveSpec, Scenario, SensingSpec, SimulationSpec,
};
use cavoid_proofs::objective::{BetaEnclosure, ObjectiveParams};
use cavoid_proofs::quantities as q;
use cavoid_proofs::theorem::Variant;
use serde::{Deserialize, Serialize};

/// Physical specifications for `cavoid design`: a scenario without r, h, epsilon and the
/// objective weights alpha (and without beta, mu_bar, gamma), which the design chooses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    pub name: String,
    pub dimension: usize,
    pub detection_radius: f64,
    pub sensing_error_bound: f64,
    pub safe_distance: f64,
    /// Fix epsilon instead of searching (0, 1) for the best one.
    #[serde(default)]
    pub epsilon: Option<f64>,
    pub agents: Vec<AgentDesignSpec>,
    #[serde(default)]
    pub sensing: SensingSpec,
    pub simulation: SimulationSpec,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentDesignSpec {
    pub dynamics: DynamicsSpec,
    pub mu: f64,
    pub eta: f64,
    /// sigma, delta and target of (17); alpha is chosen by the design.
    pub sigma: f64,
    pub delta: f64,
    pub target: Vec<f64>,
    pub initial_position: Vec<f64>,
    pub initial_velocity: InitialVelocity,
}

/// A synthesized design and its certificate.
#[derive(Debug, Clone, Serialize)]
pub struct Synthesis {
    pub variant: Variant,
    pub epsilon: f64,
    pub l_bar: Option<f64>,
    pub r: f64,
    pub h: f64,
    /// Per-agent alpha (all equal) and their sum; the budget of (iii) / (15) they fit in.
    pub alpha: f64,
    pub alpha_sum: f64,
    pub alpha_budget: f64,
    pub scenario: Scenario,
    pub all_hold: bool,
    /// The design-scope hypotheses hold (the file-scope ones: initial state, sensing, loop,
    /// come from the specification).
    pub design_holds: bool,
    /// Ids of the hypotheses that do not hold.
    pub not_holding: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error(transparent)]
    Input(#[from] ScenarioError),
    #[error("no design satisfies the conditions: {0}")]
    Infeasible(String),
}

use theory::{next_down, next_up};

/// A validation error of the scenario [`build`] writes, in the specification's terms: a field
/// of the specification by its name there (`agents[i].objective.sigma` is `agents[i].sigma`);
/// a field the design derives (r, h, L_bar, alpha, beta, mu_bar, gamma) says so.
fn in_spec_terms(e: ScenarioError) -> ScenarioError {
    let ScenarioError::Invalid {
        field,
        constraint,
        got,
    } = e
    else {
        return e;
    };
    let field = field
        .replace(".objective.sigma", ".sigma")
        .replace(".objective.delta", ".delta")
        .replace(".objective.target", ".target");
    let leaf = field.rsplit('.').next().unwrap_or(&field);
    let derived = [
        "avoidance_radius",
        "h",
        "l_bar",
        "alpha",
        "beta",
        "mu_bar",
        "gamma",
    ];
    if derived.contains(&leaf) {
        return ScenarioError::Invalid {
            field: format!("the design's {field} (derived from the specification)"),
            constraint,
            got,
        };
    }
    ScenarioError::Invalid {
        field,
        constraint,
        got,
    }
}

/// Scenario with the chosen parameters (alpha_i = alpha for all agents).
fn build(
    spec: &DesignSpec,
    eps: f64,
    l_bar: Option<f64>,
    r: f64,
    h: f64,
    alpha: f64,
    units: &[BetaEnclosure],
) -> Scenario {
    Scenario {
        schema: None,
        name: spec.name.clone(),
        description: "synthesized by `cavoid design`".into(),
        notes: vec![format!("epsilon = {eps}, r = {r}, h = {h}, alpha_i = {alpha}; beta_i is the certified upper bound of sup |grad V^o_i|, mu_bar_i = mu_i/(N-1+eps+beta_i) and gamma_i = eps mu_bar_i rounded down below their certified enclosures")],
        dimension: spec.dimension,
        detection_radius: spec.detection_radius,
        sensing_error_bound: spec.sensing_error_bound,
        safe_distance: spec.safe_distance,
        avoidance_radius: r,
        h,
        epsilon: eps,
        l_bar,
        agents: spec
            .agents
            .iter()
            .zip(units)
            .map(|(a, unit)| {
                // The certified upper end of sup |grad V^o| for this alpha, computed as `certify`
                // computes it (the unit enclosure scaled by alpha / sigma), plus two ulps.
                let objective = ObjectiveParams { alpha, sigma: a.sigma, delta: a.delta };
                let beta = next_up(next_up(objective.scale_beta(unit).hi));
                // Rounded down by two ulps so that mu_bar (N - 1 + eps + beta) <= mu survives rounding.
                // Law (4)'s gains, from their certified enclosures: the f64 just below the lower
                // end, so mu_bar <= mu/(N-1+eps+beta) and gamma <= eps mu_bar hold for the reals.
                let mu_bar = next_down(q::mu_bar_law_4(a.mu, spec.agents.len(), eps, beta).inf());
                let gamma = if eps == 0.0 { 0.0 } else { next_down(q::gamma_law_4(eps, mu_bar).inf()) };
                AgentSpec {
                    dynamics: a.dynamics.clone(),
                    mu: a.mu,
                    // The design assumes speeds up to eta (1 + 1e-12), so that an initial
                    // velocity of norm eta computed in f64 is certainly within it.
                    eta: a.eta * (1.0 + 1e-12),
                    objective: ObjectiveSpec { alpha, sigma: a.sigma, delta: a.delta, target: a.target.clone() },
                    beta: Some(beta),
                    mu_bar: Some(mu_bar),
                    gamma: Some(gamma),
                    initial_position: a.initial_position.clone(),
                    // The paper's rule with the specified eta, as an explicit vector (the design's
                    // eta above is a hair larger).
                    initial_velocity: match &a.initial_velocity {
                        InitialVelocity::Rule(crate::scenario::VelocityRule::EtaAlongTarget) => {
                            let d = crate::vecops::norm(&a.target);
                            InitialVelocity::Vector(a.target.iter().map(|x| if d == 0.0 { 0.0 } else { a.eta * x / d }).collect())
                        }
                        v => v.clone(),
                    },
                }
            })
            .collect(),
        sensing: spec.sensing.clone(),
        controller: Default::default(),
        simulation: spec.simulation.clone(),
    }
}

/// Choose epsilon, L_bar, r, h and the largest alpha budget satisfying Theorem 5.1 (or
/// Corollary 5.1 when Delta = 0) for `variant` (Paper or Tight), then certify the result.
pub fn synthesize(spec: &DesignSpec, variant: Variant) -> Result<Synthesis, DesignError> {
    let na = spec.agents.len();
    // Validate the physical part by building a provisional scenario.
    // (beta is a placeholder there: sup |grad V^o| for alpha = sigma = 1 taken as 1.)
    let placeholder = BetaEnclosure {
        lo: 1.0,
        hi: 1.0,
        argmax_x: 0.0,
        tail_bound: 0.0,
        converged: true,
        work: Default::default(),
    };
    let provisional = |eps: f64, r: f64, h: f64, alpha: f64| {
        build(spec, eps, None, r, h, alpha, &vec![placeholder; na])
    };
    let big_r = spec.detection_radius;
    let delta = spec.sensing_error_bound;
    let r_star = spec.safe_distance;
    // What the derived fields need of the specification, said in its own terms.
    let rd = theory::r_delta(big_r, delta);
    // (A valid specification for which no design exists: infeasible, said in the
    // specification's fields, not in those of the scenario the design would write.)
    if r_star.is_finite() && big_r.is_finite() && delta.is_finite() && !(r_star + delta < rd) {
        return Err(DesignError::Infeasible(format!(
            "safe_distance = {} leaves no room for r and h (r* <= r and r + Delta < h < R - Delta need safe_distance < detection_radius - 2 sensing_error_bound = {})",
            crate::error::num(r_star),
            rd - delta
        )));
    }
    for (i, a) in spec.agents.iter().enumerate() {
        // The design's mu_bar = mu / (N - 1 + eps + beta) must be a positive quantity f64 carries.
        let least = crate::scenario::MIN_POSITIVE_MAGNITUDE * (na as f64 + 1.0);
        if a.mu.is_finite() && a.mu > 0.0 && a.mu < least {
            return Err(DesignError::Input(ScenarioError::invalid(
                format!("agents[{i}].mu"),
                format!("at least {least:e} (the design's mu_bar = mu / (N - 1 + eps + beta) must be at least {:e})", crate::scenario::MIN_POSITIVE_MAGNITUDE),
                crate::error::num(a.mu),
            )));
        }
    }
    provisional(0.0, r_star, 0.5 * (r_star + big_r - delta).max(r_star), 1.0)
        .validate()
        .map_err(in_spec_terms)?;
    // sup |grad V^o| for alpha = sigma = 1, once per distinct delta (it scales with alpha /
    // sigma: `ObjectiveParams::beta_enclosure`); beta for alpha = 1 from it, certified upper ends.
    let mut by_delta: Vec<(u64, BetaEnclosure)> = Vec::new();
    let units: Vec<BetaEnclosure> = spec
        .agents
        .iter()
        .map(
            |a| match by_delta.iter().find(|(d, _)| *d == a.delta.to_bits()) {
                Some((_, u)) => *u,
                None => {
                    let u = ObjectiveParams::unit_beta_enclosure(a.delta);
                    by_delta.push((a.delta.to_bits(), u));
                    u
                }
            },
        )
        .collect();
    let betas1: Vec<f64> = spec
        .agents
        .iter()
        .zip(&units)
        .map(|(a, u)| {
            ObjectiveParams {
                alpha: 1.0,
                sigma: a.sigma,
                delta: a.delta,
            }
            .scale_beta(u)
            .hi
        })
        .collect();
    let lam: Vec<f64> = spec
        .agents
        .iter()
        .map(|a| match a.dynamics {
            DynamicsSpec::PointMass(PointMassSpec { mass, .. }) => {
                theory::lambda_max(mass, 0.0, spec.dimension)
            }
            DynamicsSpec::AddedMassField(AddedMassFieldSpec {
                mass, added_mass, ..
            }) => theory::lambda_max(mass, added_mass, spec.dimension),
        })
        .collect();
    if let Some(e) = spec.epsilon {
        if !(e.is_finite() && (0.0..1.0).contains(&e)) {
            return Err(DesignError::Input(ScenarioError::Invalid {
                field: "epsilon".into(),
                constraint: "in [0, 1)".into(),
                got: e.to_string(),
            }));
        }
    }
    // (eps, r, h) candidates.
    let mut candidates = Vec::new();
    if delta == 0.0 {
        let h = rd - 0.01 * (rd - r_star);
        candidates.push((0.0, None, r_star, h));
    } else {
        let grid: Vec<f64> = match spec.epsilon {
            Some(e) => vec![e],
            None => (1..50).map(|k| k as f64 * 0.02).collect(),
        };
        let cn = theory::c_n(spec.dimension);
        for eps in grid {
            let mut lbar = theory::l_bar_max(eps, na, delta) * (1.0 - 1e-9);
            // (i) also asks r* <= (3 + 2 sqrt(n-1))/(4 L_bar) + Delta: take L_bar no larger.
            if variant != Variant::Tight && r_star > delta {
                lbar = lbar.min(cn / (4.0 * (r_star - delta)) * (1.0 - 1e-9));
            }
            let (r_min, h_hi) = match variant {
                Variant::Tight => (theory::r_min_tight(lbar, delta), rd - 1.0 / lbar),
                _ => {
                    let b = cavoid_proofs::hbounds::h_bounds(
                        spec.dimension,
                        r_star,
                        cavoid_proofs::bnb::pt(rd),
                        cavoid_proofs::bnb::pt(lbar),
                    );
                    let r_min = theory::r_min_paper(spec.dimension, lbar, delta);
                    match b.admissible.last() {
                        Some(&[lo, hi]) if hi > r_min.max(r_star) && lo <= hi => (r_min, hi),
                        _ => continue,
                    }
                }
            };
            let r = (r_min * (1.0 + 1e-9)).max(r_star);
            let h = h_hi - 1e-9 * rd;
            // h = r_bar + Delta with r_bar in (r, R) (Section II, (5)): r + Delta < h.
            if r + delta < h && h < rd && r < rd {
                candidates.push((eps, Some(lbar), r, h));
            }
        }
    }
    // For each candidate the largest equal alpha with (iii): sum alpha < (R_D + h)/2 - r - kinetic(alpha).
    let mut best: Option<(f64, Option<f64>, f64, f64, f64, f64)> = None;
    for &(eps, lbar, r, h) in &candidates {
        let budget = |alpha: f64| -> f64 {
            let mut kin = 0.0;
            for (k, a) in spec.agents.iter().enumerate() {
                let mu_bar = theory::mu_bar_law_4(a.mu, na, eps, betas1[k] * alpha);
                kin += theory::kinetic_term(lam[k], a.eta * (1.0 + 1e-12), mu_bar);
            }
            theory::alpha_budget(rd, h, r, kin) - na as f64 * alpha
        };
        if budget(0.0) <= 0.0 {
            continue;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        while budget(hi) > 0.0 && hi < 1e12 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if budget(m) > 0.0 {
                lo = m;
            } else {
                hi = m;
            }
        }
        // Keep a certified margin: 99% of the largest alpha.
        let alpha = 0.99 * lo;
        if alpha > 0.0 && best.is_none_or(|b| alpha > b.4) {
            best = Some((eps, lbar, r, h, alpha, na as f64 * lo));
        }
    }
    let Some((eps, l_bar, r, h, alpha, alpha_budget)) = best else {
        return Err(DesignError::Infeasible(format!(
            "for no epsilon in (0, 1) do r, h exist with r* = {r_star} <= r, r + Delta < h < R - Delta = {rd} and a positive alpha budget (try a larger R or smaller Delta, eta)"
        )));
    };
    let scenario = build(spec, eps, l_bar, r, h, alpha, &units);
    let sys = scenario.validate().map_err(in_spec_terms)?;
    let report = certify(
        &sys,
        if delta == 0.0 {
            Variant::Paper
        } else {
            variant
        },
    );
    Ok(Synthesis {
        variant,
        epsilon: eps,
        l_bar,
        r,
        h,
        alpha,
        alpha_sum: alpha * na as f64,
        alpha_budget,
        scenario,
        all_hold: report.all_hold,
        design_holds: report.design_holds,
        not_holding: report.not_holding.clone(),
    })
}
