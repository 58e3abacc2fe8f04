//! Lemma 4.1 certificates: what holds, what the printed derivation gets wrong, the tight
//! constant, and canaries that show the prover can say no.

use cavoid_proofs::avoidance::Piece;
use cavoid_proofs::bnb::{pt, Budget};
use cavoid_proofs::hbounds::{contains, h_bounds};
use cavoid_proofs::lemma41::LemmaParams;
use cavoid_proofs::Verdict;

/// Example A: r = 3.67, Delta = 0.15, h = 10.19, R = 20.
fn example_a(n: usize) -> LemmaParams {
    LemmaParams {
        n,
        r: 3.67,
        delta: 0.15,
        h: 10.19,
        r_delta: 20.0 - 0.15,
    }
}

fn verdict(certs: &[cavoid_proofs::Certificate], id: &str) -> Verdict {
    certs
        .iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("no {id}"))
        .verdict
}

#[test]
fn lemma_4_1_holds_piece_by_piece_for_n_2_and_3() {
    for n in [2, 3] {
        let (rep, certs) = example_a(n).certify(Budget::default());
        for id in [
            "lemma_4_1",
            "lemma_4_1_y1",
            "lemma_4_1_y2a",
            "lemma_4_1_y2b",
            "gradient_norm",
        ] {
            assert_eq!(verdict(&certs, id), Verdict::Holds, "n = {n}: {id}");
        }
        // The proof's 1-norm route holds too (intermediate claims).
        for id in [
            "lemma_4_1_one_norm_y1",
            "lemma_4_1_one_norm_y2a",
            "lemma_4_1_one_norm_y2b",
        ] {
            assert_eq!(verdict(&certs, id), Verdict::Holds, "n = {n}: {id}");
        }
        assert_eq!(
            rep.tight_full_dimensional_check.as_ref().unwrap().verdict,
            Verdict::Holds,
            "n = {n}"
        );
        // Tight constant: 1/(r - Delta) = 1/3.52 here, certified to relative width <= 1e-9.
        let t = 1.0 / 3.52;
        assert!(rep.tight[0] <= t && t <= rep.tight[1], "{:?}", rep.tight);
        assert!(rep.tight_relative_width <= 1e-9);
        assert!(
            rep.tight_closed_form[0] <= rep.tight[1] && rep.tight[0] <= rep.tight_closed_form[1]
        );
        // The printed L exceeds the truth by the L1 factor (3 + 2 sqrt(n-1))/4 here.
        let factor = (3.0 + 2.0 * ((n - 1) as f64).sqrt()) / 4.0;
        let ratio = rep.ratio_paper_over_tight;
        assert!(ratio[0] > 1.0);
        if n == 3 {
            assert!((ratio[0] - factor).abs() < 1e-12, "{ratio:?} vs {factor}");
        }
    }
}

#[test]
fn printed_maximizer_step_fails_for_n_3_but_not_n_2() {
    let (_, c2) = example_a(2).certify(Budget::default());
    let (_, c3) = example_a(3).certify(Budget::default());
    assert_eq!(verdict(&c2, "lemma_4_1_step_maximizer"), Verdict::Holds);
    assert_eq!(verdict(&c3, "lemma_4_1_step_maximizer"), Verdict::Fails);
    // ... while the bound L1 that the step was meant to give still holds for n = 3.
    assert_eq!(verdict(&c3, "lemma_4_1_one_norm_y1"), Verdict::Holds);
}

/// Canary: a claim a hair below the true supremum must be refuted, with a witness that an
/// independent f64 computation confirms.
#[test]
fn canary_claim_just_below_the_tight_constant_is_refuted() {
    for n in [2, 3] {
        let lp = example_a(n);
        let (rep, _) = lp.certify(Budget::default());
        let c = rep.tight[0] * (1.0 - 1e-6);
        let proof = lp.two_norm_le(Piece::Y1, pt(c), Budget::default());
        assert_eq!(proof.verdict, Verdict::Fails, "n = {n}");
        let (w, _) = proof.witness.expect("witness");
        let rho = w.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(
            rho >= 3.52 * (1.0 - 1e-12) && 1.0 / rho > c,
            "witness |z| = {rho}"
        );
    }
}

#[test]
fn l2b_is_smaller_below_the_printed_threshold_not_above_it() {
    // The paper: "L2b becomes a less conservative bound if h > (1 + 4 sqrt(n) - 2 sqrt(n-1)) R_Delta / 8".
    // Certified: L2b < L2a exactly for h below that threshold.
    for n in [2, 3] {
        let rd = pt(20.0) - pt(0.15);
        let b = h_bounds(n, 3.67, rd, pt(0.16) / (pt(3.0) * pt(0.15)));
        let thr = b.printed_l2b_threshold[0];
        assert!(
            contains(&b.l2b_better, 0.5 * thr),
            "n = {n}: {:?}",
            b.l2b_better
        );
        assert!(!contains(&b.l2b_better, 0.5 * (thr + 19.85)), "n = {n}");
        let last = b.l2b_better.last().unwrap();
        assert!((last[1] - thr).abs() < 1e-9 * thr, "{last:?} vs {thr}");
    }
}

#[test]
fn example_a_h_is_just_outside_the_certified_admissible_set() {
    let rd = pt(20.0) - pt(0.15);
    let lbar = pt(0.16) / (pt(3.0) * pt(0.15));
    let b = h_bounds(2, 3.67, rd, lbar);
    // Branch (9) has a negative discriminant here: only (10) contributes.
    assert_eq!(b.printed_branch_a_defined, Some(false));
    assert_eq!(b.printed_branch_b_defined, Some(true));
    assert!(b.branch_a.is_empty());
    let [lo, hi] = b.printed.unwrap();
    assert!(
        (lo - 6.850234).abs() < 1e-5 && (hi - 10.187266).abs() < 1e-5,
        "{lo} {hi}"
    );
    assert!(!contains(&b.admissible, 10.19));
    assert!(contains(&b.admissible, 10.18));
    // With one branch the printed interval and the certified set agree (up to boundary slivers).
    assert!(
        b.printed_admits_failing.iter().all(|[a, c]| c - a < 1e-9),
        "{:?}",
        b.printed_admits_failing
    );
    assert!(
        b.printed_excludes_holding.iter().all(|[a, c]| c - a < 1e-9),
        "{:?}",
        b.printed_excludes_holding
    );
    // The tight variant admits far more: [1/L_bar, R_Delta - 1/L_bar] = [2.8125, 17.0375].
    let t = &b.admissible_tight;
    assert!(
        (t[0][0] - 2.8125).max(0.0) < 0.86 + 1e-9 && (t[0][1] - 17.0375).abs() < 1e-6,
        "{t:?}"
    );
}

/// Condition (ii) as printed demands r < h_lower, which the proof does not need: with r above
/// h_lower, admissible h (min(L2a, L2b) <= L_bar, r < h) exist but the printed condition rejects
/// every h. (On a grid of n = 2..7 and L_bar R_Delta in (0, 30) we found no case where the printed
/// hull [h_lower, h_upper] covers a gap between the two branches inside (0, R_Delta); both roots
/// of each branch lie in (0, R_Delta) because L2a and L2b blow up at both ends.)
#[test]
fn printed_condition_ii_rejects_admissible_h_when_r_exceeds_h_lower() {
    let rd = pt(20.0) - pt(0.15);
    let lbar = pt(0.16) / (pt(3.0) * pt(0.15));
    let r = 7.0;
    let b = h_bounds(2, r, rd, lbar);
    let [h_lower, _] = b.printed.unwrap();
    assert!(r > h_lower);
    assert!(contains(&b.admissible, 9.0), "{:?}", b.admissible);
    assert!(b.admissible[0][0] >= r);
}
