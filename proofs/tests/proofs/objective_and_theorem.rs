//! Properties 4.1/4.2 for (17), canaries for beta, and verdicts that never come from f64.

use cavoid_proofs::bnb::{iv, pt};
use cavoid_proofs::objective::ObjectiveParams;
use cavoid_proofs::Verdict;

#[test]
fn beta_of_example_a_is_certified_above_the_printed_value() {
    // Printed: beta_1 = 0.234 (alpha = 3) and beta_3 = 0.196 (alpha = 2.5); sigma = 5, delta = 7.
    for (alpha, printed, lo_expected) in [(3.0, 0.234, 0.2355437845), (2.5, 0.196, 0.1962864870)] {
        let o = ObjectiveParams {
            alpha,
            sigma: 5.0,
            delta: 7.0,
        };
        let e = o.beta_enclosure();
        assert!(e.converged);
        assert!((e.hi - e.lo) <= 1e-9 * e.hi, "{e:?}");
        assert!((e.lo - lo_expected).abs() < 1e-9, "{e:?}");
        assert_eq!(o.certify_beta(printed, &e).verdict, Verdict::Fails);
        assert_eq!(o.certify_property_4_1().verdict, Verdict::Holds);
    }
    // Example B's printed beta = 0.15 does bound both objectives.
    for (alpha, sigma) in [(1.0, 3.0), (2.12, 7.0)] {
        let o = ObjectiveParams {
            alpha,
            sigma,
            delta: 2.0,
        };
        let e = o.beta_enclosure();
        assert_eq!(o.certify_beta(0.15, &e).verdict, Verdict::Holds, "{e:?}");
    }
}

#[test]
fn canary_beta_just_below_the_supremum_is_caught_with_a_witness() {
    let o = ObjectiveParams {
        alpha: 3.0,
        sigma: 5.0,
        delta: 7.0,
    };
    let e = o.beta_enclosure();
    let c = o.certify_beta(e.lo * (1.0 - 1e-6), &e);
    assert_eq!(c.verdict, Verdict::Fails);
    let d = c.witness.expect("a witness distance |q - q^d|")[0];
    // Independent f64 evaluation of |grad V^o| at the witness distance.
    let x: f64 = d / 5.0;
    let g = 3.0 * 7.0 / 5.0 * (1.0 - 1.0 / x.cosh()).powi(6) / x.cosh() * x.tanh();
    assert!(g > e.lo * (1.0 - 1e-6), "{g}");
    assert_eq!(
        o.certify_beta(e.hi * (1.0 + 1e-12), &e).verdict,
        Verdict::Holds
    );
}

#[test]
fn enclosures_contain_f64_evaluations_of_17() {
    let o = ObjectiveParams {
        alpha: 2.12,
        sigma: 7.0,
        delta: 2.0,
    };
    for k in 0..200 {
        let x = k as f64 * 0.1;
        let g = 2.12 * 2.0 / 7.0 * (1.0 - 1.0 / x.cosh()) / x.cosh() * x.tanh();
        let e = o.gradient_norm(pt(x));
        assert!(
            e.inf() - 1e-15 <= g && g <= e.sup() + 1e-15,
            "x = {x}: {g} not in {e:?}"
        );
        let m = o.gradient_norm_mv(iv(x, x + 0.05));
        assert!(m.sup() >= o.gradient_norm(pt(x + 0.025)).inf());
    }
}

/// A certified verdict is never issued where rounding decides. Claim: (1e16 + 1) - 1e16 <= 0.
/// f64 evaluates the left side to 0 and would say "holds"; the truth is 1 > 0. The interval
/// margin encloses the truth and the verdict is not "holds".
#[test]
fn no_certificate_from_f64_arithmetic() {
    let f64_margin = 0.0 - ((1e16f64 + 1.0) - 1e16);
    assert_eq!(f64_margin, 0.0, "f64 would certify the false claim");
    let lhs = (pt(1e16) + pt(1.0)) - pt(1e16);
    let margin = pt(0.0) - lhs;
    assert!(
        margin.contains(-1.0),
        "the enclosure contains the true margin -1"
    );
    assert_ne!(Verdict::of_margin(margin, false), Verdict::Holds);
    // And an undecidable margin stays undecided, never rounded to a yes.
    assert_eq!(
        Verdict::of_margin(iv(-1e-300, 1e-300), false),
        Verdict::Undecided
    );
}

/// sup |grad V^o| = (alpha / sigma) sup |grad V^o|_(alpha = sigma = 1): the scaled unit
/// enclosure (what `certify` uses, one branch and bound per delta) and the branch and bound on
/// g itself enclose the same supremum (they overlap), both within the stated relative width.
#[test]
fn beta_scaled_from_the_unit_enclosure_agrees_with_direct_branch_and_bound() {
    for (alpha, sigma, delta) in [
        (3.0, 5.0, 7.0),
        (2.12, 7.0, 2.0),
        (1e-3, 0.05, 1.5),
        (250.0, 3.3, 0.7),
        (1.0, 1.0, 12.0),
    ] {
        let o = ObjectiveParams {
            alpha,
            sigma,
            delta,
        };
        let scaled = o.beta_enclosure();
        let direct = o.direct_beta_enclosure();
        assert_eq!(
            scaled.converged, direct.converged,
            "{alpha} {sigma} {delta}"
        );
        assert!(
            scaled.lo <= direct.hi && direct.lo <= scaled.hi,
            "{alpha} {sigma} {delta}: {scaled:?} vs {direct:?}"
        );
        for e in [scaled, direct] {
            assert!(e.lo <= e.hi, "{e:?}");
            if e.converged {
                assert!(e.hi - e.lo <= 2e-10 * e.hi, "{e:?}");
            }
        }
    }
}
