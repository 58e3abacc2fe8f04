//! The classes of false certificate that live inside the proofs crate (the others are in
//! `tests/suite/certify_classes.rs`): comparison direction, derived quantities rounded in f64, and the smaller defects.

use crate::common;

use cavoid_proofs::bnb::{iv, pt, Budget};
use cavoid_proofs::hbounds::{printed_bounds, union, PrintedStatus};
use cavoid_proofs::lemma41::LemmaParams;
use cavoid_proofs::theorem::Model;
use cavoid_proofs::{Variant, Verdict};
use common::paper_design;

fn verdict(rep: &cavoid_proofs::CertifyReport, id: &str) -> Verdict {
    rep.conditions.iter().find(|c| c.id == id).unwrap().verdict
}

/// Class 2: (ii) used to compare h with the outer hull [inf h_lower, sup h_upper], so an h
/// between inf and sup of h_upper's enclosure (possibly above the true h_upper) was certified.
/// Now h <= h_upper holds only when h <= inf h_upper.
#[test]
fn class_2_h_above_the_inf_of_the_printed_h_upper_enclosure_is_not_certified() {
    let base = paper_design();
    let (status, lu, _) = printed_bounds(base.n, pt(base.r_delta), pt(base.l_bar.unwrap()));
    assert_eq!(status, PrintedStatus::Defined);
    let (lo, hi) = lu.unwrap();
    assert!(hi.inf() < hi.sup(), "the enclosure has width: {hi:?}");
    let at = |h: f64| {
        let mut d = paper_design();
        d.h = h;
        verdict(
            &d.certify(Variant::Paper, Budget::default()),
            "theorem_5_1_ii",
        )
    };
    assert_eq!(at(hi.inf()), Verdict::Holds);
    assert_ne!(
        at(hi.sup()),
        Verdict::Holds,
        "sup h_upper is not certainly <= h_upper"
    );
    assert_ne!(at(f64::from_bits(hi.sup().to_bits() + 2)), Verdict::Holds);
    // The same at the lower end: h_lower <= h needs sup h_lower <= h.
    if lo.inf() < lo.sup() && lo.inf() > base.r {
        assert_ne!(at(lo.inf()), Verdict::Holds);
    }
}

/// Class 3: lambda_bar = m + a n of the added-mass field used to be an f64 sum (1 + 2 * 0.1
/// rounds down); its enclosure now contains the real value.
#[test]
fn class_3_lambda_bar_is_enclosed_not_rounded() {
    let (m, a, n) = (1.0, 0.1, 2);
    let f64_sum = m + a * n as f64;
    // Exact: 1 + 2 * 0.1000000000000000055511151231257827 = 1.2000000000000000111, while the
    // f64 sum is 1.1999999999999999556 (rounded down).
    assert_eq!(f64_sum, 1.2);
    let (_, lmax) = Model::AddedMassField {
        mass: m,
        added_mass: a,
        damping: 0.1,
    }
    .lambda_bounds(n);
    assert!(
        lmax.sup() > f64_sum,
        "sup {} must exceed the rounded-down sum {f64_sum}",
        lmax.sup()
    );
    assert!(lmax.inf() <= f64_sum);
}

/// Class 3: the controller holds R_Delta as an f64. Rounded to nearest, fl(20 - 0.15) lies
/// above the real 20 - 0.15, and the proof's pairing of (6) with theta_ij fails by a sliver.
#[test]
fn class_3_r_delta_rounded_up_fails_theta_covers_avoidance() {
    let mut d = paper_design();
    d.r_delta = 20.0 - 0.15;
    let rep = d.certify(Variant::Paper, Budget::default());
    assert_eq!(verdict(&rep, "theta_covers_avoidance"), Verdict::Fails);
    assert!(!rep.all_hold);
    let rep = paper_design().certify(Variant::Paper, Budget::default());
    assert_eq!(verdict(&rep, "theta_covers_avoidance"), Verdict::Holds);
}

/// Class 6: merging unsorted intervals used to swallow the gap between them.
#[test]
fn class_6_union_of_unsorted_intervals_keeps_the_gaps() {
    let a = vec![[5.0, 6.0]];
    let b = vec![[1.0, 2.0], [3.0, 4.0]];
    assert_eq!(union(&[&a, &b]), vec![[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]);
    assert_eq!(
        union(&[&vec![[1.0, 3.0]], &vec![[2.0, 5.0]]]),
        vec![[1.0, 5.0]]
    );
}

/// Class 6: when a discriminant's sign is not decided, (ii) is undecided, not fails.
#[test]
fn class_6_undecided_discriminant_sign_gives_undecided_ii() {
    // Branch (9)'s discriminant 1 + x^2 - 2x(1 + 2 sqrt 2) vanishes at x = k - sqrt(k^2 - 1),
    // k = 1 + 2 sqrt 2; an L_bar enclosure around it leaves the sign undecided.
    let n = 2;
    let k = 1.0 + 2.0 * 2f64.sqrt();
    let x = k - (k * k - 1.0).sqrt();
    let rd = 10.0;
    let l = x / rd;
    let (status, _, defined) = printed_bounds(n, pt(rd), iv(l * (1.0 - 1e-9), l * (1.0 + 1e-9)));
    assert_eq!(defined[0], None, "branch (9) undecided");
    assert_eq!(status, PrintedStatus::Undecided);
}

/// Class 6: the claim text and value of the printed maximizer step for n >= 6, where the
/// vertex sqrt(n-1) rho/2 lies beyond rho and the maximum is sqrt(n-1) rho^2 at t = rho.
#[test]
fn class_6_step_maximizer_is_capped_at_rho_for_n_at_least_6() {
    for n in [2usize, 3, 5, 6, 9] {
        let lp = LemmaParams {
            n,
            r: 3.67,
            delta: 0.15,
            h: 10.19,
            r_delta: 19.85,
        };
        let (_, certs) = lp.certify(Budget::default());
        let c = certs
            .iter()
            .find(|c| c.id == "lemma_4_1_step_maximizer")
            .unwrap();
        let printed = (3.0 + 2.0 * (n as f64 - 1.0).sqrt()) / 4.0;
        let truth = if n <= 5 {
            (n as f64 + 3.0) / 4.0
        } else {
            (n as f64 - 1.0).sqrt()
        };
        let m = printed - truth;
        assert!(
            c.margin[0] <= m && m <= c.margin[1] + 1e-15,
            "n = {n}: {:?} vs {m}",
            c.margin
        );
        if n >= 6 {
            assert!(c.claim.contains("t = rho"), "{}", c.claim);
        }
        assert_eq!(c.verdict == Verdict::Holds, n == 2 || m >= 0.0, "n = {n}");
    }
}
