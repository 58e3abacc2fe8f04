//! Mutation canaries: for each entry of the hypothesis ledger, a certified design mutated so
//! that this hypothesis breaks is never `all_hold`, and the entry itself does not hold. A
//! canary that passed would mean the ledger does not check what it says; the last test fails
//! when a ledger id has neither a canary nor a stated reason why none can exist.

mod common;

use cavoid_proofs::bnb::Budget;
use cavoid_proofs::objective::ObjectiveParams;
use cavoid_proofs::quantities as q;
use cavoid_proofs::theorem::{AgentDesign, Design, Model, SensingBound};
use cavoid_proofs::{CertifyReport, Role, Variant, Verdict};
use common::{paper_design, tight_design};

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// A certified Corollary 5.1 design (Delta = 0): two agents 20 m apart, R = 10.
fn corollary_design() -> Design {
    let objective = ObjectiveParams {
        alpha: 0.5,
        sigma: 3.0,
        delta: 2.0,
    };
    let beta = f64::from_bits(objective.beta_enclosure().hi.to_bits() + 2);
    let mu_bar = next_down(q::mu_bar_law_4(100.0, 2, 0.0, beta).inf());
    let agent = |x: f64| AgentDesign {
        mu: 100.0,
        mu_bar,
        gamma: 0.0,
        beta,
        eta: 1.0,
        model: Model::PointMass {
            mass: 2.0,
            damping: 0.2,
        },
        objective,
        q0: vec![x, 0.0],
        qd0: vec![1.0, 0.0],
    };
    Design {
        n: 2,
        big_r: 10.0,
        delta: 0.0,
        r_delta: 10.0,
        r_star: 2.0,
        r: 2.0,
        h: 5.0,
        epsilon: 0.0,
        l_bar: None,
        agents: vec![agent(0.0), agent(20.0)],
        sensing: SensingBound::Radius(0.0),
        sensing_name: "none".into(),
        continuous_loop: true,
        law_is_paper: true,
    }
}

fn certify(d: &Design, v: Variant) -> CertifyReport {
    d.certify(v, Budget::default())
}

type Mutation = fn(&mut Design);

/// (ledger id, base design, route, mutation that breaks that hypothesis).
fn canaries() -> Vec<(&'static str, fn() -> Design, Variant, Mutation)> {
    let p = paper_design as fn() -> Design;
    let t = tight_design as fn() -> Design;
    let c = corollary_design as fn() -> Design;
    use Variant::{Paper, Tight};
    vec![
        ("initial_separation", p, Paper, |d| {
            d.agents[1].q0 = vec![d.agents[0].q0[0] + d.big_r / 2.0, d.agents[0].q0[1]]
        }),
        ("initial_speed", p, Paper, |d| d.agents[0].qd0[0] *= 1.01),
        ("sensing_bound", p, Paper, |d| {
            d.sensing = SensingBound::Radius(33.0 * d.delta)
        }),
        ("continuous_loop", p, Paper, |d| d.continuous_loop = false),
        ("control_law", p, Paper, |d| d.law_is_paper = false),
        ("property_2_2", p, Paper, |d| {
            d.agents[0].model = Model::PointMass {
                mass: 0.0,
                damping: 0.1,
            }
        }),
        ("dissipation", p, Paper, |d| {
            d.agents[0].model = Model::PointMass {
                mass: 1.5,
                damping: -0.01,
            }
        }),
        ("objective_gradient_bound", p, Paper, |d| {
            d.agents[0].beta *= 0.5
        }),
        ("mu_bar_law_4", p, Paper, |d| d.agents[0].mu_bar *= 1.001),
        ("gamma_law_4", p, Paper, |d| d.agents[0].gamma *= 1.001),
        ("input_bound", p, Paper, |d| d.agents[0].mu *= 0.99),
        ("epsilon_range", p, Paper, |d| d.epsilon = 1.0),
        ("lemma_4_1_domain", p, Paper, |d| d.r = d.delta),
        ("theta_covers_avoidance", p, Paper, |d| {
            d.r_delta = f64::from_bits((d.big_r - d.delta).to_bits() + 1)
        }),
        ("l_bar_range", p, Paper, |d| {
            d.l_bar = d.l_bar.map(|l| l * 2.0)
        }),
        ("theorem_5_1_i", p, Paper, |d| d.r_star = d.r * 1.01),
        ("theorem_5_1_ii", p, Paper, |d| d.h = d.r_delta - 1e-3),
        ("lipschitz_bound", p, Paper, |d| d.h = d.r_delta - 1e-3),
        ("theta_dominance", p, Paper, |d| d.agents[0].gamma *= 0.5),
        ("theorem_5_1_iii", p, Paper, |d| {
            d.agents[0].objective.alpha *= 1.5
        }),
        ("theorem_5_1_i_tight", t, Tight, |d| d.r = d.r * 0.999),
        ("theorem_5_1_ii_tight", t, Tight, |d| d.h = d.r_delta - 0.1),
        ("lipschitz_bound_tight", t, Tight, |d| d.h = d.r_delta - 0.1),
        ("theta_dominance_tight", t, Tight, |d| {
            d.agents[2].gamma *= 0.9
        }),
        ("corollary_5_1_epsilon", c, Paper, |d| d.epsilon = 0.1),
        ("corollary_5_1_r", c, Paper, |d| d.r_star = 2.5),
        ("corollary_5_1_h", c, Paper, |d| d.h = d.big_r),
        ("corollary_5_1", c, Paper, |d| d.agents[0].eta = 40.0),
    ]
}

/// Ledger entries that no mutation of a design can break, and why.
const NO_CANARY: &[(&str, &str)] = &[
    ("property_2_1", "structural: both built-in models satisfy M_dot = C + C^T by construction"),
    ("property_4_1", "0 <= V^o <= alpha holds for every (17); refutation is tested in objective_and_theorem.rs"),
    ("lemma_4_1", "(7) is a true bound for every design; claims below the tight constant are refuted in lemma_4_1.rs"),
    ("lemma_4_1_tight", "an enclosure of the supremum is certified by construction"),
    ("gradient_norm", "|(6)| <= 1 for every design"),
];

#[test]
fn base_designs_are_certified() {
    for (name, d, v) in [
        ("paper", paper_design(), Variant::Paper),
        ("tight", tight_design(), Variant::Tight),
        ("corollary", corollary_design(), Variant::Paper),
    ] {
        let rep = certify(&d, v);
        assert!(rep.all_hold, "{name}: {:?}", rep.not_holding);
    }
}

#[test]
fn a_design_that_breaks_one_hypothesis_is_never_certified() {
    for (id, base, v, mutate) in canaries() {
        let mut d = base();
        mutate(&mut d);
        let rep = certify(&d, v);
        assert!(!rep.all_hold, "{id}: the mutated design is still certified");
        let entries: Vec<_> = rep.ledger.iter().filter(|c| c.id == id).collect();
        assert!(!entries.is_empty(), "{id}: not in the ledger");
        assert!(
            entries.iter().any(|c| c.verdict != Verdict::Holds),
            "{id}: the mutated hypothesis still holds"
        );
    }
}

#[test]
fn every_ledger_entry_has_a_canary_or_a_reason() {
    let have: Vec<&str> = canaries().iter().map(|c| c.0).collect();
    for (d, v) in [
        (paper_design(), Variant::Paper),
        (tight_design(), Variant::Tight),
        (corollary_design(), Variant::Paper),
    ] {
        for c in certify(&d, v).ledger {
            assert_eq!(c.role, Role::Hypothesis);
            assert!(
                have.contains(&c.id.as_str()) || NO_CANARY.iter().any(|(i, _)| *i == c.id),
                "ledger entry {} has no mutation canary",
                c.id
            );
        }
    }
}
