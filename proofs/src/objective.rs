//! Certificates for the objective function (17): Property 4.1 (0 <= V^o <= alpha) and the
//! gradient bound beta of Property 4.2, over all of R^n.
//!
//! |grad V^o| depends only on x = |q - q^d| / sigma:
//! g(x) = (alpha delta / sigma) (1 - sech x)^{delta-1} sech x tanh x, with
//! 1 - sech x = 2 sinh^2(x/2) / cosh x (no cancellation near 0). The domain x >= 0 is unbounded:
//! [0, X] is covered by branch and bound, and for x >= X, since 1 - sech x < 1 (for delta >= 1;
//! for delta < 1 the factor is at most (1 - sech X)^{delta-1}), tanh <= 1 and sech decreasing,
//! g(x) <= (alpha delta / sigma) P sech X, which we add as a rigorous tail bound.

use crate::bnb::{enclose_sup, iv, prove_le, pt, Budget, IBox};
use crate::certificate::{Certificate, Verdict, Work};
use inari::Interval;

/// Parameters of (17) (the f64 values the controller runs with, as point intervals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectiveParams {
    pub alpha: f64,
    pub sigma: f64,
    pub delta: f64,
}

/// Relative width of the certified enclosure of beta.
pub const BETA_REL_TOL: f64 = 1e-10;

/// Where the B&B domain ends; beyond, the tail bound.
pub const X_TAIL: f64 = 60.0;

fn one_minus_sech(x: Interval) -> Interval {
    let two = pt(2.0);
    (two * (x / two).sinh().sqr() / x.cosh()).intersection(iv(0.0, 1.0))
}

fn power(base: Interval, e: f64) -> Interval {
    if e.fract() == 0.0 && e.abs() < 1e6 {
        base.powi(e as i32)
    } else {
        base.pow(pt(e))
    }
}

impl ObjectiveParams {
    /// Interval extension of g(x) = |grad V^o| at x = |q - q^d|/sigma >= 0.
    pub fn gradient_norm(&self, x: Interval) -> Interval {
        let x = x.intersection(iv(0.0, f64::INFINITY));
        if x.is_empty() {
            return Interval::EMPTY;
        }
        let c = pt(self.alpha) * pt(self.delta) / pt(self.sigma);
        c * power(one_minus_sech(x), self.delta - 1.0) * x.cosh().recip() * x.tanh()
    }

    /// g'(x) = C u^{p-1} s (p s t^2 - u t^2 + u s^2), u = 1 - sech, s = sech, t = tanh,
    /// p = delta - 1 (for the mean-value form).
    pub fn gradient_norm_derivative(&self, x: Interval) -> Interval {
        let x = x.intersection(iv(0.0, f64::INFINITY));
        let c = pt(self.alpha) * pt(self.delta) / pt(self.sigma);
        let p = self.delta - 1.0;
        let u = one_minus_sech(x);
        let s = x.cosh().recip();
        let t = x.tanh();
        let up = if p >= 1.0 {
            power(u, p - 1.0)
        } else {
            Interval::ENTIRE
        };
        c * up * s * (pt(p) * s * t.sqr() - u * t.sqr() + u * s.sqr())
    }

    /// Natural extension intersected with the mean-value form g(m) + g'(X)(X - m), which is
    /// second-order accurate near the maximum where g' vanishes.
    pub fn gradient_norm_mv(&self, x: Interval) -> Interval {
        let nat = self.gradient_norm(x);
        if nat.is_empty() || x.wid() == 0.0 {
            return nat;
        }
        let m = x.mid();
        let mv = self.gradient_norm(pt(m)) + self.gradient_norm_derivative(x) * (x - pt(m));
        let both = nat.intersection(mv);
        if both.is_empty() {
            nat
        } else {
            both
        }
    }

    /// Interval extension of V^o / alpha = (1 - sech x)^delta.
    pub fn value_over_alpha(&self, x: Interval) -> Interval {
        power(one_minus_sech(x), self.delta)
    }

    /// Rigorous bound of g on [X, inf).
    pub fn tail_bound(&self, x_tail: f64) -> Interval {
        let c = pt(self.alpha) * pt(self.delta) / pt(self.sigma);
        let p = if self.delta >= 1.0 {
            pt(1.0)
        } else {
            power(one_minus_sech(pt(x_tail)), self.delta - 1.0)
        };
        c * p * pt(x_tail).cosh().recip()
    }

    /// Certified enclosure of beta* = sup_q |grad V^o(q)|, in the same units as q.
    ///
    /// g(x) = (alpha / sigma) g_1(x), with g_1 the gradient norm of the same delta at alpha =
    /// sigma = 1, so sup g = (alpha / sigma) sup g_1 exactly: the branch and bound runs once per
    /// delta ([`ObjectiveParams::unit_beta_enclosure`]) and its enclosure is scaled by the
    /// interval alpha / sigma ([`ObjectiveParams::scale_beta`]).
    pub fn beta_enclosure(&self) -> BetaEnclosure {
        self.scale_beta(&Self::unit_beta_enclosure(self.delta))
    }

    /// The enclosure of sup g_1 for alpha = sigma = 1 (branch and bound over x in [0, X] and the
    /// tail bound beyond).
    pub fn unit_beta_enclosure(delta: f64) -> BetaEnclosure {
        ObjectiveParams {
            alpha: 1.0,
            sigma: 1.0,
            delta,
        }
        .direct_beta_enclosure()
    }

    /// `unit` (the enclosure of sup g_1 for this delta) times alpha / sigma, rounded outward:
    /// lo stays a lower and hi an upper bound of sup g.
    pub fn scale_beta(&self, unit: &BetaEnclosure) -> BetaEnclosure {
        let s = pt(self.alpha) / pt(self.sigma);
        BetaEnclosure {
            lo: (s * pt(unit.lo)).inf(),
            hi: (s * pt(unit.hi)).sup(),
            argmax_x: unit.argmax_x,
            tail_bound: (s * pt(unit.tail_bound)).sup(),
            converged: unit.converged,
            work: unit.work,
        }
    }

    /// The enclosure of sup g by branch and bound on g itself (no scaling; kept to test the
    /// scaling against).
    pub fn direct_beta_enclosure(&self) -> BetaEnclosure {
        let f = |b: &IBox| Some(self.gradient_norm_mv(b[0]));
        // Seed with a coarse f64 scan for the maximizer.
        let mut best = (0.0, 0.0);
        for k in 1..=4000 {
            let x = X_TAIL * k as f64 / 4000.0;
            let g = self.gradient_norm(pt(x)).mid();
            if g > best.1 {
                best = (x, g);
            }
        }
        let e = enclose_sup(
            vec![iv(0.0, X_TAIL)],
            &f,
            &[vec![best.0]],
            BETA_REL_TOL,
            Budget {
                max_boxes: 200_000,
                min_rel_width: 1e-16,
            },
        );
        let tail = self.tail_bound(X_TAIL).sup();
        BetaEnclosure {
            lo: e.lo,
            hi: e.hi.max(tail),
            argmax_x: e.witness.first().copied().unwrap_or(0.0),
            tail_bound: tail,
            converged: e.converged,
            work: e.work,
        }
    }

    /// Property 4.2 with a stated beta: sup |grad V^o| <= beta.
    pub fn certify_beta(&self, stated: f64, enc: &BetaEnclosure) -> Certificate {
        let margin = pt(stated) - iv(enc.lo, enc.hi);
        let verdict = if stated >= enc.hi {
            Verdict::Holds
        } else if stated < enc.lo {
            Verdict::Fails
        } else {
            Verdict::Undecided
        };
        let mut c = Certificate::with_verdict(
            "objective_gradient_bound",
            format!(
                "sup_q |grad V^o(q)| <= beta = {stated} for (17) with alpha = {}, sigma = {}, delta = {}; certified sup in [{:.12}, {:.12}]",
                self.alpha, self.sigma, self.delta, enc.lo, enc.hi
            ),
            margin,
            verdict,
        )
        .paper("Property 4.2 (beta_i in (4))");
        c.domain = format!("q in R^n (x = |q - q^d|/sigma in [0, {X_TAIL}] by branch and bound, tail bound {:.3e} beyond)", enc.tail_bound);
        c.witness = if verdict == Verdict::Fails {
            Some(vec![enc.argmax_x * self.sigma])
        } else {
            None
        };
        c.work = enc.work;
        c
    }

    /// Property 4.1: 0 <= V^o <= alpha on R^n.
    pub fn certify_property_4_1(&self) -> Certificate {
        // (1 - sech x)^delta in [0, 1]: B&B on [0, X], and monotone (increasing to 1) beyond.
        let f = |b: &IBox| Some(self.value_over_alpha(b[0]));
        let upper = prove_le(
            vec![iv(0.0, X_TAIL)],
            &f,
            pt(1.0),
            Budget {
                max_boxes: 10_000,
                min_rel_width: 1e-12,
            },
        );
        let nonneg = prove_le(
            vec![iv(0.0, X_TAIL)],
            &|b: &IBox| Some(-self.value_over_alpha(b[0])),
            pt(0.0),
            Budget {
                max_boxes: 10_000,
                min_rel_width: 1e-12,
            },
        );
        let v = upper.verdict.and(nonneg.verdict);
        let mut c = Certificate::with_verdict(
            "property_4_1",
            format!(
                "0 <= V^o(q) <= alpha = {} for all q (1 - sech x in [0, 1] for all x)",
                self.alpha
            ),
            iv(0.0, self.alpha),
            v,
        )
        .paper("Property 4.1");
        c.domain = format!(
            "x in [0, {X_TAIL}] by branch and bound; beyond, 1 - sech x is increasing and < 1"
        );
        c.work = upper.work.plus(nonneg.work);
        c
    }
}

/// Certified enclosure of sup |grad V^o|.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BetaEnclosure {
    pub lo: f64,
    pub hi: f64,
    /// x = |q - q^d|/sigma where lo was attained.
    pub argmax_x: f64,
    pub tail_bound: f64,
    pub converged: bool,
    pub work: Work,
}
