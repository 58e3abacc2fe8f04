//! Lohner's QR method for the continuous replay: the enclosure kept as x^ + A r, with x^ a point,
//! A a matrix and r an interval box, so that the wrapping of a box propagation (a box around a
//! rotated box, step after step) is avoided where the flow rotates and shears the set.
//!
//! One step with the truncated Taylor map T and the remainder box E (valid for every start in
//! the box X = x^ + A r): x(h) is in T(x^) + E + J (x0 - x^) with J an interval Jacobian of T
//! over X (the mean-value theorem, row by row; where the input is only Lipschitz, J holds the
//! hull of the pieces' Jacobians). With z = T(x^) + E, x^' = mid z, M = J A and Q the
//! orthogonal factor of mid M (nalgebra's QR), the new representation is A' = Q and
//! r' = (Q^{-1} M) r + Q^{-1} (z - x^'), where Q^{-1} is enclosed rigorously: with B = Q^T and
//! E_Q = I - B Q (in interval arithmetic), |Q^{-1} - B| <= ||E_Q|| ||B|| / (1 - ||E_Q||) entrywise
//! (infinity norms), which must be below 1/2.

use super::law::pt;
use inari::{const_interval, Interval};
use nalgebra::DMatrix;

/// The enclosure x^ + A r.
#[derive(Debug, Clone)]
pub(super) struct Affine {
    pub xhat: Vec<f64>,
    pub a: DMatrix<f64>,
    pub r: Vec<Interval>,
}

impl Affine {
    /// A box as x^ + I r (x^ its midpoint).
    pub(super) fn from_box(x: &[Interval]) -> Affine {
        // An empty or unbounded component has no finite midpoint: the set is then all of it
        // (x^ = 0, r = x), which the caller's width test stops at.
        let xhat: Vec<f64> = x
            .iter()
            .map(|e| if e.mid().is_finite() { e.mid() } else { 0.0 })
            .collect();
        let r = x.iter().zip(&xhat).map(|(e, &c)| *e - pt(c)).collect();
        Affine {
            a: DMatrix::identity(x.len(), x.len()),
            xhat,
            r,
        }
    }

    /// The box around x^ + A r.
    pub(super) fn to_box(&self) -> Vec<Interval> {
        let d = self.xhat.len();
        (0..d)
            .map(|i| {
                let mut s = pt(self.xhat[i]);
                for k in 0..d {
                    let a = self.a[(i, k)];
                    if a != 0.0 {
                        s += pt(a) * self.r[k];
                    }
                }
                s
            })
            .collect()
    }

    /// The representation after a step: `z` = T(x^) + E (d intervals), `jac` the interval
    /// Jacobian of T over the box (d x d, row-major). None: Q's inverse could not be enclosed
    /// (the caller starts again from the box).
    pub(super) fn advance(&self, z: &[Interval], jac: &[Interval]) -> Option<Affine> {
        let d = self.xhat.len();
        let bounded = |x: &Interval| !x.is_empty() && x.inf().is_finite() && x.sup().is_finite();
        if !z.iter().all(bounded) || !jac.iter().all(bounded) {
            return None;
        }
        let zero = const_interval!(0.0, 0.0);
        // M = J A.
        let mut m = vec![zero; d * d];
        for i in 0..d {
            for l in 0..d {
                let j = jac[i * d + l];
                if j == zero {
                    continue;
                }
                for k in 0..d {
                    let a = self.a[(l, k)];
                    if a != 0.0 {
                        m[i * d + k] += j * pt(a);
                    }
                }
            }
        }
        let mid = DMatrix::from_fn(d, d, |i, k| m[i * d + k].mid());
        if mid.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let q = mid.qr().q();
        // Q^{-1} enclosed around B = Q^T.
        let b = q.transpose();
        let mut norm_e = zero;
        let mut norm_b = zero;
        for i in 0..d {
            let mut row_e = zero;
            let mut row_b = zero;
            for k in 0..d {
                let mut bq = if i == k {
                    const_interval!(1.0, 1.0)
                } else {
                    zero
                };
                for l in 0..d {
                    bq -= pt(b[(i, l)]) * pt(q[(l, k)]);
                }
                row_e += pt(bq.mag());
                row_b += pt(b[(i, k)].abs());
            }
            norm_e = norm_e.max(row_e);
            norm_b = norm_b.max(row_b);
        }
        if !(norm_e.sup() < 0.5) {
            return None;
        }
        let eta = (pt(norm_e.sup()) / (const_interval!(1.0, 1.0) - pt(norm_e.sup()))
            * pt(norm_b.sup()))
        .sup();
        let widen = Interval::try_from((-eta, eta)).ok()?;
        let qinv = |i: usize, l: usize| pt(b[(i, l)]) + widen;
        let xhat: Vec<f64> = z.iter().map(|e| e.mid()).collect();
        let e: Vec<Interval> = z.iter().zip(&xhat).map(|(x, &c)| *x - pt(c)).collect();
        // r' = (Q^{-1} M) r + Q^{-1} e: the product Q^{-1} M first (near triangular, tight),
        // applied to r after (a box M r would wrap).
        let mut r = vec![zero; d];
        let mut c = vec![zero; d];
        for i in 0..d {
            c.iter_mut().for_each(|x| *x = zero);
            let mut s = zero;
            for l in 0..d {
                let qi = qinv(i, l);
                s += qi * e[l];
                for k in 0..d {
                    let x = m[l * d + k];
                    if x != zero {
                        c[k] += qi * x;
                    }
                }
            }
            for k in 0..d {
                s += c[k] * self.r[k];
            }
            r[i] = s;
        }
        if r.iter()
            .any(|x| x.is_empty() || !x.sup().is_finite() || !x.inf().is_finite())
        {
            return None;
        }
        Some(Affine { xhat, a: q, r })
    }
}
