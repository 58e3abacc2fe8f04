//! Threshold tests to the ulp: one `#[test]` per numeric hypothesis id of the ledger.
//!
//! For each condition we pick one parameter the condition is monotone in, compute the exact
//! threshold of that parameter independently of the crate (rug: `Rational`, exact for + - * / of
//! f64 inputs, or `Float` at 256 bits where a square root or a maximum of (17) enters), and
//! certify designs at the f64 neighbours of the threshold (the nearest f64 and several ulps on
//! either side; for branch-and-bound quantities relative steps around the enclosure band). At
//! every probe the verdict of the condition (for the varied agent where the condition is per
//! agent) is compared with the exact truth of the claim at that parameter value:
//!
//! * `Holds` only where the claim is true,
//! * `Fails` only where the claim is false,
//! * `Undecided` only inside the band stated per test,
//!
//! and every sweep must see both a `Holds` and a `Fails` (it straddles the threshold and is decided
//! away from it).
//!
//! Budget: the probes certify with `FAST` = 50 000 boxes (default min_rel_width). The ledger's
//! branch-and-bound entries need about 13 000 boxes for these designs (the coverage test checks
//! that the base designs give the same ledger with `Budget::default()`); what the smaller budget
//! cuts is the full-dimensional cross-check of the tight constant in `LipschitzReport` (500 000
//! boxes, not a ledger entry). The tests that read the tight enclosure assert it converged.

use cavoid_proofs::bnb::Budget;
use cavoid_proofs::objective::{ObjectiveParams, BETA_REL_TOL};
use cavoid_proofs::*;
use rug::float::Round;
use rug::ops::Pow;
use rug::{Float, Rational};
use std::cmp::Ordering;

// ---------------------------------------------------------------------------------------------
// The id lists.

/// Every numeric hypothesis id with a `threshold_<id>` test in this file.
const TESTED_IDS: &[&str] = &[
    "initial_separation",
    "initial_speed",
    "sensing_bound",
    "property_2_2",
    "dissipation",
    "objective_gradient_bound",
    "mu_bar_law_4",
    "gamma_law_4",
    "input_bound",
    "epsilon_range",
    "lemma_4_1_domain",
    "theta_covers_avoidance",
    "h_above_r_plus_delta",
    "l_bar_range",
    "theorem_5_1_i",
    "theorem_5_1_ii",
    "lipschitz_bound",
    "theta_dominance",
    "theorem_5_1_iii",
    "theorem_5_1_i_tight",
    "theorem_5_1_ii_tight",
    "lipschitz_bound_tight",
    "theta_dominance_tight",
    "corollary_5_1_epsilon",
    "corollary_5_1_r",
    "corollary_5_1_h",
    "corollary_5_1",
];

/// Hypothesis ids without a threshold test, with the reason.
const NOT_THRESHOLD_TESTED: &[(&str, &str)] = &[
    ("property_2_1", "structural: holds by the model's definition, no margin"),
    ("continuous_loop", "structural: a property of the file's loop, no margin"),
    ("control_law", "structural: whether the law is (2)-(6) as printed, no margin"),
    ("property_4_1", "branch and bound over x of (1 - sech x)^delta in [0, 1]: true for every design, no parameter threshold"),
    ("gradient_norm", "branch and bound of |phi'| <= 1: true for every design, no parameter threshold"),
    ("lemma_4_1", "branch and bound of the Jacobian's 2-norm against (7): no closed-form threshold (the printed L is an over-bound)"),
    ("lemma_4_1_tight", "holds whenever the tight enclosure is finite (margin is its width); its value is tested via lipschitz_bound_tight"),
];

// ---------------------------------------------------------------------------------------------
// Exact arithmetic (rug) and ulp stepping.

const PREC: u32 = 256;

fn rat(x: f64) -> Rational {
    Rational::from_f64(x).expect("finite f64")
}

fn flt(x: f64) -> Float {
    Float::with_val(PREC, x)
}

fn rflt(r: &Rational) -> Float {
    Float::with_val(PREC, r)
}

/// Total order key of an f64 (the two zeros share key 0).
fn key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    if b < 0 {
        -(b & i64::MAX)
    } else {
        b
    }
}

fn from_key(k: i64) -> f64 {
    if k < 0 {
        -f64::from_bits((-k) as u64)
    } else {
        f64::from_bits(k as u64)
    }
}

/// x moved by k ulps (through zero and across signs).
fn step(x: f64, k: i64) -> f64 {
    from_key(key(x) + k)
}

/// The f64 nearest to an exact rational (ties: either).
fn nearest_rat(r: &Rational) -> f64 {
    let t = r.to_f64(); // truncates towards zero
    let mut best = t;
    for c in [step(t, -1), step(t, 1)] {
        let d = (rat(c) - r).abs();
        if d < (rat(best) - r).abs() {
            best = c;
        }
    }
    best
}

/// The largest f64 <= r.
fn down_rat(r: &Rational) -> f64 {
    let mut f = nearest_rat(r);
    if rat(f) > *r {
        f = step(f, -1);
    }
    f
}

/// The f64 nearest to a 256-bit value.
fn nearest_flt(x: &Float) -> f64 {
    x.to_f64_round(Round::Nearest)
}

/// Ordering of a and b, two values computed at 256 bits (relative error far below 2^-200):
/// panics if they are too close for that precision to decide.
fn cmp_flt(a: &Float, b: &Float) -> Ordering {
    let d = Float::with_val(PREC, a - b);
    let scale = Float::with_val(PREC, a.abs_ref()).max(&Float::with_val(PREC, b.abs_ref()));
    let tol = scale * Float::with_val(PREC, Float::u_exp(1, -200));
    if Float::with_val(PREC, d.abs_ref()) <= tol {
        panic!("{a} and {b} are too close to compare at {PREC} bits");
    }
    if d > 0 {
        Ordering::Greater
    } else {
        Ordering::Less
    }
}

fn ge_f(a: &Float, b: &Float) -> bool {
    cmp_flt(a, b) == Ordering::Greater
}

fn le_f(a: &Float, b: &Float) -> bool {
    cmp_flt(a, b) == Ordering::Less
}

/// Spacing of f64 at x (the ulp above |x|).
fn ulp(x: f64) -> f64 {
    let a = x.abs();
    step(a, 1) - a
}

// ---------------------------------------------------------------------------------------------
// Designs.

/// The controller's R_Delta: the largest f64 not above the real R - Delta, computed exactly.
fn r_delta(big_r: f64, delta: f64) -> f64 {
    down_rat(&(rat(big_r) - rat(delta)))
}

const POINT_MASS: Model = Model::PointMass {
    mass: 1.5,
    damping: 0.06666666666666667,
};
const ETAS: [f64; 4] = [
    1.000000000001,
    1.000000000001,
    2.000000000002,
    3.0000000000030003,
];
const Q0S: [[f64; 2]; 4] = [[35.0, 0.0], [0.0, -35.0], [-35.0, 0.0], [0.0, 35.0]];
const QD0S: [[f64; 2]; 4] = [
    [-0.7071067811865475, 0.7071067811865475],
    [0.7071067811865475, 0.7071067811865475],
    [1.414213562373095, -1.414213562373095],
    [-2.1213203435596424, -2.1213203435596424],
];

fn agents(na: usize, alpha: f64, beta: f64, mu_bar: f64, gamma: f64) -> Vec<AgentDesign> {
    (0..na)
        .map(|i| AgentDesign {
            mu: 100.0,
            mu_bar,
            gamma,
            beta,
            eta: ETAS[i],
            model: POINT_MASS,
            objective: ObjectiveParams {
                alpha,
                sigma: 5.0,
                delta: 7.0,
            },
            q0: Q0S[i].to_vec(),
            qd0: QD0S[i].to_vec(),
        })
        .collect()
}

/// scenarios/designed_example_a_paper.json with its first `na` agents (Variant::Paper).
fn paper(na: usize) -> Design {
    Design {
        n: 2,
        big_r: 20.0,
        delta: 0.15,
        r_delta: r_delta(20.0, 0.15),
        r_star: 2.0,
        r: 2.0000000038500003,
        h: 17.208505074445974,
        epsilon: 0.32,
        l_bar: Some(0.675675675),
        agents: agents(
            na,
            3.9897385197263904,
            0.31325270340338124,
            27.523546574761188,
            8.807534903923578,
        ),
        sensing: SensingBound::Radius(0.15),
        sensing_name: "uniform_ball".into(),
        continuous_loop: true,
        law_is_paper: true,
    }
}

/// scenarios/designed_example_a_tight.json with its first `na` agents (Variant::Tight).
fn tight(na: usize) -> Design {
    Design {
        r: 2.0,
        h: 19.390816306221428,
        epsilon: 0.98,
        l_bar: Some(2.1777777756000005),
        agents: agents(
            na,
            4.240868110478198,
            0.3329700414741938,
            23.185878649372555,
            22.7221610763851,
        ),
        ..paper(na)
    }
}

/// A Delta = 0 design (Corollary 5.1): two agents of Example A with eps = 0, gamma = 0,
/// R_Delta = R = 20, r = r* = 2, exact sensing.
fn corollary() -> Design {
    Design {
        delta: 0.0,
        r_delta: r_delta(20.0, 0.0),
        r: 2.0,
        epsilon: 0.0,
        l_bar: None,
        agents: agents(
            2,
            3.9897385197263904,
            0.31325270340338124,
            27.523546574761188,
            0.0,
        ),
        sensing: SensingBound::Radius(0.0),
        sensing_name: "none".into(),
        ..paper(2)
    }
}

const FAST: Budget = Budget {
    max_boxes: 50_000,
    min_rel_width: 1e-12,
};

// ---------------------------------------------------------------------------------------------
// Probes and sweeps.

#[derive(Debug, Clone, Copy)]
struct Probe {
    value: f64,
    /// Offset (ulps or relative steps) from the threshold, for the report.
    offset: i64,
    undecided_ok: bool,
}

/// The nearest f64 `t` to the threshold and `t + k ulps` for |k| <= reach; undecided allowed
/// for |k| <= band.
fn ulp_probes(t: f64, band: i64, reach: i64) -> Vec<Probe> {
    assert!(reach >= band + 3 && reach >= 3);
    (-reach..=reach)
        .map(|k| Probe {
            value: step(t, k),
            offset: k,
            undecided_ok: k.abs() <= band,
        })
        .collect()
}

/// Around a threshold `t` (256 bits): t (1 + k rel) rounded to nearest, |k| <= reach; undecided
/// allowed where |value - t| <= band_abs.
fn rel_probes(t: &Float, rel: f64, reach: i64, band_abs: &Float) -> Vec<Probe> {
    (-reach..=reach)
        .map(|k| {
            let v = nearest_flt(&Float::with_val(
                PREC,
                t * Float::with_val(PREC, 1 + Float::with_val(PREC, k) * rel),
            ));
            let dist = Float::with_val(PREC, flt(v) - t).abs();
            Probe {
                value: v,
                offset: k,
                undecided_ok: dist <= *band_abs,
            }
        })
        .collect()
}

/// ulp probes whose undecided allowance comes from a distance `band_abs` to the exact threshold.
fn ulp_probes_abs(t: &Float, reach: i64, band_abs: &Float) -> Vec<Probe> {
    let t0 = nearest_flt(t);
    (-reach..=reach)
        .map(|k| {
            let v = step(t0, k);
            let dist = Float::with_val(PREC, flt(v) - t).abs();
            Probe {
                value: v,
                offset: k,
                undecided_ok: dist <= *band_abs,
            }
        })
        .collect()
}

fn with_neg_zero(mut p: Vec<Probe>) -> Vec<Probe> {
    p.push(Probe {
        value: -0.0,
        offset: 0,
        undecided_ok: false,
    });
    p
}

struct Sweep<'a> {
    name: &'a str,
    id: &'a str,
    agent: Option<usize>,
    variant: Variant,
    budget: Budget,
    /// Also check: the tight enclosure converged to its relative tolerance.
    tight_converged: bool,
}

impl Sweep<'_> {
    /// Certify `make(v)` for each probe and compare the verdict with `truth(v)`.
    fn run(&self, probes: &[Probe], make: impl Fn(f64) -> Design, truth: impl Fn(f64) -> bool) {
        let mut errors = Vec::new();
        let (mut seen_holds, mut seen_fails) = (false, false);
        println!("{} ({}, agent {:?}):", self.name, self.id, self.agent);
        for p in probes {
            let d = make(p.value);
            let rep = d.certify(self.variant, self.budget);
            let mine: Vec<&Certificate> = rep
                .conditions
                .iter()
                .filter(|c| c.id == self.id && c.agent == self.agent)
                .collect();
            assert_eq!(
                mine.len(),
                1,
                "{}: {} for agent {:?}",
                self.name,
                self.id,
                self.agent
            );
            let c = mine[0];
            assert_eq!(c.role, Role::Hypothesis, "{}: {}", self.name, self.id);
            // The other agents' entries of a per-agent condition are untouched by the probe.
            if self.agent.is_some() {
                for o in rep
                    .conditions
                    .iter()
                    .filter(|o| o.id == self.id && o.agent != self.agent)
                {
                    if o.verdict != Verdict::Holds {
                        errors.push(format!(
                            "  {} = {:e}: agent {:?} (not varied) is {:?}",
                            self.id, p.value, o.agent, o.verdict
                        ));
                    }
                }
            }
            if self.tight_converged {
                let w = rep.lipschitz.tight_relative_width;
                assert!(
                    w <= 1e-12,
                    "{}: tight enclosure not converged ({w})",
                    self.name
                );
            }
            let t = truth(p.value);
            let ok = match c.verdict {
                Verdict::Holds => t,
                Verdict::Fails => !t,
                Verdict::Undecided => p.undecided_ok,
            };
            seen_holds |= c.verdict == Verdict::Holds;
            seen_fails |= c.verdict == Verdict::Fails;
            let line = format!(
                "  {:>4} {:<24e} bits {:#018x} exact {:<5} verdict {:<9} margin [{:e}, {:e}]{}",
                p.offset,
                p.value,
                p.value.to_bits(),
                t,
                format!("{:?}", c.verdict),
                c.margin[0],
                c.margin[1],
                if ok { "" } else { "   <-- WRONG" }
            );
            println!("{line}");
            if !ok {
                errors.push(line);
            }
        }
        assert!(
            errors.is_empty(),
            "{}: verdicts on the wrong side of the exact threshold or undecided outside the band:\n{}",
            self.name,
            errors.join("\n")
        );
        assert!(
            seen_holds && seen_fails,
            "{}: the sweep must see both holds and fails",
            self.name
        );
    }
}

fn sweep<'a>(name: &'a str, id: &'a str, agent: Option<usize>, variant: Variant) -> Sweep<'a> {
    Sweep {
        name,
        id,
        agent,
        variant,
        budget: FAST,
        tight_converged: false,
    }
}

// ---------------------------------------------------------------------------------------------
// Exact quantities shared by several tests.

/// sup_x>=0 of |grad V^o| for (17): (alpha delta / sigma) (1 - sech x)^(delta-1) sech x tanh x,
/// maximized at 256 bits by golden-section search (the function is unimodal on x > 0).
fn beta_star(o: &ObjectiveParams) -> Float {
    let c = Float::with_val(PREC, flt(o.alpha) * flt(o.delta)) / flt(o.sigma);
    let p = Float::with_val(PREC, flt(o.delta) - 1);
    let g = |x: &Float| -> Float {
        let s = Float::with_val(PREC, x.sech_ref());
        let t = Float::with_val(PREC, x.tanh_ref());
        let u = Float::with_val(PREC, 1 - &s);
        Float::with_val(PREC, &c * u.pow(&p)) * s * t
    };
    // Coarse scan for the bracket.
    let (mut best, mut bx) = (flt(0.0), 0.0);
    for k in 1..=6000 {
        let x = k as f64 * 0.01;
        let v = g(&flt(x));
        if v > best {
            best = v;
            bx = x;
        }
    }
    let (mut a, mut b) = (flt(bx - 0.01), flt(bx + 0.01));
    let phi = Float::with_val(PREC, (Float::with_val(PREC, 5).sqrt() - 1u32) / 2u32);
    for _ in 0..400 {
        let w = Float::with_val(PREC, &b - &a);
        let x1 = Float::with_val(PREC, &b - Float::with_val(PREC, &w * &phi));
        let x2 = Float::with_val(PREC, &a + Float::with_val(PREC, &w * &phi));
        if g(&x1) < g(&x2) {
            a = x1;
        } else {
            b = x2;
        }
    }
    let m = Float::with_val(PREC, (a + b) / 2u32);
    g(&m)
}

/// The printed constants (8)-(10) and (7) for n = 2 at 256 bits: (L1, L2a, L2b, L).
fn paper_l(d: &Design) -> (Float, Float, Float, Float) {
    let n = d.n as u32;
    let cn = Float::with_val(PREC, 3 + 2 * Float::with_val(PREC, n - 1).sqrt());
    let sn = Float::with_val(PREC, n).sqrt();
    let (r, dl, h, rd) = (flt(d.r), flt(d.delta), flt(d.h), flt(d.r_delta));
    let l1 = Float::with_val(
        PREC,
        &cn / Float::with_val(PREC, 4 * Float::with_val(PREC, &r - &dl)),
    );
    let hb = Float::with_val(PREC, &h * Float::with_val(PREC, &rd - &h));
    let l2a = Float::with_val(PREC, 1 / h.clone()) + Float::with_val(PREC, &rd * &sn) / &hb;
    let l2b = Float::with_val(PREC, 1 / Float::with_val(PREC, &rd - &h))
        + Float::with_val(PREC, &cn * &rd) / Float::with_val(PREC, 4 * &hb);
    let l = l1.clone().max(&l2a.clone().min(&l2b));
    (l1, l2a, l2b, l)
}

/// The tight constant max(1/(r - Delta), 1/h, 1/(R_Delta - h)) (exact): the supremum over Y of
/// max(|phi''|, |phi'/rho|), the 2-norm of the Hessian of the radial V^a (on Y1 1/rho, largest at
/// r - Delta; on Y2 max(1, R_Delta/rho - 1)/(R_Delta - h), largest at rho = h).
fn tight_l(d: &Design) -> Rational {
    let a = Rational::from(1) / (rat(d.r) - rat(d.delta));
    let b = Rational::from(1) / rat(d.h);
    let c = Rational::from(1) / (rat(d.r_delta) - rat(d.h));
    a.max(b).max(c)
}

/// The printed closed forms of (ii) (n = 2 constants, "2L" read as 2 L_bar) at 256 bits:
/// (h_lower, h_upper) over the branches with non-negative discriminant.
fn printed_h(d: &Design) -> (Float, Float) {
    let n = d.n as u32;
    let lb = flt(d.l_bar.unwrap());
    let x = Float::with_val(PREC, &lb * flt(d.r_delta));
    let sn = Float::with_val(PREC, n).sqrt();
    let ka = Float::with_val(PREC, 2 * Float::with_val(PREC, 1 + 2 * sn));
    let kb = Float::with_val(PREC, 5 + 2 * Float::with_val(PREC, n - 1).sqrt());
    let two_l = Float::with_val(PREC, 2 * &lb);
    let mut lows = vec![];
    let mut ups = vec![];
    for (k, plus) in [(ka, true), (kb, false)] {
        let disc = Float::with_val(PREC, 1 + Float::with_val(PREC, x.square_ref()))
            - Float::with_val(PREC, &x * &k);
        if disc < 0 {
            continue;
        }
        let s = disc.sqrt();
        let base = if plus {
            Float::with_val(PREC, &x + 1)
        } else {
            Float::with_val(PREC, &x - 1)
        };
        lows.push(Float::with_val(PREC, &base - &s) / &two_l);
        ups.push(Float::with_val(PREC, &base + &s) / &two_l);
    }
    let lo = lows
        .into_iter()
        .reduce(|a, b| a.min(&b))
        .expect("a defined branch");
    let hi = ups
        .into_iter()
        .reduce(|a, b| a.max(&b))
        .expect("a defined branch");
    (lo, hi)
}

/// sum_i lambda_bar_i eta_i^2 / (2 mu_bar_i) for point masses (lambda_bar = m), exact.
fn kinetic(d: &Design) -> Rational {
    let mut s = Rational::new();
    for a in &d.agents {
        let m = match a.model {
            Model::PointMass { mass, .. } => rat(mass),
            Model::AddedMassField { .. } | Model::Claimed { .. } => panic!("point masses only"),
        };
        s += m * rat(a.eta).square() / (Rational::from(2) * rat(a.mu_bar));
    }
    s
}

/// The (iii) / (15) budget (R_Delta + h)/2 - r - kinetic, exact.
fn alpha_budget(d: &Design) -> Rational {
    (rat(d.r_delta) + rat(d.h)) / Rational::from(2) - rat(d.r) - kinetic(d)
}

// ---------------------------------------------------------------------------------------------
// Scenario-scope hypotheses.

/// initial_separation: |q_0(0) - q_1(0)| >= R with q_0 = (x, 0), q_1 = (0, 7): x >= sqrt(351).
/// Band: 2 ulps (the margin sqrt(x^2 + 49) - 20 is enclosed within about 2 ulp(20) = 4 ulp(x)
/// wide, so |x - x*| <= 2 ulp(x) either side).
#[test]
fn threshold_initial_separation() {
    let t = nearest_flt(&Float::with_val(PREC, 351).sqrt());
    let make = |x: f64| {
        let mut d = paper(2);
        d.agents[0].q0 = vec![x, 0.0];
        d.agents[1].q0 = vec![0.0, 7.0];
        d
    };
    let truth = |x: f64| rat(x).square() + rat(49.0) >= rat(400.0);
    sweep(
        "initial_separation vs q_0(0).x",
        "initial_separation",
        None,
        Variant::Paper,
    )
    .run(&ulp_probes(t, 2, 5), make, truth);
}

/// initial_speed: |q_dot_1(0)| <= eta_1 with q_dot_1(0) = (0.7071067811865475, 0.7071067811865475):
/// eta_1 >= sqrt(2 * 0.7071067811865475^2). Band 0: the ledger compares the squares of the f64
/// data exactly.
#[test]
fn threshold_initial_speed() {
    let v = 0.7071067811865475;
    let s2 = rat(v).square() * Rational::from(2);
    let t = nearest_flt(&rflt(&s2).sqrt());
    let make = |eta: f64| {
        let mut d = paper(2);
        d.agents[1].eta = eta;
        d
    };
    let truth = |eta: f64| eta >= 0.0 && rat(eta).square() >= s2;
    sweep(
        "initial_speed vs eta_1",
        "initial_speed",
        Some(1),
        Variant::Paper,
    )
    .run(&ulp_probes(t, 0, 5), make, truth);
}

/// sensing_bound: three models, each decided exactly from its f64 data (band 0). Radius(b) <=
/// Delta: b = Delta exactly. Quantization(s): s sqrt(2)/2 <= Delta, s^2 <= 2 Delta^2. Vectors
/// {(x, 0.1)}: x^2 + 0.1^2 <= Delta^2.
#[test]
fn threshold_sensing_bound() {
    let dl = rat(0.15);
    sweep(
        "sensing_bound vs Radius",
        "sensing_bound",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(0.15, 0, 3),
        |b| SensingBound::Radius(b).with(paper(2)),
        |b| rat(b) <= dl,
    );
    let t = nearest_flt(&Float::with_val(
        PREC,
        rflt(&(Rational::from(2) * dl.clone().square())).sqrt(),
    ));
    sweep(
        "sensing_bound vs Quantization step",
        "sensing_bound",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(t, 0, 5),
        |s| SensingBound::Quantization(s).with(paper(2)),
        |s| rat(s).square() * Rational::from(2) / Rational::from(4) <= dl.clone().square(),
    );
    let y = rat(0.1).square();
    let t = nearest_flt(&rflt(&(dl.clone().square() - y.clone())).sqrt());
    sweep(
        "sensing_bound vs Vectors (x, 0.1)",
        "sensing_bound",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(t, 0, 8),
        |x| SensingBound::Vectors(vec![vec![x, 0.1]]).with(paper(2)),
        |x| rat(x).square() + y.clone() <= dl.clone().square(),
    );
}

trait WithSensing {
    fn with(self, d: Design) -> Design;
}
impl WithSensing for SensingBound {
    fn with(self, mut d: Design) -> Design {
        d.sensing = self;
        d
    }
}

// ---------------------------------------------------------------------------------------------
// Model and gains.

/// property_2_2: lambda_min = m_1 > 0 (strict), m_1 around 0 (subnormals, -0). Band 0.
#[test]
fn threshold_property_2_2() {
    let make = |m: f64| {
        let mut d = paper(2);
        d.agents[1].model = Model::PointMass {
            mass: m,
            damping: 0.06666666666666667,
        };
        d
    };
    sweep(
        "property_2_2 vs m_1",
        "property_2_2",
        Some(1),
        Variant::Paper,
    )
    .run(&with_neg_zero(ulp_probes(0.0, 0, 3)), make, |m| m > 0.0);
}

/// A model of the user's own (`Dynamics::Custom` in the simulator) states its Property 2.2
/// bounds; nothing checks them, so Properties 2.1 and 2.2 are undecided and the ledger never
/// holds, however good the claimed numbers (here exactly the point mass's).
#[test]
fn a_claimed_model_leaves_properties_2_1_and_2_2_undecided() {
    let base = paper(2);
    assert!(base.certify(Variant::Paper, Budget::default()).all_hold);
    let mut d = base.clone();
    d.agents[1].model = Model::Claimed {
        lambda_min: 1.5,
        lambda_max: 1.5,
        damping: 0.06666666666666667,
    };
    let rep = d.certify(Variant::Paper, Budget::default());
    for id in ["property_2_1", "property_2_2"] {
        let c = rep
            .conditions
            .iter()
            .find(|c| c.id == id && c.agent == Some(1))
            .unwrap_or_else(|| panic!("{id} for agent 2"));
        assert_eq!(c.verdict, Verdict::Undecided, "{id}: {}", c.claim);
    }
    assert!(!rep.all_hold);
}

/// dissipation: rho_1 >= 0, rho_1 around 0 (subnormals, -0). Band 0.
#[test]
fn threshold_dissipation() {
    let make = |rho: f64| {
        let mut d = paper(2);
        d.agents[1].model = Model::PointMass {
            mass: 1.5,
            damping: rho,
        };
        d
    };
    sweep(
        "dissipation vs rho_1",
        "dissipation",
        Some(1),
        Variant::Paper,
    )
    .run(&with_neg_zero(ulp_probes(0.0, 0, 3)), make, |rho| {
        rho >= 0.0
    });
}

/// objective_gradient_bound: sup |grad V^o_1| <= beta_1, threshold beta* (256-bit golden-section
/// maximum of (17)). The verdict compares with a branch-and-bound enclosure of relative width
/// <= BETA_REL_TOL = 1e-10: band |beta - beta*| <= 1e-10 beta*. Probes: beta* (1 + k 4e-11),
/// |k| <= 6, and the ulp neighbours of beta* (inside the band).
#[test]
fn threshold_objective_gradient_bound() {
    let b = beta_star(&paper(2).agents[1].objective);
    let band = Float::with_val(PREC, &b * BETA_REL_TOL);
    let mut probes = rel_probes(&b, 4e-11, 6, &band);
    probes.extend(ulp_probes_abs(&b, 3, &band));
    let make = |beta: f64| {
        let mut d = paper(2);
        d.agents[1].beta = beta;
        d
    };
    sweep(
        "objective_gradient_bound vs beta_1",
        "objective_gradient_bound",
        Some(1),
        Variant::Paper,
    )
    .run(&probes, make, |beta| ge_f(&flt(beta), &b));
}

/// mu_bar_law_4: mu_bar_1 <= mu/(N - 1 + eps + beta) (exact rational). Band 2 ulps.
#[test]
fn threshold_mu_bar_law_4() {
    let d0 = paper(2);
    let a = &d0.agents[1];
    let law = rat(a.mu) / (Rational::from(d0.agents.len() - 1) + rat(d0.epsilon) + rat(a.beta));
    let make = |mb: f64| {
        let mut d = paper(2);
        d.agents[1].mu_bar = mb;
        d
    };
    sweep(
        "mu_bar_law_4 vs mu_bar_1",
        "mu_bar_law_4",
        Some(1),
        Variant::Paper,
    )
    .run(&ulp_probes(nearest_rat(&law), 2, 5), make, |mb| {
        rat(mb) <= law
    });
}

/// gamma_law_4: gamma_1 <= eps mu_bar_1 (exact product). Band 1 ulp.
#[test]
fn threshold_gamma_law_4() {
    let d0 = paper(2);
    let g = rat(d0.epsilon) * rat(d0.agents[1].mu_bar);
    let make = |gamma: f64| {
        let mut d = paper(2);
        d.agents[1].gamma = gamma;
        d
    };
    sweep(
        "gamma_law_4 vs gamma_1",
        "gamma_law_4",
        Some(1),
        Variant::Paper,
    )
    .run(&ulp_probes(nearest_rat(&g), 1, 4), make, |gamma| {
        rat(gamma) <= g
    });
}

/// input_bound: mu_bar_1 (beta* + N - 1) + gamma_1 <= mu_1, threshold with the exact beta*
/// (256 bits). The crate uses the beta enclosure (relative width <= 1e-10): band
/// |mu - mu*| <= mu_bar 1e-10 beta* + 8 ulp(mu*). Probes: mu* (1 + k 1e-11), |k| <= 6, and the
/// ulp neighbours of mu*.
#[test]
fn threshold_input_bound() {
    let d0 = paper(2);
    let a = &d0.agents[1];
    let b = beta_star(&a.objective);
    let nm1 = (d0.agents.len() - 1) as u32;
    let mu_star =
        Float::with_val(PREC, flt(a.mu_bar) * Float::with_val(PREC, &b + nm1)) + flt(a.gamma);
    let band = Float::with_val(
        PREC,
        flt(a.mu_bar) * Float::with_val(PREC, &b * BETA_REL_TOL),
    ) + 8.0 * ulp(nearest_flt(&mu_star));
    let mut probes = rel_probes(&mu_star, 1e-11, 6, &band);
    probes.extend(ulp_probes_abs(&mu_star, 3, &band));
    let make = |mu: f64| {
        let mut d = paper(2);
        d.agents[1].mu = mu;
        d
    };
    sweep(
        "input_bound vs mu_1",
        "input_bound",
        Some(1),
        Variant::Paper,
    )
    .run(&probes, make, |mu| ge_f(&flt(mu), &mu_star));
}

/// epsilon_range: 0 <= eps < 1, eps around 0 (subnormals, -0) and around 1. Band 0 (exact
/// comparisons of the f64 eps).
#[test]
fn threshold_epsilon_range() {
    let make = |e: f64| Design {
        epsilon: e,
        ..paper(2)
    };
    let truth = |e: f64| rat(e) >= 0 && rat(e) < 1;
    sweep(
        "epsilon_range vs eps near 0",
        "epsilon_range",
        None,
        Variant::Paper,
    )
    .run(&with_neg_zero(ulp_probes(0.0, 0, 3)), make, truth);
    sweep(
        "epsilon_range vs eps near 1",
        "epsilon_range",
        None,
        Variant::Paper,
    )
    .run(&ulp_probes(1.0, 0, 3), make, truth);
}

// ---------------------------------------------------------------------------------------------
// Lemma 4.1's domain and the Theorem 5.1 closed forms (paper route).

/// lemma_4_1_domain: r - Delta > 0 and h < R_Delta (strict). r around Delta and h around R_Delta
/// (differences of nearby f64 are exact): band 0.
#[test]
fn threshold_lemma_4_1_domain() {
    let d0 = paper(2);
    let truth = |d: &Design| rat(d.r) > rat(d.delta) && rat(d.h) < rat(d.r_delta);
    sweep(
        "lemma_4_1_domain vs r near Delta",
        "lemma_4_1_domain",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(d0.delta, 0, 3),
        |r| Design { r, ..paper(2) },
        |r| truth(&Design { r, ..paper(2) }),
    );
    sweep(
        "lemma_4_1_domain vs h near R_Delta",
        "lemma_4_1_domain",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(d0.r_delta, 0, 3),
        |h| Design { h, ..paper(2) },
        |h| truth(&Design { h, ..paper(2) }),
    );
}

/// h_above_r_plus_delta: r + Delta < h (strict; Section II, (5): h = r_bar + Delta, r_bar > r),
/// h around r + Delta = 2 + 0.15 (not an f64: the sum is enclosed in one rounding each way, band
/// 1 ulp) in the tight design, and around r + 0 = 2 in the corollary design (an f64: band 0,
/// h = r itself fails).
#[test]
fn threshold_h_above_r_plus_delta() {
    let d0 = tight(2);
    let t = rat(d0.r) + rat(d0.delta);
    sweep(
        "h_above_r_plus_delta vs h near r + Delta",
        "h_above_r_plus_delta",
        None,
        Variant::Tight,
    )
    .run(
        &ulp_probes(nearest_rat(&t), 1, 4),
        |h| Design { h, ..tight(2) },
        |h| t < rat(h),
    );
    sweep(
        "h_above_r_plus_delta vs h near r (Delta = 0)",
        "h_above_r_plus_delta",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(corollary().r, 0, 3),
        |h| Design { h, ..corollary() },
        |h| rat(corollary().r) < rat(h),
    );
}

/// theta_covers_avoidance: R_Delta + Delta <= R, R_Delta around R - Delta (exact). Band 1 ulp
/// (the sum is enclosed in one rounding each way).
#[test]
fn threshold_theta_covers_avoidance() {
    let t = rat(20.0) - rat(0.15);
    sweep(
        "theta_covers_avoidance vs R_Delta",
        "theta_covers_avoidance",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(nearest_rat(&t), 1, 4),
        |rd| Design {
            r_delta: rd,
            ..paper(2)
        },
        |rd| rat(rd) <= t,
    );
}

/// l_bar_range: 0 < L_bar <= eps/((N-1) Delta) (exact rational), L_bar around the upper end
/// (band 1 ulp) and around 0 (subnormals, -0; band 0).
#[test]
fn threshold_l_bar_range() {
    let d0 = paper(2);
    let lmax = rat(d0.epsilon) / (Rational::from(d0.agents.len() - 1) * rat(d0.delta));
    let make = |l: f64| Design {
        l_bar: Some(l),
        ..paper(2)
    };
    let truth = |l: f64| rat(l) > 0 && rat(l) <= lmax;
    sweep(
        "l_bar_range vs L_bar near eps/((N-1) Delta)",
        "l_bar_range",
        None,
        Variant::Paper,
    )
    .run(&ulp_probes(nearest_rat(&lmax), 1, 4), make, truth);
    sweep(
        "l_bar_range vs L_bar near 0",
        "l_bar_range",
        None,
        Variant::Paper,
    )
    .run(&with_neg_zero(ulp_probes(0.0, 0, 3)), make, truth);
}

/// theorem_5_1_i: r* <= (3 + 2 sqrt(n-1))/(4 L_bar) + Delta <= r < R_Delta; n = 2, so the
/// threshold 5/(4 L_bar) + Delta of r is rational. Band 2 ulps.
#[test]
fn threshold_theorem_5_1_i() {
    let d0 = paper(2);
    let rmin = Rational::from(5) / (Rational::from(4) * rat(d0.l_bar.unwrap())) + rat(d0.delta);
    let truth = |r: f64| rat(d0.r_star) <= rmin && rmin <= rat(r) && rat(r) < rat(d0.r_delta);
    sweep("theorem_5_1_i vs r", "theorem_5_1_i", None, Variant::Paper).run(
        &ulp_probes(nearest_rat(&rmin), 2, 5),
        |r| Design { r, ..paper(2) },
        truth,
    );
}

/// theorem_5_1_ii: r < h_lower <= h <= h_upper < R_Delta with the printed closed forms
/// (hbounds::printed_bounds), h_lower and h_upper at 256 bits. h around h_upper ~ 17.2 (band 4
/// ulps) and around h_lower ~ 2.28 (band 10 ulps: h_lower is (x - 1 - sqrt(disc))/(2 L_bar), a
/// difference of two numbers ~ 12 and ~ 9.3 whose enclosures are a few ulp(12) = 4 ulp(h) wide,
/// the discriminant 1 + x^2 - 7x ~ 87 cancelling from x^2 ~ 180).
#[test]
fn threshold_theorem_5_1_ii() {
    let d0 = paper(2);
    let (lo, hi) = printed_h(&d0);
    let truth = |h: f64| {
        let hf = flt(h);
        le_f(&flt(d0.r), &lo) && le_f(&lo, &hf) && le_f(&hf, &hi) && le_f(&hi, &flt(d0.r_delta))
    };
    sweep(
        "theorem_5_1_ii vs h near h_upper",
        "theorem_5_1_ii",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(nearest_flt(&hi), 4, 7),
        |h| Design { h, ..paper(2) },
        truth,
    );
    sweep(
        "theorem_5_1_ii vs h near h_lower",
        "theorem_5_1_ii",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(nearest_flt(&lo), 10, 13),
        |h| Design { h, ..paper(2) },
        truth,
    );
}

/// lipschitz_bound: L = max(L1, min(L2a, L2b)) <= L_bar, L at 256 bits; L_bar around L.
/// Band 3 ulps.
#[test]
fn threshold_lipschitz_bound() {
    let (_, _, _, l) = paper_l(&paper(2));
    sweep(
        "lipschitz_bound vs L_bar",
        "lipschitz_bound",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(nearest_flt(&l), 3, 6),
        |lb| Design {
            l_bar: Some(lb),
            ..paper(2)
        },
        |lb| ge_f(&flt(lb), &l),
    );
}

/// theta_dominance: gamma_1 / mu_bar_1 >= (N - 1) Delta L with the printed L (256 bits);
/// threshold gamma* = mu_bar (N - 1) Delta L. Band 3 ulps.
#[test]
fn threshold_theta_dominance() {
    let d0 = paper(2);
    let (_, _, _, l) = paper_l(&d0);
    let nm1 = (d0.agents.len() - 1) as u32;
    let g = Float::with_val(PREC, flt(d0.agents[1].mu_bar) * nm1) * flt(d0.delta) * l;
    sweep(
        "theta_dominance vs gamma_1",
        "theta_dominance",
        Some(1),
        Variant::Paper,
    )
    .run(
        &ulp_probes(nearest_flt(&g), 3, 6),
        |gamma| {
            let mut d = paper(2);
            d.agents[1].gamma = gamma;
            d
        },
        |gamma| ge_f(&flt(gamma), &g),
    );
}

/// theorem_5_1_iii: sum alpha < (R_Delta + h)/2 - r - sum lambda_bar eta^2/(2 mu_bar) (strict,
/// exact rational), 4 agents of the paper design, alpha_4 varied. Band |alpha_4 - alpha*| <=
/// 5 ulp(16) = 20 ulp(alpha_4): the margin is the difference of the budget (~16.6, about five
/// roundings: sum, halving, minus r, the kinetic sum) and the sum of the four alphas (~16.6, three
/// roundings), each enclosure about 2 ulp(16) wide.
#[test]
fn threshold_theorem_5_1_iii() {
    let d0 = paper(4);
    let others: Rational = d0.agents[..3].iter().map(|a| rat(a.objective.alpha)).sum();
    let t = alpha_budget(&d0) - others;
    let band = Float::with_val(PREC, 5.0 * ulp(16.0));
    sweep(
        "theorem_5_1_iii vs alpha_4",
        "theorem_5_1_iii",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes_abs(&rflt(&t), 23, &band),
        |al| {
            let mut d = paper(4);
            d.agents[3].objective.alpha = al;
            d
        },
        |al| rat(al) < t,
    );
}

// ---------------------------------------------------------------------------------------------
// The tight route.

/// theorem_5_1_i_tight: max(r*, 1/L_bar + Delta) <= r < R_Delta, with r* = 0.5 so that
/// 1/L_bar + Delta (exact rational) is the binding end; r around it. Band 2 ulps.
#[test]
fn threshold_theorem_5_1_i_tight() {
    let make = |r: f64| Design {
        r,
        r_star: 0.5,
        ..tight(2)
    };
    let d0 = make(2.0);
    let rmin = (Rational::from(1) / rat(d0.l_bar.unwrap()) + rat(d0.delta)).max(rat(d0.r_star));
    let truth = |r: f64| rmin <= rat(r) && rat(r) < rat(d0.r_delta);
    sweep(
        "theorem_5_1_i_tight vs r",
        "theorem_5_1_i_tight",
        None,
        Variant::Tight,
    )
    .run(&ulp_probes(nearest_rat(&rmin), 2, 5), make, truth);
}

/// theorem_5_1_ii_tight: r < h < R_Delta and max(1/h, 1/(R_Delta - h)) <= L_bar (exact);
/// h around R_Delta - 1/L_bar. Band 1 ulp.
#[test]
fn threshold_theorem_5_1_ii_tight() {
    let d0 = tight(2);
    let lb = rat(d0.l_bar.unwrap());
    let rd = rat(d0.r_delta);
    let t = rd.clone() - Rational::from(1) / lb.clone();
    let truth = |h: f64| {
        let h = rat(h);
        rat(d0.r) < h
            && h < rd
            && Rational::from(1) / h.clone() <= lb
            && Rational::from(1) / (rd.clone() - h) <= lb
    };
    sweep(
        "theorem_5_1_ii_tight vs h",
        "theorem_5_1_ii_tight",
        None,
        Variant::Tight,
    )
    .run(
        &ulp_probes(nearest_rat(&t), 1, 4),
        |h| Design { h, ..tight(2) },
        truth,
    );
}

/// lipschitz_bound_tight: L* <= L_bar with the exact tight constant
/// L* = max(1/(r - Delta), 1/h, 1/(R_Delta - h)); the crate compares L_bar with a
/// branch-and-bound enclosure [lo, hi] of relative width <= 1e-12 (holds iff hi <= L_bar, fails
/// iff lo > L_bar): band |L_bar - L*| <= 1e-12 L* + 2 ulp. Probes: the ulp neighbours of L* and
/// L* (1 + k 4e-13), |k| <= 6; then a design whose L* = 2 is an f64 (band 0 there: the
/// enclosure's upper end is 2 itself). Probes on the safe side inside a wider enclosure are in
/// `enclosure_edges.rs`.
#[test]
fn threshold_lipschitz_bound_tight() {
    let l = rflt(&tight_l(&tight(2)));
    let band = Float::with_val(PREC, &l * 1e-12) + 2.0 * ulp(nearest_flt(&l));
    let mut probes = ulp_probes_abs(&l, 4, &band);
    probes.extend(rel_probes(&l, 4e-13, 6, &band));
    let mut s = sweep(
        "lipschitz_bound_tight vs L_bar",
        "lipschitz_bound_tight",
        None,
        Variant::Tight,
    );
    s.tight_converged = true;
    s.run(
        &probes,
        |lb| Design {
            l_bar: Some(lb),
            ..tight(2)
        },
        |lb| ge_f(&flt(lb), &l),
    );
    // A design whose tight constant is an f64: 1/(r - Delta) = 1/(0.75 - 0.25) = 2 on Y1 (h = 17,
    // R_Delta = 19.75 give 1/h, 1/(R_Delta - h) < 2); L_bar = 2 itself must hold.
    let exact = |lb: f64| Design {
        delta: 0.25,
        r: 0.75,
        r_star: 0.5,
        h: 17.0,
        r_delta: r_delta(20.0, 0.25),
        l_bar: Some(lb),
        ..tight(2)
    };
    let l2 = tight_l(&exact(2.0));
    assert_eq!(l2, 2);
    let mut s = sweep(
        "lipschitz_bound_tight vs L_bar, L* = 2",
        "lipschitz_bound_tight",
        None,
        Variant::Tight,
    );
    s.tight_converged = true;
    s.run(&ulp_probes(2.0, 0, 3), exact, |lb| rat(lb) >= l2);
}

/// theta_dominance_tight: gamma_4 / mu_bar_4 >= (N - 1) Delta L* (4 agents of the tight design,
/// designed at this threshold), L* exact; threshold gamma* = mu_bar (N - 1) Delta L*. Band
/// |gamma - gamma*| <= 1e-12 gamma* + 3 ulp. Probes: the ulp neighbours and gamma* (1 + k 4e-13).
#[test]
fn threshold_theta_dominance_tight() {
    let d0 = tight(4);
    let nm1 = (d0.agents.len() - 1) as u32;
    let g = rflt(&(rat(d0.agents[3].mu_bar) * Rational::from(nm1) * rat(d0.delta) * tight_l(&d0)));
    let band = Float::with_val(PREC, &g * 1e-12) + 3.0 * ulp(nearest_flt(&g));
    let mut probes = ulp_probes_abs(&g, 4, &band);
    probes.extend(rel_probes(&g, 4e-13, 6, &band));
    let mut s = sweep(
        "theta_dominance_tight vs gamma_4",
        "theta_dominance_tight",
        Some(3),
        Variant::Tight,
    );
    s.tight_converged = true;
    s.run(
        &probes,
        |gamma| {
            let mut d = tight(4);
            d.agents[3].gamma = gamma;
            d
        },
        |gamma| ge_f(&flt(gamma), &g),
    );
}

// ---------------------------------------------------------------------------------------------
// Corollary 5.1 (Delta = 0).

/// corollary_5_1_epsilon: eps = 0, eps around 0 (subnormals, -0). Band 0.
#[test]
fn threshold_corollary_5_1_epsilon() {
    sweep(
        "corollary_5_1_epsilon vs eps",
        "corollary_5_1_epsilon",
        None,
        Variant::Paper,
    )
    .run(
        &with_neg_zero(ulp_probes(0.0, 0, 3)),
        |e| Design {
            epsilon: e,
            ..corollary()
        },
        |e| rat(e) == 0,
    );
}

/// corollary_5_1_r: r >= r* (exact f64 comparison), r around r* = 2. Band 0.
#[test]
fn threshold_corollary_5_1_r() {
    sweep(
        "corollary_5_1_r vs r",
        "corollary_5_1_r",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(2.0, 0, 3),
        |r| Design { r, ..corollary() },
        |r| r >= 2.0,
    );
}

/// corollary_5_1_h: h < R (= R_Delta), h around R = 20. Band 0.
#[test]
fn threshold_corollary_5_1_h() {
    sweep(
        "corollary_5_1_h vs h",
        "corollary_5_1_h",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(20.0, 0, 3),
        |h| Design { h, ..corollary() },
        |h| h < 20.0,
    );
}

/// corollary_5_1: sum alpha < (R + h)/2 - r - sum lambda_bar eta^2/(2 mu_bar) (15), strict,
/// exact rational; alpha_2 varied. Band 4 ulps.
#[test]
fn threshold_corollary_5_1() {
    let d0 = corollary();
    let t = alpha_budget(&d0) - rat(d0.agents[0].objective.alpha);
    sweep(
        "corollary_5_1 vs alpha_2",
        "corollary_5_1",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(nearest_rat(&t), 4, 7),
        |al| {
            let mut d = corollary();
            d.agents[1].objective.alpha = al;
            d
        },
        |al| rat(al) < t,
    );
}

// ---------------------------------------------------------------------------------------------
// Coverage.

/// Every numeric hypothesis id (finite margin) of the base designs has a threshold test here or a
/// stated reason in NOT_THRESHOLD_TESTED; the base designs certify all_hold, with the same ledger
/// verdicts under FAST as under Budget::default().
#[test]
fn every_numeric_condition_id_has_a_threshold_test() {
    let src = include_str!("thresholds.rs");
    let mut seen = std::collections::BTreeSet::new();
    // Every hypothesis id of the ledgers, numeric or not (a structural id, or one whose margin is
    // not finite in these designs, still needs a threshold test or a stated reason).
    let mut all = std::collections::BTreeSet::new();
    for (d, v) in [
        (paper(4), Variant::Paper),
        (tight(4), Variant::Tight),
        (paper(2), Variant::Both),
        (corollary(), Variant::Paper),
    ] {
        let rep = d.certify(v, Budget::default());
        let fast = d.certify(v, FAST);
        if v != Variant::Both {
            assert!(rep.all_hold, "{v:?}: {:?}", rep.not_holding);
        }
        let verdicts = |r: &CertifyReport| -> Vec<(String, Option<usize>, Verdict)> {
            r.ledger
                .iter()
                .map(|c| (c.id.clone(), c.agent, c.verdict))
                .collect()
        };
        assert_eq!(
            verdicts(&rep),
            verdicts(&fast),
            "{v:?}: FAST changes the ledger"
        );
        for c in rep.conditions.iter().filter(|c| c.role == Role::Hypothesis) {
            all.insert(c.id.clone());
            if c.margin.iter().all(|m| m.is_finite()) {
                seen.insert(c.id.clone());
            }
        }
    }
    let reasons: Vec<&str> = NOT_THRESHOLD_TESTED.iter().map(|(id, _)| *id).collect();
    for id in &all {
        assert!(
            TESTED_IDS.contains(&id.as_str()) || reasons.contains(&id.as_str()),
            "hypothesis `{id}` has neither a threshold test nor a reason in NOT_THRESHOLD_TESTED"
        );
    }
    for id in &reasons {
        assert!(
            all.contains(*id),
            "{id} is listed in NOT_THRESHOLD_TESTED but no base design's ledger has it"
        );
    }
    for id in &seen {
        assert!(
            TESTED_IDS.contains(&id.as_str()) || reasons.contains(&id.as_str()),
            "numeric hypothesis `{id}` has no threshold test (add threshold_{id} and list it in TESTED_IDS)"
        );
    }
    for id in TESTED_IDS {
        assert!(!reasons.contains(id), "{id} is in both lists");
        assert!(
            seen.contains(*id),
            "{id} is listed but no base design has it as a numeric hypothesis"
        );
        assert!(
            src.contains(&format!("fn threshold_{id}()")),
            "{id} is listed in TESTED_IDS but threshold_{id} is missing"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Wrong-side verdicts found while writing these tests (reachable through the `Design` API only:
// the scenario parser rejects these inputs), fixed in the ledger; kept as regressions.

/// property_2_2 with Model::AddedMassField and a negative added mass a around -m/n: the
/// eigenvalues of m I + a w w^T lie between m + a n and m, so Property 2.2 holds iff
/// m + a n > 0 (lambda_min and lambda_bar follow the sign of a: for a < 0, lambda_bar = m is
/// the larger).
#[test]
fn threshold_property_2_2_added_mass() {
    let make = |a: f64| {
        let mut d = paper(2);
        d.agents[1].model = Model::AddedMassField {
            mass: 1.5,
            added_mass: a,
            damping: 0.06666666666666667,
        };
        d
    };
    sweep(
        "property_2_2 vs added_mass_1 near -m/n",
        "property_2_2",
        Some(1),
        Variant::Paper,
    )
    .run(&ulp_probes(-0.75, 0, 3), make, |a| {
        rat(1.5) + rat(a) * Rational::from(2) > 0
    });
}

/// mu_bar_law_4 with mu_bar_1 around 0 (subnormals, -0), gamma_1 = 0: the proof needs
/// 0 < mu_bar_i <= mu_i/(N - 1 + eps + beta_i) (V divides by mu_bar_i); the ledger checks only the
/// upper end, so mu_bar_1 <= 0 holds. With gamma_i = eps mu_bar_i and mu_bar_i = -1 for every
/// agent, every hypothesis held and all_hold was true (the kinetic term of (iii) turned negative);
/// the ledger now asks 0 < mu_bar_i (and 0 <= gamma_i).
#[test]
fn threshold_mu_bar_law_4_positivity() {
    let d0 = paper(2);
    let a = &d0.agents[1];
    let law = rat(a.mu) / (Rational::from(d0.agents.len() - 1) + rat(d0.epsilon) + rat(a.beta));
    let make = |mb: f64| {
        let mut d = paper(2);
        d.agents[1].mu_bar = mb;
        d.agents[1].gamma = 0.0;
        d
    };
    sweep(
        "mu_bar_law_4 vs mu_bar_1 near 0",
        "mu_bar_law_4",
        Some(1),
        Variant::Paper,
    )
    .run(&with_neg_zero(ulp_probes(0.0, 0, 3)), make, |mb| {
        rat(mb) > 0 && rat(mb) <= law
    });
}

/// sensing_bound with SensingBound::Quantization(s), s around -sqrt(2) Delta: rounding to
/// multiples of s has errors up to |s| sqrt(n)/2, so the claim is s^2/2 <= Delta^2 (|s|, not s:
/// a negative step certifies nothing for free), decided as n s^2 / 4 <= Delta^2 exactly (band 0).
#[test]
fn threshold_sensing_bound_negative_step() {
    let dl = rat(0.15);
    let t = nearest_flt(&rflt(&(Rational::from(2) * dl.clone().square())).sqrt());
    sweep(
        "sensing_bound vs Quantization step < 0",
        "sensing_bound",
        None,
        Variant::Paper,
    )
    .run(
        &ulp_probes(-t, 0, 5),
        |s| SensingBound::Quantization(s).with(paper(2)),
        |s| rat(s).square() * Rational::from(2) / Rational::from(4) <= dl.clone().square(),
    );
}
