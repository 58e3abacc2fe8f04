//! Mutation canaries: for each entry of the hypothesis ledger, a certified design mutated so
//! that this hypothesis breaks is never `all_hold`, and the entry itself does not hold. A
//! canary that passed would mean the ledger does not check what it says; the last test fails
//! when a ledger id has neither a canary nor a stated reason why none can exist.

use crate::common;

use cavoid_proofs::bnb::Budget;
use cavoid_proofs::objective::ObjectiveParams;
use cavoid_proofs::quantities as q;
use cavoid_proofs::theorem::{AgentDesign, Design, Model, SensingBound};
use cavoid_proofs::{CertifyReport, Role, Variant, Verdict};
use common::{paper_design, tight_design};

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

fn next_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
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
        // A larger stated beta lowers law (4)'s mu_bar below the stated one, while the input
        // bound (which uses the certified sup |grad V^o|) still holds.
        ("mu_bar_law_4", p, Paper, |d| d.agents[0].beta *= 1.01),
        // A smaller mu_bar puts gamma above eps mu_bar and spends less input.
        ("gamma_law_4", p, Paper, |d| d.agents[0].mu_bar *= 0.999),
        ("input_bound", p, Paper, |d| d.agents[0].mu *= 0.99),
        // eps = 1 with law (4)'s mu_bar for it (the tight design's eps = 0.98 is close).
        ("epsilon_range", t, Tight, |d| {
            d.epsilon = 1.0;
            let na = d.agents.len();
            for a in &mut d.agents {
                a.mu_bar = next_down(q::mu_bar_law_4(a.mu, na, 1.0, a.beta).inf());
            }
        }),
        ("lemma_4_1_domain", p, Paper, |d| d.r = d.delta),
        ("theta_covers_avoidance", p, Paper, |d| {
            d.r_delta = f64::from_bits((d.big_r - d.delta).to_bits() + 1)
        }),
        // Two ulps above eps / ((N - 1) Delta) (the tight route: the paper's (i) also needs
        // r* <= c(n) / (4 L_bar) + Delta, which a larger L_bar breaks in the paper design).
        ("l_bar_range", t, Tight, |d| {
            let max = q::l_bar_max(d.epsilon, d.agents.len(), d.delta).sup();
            d.l_bar = Some(next_up(next_up(max)))
        }),
        ("theorem_5_1_i", p, Paper, |d| d.r_star = d.r * 1.01),
        ("theorem_5_1_ii", p, Paper, |d| d.h = d.r_delta - 1e-3),
        ("lipschitz_bound", p, Paper, |d| d.h = d.r_delta - 1e-3),
        ("theta_dominance", p, Paper, |d| d.agents[0].gamma *= 0.5),
        // A larger eta_0 (the initial speed still within it) raises the kinetic term of (iii).
        ("theorem_5_1_iii", p, Paper, |d| d.agents[0].eta *= 10.0),
        ("theorem_5_1_i_tight", t, Tight, |d| d.r = d.r * 0.999),
        ("theorem_5_1_ii_tight", t, Tight, |d| d.h = d.r_delta - 0.1),
        ("lipschitz_bound_tight", t, Tight, |d| d.h = d.r_delta - 0.1),
        ("theta_dominance_tight", t, Tight, |d| {
            d.agents[2].gamma *= 0.9
        }),
        // h strictly between r and r + Delta: (ii) in its tight form (r < h, 1/h <= L_bar,
        // 1/(R_Delta - h) <= L_bar) still holds; alpha lowered so that (iii)'s budget
        // ((R_Delta + h)/2 - r shrinks with h) still covers it (a smaller alpha keeps the stated
        // beta above sup |grad V^o|).
        ("h_above_r_plus_delta", t, Tight, |d| {
            d.h = d.r + d.delta / 2.0;
            for a in &mut d.agents {
                a.objective.alpha *= 0.3;
            }
        }),
        // Corollary 5.1 (Delta = 0): h = r, so the branch |q_i - q_j| < h of (5) is not reached
        // at distance r.
        ("h_above_r_plus_delta", c, Paper, |d| d.h = d.r),
        ("corollary_5_1_epsilon", c, Paper, |d| {
            d.epsilon = 0.1;
            let na = d.agents.len();
            for a in &mut d.agents {
                a.mu_bar = next_down(q::mu_bar_law_4(a.mu, na, 0.1, a.beta).inf());
            }
        }),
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

/// Hypotheses that a canary's mutation cannot help breaking along with its own, and why. Every
/// other canary breaks exactly one hypothesis: its design would be certified if that one entry
/// were missing from the ledger, so each entry is needed, not only present.
const CO_BREAKS: &[(&str, &[&str], &str)] = &[
    (
        "input_bound",
        &["mu_bar_law_4"],
        "implied by mu_bar_law_4, gamma_law_4 and objective_gradient_bound (mu_bar (beta + N - 1) + gamma <= mu_bar (N - 1 + eps + beta) <= mu), so it cannot break alone; it is checked because it is what (2) needs",
    ),
    (
        "lemma_4_1_domain",
        &["gradient_norm", "lemma_4_1", "lipschitz_bound", "theorem_5_1_i", "theta_dominance"],
        "outside Lemma 4.1's domain (r <= Delta) L1 = c(n) / (4 (r - Delta)) and the bounds on Y are undefined, so every entry built on them cannot hold",
    ),
    (
        "theorem_5_1_ii",
        &["lipschitz_bound", "theta_dominance"],
        "(ii) is the closed form of min(L2a, L2b) <= L_bar, so moving h across its bound moves L above L_bar; theta dominance uses L and the design has gamma / mu_bar = eps = (N - 1) Delta L_bar",
    ),
    (
        "lipschitz_bound",
        &["theorem_5_1_ii", "theta_dominance"],
        "L <= L_bar is (i) and (ii) together; the same mutation as theorem_5_1_ii",
    ),
    (
        "theorem_5_1_ii_tight",
        &["lipschitz_bound_tight", "theta_dominance_tight"],
        "as theorem_5_1_ii, for the tight constant",
    ),
    (
        "lipschitz_bound_tight",
        &["theorem_5_1_ii_tight", "theta_dominance_tight"],
        "as lipschitz_bound, for the tight constant",
    ),
    (
        "corollary_5_1_h",
        &["gradient_norm", "lemma_4_1_domain"],
        "with Delta = 0, R_Delta = R: h < R is also Lemma 4.1's domain condition h < R_Delta, on which the gradient bound of (6) is evaluated",
    ),
];

/// The hypotheses of `rep` that do not hold.
fn broken(rep: &CertifyReport) -> std::collections::BTreeSet<String> {
    rep.ledger
        .iter()
        .filter(|c| c.verdict != Verdict::Holds)
        .map(|c| c.id.clone())
        .collect()
}

#[test]
fn each_canary_breaks_only_its_hypothesis_or_a_stated_co_break() {
    let mut wrong = Vec::new();
    for (id, base, v, mutate) in canaries() {
        let mut d = base();
        mutate(&mut d);
        let got = broken(&certify(&d, v));
        let mut want: std::collections::BTreeSet<String> = [id.to_string()].into();
        if let Some((_, co, _)) = CO_BREAKS.iter().find(|(i, _, _)| *i == id) {
            want.extend(co.iter().map(|s| s.to_string()));
        }
        if got != want {
            wrong.push(format!("{id}: breaks {got:?}, stated {want:?}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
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
