//! Lemma 4.1: the Lipschitz constant of (6) in $q_j$ on
//! $\mathcal Y = \lbrace \lVert q_i - q_j \rVert \ge r - \Delta \rbrace$.
//!
//! The lemma states, with $R_\Delta = R - \Delta$,
//!
//! ```math
//! \Bigl\lVert \frac{\partial^2 V^a_{ij}}{\partial q_i \partial q_j} \Bigr\rVert
//!   \le L = \max\{L_1, \min\{L_{2a}, L_{2b}\}\}, \quad
//! L_1 = \frac{3 + 2\sqrt{n - 1}}{4 (r - \Delta)}, \quad
//! L_{2a} = \frac{1}{h} + \frac{R_\Delta \sqrt{n}}{h (R_\Delta - h)}, \quad
//! L_{2b} = \frac{1}{R_\Delta - h} + \frac{(3 + 2\sqrt{n - 1}) R_\Delta}{4 h (R_\Delta - h)}
//! ```
//!
//! ((7)-(10); [`crate::quantities::lemma_4_1_paper`]), bounded piece by piece on
//! $\mathcal Y_1 = \lbrace r - \Delta \le \lVert z \rVert < h \rbrace$ by $L_1$, on
//! $\mathcal Y_2 = \lbrace h < \lVert z \rVert < R_\Delta \rbrace$ by $\min\lbrace L_{2a}, L_{2b}
//! \rbrace$, and 0 on $\mathcal Y_3 = \lbrace \lVert z \rVert > R_\Delta \rbrace$, for the
//! relative position $z = q_i - q_j$.
//!
//! Certified claims (n = 2 and 3 by branch and bound over the full relative position z; any n by
//! the radial reduction documented in [`crate::avoidance`]):
//!
//! * `lemma_4_1`: $\lVert \partial^2 V^a / \partial q_i \partial q_j \rVert_2 \le L$ on
//!   $\mathcal Y$ (7)-(10); piece by piece `lemma_4_1_y1` ($\le L_1$ on $\mathcal Y_1$),
//!   `lemma_4_1_y2a` ($\le L_{2a}$ on $\mathcal Y_2$), `lemma_4_1_y2b` ($\le L_{2b}$ on
//!   $\mathcal Y_2$); zero on $\mathcal Y_3$ by (6).
//! * The proof's intermediate claims: the 1-norm bounds on $\mathcal Y_1$ and $\mathcal Y_2$
//!   (`lemma_4_1_one_norm_*`), and the step "the numerator is maximized at
//!   $|x_l - y_l| = \rho/2$" (`lemma_4_1_step_maximizer`), which is false for $n \ge 3$: the
//!   maximizer is $\sqrt{n - 1} \rho / 2$, and the maximum $(n + 3) \rho^2 / 4$ exceeds the
//!   printed $(3 + 2\sqrt{n - 1}) \rho^2 / 4$ by $(\sqrt{n - 1} - 1)^2 \rho^2 / 4$, even though
//!   the final bound $L_1$ still holds.
//! * `gradient_norm`: $\lVert \partial V^a / \partial q_i \rVert \le 1$ on $\mathbb R^n$ minus
//!   the origin.
//! * The tight constant: a certified enclosure `[lo, hi]` of
//!   $\sup_{\mathcal Y} \lVert \cdot \rVert_2$ (lo from the printed entry formulas at a witness
//!   point, hi from branch and bound of the radial form), its closed form
//!   $L^\ast = \max\lbrace 1/(r - \Delta), 1/h, 1/(R_\Delta - h) \rbrace$, and a
//!   full-dimensional cross-check.
//!
//! Why a 2-norm bound is a Lipschitz bound here: the proof of Theorem 5.1 compares (6) at $q_j$
//! and at $\hat q^i_j = q_j + d_{ij}$ with $\lVert d_{ij} \rVert \le \Delta$ while
//! $\lVert q_i - q_j \rVert \ge r$, so the segment between the two relative positions stays in
//! $\mathcal Y$, where (6) is $C^1$ except on the null set
//! $\lVert z \rVert \in \lbrace h, R_\Delta \rbrace$.

use crate::avoidance::{two_norm_at_most, AvoidanceParams, Piece};
use crate::bnb::{decide_with_seeds, enclose_sup, iv, prove_le, pt, Budget, IBox, Proof, Tri};
use crate::certificate::{pair, ser_f64, ser_pair, Certificate, Verdict, Work};
use inari::Interval;
use serde::Serialize;

/// Inputs of Lemma 4.1 (f64 values; enclosed as point intervals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LemmaParams {
    pub n: usize,
    pub r: f64,
    pub delta: f64,
    pub h: f64,
    /// R_Delta as the controller holds it (an f64: the controller's avoidance function (5)-(6)
    /// vanishes beyond this value, so the certificate is about it, not about the real R - Delta).
    pub r_delta: f64,
}

/// The printed constants (7)-(10), as enclosures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperConstants {
    pub l1: Interval,
    pub l2a: Interval,
    pub l2b: Interval,
    pub l: Interval,
}

/// Lipschitz constants as JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LipschitzReport {
    #[serde(serialize_with = "ser_pair")]
    pub paper: [f64; 2],
    #[serde(serialize_with = "ser_pair")]
    pub l1: [f64; 2],
    #[serde(serialize_with = "ser_pair")]
    pub l2a: [f64; 2],
    #[serde(serialize_with = "ser_pair")]
    pub l2b: [f64; 2],
    /// Certified enclosure of the true supremum.
    #[serde(serialize_with = "ser_pair")]
    pub tight: [f64; 2],
    #[serde(serialize_with = "ser_f64")]
    pub tight_relative_width: f64,
    /// max(1/(r - Delta), 1/h, 1/(R_Delta - h)).
    #[serde(serialize_with = "ser_pair")]
    pub tight_closed_form: [f64; 2],
    pub tight_witness_z: Vec<f64>,
    /// paper L / tight L.
    #[serde(serialize_with = "ser_pair")]
    pub ratio_paper_over_tight: [f64; 2],
    /// Corroboration of the radial reduction by full-dimensional branch and bound at a slack
    /// (n = 2, 3). Not one of the conditions: where the supremum is attained on a whole annulus
    /// the boxes needed grow like slack^-n and the check may end undecided.
    pub tight_full_dimensional_check: Option<Certificate>,
}

pub use crate::quantities::c_n;

impl LemmaParams {
    pub fn r_delta(&self) -> Interval {
        pt(self.r_delta)
    }
    /// Lemma 4.1's domain Y = {|z| >= r - Delta} excludes the origin, where (6) is undefined,
    /// and the pieces are ordered: 0 < r - Delta and h < R_Delta. Certified margin: the least of
    /// r - Delta and R_Delta - h.
    pub fn domain_margin(&self) -> Interval {
        (pt(self.r) - pt(self.delta)).min(self.r_delta() - pt(self.h))
    }
    pub fn avoidance(&self) -> AvoidanceParams {
        AvoidanceParams {
            n: self.n,
            rho_min: pt(self.r) - pt(self.delta),
            h: pt(self.h),
            r_delta: self.r_delta(),
        }
    }

    /// (8)-(10) and (7).
    pub fn paper_constants(&self) -> PaperConstants {
        let [l1, l2a, l2b, l] =
            crate::quantities::lemma_4_1_paper(self.n, self.r, self.delta, self.h, self.r_delta());
        PaperConstants { l1, l2a, l2b, l }
    }

    /// $L^\ast = \max\lbrace 1/(r - \Delta), 1/h, 1/(R_\Delta - h) \rbrace$ ($n \ge 2$).
    pub fn tight_closed_form(&self) -> Interval {
        crate::quantities::lemma_4_1_tight(self.n, self.r, self.delta, self.h, self.r_delta())
    }

    fn domain(&self) -> IBox {
        let m = self.r_delta().sup();
        vec![iv(-m, m); self.n]
    }

    /// ||A||_2 <= c on a piece, full-dimensional (n <= 3) or radial (any n).
    pub fn two_norm_le(&self, p: Piece, c: Interval, budget: Budget) -> Proof {
        let av = self.avoidance();
        if self.n <= 3 {
            let test = |b: &IBox| -> Option<Tri> {
                av.jacobian(b, p).map(|a| two_norm_at_most(&a, self.n, c))
            };
            // Candidate maximizers: the ends of the piece's radius range along the first axis.
            let range = av.range(p);
            let seeds: Vec<Vec<f64>> = [range.inf(), range.sup(), av.rho_min.sup(), self.h]
                .iter()
                .map(|&r| {
                    let mut z = vec![0.0; self.n];
                    z[0] = r;
                    z
                })
                .collect();
            decide_with_seeds(self.domain(), &test, &seeds, budget)
        } else {
            let f = |b: &IBox| av.two_norm_radial(b[0], p);
            prove_le(vec![av.range(p)], &f, c, budget)
        }
    }

    fn cert(
        &self,
        id: &str,
        claim: String,
        proof: Proof,
        domain: &str,
        margin: Interval,
    ) -> Certificate {
        let mut c = Certificate::with_verdict(id, claim, margin, proof.verdict);
        c.domain = domain.into();
        c.witness = proof.witness.map(|(w, _)| w);
        c.work = proof.work;
        c
    }

    fn describe(&self) -> String {
        format!(
            "n = {}, r = {}, Delta = {}, h = {}, R_Delta = {}",
            self.n, self.r, self.delta, self.h, self.r_delta
        )
    }

    /// Everything Lemma 4.1 claims, plus the tight constant.
    pub fn certify(&self, budget: Budget) -> (LipschitzReport, Vec<Certificate>) {
        let k = self.paper_constants();
        let dm = self.domain_margin();
        let domain_cert = Certificate::closed_form(
            "lemma_4_1_domain",
            format!(
                "Lemma 4.1's domain Y = {{|q_i - q_j| >= r - Delta}} excludes the origin and its pieces are ordered: r - Delta > 0 and h < R_Delta ({})",
                self.describe()
            ),
            dm,
            true,
        )
        .paper("Lemma 4.1 (domain Y); (5) needs h < R_Delta");
        if domain_cert.verdict != Verdict::Holds {
            return self.not_evaluated(domain_cert, k);
        }
        let tight = self.tight_enclosure(budget);
        let t_iv = iv(tight.0.lo, tight.0.hi);
        let mut certs = Vec::new();
        let full = if self.n <= 3 {
            "full-dimensional z"
        } else {
            "radial reduction"
        };
        let dom1 = format!("Y1: r - Delta <= |z| <= h, z in R^{} ({full})", self.n);
        let dom2 = format!("Y2: h <= |z| <= R_Delta, z in R^{} ({full})", self.n);
        let p = self.describe();

        let y1 = self.two_norm_le(Piece::Y1, k.l, budget);
        let y2 = self.two_norm_le(Piece::Y2, k.l, budget);
        let v = y1.verdict.and(y2.verdict);
        let work = y1.work.plus(y2.work);
        let witness = y1.witness.clone().or(y2.witness.clone()).map(|(w, _)| w);
        let mut c = Certificate::with_verdict(
            "lemma_4_1",
            format!("||d^2 V^a/dq_i dq_j||_2 <= L = max(L1, min(L2a, L2b)) = {:.9} on Y ({p}); zero on Y3 by (6)", k.l.sup()),
            k.l - t_iv,
            v,
        )
        .paper("Lemma 4.1, (7)-(10)");
        c.domain = format!("Y = Y1 u Y2 u Y3, |z| >= r - Delta ({full})");
        c.witness = witness;
        c.work = work;
        certs.push(domain_cert);
        certs.push(c);
        // The tight constant: [lo, hi] encloses sup_Y ||.||_2 by construction (best-first branch
        // and bound), so hi is a certified Lipschitz constant whenever it is finite.
        let tight_ok = tight.0.hi.is_finite() && tight.0.lo <= tight.0.hi;
        let mut c = Certificate::with_verdict(
            "lemma_4_1_tight",
            format!(
                "||d^2 V^a/dq_i dq_j||_2 <= L*_hi = {:.12} on Y, the upper end of the certified enclosure [{:.12}, {:.12}] of its supremum (radial reduction, branch and bound; {p})",
                tight.0.hi, tight.0.lo, tight.0.hi
            ),
            // The margin hi - sup is in [0, hi - lo], the width rounded up.
            if tight_ok { iv(0.0, (pt(tight.0.hi) - pt(tight.0.lo)).sup()) } else { Interval::ENTIRE },
            if tight_ok { Verdict::Holds } else { Verdict::Undecided },
        )
        .paper("Lemma 4.1 (its claim with the certified tight constant in place of (7))");
        c.domain = "Y = {|z| >= r - Delta}, radial form rho in [r - Delta, R_Delta]".into();
        c.work = tight.0.work;
        certs.push(c);
        for (id, piece, c, name, dom) in [
            ("lemma_4_1_y1", Piece::Y1, k.l1, "L1 (8)", &dom1),
            ("lemma_4_1_y2a", Piece::Y2, k.l2a, "L2a (9)", &dom2),
            ("lemma_4_1_y2b", Piece::Y2, k.l2b, "L2b (10)", &dom2),
        ] {
            let pr = self.two_norm_le(piece, c, budget);
            let sup_piece = self.tight_piece(piece);
            certs.push(
                self.cert(
                    id,
                    format!("||d^2 V^a/dq_i dq_j||_2 <= {name} = {:.9} ({p})", c.sup()),
                    pr,
                    dom,
                    c - sup_piece,
                )
                .paper(&format!(
                    "Lemma 4.1, {name} on its piece (intermediate claim)"
                ))
                .step(),
            );
        }
        // The proof's route through the 1-norm (11)-(13).
        if self.n <= 3 {
            let av = self.avoidance();
            for (id, piece, c, name, dom) in [
                ("lemma_4_1_one_norm_y1", Piece::Y1, k.l1, "L1", &dom1),
                (
                    "lemma_4_1_one_norm_y2a",
                    Piece::Y2,
                    k.l2a,
                    "L2a (12)",
                    &dom2,
                ),
                (
                    "lemma_4_1_one_norm_y2b",
                    Piece::Y2,
                    k.l2b,
                    "L2b (13)",
                    &dom2,
                ),
            ] {
                let f = |b: &IBox| av.one_norm(b, piece);
                let pr = prove_le(self.domain(), &f, c, budget);
                let m = c - pt(pr.upper);
                let margin = if pr.verdict == Verdict::Holds {
                    iv(m.inf(), c.sup())
                } else {
                    Interval::ENTIRE
                };
                certs.push(
                    self.cert(id, format!("||d^2 V^a/dq_i dq_j||_1 <= {name} = {:.9} (intermediate claim of the proof; {p})", c.sup()), pr, dom, margin)
                        .paper("proof of Lemma 4.1, (11)-(13)")
                        .step(),
                );
            }
        }
        // The step "numerator maximized at |x_l - y_l| = rho/2". Over t = |x_l - y_l| in
        // [0, rho], rho^2 - t^2 + sqrt(n-1) t rho is a concave parabola in t with vertex
        // t* = sqrt(n-1) rho/2: inside [0, rho] for n <= 5 (maximum (n+3)/4 rho^2), beyond rho for
        // n >= 6 (maximum at t = rho: sqrt(n-1) rho^2). Printed: (3 + 2 sqrt(n-1))/4 rho^2.
        let printed = c_n(self.n) / pt(4.0);
        let nm1 = pt(self.n as f64 - 1.0);
        let (truth, where_) = if self.n <= 5 {
            (
                (pt(self.n as f64) + pt(3.0)) / pt(4.0),
                "t* = sqrt(n-1) rho/2 with value (n+3)/4 rho^2",
            )
        } else {
            (
                nm1.sqrt(),
                "t = rho (the vertex sqrt(n-1) rho/2 lies beyond rho for n >= 6) with value sqrt(n-1) rho^2",
            )
        };
        certs.push(
            Certificate::closed_form(
                "lemma_4_1_step_maximizer",
                format!(
                    "max over t in [0, rho] of (rho^2 - t^2 + sqrt(n-1) t rho) <= (3 + 2 sqrt(n-1)) rho^2 / 4, the value at the printed maximizer t = rho/2 (n = {}); the true maximizer is {where_}",
                    self.n
                ),
                printed - truth,
                false,
            )
            .paper("proof of Lemma 4.1, the step before L1 (8)")
            .step(),
        );
        // |dV^a/dq_i| <= 1 on R^n \ {0}: radial, |(6)| = |phi'(rho)|.
        let av = self.avoidance();
        let g = |b: &IBox| Some(av.gradient_norm_radial(b[0]));
        let rmax = 2.0 * self.r_delta().sup() + 1.0;
        let gp = prove_le(vec![iv(f64::MIN_POSITIVE, rmax)], &g, pt(1.0), budget);
        certs.push(
            self.cert(
                "gradient_norm",
                format!("|dV^a_ij/dq_i| <= 1 for all q_i != q_j ({p}); |(6)| = |phi'(|z|)| is radial, 0 beyond R_Delta"),
                gp,
                &format!("|z| in (0, {rmax}] by branch and bound; 0 beyond R_Delta by (6)"),
                iv(0.0, 1.0),
            )
            .paper("(6): |dV^a/dq_i| <= 1, used by the input bound (2)"),
        );
        let mut full_check = None;
        // Full-dimensional cross-check of the tight constant (slack 1e-3 for n = 2, 0.3 for n = 3:
        // the supremum is attained on a whole sphere, which boxes must cover at the slack's scale).
        if self.n == 2 || self.n == 3 {
            let slack = if self.n == 2 { 1e-3 } else { 0.3 };
            let c = pt(tight.0.hi) * pt(1.0 + slack);
            let a = self.two_norm_le(Piece::Y1, c, budget);
            let b = self.two_norm_le(Piece::Y2, c, budget);
            let mut fc = Certificate::with_verdict(
                "lemma_4_1_tight_full_dimensional",
                format!(
                    "||d^2 V^a/dq_i dq_j||_2 <= (1 + {slack}) tight_hi = {:.9} on Y, by full-dimensional branch and bound (independent of the radial reduction; {p})",
                    c.sup()
                ),
                c - t_iv,
                a.verdict.and(b.verdict),
            )
            .paper("cross-check of the radial reduction")
            .step();
            fc.domain = format!("Y1 and Y2, z in R^{}", self.n);
            fc.witness = a.witness.or(b.witness).map(|(w, _)| w);
            fc.work = a.work.plus(b.work);
            full_check = Some(fc);
        }
        let closed = self.tight_closed_form();
        let ratio = k.l / t_iv;
        let report = LipschitzReport {
            paper: pair(k.l),
            l1: pair(k.l1),
            l2a: pair(k.l2a),
            l2b: pair(k.l2b),
            tight: [tight.0.lo, tight.0.hi],
            tight_relative_width: (tight.0.hi - tight.0.lo) / tight.0.hi,
            tight_closed_form: pair(closed),
            tight_witness_z: tight.1,
            ratio_paper_over_tight: pair(ratio),
            tight_full_dimensional_check: full_check,
        };
        (report, certs)
    }

    /// The report when Lemma 4.1's domain hypothesis does not hold: nothing is evaluated (the
    /// Jacobian is unbounded near the origin), the lemma's claims are undecided.
    fn not_evaluated(
        &self,
        domain_cert: Certificate,
        k: PaperConstants,
    ) -> (LipschitzReport, Vec<Certificate>) {
        let why = "not evaluated: Lemma 4.1's domain hypothesis (r - Delta > 0, h < R_Delta) is not certified";
        let mut certs = vec![domain_cert];
        for (id, r) in [
            ("lemma_4_1", "Lemma 4.1, (7)-(10)"),
            (
                "lemma_4_1_tight",
                "Lemma 4.1 (its claim with the certified tight constant in place of (7))",
            ),
        ] {
            certs.push(
                Certificate::with_verdict(id, why.into(), Interval::ENTIRE, Verdict::Undecided)
                    .paper(r),
            );
        }
        certs.push(
            Certificate::with_verdict(
                "gradient_norm",
                why.into(),
                Interval::ENTIRE,
                Verdict::Undecided,
            )
            .paper("(6): |dV^a/dq_i| <= 1, used by the input bound (2)"),
        );
        let e = [f64::NEG_INFINITY, f64::INFINITY];
        let report = LipschitzReport {
            paper: pair(k.l),
            l1: pair(k.l1),
            l2a: pair(k.l2a),
            l2b: pair(k.l2b),
            tight: e,
            tight_relative_width: f64::INFINITY,
            tight_closed_form: pair(self.tight_closed_form()),
            tight_witness_z: vec![],
            ratio_paper_over_tight: e,
            tight_full_dimensional_check: None,
        };
        (report, certs)
    }

    /// sup of the radial form on one piece (closed form, used for margins).
    fn tight_piece(&self, p: Piece) -> Interval {
        let av = self.avoidance();
        match p {
            Piece::Y1 => av
                .two_norm_radial(iv(av.rho_min.inf(), av.rho_min.sup()), p)
                .unwrap_or(Interval::EMPTY),
            Piece::Y2 => {
                let rd = self.r_delta();
                let h = pt(self.h);
                if self.n >= 2 {
                    (rd - h).recip().max(h.recip())
                } else {
                    (rd - h).recip()
                }
            }
        }
    }

    /// Certified [lo, hi] of sup_Y ||A||_2: hi by best-first branch and bound on the radial
    /// form over both pieces; lo from the printed entry formulas at the witness z = (rho*, 0, ...)
    /// (a diagonal matrix there, so its 2-norm is the largest |a_kk|).
    pub fn tight_enclosure(&self, budget: Budget) -> (crate::bnb::SupEnclosure, Vec<f64>) {
        let av = self.avoidance();
        let f = |b: &IBox| {
            let a = av.two_norm_radial(b[0], Piece::Y1);
            let c = av.two_norm_radial(b[0], Piece::Y2);
            match (a, c) {
                (Some(a), Some(c)) => Some(a.convex_hull(c)),
                (a, c) => a.or(c),
            }
        };
        let seeds = vec![
            vec![av.rho_min.sup()],
            vec![self.h],
            vec![self.r_delta().inf()],
        ];
        let mut e = enclose_sup(
            vec![iv(av.rho_min.inf(), self.r_delta().sup())],
            &f,
            &seeds,
            1e-12,
            budget,
        );
        // The lower end must be a value attained in Y = {|z| >= r - Delta}: the domain starts at
        // the enclosure's lower end of r - Delta, so a witness below its upper end may lie
        // outside Y; the bound is then taken at rho_min.sup(), which is certainly in Y.
        if e.witness.first().is_none_or(|&w| w < av.rho_min.sup()) {
            let at = av.rho_min.sup();
            e.lo = f(&vec![pt(at)]).map_or(f64::NEG_INFINITY, |y| y.inf());
            e.witness = vec![at];
        }
        // Lower bound from the paper's entries at z* on the first axis.
        let rho_star = e.witness.first().copied().unwrap_or(av.rho_min.sup());
        let mut z = vec![pt(0.0); self.n];
        z[0] = pt(rho_star);
        let mut lo_full = f64::NEG_INFINITY;
        for p in [Piece::Y1, Piece::Y2] {
            if let Some(a) = av.jacobian(&z, p) {
                for k in 0..self.n {
                    lo_full = lo_full.max(a[k * self.n + k].abs().inf());
                }
            }
        }
        if lo_full.is_finite() && lo_full <= e.hi {
            e.lo = lo_full;
        }
        let mut zw = vec![0.0; self.n];
        zw[0] = rho_star;
        (e, zw)
    }
}

/// Work of several certificates.
pub fn total_work(c: &[Certificate]) -> Work {
    c.iter().fold(Work::default(), |a, c| a.plus(c.work))
}
