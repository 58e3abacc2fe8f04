//! Verdicts at the edges of an enclosure, and exact decisions at equality.
//!
//! * The tight route compares L_bar (and gamma_i / mu_bar_i) with the certified enclosure
//!   [lo, hi] of L* = sup_Y ||d^2 V^a/dq_i dq_j||_2 (Lemma 4.1's claim, proof of Theorem 5.1):
//!   `holds` needs every point of the enclosure on the safe side (hi <= L_bar), `fails` needs
//!   every point on the wrong side (lo > L_bar); a value inside [lo, hi) is `undecided`, even
//!   when it is on the safe side of the exact L*. The design below has an enclosure a few ulps
//!   wide whose upper end lies above the smallest f64 >= L*.
//! * ||q_dot_i(0)|| <= eta_i (Theorem 5.1 / Corollary 5.1) and ||d_ij|| <= Delta for a bias or an
//!   explicit error sequence (Section II) are comparisons of f64 data, decided exactly: equality
//!   holds, one ulp beyond fails, one ulp inside holds.
//! * r + Delta < h (Section II: h = r_bar + Delta with r_bar in (r, R), (5)) is a hypothesis shared
//!   by both routes of Theorem 5.1 and of Corollary 5.1.

use crate::common;

use cavoid_proofs::bnb::Budget;
use cavoid_proofs::theorem::{Design, SensingBound};
use cavoid_proofs::{CertifyReport, Route, Variant, Verdict};
use common::tight_design;
use rug::Rational;

fn rat(x: f64) -> Rational {
    Rational::from_f64(x).expect("finite f64")
}

fn next_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// The smallest f64 >= q.
fn up_rat(q: &Rational) -> f64 {
    let mut f = q.to_f64();
    while rat(f) < *q {
        f = next_up(f);
    }
    while rat(next_down(f)) >= *q {
        f = next_down(f);
    }
    f
}

/// The largest f64 < q.
fn below_rat(q: &Rational) -> f64 {
    next_down(up_rat(q))
}

/// The verdict of the single entry `id` (for `agent`) of the report.
fn verdict(rep: &CertifyReport, id: &str, agent: Option<usize>) -> Verdict {
    let v: Vec<Verdict> = rep
        .ledger
        .iter()
        .filter(|c| c.id == id && c.agent == agent)
        .map(|c| c.verdict)
        .collect();
    assert_eq!(v.len(), 1, "{id} for agent {agent:?}: {v:?}");
    v[0]
}

// ---------------------------------------------------------------------------------------------
// The tight Lipschitz comparisons.

/// Two agents of the tight design of Example A with Delta = 0.0152 and r = 0.5054: L* =
/// 1/(r - Delta) on Y1 (r - Delta is not an f64, so its enclosure, and L*'s, are a few ulps
/// wide). Chosen so that the enclosure's upper end lies one ulp above the smallest f64 >= L*, and
/// (N - 1) Delta hi two ulps above the smallest gamma_1 >= (N - 1) Delta L* (mu_bar_1 = 1): both
/// safe-side values lie strictly inside what a comparison with hi alone would refute.
fn y1_design() -> Design {
    let mut d = tight_design();
    d.agents.truncate(2);
    d.delta = 0.0152;
    d.r_delta = common::r_delta(d.big_r, d.delta);
    d.r = 0.5054;
    d.r_star = 0.25;
    d
}

/// The exact L* of a design: max(1/(r - Delta), 1/h, 1/(R_Delta - h)) (n >= 2).
fn exact_l_star(d: &Design) -> Rational {
    let a = Rational::from(1) / (rat(d.r) - rat(d.delta));
    let b = Rational::from(1) / rat(d.h);
    let c = Rational::from(1) / (rat(d.r_delta) - rat(d.h));
    a.max(b).max(c)
}

/// The design's certified enclosure of L*, checked to contain the exact value.
fn enclosure(d: &Design) -> [f64; 2] {
    let rep = d.certify(Variant::Tight, Budget::default());
    let [lo, hi] = rep.lipschitz.tight;
    let l = exact_l_star(d);
    assert!(rat(lo) <= l && l <= rat(hi), "[{lo:e}, {hi:e}] misses L*");
    [lo, hi]
}

fn lipschitz_tight_at(l_bar: f64) -> Verdict {
    let d = Design {
        l_bar: Some(l_bar),
        ..y1_design()
    };
    verdict(
        &d.certify(Variant::Tight, Budget::default()),
        "lipschitz_bound_tight",
        None,
    )
}

#[test]
fn tight_lipschitz_one_ulp_on_the_safe_side_is_undecided_not_fails() {
    let d = y1_design();
    let [lo, hi] = enclosure(&d);
    let l = exact_l_star(&d);
    // The smallest L_bar >= L*, and one ulp above it: both true, both inside [lo, hi) for this
    // design (a comparison with hi alone would call them fails).
    let safe = up_rat(&l);
    assert!(
        lo < safe && next_up(safe) <= hi,
        "premise: [{lo:e}, {hi:e}], L_bar {safe:e}"
    );
    for lb in [safe, next_up(safe)].into_iter().filter(|&lb| lb < hi) {
        assert!(rat(lb) >= l);
        assert_eq!(lipschitz_tight_at(lb), Verdict::Undecided, "L_bar = {lb:e}");
    }
}

#[test]
fn tight_lipschitz_one_ulp_below_the_supremum_is_not_certified() {
    let d = y1_design();
    let l = exact_l_star(&d);
    let below = below_rat(&l);
    assert!(rat(below) < l);
    assert_ne!(
        lipschitz_tight_at(below),
        Verdict::Holds,
        "L_bar = {below:e} < L*"
    );
}

#[test]
fn tight_lipschitz_below_the_enclosure_fails_and_at_its_upper_end_holds() {
    let [lo, hi] = enclosure(&y1_design());
    assert_eq!(lipschitz_tight_at(next_down(lo)), Verdict::Fails);
    assert_eq!(lipschitz_tight_at(lo * (1.0 - 1e-9)), Verdict::Fails);
    // lo itself: every point of [lo, hi] is >= L_bar = lo, but only lo itself equals it.
    assert_eq!(lipschitz_tight_at(lo), Verdict::Undecided);
    assert_eq!(lipschitz_tight_at(hi), Verdict::Holds);
    assert_eq!(lipschitz_tight_at(next_up(hi)), Verdict::Holds);
}

/// theta_dominance_tight for agent 1 of the same design with mu_bar_1 = 1 (so gamma_1 / mu_bar_1
/// is gamma_1 itself): gamma_1 >= (N - 1) Delta L* = Delta L*.
fn theta_tight_at(gamma: f64) -> Verdict {
    let mut d = y1_design();
    d.agents[1].mu_bar = 1.0;
    d.agents[1].gamma = gamma;
    verdict(
        &d.certify(Variant::Tight, Budget::default()),
        "theta_dominance_tight",
        Some(1),
    )
}

#[test]
fn theta_dominance_tight_one_ulp_on_the_safe_side_is_undecided_not_fails() {
    let d = y1_design();
    let [lo, hi] = enclosure(&d);
    let need = rat(d.delta) * exact_l_star(&d);
    let safe = up_rat(&need);
    // Premise: the smallest sufficient gamma is at least one f64 below (N - 1) Delta hi, where a
    // comparison with the upper end of L*'s enclosure alone would refute it.
    assert!(
        rat(next_up(safe)) <= rat(d.delta) * rat(hi),
        "premise: gamma {safe:e} is not below (N - 1) Delta hi by an ulp"
    );
    // The smallest sufficient gamma and the next f64: undecided while still below (N - 1) Delta
    // hi (safe-side values inside the enclosure), never fails.
    for g in [safe, next_up(safe)]
        .into_iter()
        .filter(|&g| rat(g) < rat(d.delta) * rat(hi))
    {
        assert!(rat(g) >= need);
        assert_eq!(theta_tight_at(g), Verdict::Undecided, "gamma = {g:e}");
    }
    // A gamma below (N - 1) Delta lo fails; one above (N - 1) Delta hi holds.
    let clearly_low = (rat(d.delta) * rat(lo)).to_f64() * (1.0 - 1e-12);
    assert_eq!(theta_tight_at(clearly_low), Verdict::Fails);
    let clearly_high = (rat(d.delta) * rat(hi)).to_f64() * (1.0 + 1e-12);
    assert_eq!(theta_tight_at(clearly_high), Verdict::Holds);
}

#[test]
fn theta_dominance_tight_one_ulp_below_the_threshold_is_not_certified() {
    let d = y1_design();
    let need = rat(d.delta) * exact_l_star(&d);
    let below = below_rat(&need);
    assert!(rat(below) < need);
    assert_ne!(theta_tight_at(below), Verdict::Holds, "gamma = {below:e}");
}

// ---------------------------------------------------------------------------------------------
// ||q_dot_i(0)|| <= eta_i, exactly.

/// Agent 1 of the tight design with q_dot_1(0) = v and eta_1 = eta.
fn initial_speed_at(v: [f64; 2], eta: f64) -> Verdict {
    let mut d = tight_design();
    d.agents[1].qd0 = v.to_vec();
    d.agents[1].eta = eta;
    verdict(
        &d.certify(Variant::Tight, Budget::default()),
        "initial_speed",
        Some(1),
    )
}

#[test]
fn initial_speed_equal_to_eta_holds() {
    // |(1.5, 2)| = 2.5 exactly (a 3-4-5 triangle).
    assert_eq!(initial_speed_at([1.5, 2.0], 2.5), Verdict::Holds);
    assert_eq!(initial_speed_at([-1.5, -2.0], 2.5), Verdict::Holds);
    assert_eq!(initial_speed_at([0.0, 0.0], 0.0), Verdict::Holds);
}

#[test]
fn initial_speed_one_ulp_above_eta_fails() {
    assert_eq!(initial_speed_at([1.5, 2.0], next_down(2.5)), Verdict::Fails);
    assert_eq!(initial_speed_at([1.5, next_up(2.0)], 2.5), Verdict::Fails);
    assert_eq!(
        initial_speed_at([f64::from_bits(1), 0.0], 0.0),
        Verdict::Fails
    );
}

#[test]
fn initial_speed_one_ulp_below_eta_holds() {
    assert_eq!(initial_speed_at([1.5, 2.0], next_up(2.5)), Verdict::Holds);
    assert_eq!(initial_speed_at([1.5, next_down(2.0)], 2.5), Verdict::Holds);
}

#[test]
fn an_exact_initial_speed_verdict_reports_a_margin_of_its_sign() {
    let mut d = tight_design();
    d.agents[1].qd0 = vec![1.5, 2.0];
    d.agents[1].eta = 2.5;
    let rep = d.certify(Variant::Tight, Budget::default());
    let c = rep
        .ledger
        .iter()
        .find(|c| c.id == "initial_speed" && c.agent == Some(1))
        .unwrap();
    assert_eq!(c.verdict, Verdict::Holds);
    assert!(
        c.margin[0] >= 0.0 && c.margin[0] <= c.margin[1],
        "{:?}",
        c.margin
    );
}

// ---------------------------------------------------------------------------------------------
// |bias| <= Delta, exactly.

/// A bias vector of length exactly 0.15 (the f64 Delta of Example A): 0.15 = m 2^-55 with the
/// integer m divisible by 5, and (3 m/5, 4 m/5) 2^-55 has length m 2^-55 (every step exact).
fn bias_of_length_delta() -> [f64; 2] {
    let s = 2f64.powi(55);
    let m = 0.15 * s;
    assert_eq!(m.fract(), 0.0);
    assert_eq!(m % 5.0, 0.0);
    let v = [3.0 * (m / 5.0) / s, 4.0 * (m / 5.0) / s];
    assert_eq!(
        rat(v[0]).square() + rat(v[1]).square(),
        rat(0.15).square(),
        "the bias has length 0.15 exactly"
    );
    v
}

fn sensing_at(vectors: Vec<Vec<f64>>, delta: f64) -> Verdict {
    let mut d = tight_design();
    d.sensing = SensingBound::Vectors(vectors);
    d.delta = delta;
    verdict(
        &d.certify(Variant::Tight, Budget::default()),
        "sensing_bound",
        None,
    )
}

#[test]
fn bias_of_length_delta_holds() {
    let b = bias_of_length_delta();
    assert_eq!(sensing_at(vec![b.to_vec()], 0.15), Verdict::Holds);
    // A sequence whose longest error has length Delta, and the bias reversed.
    assert_eq!(
        sensing_at(vec![vec![0.1, 0.0], b.to_vec(), vec![-b[0], -b[1]]], 0.15),
        Verdict::Holds
    );
}

#[test]
fn bias_one_ulp_longer_than_delta_fails() {
    let b = bias_of_length_delta();
    assert_eq!(
        sensing_at(vec![b.to_vec()], next_down(0.15)),
        Verdict::Fails
    );
    assert_eq!(
        sensing_at(vec![vec![b[0], next_up(b[1])]], 0.15),
        Verdict::Fails
    );
    assert_eq!(
        sensing_at(vec![vec![0.1, 0.0], vec![next_up(b[0]), b[1]]], 0.15),
        Verdict::Fails
    );
}

#[test]
fn bias_one_ulp_shorter_than_delta_holds() {
    let b = bias_of_length_delta();
    assert_eq!(sensing_at(vec![b.to_vec()], next_up(0.15)), Verdict::Holds);
    assert_eq!(
        sensing_at(vec![vec![next_down(b[0]), b[1]]], 0.15),
        Verdict::Holds
    );
}

// ---------------------------------------------------------------------------------------------
// r + Delta < h.

#[test]
fn h_above_r_plus_delta_is_a_shared_hypothesis_of_both_routes_and_of_corollary_5_1() {
    let d = tight_design();
    for v in [Variant::Paper, Variant::Tight, Variant::Both] {
        let rep = d.certify(v, Budget::default());
        let cs: Vec<_> = rep
            .ledger
            .iter()
            .filter(|c| c.id == "h_above_r_plus_delta")
            .collect();
        assert_eq!(cs.len(), 1, "{v:?}");
        assert_eq!(cs[0].route, None::<Route>, "{v:?}: shared by both routes");
        assert_eq!(cs[0].verdict, Verdict::Holds, "{v:?}");
        assert!(!cs[0].paper_ref.is_empty());
    }
    let mut c = Design {
        delta: 0.0,
        r_delta: 20.0,
        epsilon: 0.0,
        l_bar: None,
        sensing: SensingBound::Radius(0.0),
        ..tight_design()
    };
    c.h = 5.0;
    let rep = c.certify(Variant::Paper, Budget::default());
    assert_eq!(verdict(&rep, "h_above_r_plus_delta", None), Verdict::Holds);
    c.h = c.r;
    let rep = c.certify(Variant::Paper, Budget::default());
    assert_eq!(verdict(&rep, "h_above_r_plus_delta", None), Verdict::Fails);
    assert!(rep
        .not_holding
        .iter()
        .any(|id| id == "h_above_r_plus_delta"));
}

#[test]
fn h_between_r_and_r_plus_delta_is_not_certified_by_the_tight_route() {
    // (ii) in its tight form asks r < h only; h = r + Delta/2 passes it.
    let mut d = tight_design();
    d.h = d.r + d.delta / 2.0;
    let rep = d.certify(Variant::Tight, Budget::default());
    assert_eq!(verdict(&rep, "theorem_5_1_ii_tight", None), Verdict::Holds);
    assert_eq!(verdict(&rep, "h_above_r_plus_delta", None), Verdict::Fails);
    assert!(!rep.all_hold);
}
