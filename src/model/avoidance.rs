//! The avoidance function $V^a_{ij}$ (5) and its gradient (6) with respect to $q_i$.
//!
//! With $R_\Delta = R - \Delta$ and $0 < h < R_\Delta$, as functions of the distance
//! $d = \lVert q_i - q_j \rVert$ and the relative position $z = q_i - q_j$:
//!
//! ```math
//! V^a_{ij}(q_i, q_j) = \begin{cases}
//!   0 & \text{if } d \ge R_\Delta, \\
//!   \dfrac{R_\Delta + h}{2} - d & \text{if } d < h, \\
//!   \dfrac{(d - R_\Delta)^2}{2 (R_\Delta - h)} & \text{otherwise,}
//! \end{cases} \tag{5}
//! ```
//!
//! ```math
//! \frac{\partial V^a_{ij}(q_i, q_j)}{\partial q_i} = s(d) \, z, \qquad
//! s(d) = \begin{cases}
//!   0 & \text{if } d \ge R_\Delta, \\
//!   -1/d & \text{if } 0 < d < h, \\
//!   \dfrac{1 - R_\Delta / d}{R_\Delta - h} & \text{otherwise.}
//! \end{cases} \tag{6}
//! ```
//!
//! Both are continuous at $d = h$ and $d = R_\Delta$, the gradient has norm at most 1, and (6)
//! is not defined at $d = 0$.

use crate::vecops;

/// The avoidance function (5) and its gradient (6), for given h and $R_\Delta = R - \Delta$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidanceFunction {
    pub h: f64,
    pub r_delta: f64,
    /// $1 / (R_\Delta - h)$, precomputed for the hot loop.
    inv_band: f64,
}

impl AvoidanceFunction {
    /// Requires $0 < h < R_\Delta$ = `r_delta` (checked by scenario validation).
    pub fn new(h: f64, r_delta: f64) -> Self {
        AvoidanceFunction {
            h,
            r_delta,
            inv_band: 1.0 / (r_delta - h),
        }
    }

    /// $V^a_{ij}$ as a function of the distance $d = \lVert q_i - q_j \rVert$, equation (5).
    #[inline]
    pub fn value(&self, d: f64) -> f64 {
        let (h, rd) = (self.h, self.r_delta);
        if d >= rd {
            0.0
        } else if d < h {
            (rd + h) / 2.0 - d
        } else {
            (d - rd) * (d - rd) / (2.0 * (rd - h))
        }
    }

    /// The scalar $s(d)$ with $\partial V^a_{ij} / \partial q_i = s(d) (q_i - q_j)$, equation (6):
    /// 0 for $d \ge R_\Delta$; $-1/d$ for $0 < d < h$; $(1 - R_\Delta/d)/(R_\Delta - h)$ otherwise.
    /// (6) is "not defined" at $d = 0$; we return 0 there (coincident agents have no direction
    /// to repel along), and the simulator reports such a state as a collision anyway.
    #[inline]
    pub fn gradient_factor(&self, d: f64) -> f64 {
        let (h, rd) = (self.h, self.r_delta);
        if d >= rd || d == 0.0 {
            0.0
        } else if d < h {
            -1.0 / d
        } else {
            (1.0 - rd / d) * self.inv_band
        }
    }

    /// `out` $= \partial V^a_{ij} / \partial q_i$ at the relative position $z = q_i - q_j$,
    /// equation (6).
    pub fn gradient(&self, z: &[f64], out: &mut [f64]) {
        let s = self.gradient_factor(vecops::norm(z));
        for k in 0..z.len() {
            out[k] = s * z[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn avoidance_function_hand_values() {
        // R = 20, Delta = 0.15 -> R_Delta = 19.85; h = 10.19 (Example A).
        let f = AvoidanceFunction::new(10.19, 19.85);
        assert_eq!(f.value(25.0), 0.0);
        assert_eq!(f.value(19.85), 0.0);
        // inner branch: (19.85 + 10.19)/2 - 4 = 11.02
        assert!((f.value(4.0) - 11.02).abs() < 1e-12);
        // middle branch: (15 - 19.85)^2 / (2 * 9.66)
        assert!((f.value(15.0) - 4.85f64.powi(2) / 19.32).abs() < 1e-12);
        // continuity at h: (R_D - h)/2 from both sides
        let a = f.value(10.19 - 1e-12);
        let b = f.value(10.19);
        assert!((a - b).abs() < 1e-9 && (b - 9.66 / 2.0).abs() < 1e-12);
        assert_eq!(f.gradient_factor(0.0), 0.0);
        assert!((f.gradient_factor(2.0) + 0.5).abs() < 1e-15);
    }
}
