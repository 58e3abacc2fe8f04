//! Interval extensions of the avoidance function (5), its gradient (6) and the Jacobian
//! $[a_{kl}] = \partial^2 V^a / \partial q_i \partial q_j$ of the proof of Lemma 4.1, as
//! functions of the relative position $z = q_i - q_j$, $\rho = \lVert z \rVert$.
//!
//! On $\mathcal Y_1$ ($r - \Delta \le \rho < h$): $a_{kl} = (\rho^2\delta_{kl} - z_k z_l)/\rho^3$.
//! On $\mathcal Y_2$ ($h < \rho < R_\Delta$):
//! $a_{kl} = ((R_\Delta\rho^2 - \rho^3)\delta_{kl} - R_\Delta z_k z_l)/((R_\Delta - h)\rho^3)$.
//! On $\mathcal Y_3$ ($\rho > R_\Delta$): 0.
//!
//! **Radial reduction** (used for the tight constant, any $n \ge 2$). $V^a = \varphi(\rho)$ is
//! radial, so with $\hat z = z / \rho$ its Hessian is
//!
//! ```math
//! \varphi''(\rho) \hat z \hat z^T + \frac{\varphi'(\rho)}{\rho} (I - \hat z \hat z^T),
//! ```
//!
//! with eigenvalues $\varphi^{\prime\prime}$ (along z) and $\varphi^\prime / \rho$ ($n - 1$
//! times, across z); the matrix above is minus this Hessian ($\partial / \partial q_j =
//! -\partial / \partial z$). Hence
//! $\lVert [a_{kl}] \rVert_2 = \max(|\varphi^{\prime\prime}|, |\varphi^\prime / \rho|)$:
//! on $\mathcal Y_1$, $\varphi^\prime = -1$ and $\varphi^{\prime\prime} = 0$, so the norm is
//! $1 / \rho$; on $\mathcal Y_2$, $\varphi^\prime = (\rho - R_\Delta) / (R_\Delta - h)$ and
//! $\varphi^{\prime\prime} = 1 / (R_\Delta - h)$, so the norm is
//! $\max(1, R_\Delta / \rho - 1) / (R_\Delta - h)$. The supremum over $\mathcal Y$ is therefore
//!
//! ```math
//! L^\star = \max\Bigl\{ \frac{1}{r - \Delta}, \frac{1}{h}, \frac{1}{R_\Delta - h} \Bigr\},
//! ```
//!
//! the same for every $n \ge 2$ (for $n = 1$ there is no direction across z and the
//! $\mathcal Y_1$ part is 0). Likewise
//! $\lVert \partial V^a / \partial q_i \rVert = |\varphi^\prime(\rho)| \le 1$.

use crate::bnb::{iv, IBox, Tri};
use inari::Interval;

/// [a, b] when a <= b; the empty set otherwise (an empty piece of Y, e.g. Y1 when h < r - Delta).
fn ordered(a: f64, b: f64) -> Interval {
    if a <= b {
        iv(a, b)
    } else {
        Interval::EMPTY
    }
}

/// The scalar parameters of (5)-(6) and of Lemma 4.1's domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidanceParams {
    pub n: usize,
    /// r - Delta: inner radius of the domain Y.
    pub rho_min: Interval,
    pub h: Interval,
    pub r_delta: Interval,
}

/// Which piece of Y.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Piece {
    Y1,
    Y2,
}

impl AvoidanceParams {
    /// The closed radius range of a piece (closing the half-open ends only adds points where
    /// the formulas extend continuously, so claims proved on the closure hold on the piece).
    pub fn range(&self, p: Piece) -> Interval {
        match p {
            Piece::Y1 => ordered(self.rho_min.inf(), self.h.sup()),
            Piece::Y2 => ordered(self.h.inf(), self.r_delta.sup()),
        }
    }

    /// rho over the box, intersected with the piece; None if the box misses the piece.
    pub fn rho(&self, z: &IBox, p: Piece) -> Option<Interval> {
        let mut s = iv(0.0, 0.0);
        for x in z {
            s += x.sqr();
        }
        let rho = s.sqrt().intersection(self.range(p));
        if rho.is_empty() {
            None
        } else {
            Some(rho)
        }
    }

    /// The entries a_kl (row-major n x n) over the box on the piece.
    pub fn jacobian(&self, z: &IBox, p: Piece) -> Option<Vec<Interval>> {
        let n = self.n;
        let rho = self.rho(z, p)?;
        // Clamp below: the piece excludes rho < r - Delta, and rho > 0 there.
        let rho2 = rho.sqr();
        let rho3 = rho2 * rho;
        let mut a = Vec::with_capacity(n * n);
        match p {
            Piece::Y1 => {
                for k in 0..n {
                    for l in 0..n {
                        let num = if k == l {
                            rho2 - z[k].sqr()
                        } else {
                            -(z[k] * z[l])
                        };
                        a.push(num / rho3);
                    }
                }
            }
            Piece::Y2 => {
                let den = (self.r_delta - self.h) * rho3;
                let diag = self.r_delta * rho2 - rho3;
                for k in 0..n {
                    for l in 0..n {
                        let num = if k == l {
                            diag - self.r_delta * z[k].sqr()
                        } else {
                            -(self.r_delta * z[k] * z[l])
                        };
                        a.push(num / den);
                    }
                }
            }
        }
        Some(a)
    }

    /// ||A||_1 = max_l sum_k |a_kl| over the box on the piece.
    pub fn one_norm(&self, z: &IBox, p: Piece) -> Option<Interval> {
        let n = self.n;
        let a = self.jacobian(z, p)?;
        let mut best: Option<Interval> = None;
        for l in 0..n {
            let mut s = iv(0.0, 0.0);
            for k in 0..n {
                s += a[k * n + l].abs();
            }
            best = Some(match best {
                None => s,
                Some(b) => b.max(s),
            });
        }
        best
    }

    /// The reduced (radial) form of ||A||_2 over a radius interval on a piece.
    pub fn two_norm_radial(&self, rho: Interval, p: Piece) -> Option<Interval> {
        let rho = rho.intersection(self.range(p));
        if rho.is_empty() {
            return None;
        }
        Some(match p {
            Piece::Y1 => {
                if self.n >= 2 {
                    rho.recip()
                } else {
                    iv(0.0, 0.0)
                }
            }
            Piece::Y2 => {
                let one = iv(1.0, 1.0);
                let k = (self.r_delta - self.h).recip();
                if self.n >= 2 {
                    k * one.max(self.r_delta / rho - one)
                } else {
                    k
                }
            }
        })
    }

    /// |dV^a/dq_i| = |phi'(rho)| over a radius interval (rho > 0), all of R^n.
    pub fn gradient_norm_radial(&self, rho: Interval) -> Interval {
        let mut out = Interval::EMPTY;
        let y1 = rho.intersection(iv(0.0, self.h.sup()));
        if !y1.is_empty() {
            out = out.convex_hull(iv(1.0, 1.0));
        }
        let y2 = rho.intersection(iv(self.h.inf(), self.r_delta.sup()));
        if !y2.is_empty() {
            // (R_Delta - rho)/(R_Delta - h) = 1 - (rho - h)/(R_Delta - h) with rho >= h: written so
            // that the value at rho = h is exactly 1 (no dependency between the two R_Delta).
            let t = (y2 - self.h).intersection(iv(0.0, f64::INFINITY)) / (self.r_delta - self.h);
            out = out.convex_hull((iv(1.0, 1.0) - t).intersection(iv(0.0, 1.0)));
        }
        let y3 = rho.intersection(iv(self.r_delta.inf(), f64::INFINITY));
        if !y3.is_empty() {
            out = out.convex_hull(iv(0.0, 0.0));
        }
        out
    }
}

/// Leading principal minors of the symmetric matrix M (n <= 3).
fn leading_minors(m: &[Interval], n: usize) -> Vec<Interval> {
    let e = |k: usize, l: usize| m[k * n + l];
    let mut out = vec![e(0, 0)];
    if n >= 2 {
        out.push(e(0, 0) * e(1, 1) - e(0, 1) * e(1, 0));
    }
    if n >= 3 {
        out.push(
            e(0, 0) * (e(1, 1) * e(2, 2) - e(1, 2) * e(2, 1))
                - e(0, 1) * (e(1, 0) * e(2, 2) - e(1, 2) * e(2, 0))
                + e(0, 2) * (e(1, 0) * e(2, 1) - e(1, 1) * e(2, 0)),
        );
    }
    out
}

/// ||A||_2 <= c for every matrix of the (symmetric) interval matrix A, n <= 3, decided by
/// Sylvester's criterion on cI - A and cI + A: Yes if all their leading minors are certainly
/// positive (both positive definite, so every eigenvalue of A lies in (-c, c)); No if some leading
/// minor is certainly negative (then, by interlacing, cI - A or cI + A has a negative eigenvalue
/// and ||A||_2 > c for every matrix in the box); Unknown otherwise.
pub fn two_norm_at_most(a: &[Interval], n: usize, c: Interval) -> Tri {
    assert!(n <= 3, "the determinant test is written out for n <= 3");
    let mut all_pos = true;
    for sign in [1.0, -1.0] {
        let s = iv(sign, sign);
        let m: Vec<Interval> = (0..n * n)
            .map(|idx| {
                let (k, l) = (idx / n, idx % n);
                let v = -(s * a[idx]);
                if k == l {
                    c + v
                } else {
                    v
                }
            })
            .collect();
        for minor in leading_minors(&m, n) {
            if minor.sup() < 0.0 {
                return Tri::No;
            }
            if minor.inf() <= 0.0 {
                all_pos = false;
            }
        }
    }
    if all_pos {
        Tri::Yes
    } else {
        Tri::Unknown
    }
}

impl AvoidanceParams {
    /// V^a (5) over a radius interval (all of [0, inf)).
    pub fn value_radial(&self, rho: Interval) -> Interval {
        let (h, rd) = (self.h, self.r_delta);
        let mut out = Interval::EMPTY;
        let y1 = rho.intersection(iv(0.0, h.sup()));
        if !y1.is_empty() {
            out = out.convex_hull((rd + h) / iv(2.0, 2.0) - y1);
        }
        let y2 = rho.intersection(iv(h.inf(), rd.sup()));
        if !y2.is_empty() {
            out = out.convex_hull((y2 - rd).sqr() / (iv(2.0, 2.0) * (rd - h)));
        }
        if !rho.intersection(iv(rd.inf(), f64::INFINITY)).is_empty() {
            out = out.convex_hull(iv(0.0, 0.0));
        }
        out
    }

    /// The gradient (6) at a point box z (z != 0), componentwise enclosures.
    pub fn gradient(&self, z: &IBox) -> Vec<Interval> {
        let mut s2 = iv(0.0, 0.0);
        for x in z {
            s2 += x.sqr();
        }
        let rho = s2.sqrt();
        let (h, rd) = (self.h, self.r_delta);
        let mut s = Interval::EMPTY;
        if !rho.intersection(iv(0.0, h.sup())).is_empty() {
            s = s.convex_hull(-rho.recip());
        }
        let y2 = rho.intersection(iv(h.inf(), rd.sup()));
        if !y2.is_empty() {
            s = s.convex_hull((iv(1.0, 1.0) - rd / y2) / (rd - h));
        }
        if !rho.intersection(iv(rd.inf(), f64::INFINITY)).is_empty() {
            s = s.convex_hull(iv(0.0, 0.0));
        }
        z.iter().map(|x| s * *x).collect()
    }
}
