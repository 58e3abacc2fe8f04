//! The two formula sets stay honest: at random points, the interval enclosures of the proofs
//! crate (V^a (5), its gradient (6), the objective (17) and its gradient norm) contain the core
//! crate's f64 values. The f64 values carry rounding error, so each enclosure is widened by a
//! stated bound on it (64 ulps relative plus 1e-300 absolute) before the containment check.

use cavoid::controller::AvoidanceFunction;
use cavoid::model::objective::Objective;
use cavoid::sensing::{uniform_in_ball, PairRng};
use cavoid_proofs::avoidance::AvoidanceParams;
use cavoid_proofs::bnb::pt;
use cavoid_proofs::objective::ObjectiveParams;
use inari::Interval;

fn contains_f64(e: Interval, x: f64) -> bool {
    let slack = 64.0 * f64::EPSILON * x.abs().max(e.mag()) + 1e-300;
    e.inf() - slack <= x && x <= e.sup() + slack
}

#[test]
fn interval_enclosures_contain_the_core_f64_values() {
    let mut checked = 0;
    for k in 0..4000u64 {
        let mut rng = PairRng::new(42, k, 0, 1);
        let n = 2 + (k % 2) as usize;
        let mut p = [0.0; 4];
        uniform_in_ball(&mut rng, 1.0, &mut p);
        let big_r = 5.0 + 30.0 * p[0].abs();
        let delta = 0.3 * p[1].abs();
        let rd = big_r - delta;
        let h = rd * (0.1 + 0.8 * p[2].abs());
        let mut z = vec![0.0; n];
        uniform_in_ball(&mut rng, 1.2 * rd, &mut z);
        let core = AvoidanceFunction::new(h, rd);
        let av = AvoidanceParams {
            n,
            rho_min: pt(0.0),
            h: pt(h),
            r_delta: pt(big_r) - pt(delta),
        };
        let d = cavoid::vecops::norm(&z);
        if d == 0.0 {
            continue;
        }
        let zb: Vec<Interval> = z.iter().map(|&x| pt(x)).collect();
        let mut s2 = pt(0.0);
        for x in &zb {
            s2 += x.sqr();
        }
        let v = av.value_radial(s2.sqrt());
        assert!(
            contains_f64(v, core.value(d)),
            "V^a: {} not in {v:?} (z = {z:?}, h = {h}, R_D = {rd})",
            core.value(d)
        );
        let mut g = vec![0.0; n];
        core.gradient(&z, &mut g);
        for (gi, e) in g.iter().zip(av.gradient(&zb)) {
            assert!(contains_f64(e, *gi), "(6): {gi} not in {e:?}");
        }
        // (17)
        let (alpha, sigma, dl) = (
            0.1 + 5.0 * p[3].abs(),
            0.5 + 10.0 * p[0].abs(),
            [2.0, 7.0, 1.5][(k % 3) as usize],
        );
        let obj = Objective::new(alpha, sigma, dl, vec![0.0; n]);
        let op = ObjectiveParams {
            alpha,
            sigma,
            delta: dl,
        };
        let x = d / sigma;
        let e = op.gradient_norm(pt(x));
        assert!(
            contains_f64(e, obj.gradient_norm_at(x)),
            "|grad (17)|: {} not in {e:?} (x = {x})",
            obj.gradient_norm_at(x)
        );
        let val = pt(alpha) * op.value_over_alpha(pt(x));
        assert!(
            contains_f64(val, obj.value(&z)),
            "(17): {} not in {val:?}",
            obj.value(&z)
        );
        checked += 1;
    }
    assert!(checked > 3900);
}

/// One home for Theorem 5.1's arithmetic: every f64 twin in `cavoid::model::theory` lies within
/// rounding of the certified enclosure of `cavoid_proofs::quantities` at random inputs.
#[test]
fn theory_f64_twins_lie_in_the_certified_quantities() {
    use cavoid::model::theory as t;
    use cavoid_proofs::quantities as q;
    for k in 0..2000u64 {
        let mut p = [0.0; 8];
        let mut rng = PairRng::new(7, k, 0, 1);
        uniform_in_ball(&mut rng, 1.0, &mut p);
        let u = |i: usize| p[i].abs() + 1e-3;
        let n = 1 + (k % 6) as usize;
        let na = 2 + (k % 9) as usize;
        let (eps, delta, mu, beta) = (u(0).min(0.99), u(1), 1.0 + 100.0 * u(2), u(3));
        let (mass, added, eta, mu_bar) = (u(4) * 10.0, u(5), u(6) * 5.0, 1.0 + 50.0 * u(7));
        let l = u(2) * 3.0;
        let pairs: [(f64, Interval); 10] = [
            (t::c_n(n), q::c_n(n)),
            (t::l_bar_max(eps, na, delta), q::l_bar_max(eps, na, delta)),
            (
                t::mu_bar_law_4(mu, na, eps, beta),
                q::mu_bar_law_4(mu, na, eps, beta),
            ),
            (t::gamma_law_4(eps, mu_bar), q::gamma_law_4(eps, mu_bar)),
            (t::r_min_paper(n, l, delta), q::r_min_paper(n, pt(l), delta)),
            (t::r_min_tight(l, delta), q::r_min_tight(pt(l), delta)),
            (t::lambda_max(mass, added, n), q::lambda_max(mass, added, n)),
            (
                t::kinetic_term(t::lambda_max(mass, added, n), eta, mu_bar),
                q::kinetic_term(q::lambda_max(mass, added, n), eta, mu_bar),
            ),
            (
                t::alpha_budget(20.0 - delta, 10.0, 3.0, eta),
                q::alpha_budget(pt(20.0 - delta), 10.0, 3.0, pt(eta)),
            ),
            (
                t::theta_dominance_margin(eps * mu_bar, mu_bar, na, delta, l),
                q::theta_dominance_margin(eps * mu_bar, mu_bar, na, delta, pt(l)),
            ),
        ];
        for (i, (x, e)) in pairs.iter().enumerate() {
            assert!(
                contains_f64(*e, *x),
                "quantity {i} at k = {k}: {x} not in {e:?}"
            );
        }
        // Lemma 4.1's constants, on a design with r - Delta > 0 and 0 < h < R_Delta.
        let (r, rd) = (delta + 0.5 + 5.0 * u(4), 30.0 + 20.0 * u(5));
        let h = rd * (0.1 + 0.8 * u(6).min(1.0));
        let f = t::lemma_4_1_paper(n, r, delta, h, rd);
        let e = q::lemma_4_1_paper(n, r, delta, h, pt(rd));
        for (j, (x, e)) in f.iter().zip(e).enumerate() {
            assert!(
                contains_f64(e, *x),
                "L constant {j} at k = {k}: {x} not in {e:?}"
            );
        }
        let (x, e) = (
            t::lemma_4_1_tight(n, r, delta, h, rd),
            q::lemma_4_1_tight(n, r, delta, h, pt(rd)),
        );
        assert!(contains_f64(e, x), "L* at k = {k}: {x} not in {e:?}");
    }
}

/// The f64 printed h-bounds of condition (ii) (`cavoid::model::theory::printed_h_bounds`, used by the
/// fuzz suite's theorem designs and `cavoid check`) lie within rounding of the certified
/// enclosures of `cavoid_proofs::hbounds::printed_bounds`, and both agree on whether they exist.
#[test]
fn printed_h_bounds_f64_lie_in_their_certified_enclosures() {
    use cavoid_proofs::hbounds::{printed_bounds, PrintedStatus};
    let mut defined = 0;
    for k in 0..2000u64 {
        let mut p = [0.0; 4];
        let mut rng = PairRng::new(11, k, 0, 1);
        uniform_in_ball(&mut rng, 1.0, &mut p);
        let n = 1 + (k % 6) as usize;
        let rd = 5.0 + 30.0 * p[0].abs();
        let l_bar = (0.01 + 3.0 * p[1].abs()) / rd * 10.0;
        let f = cavoid::model::theory::printed_h_bounds(l_bar, rd, n);
        let (status, lu, _) = printed_bounds(n, pt(rd), pt(l_bar));
        match (status, f, lu) {
            (PrintedStatus::Defined, Some((lo, hi)), Some((el, eh))) => {
                assert!(contains_f64(el, lo), "k = {k}: h_lower {lo} not in {el:?}");
                assert!(contains_f64(eh, hi), "k = {k}: h_upper {hi} not in {eh:?}");
                defined += 1;
            }
            (PrintedStatus::Undefined, None, None) => {}
            // Rounding may decide a discriminant the enclosure leaves undecided.
            (PrintedStatus::Undecided, ..) => {}
            other => panic!("k = {k}: f64 and certified disagree: {other:?}"),
        }
    }
    assert!(defined > 100, "{defined}");
}
