//! `cavoid certify`: the bridge to `cavoid-proofs`. A validated scenario becomes a [`Design`]
//! (its parameters as the controller holds them, its dynamics models, its sensing model's
//! guarantee and its loop) whose hypothesis ledger the proofs crate certifies.

use crate::model::dynamics::Dynamics;
use crate::scenario::{Mode, System};
use crate::sensing::SensingModel;
use cavoid_proofs::bnb::Budget;
use cavoid_proofs::objective::ObjectiveParams;
use cavoid_proofs::theorem::{AgentDesign, CertifyReport, Design, Model, SensingBound, Variant};

/// What the sensing model guarantees about |d_ij|, and its name.
fn sensing_bound(sys: &System) -> (SensingBound, String) {
    let n = sys.n();
    match sys.sensing() {
        SensingModel::None => (SensingBound::Radius(0.0), "none".into()),
        SensingModel::UniformBall { radius } => (
            SensingBound::Radius(*radius),
            format!("uniform_ball (radius {radius})"),
        ),
        SensingModel::Bias { vector } => (
            SensingBound::Vectors(vec![vector.clone()]),
            format!("bias {vector:?}"),
        ),
        SensingModel::Delay { samples } => {
            if *samples == 0 {
                (SensingBound::Radius(0.0), "delay (0 samples)".into())
            } else {
                (
                    SensingBound::Unbounded(format!(
                        "a delay of {samples} samples gives |d_ij| = |q_j(t - tau) - q_j(t)|, bounded only by the speeds reached"
                    )),
                    format!("delay ({samples} samples)"),
                )
            }
        }
        SensingModel::Quantization { step } => (
            SensingBound::Quantization(*step),
            format!("quantization (step {step})"),
        ),
        SensingModel::Sequence { values, .. } => (
            SensingBound::Vectors(values.chunks(n).map(|c| c.to_vec()).collect()),
            "sequence".into(),
        ),
        SensingModel::Adversary { kind, radius } => (
            SensingBound::Radius(*radius),
            format!("adversary {kind:?} (radius {radius})"),
        ),
        SensingModel::Custom(m) => (
            SensingBound::Unbounded(format!(
                "the custom model {:?} declares |d_ij| <= {:?}: its author's claim, not a checked fact",
                m.0.name(),
                m.0.declared_bound(n)
            )),
            format!("custom ({})", m.0.name()),
        ),
    }
}

/// The design parameters of a validated scenario, as the controller runs them.
pub fn design_of(sys: &System) -> Design {
    let (sensing, sensing_name) = sensing_bound(sys);
    Design {
        n: sys.n(),
        big_r: sys.regions().big_r,
        delta: sys.delta(),
        r_delta: sys.r_delta(),
        r_star: sys.regions().r_star,
        r: sys.regions().r,
        h: sys.h(),
        epsilon: sys.law().epsilon,
        l_bar: sys.l_bar(),
        agents: sys
            .agents()
            .iter()
            .map(|a| AgentDesign {
                mu: a.gains.mu,
                mu_bar: a.gains.mu_bar,
                gamma: a.gains.gamma,
                beta: a.gains.beta,
                eta: a.eta,
                model: match &a.dynamics {
                    Dynamics::PointMass(p) => Model::PointMass {
                        mass: p.mass,
                        damping: p.damping,
                    },
                    Dynamics::AddedMassField(m) => Model::AddedMassField {
                        mass: m.mass,
                        added_mass: m.added_mass,
                        damping: m.damping,
                    },
                    Dynamics::Custom(c) => {
                        let b = c.0.inertia_bounds();
                        Model::Claimed {
                            lambda_min: b.lambda_min,
                            lambda_max: b.lambda_max,
                            damping: c.0.dissipation(),
                        }
                    }
                },
                objective: ObjectiveParams {
                    alpha: a.objective.alpha,
                    sigma: a.objective.sigma,
                    delta: a.objective.delta,
                },
                q0: a.q0.clone(),
                qd0: a.qd0.clone(),
            })
            .collect(),
        sensing,
        sensing_name,
        continuous_loop: sys.mode() == Mode::Continuous,
        law_is_paper: sys.controller().is_paper(),
    }
}

/// Certify a validated scenario.
pub fn certify(sys: &System, variant: Variant) -> CertifyReport {
    design_of(sys).certify(variant, Budget::default())
}
