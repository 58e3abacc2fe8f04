//! The regions of Fig. 1 for a pair (i, j), as functions of the true distance
//! $d = \lVert q_i - q_j \rVert$: antitarget $\mathcal T_{ij}$ ($d \le r^\ast$), avoidance
//! $\Omega_{ij}$ ($d \le r$), conflict $\mathcal W_{ij}$ ($r < d \le \bar r$) and detection
//! $\mathcal D_{ij}$ ($d \le R$). The conflict radius is $\bar r = h - \Delta$ (the paper sets
//! $h = \bar r + \Delta$).

use serde::Serialize;

/// The innermost region of Fig. 1 that contains a pair at a given distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    /// $\lVert q_i - q_j \rVert \le r^\ast$: a collision.
    Antitarget,
    /// $\lVert q_i - q_j \rVert \le r$: forbidden by design.
    Avoidance,
    /// $r < \lVert q_i - q_j \rVert \le \bar r$.
    Conflict,
    /// $\bar r < \lVert q_i - q_j \rVert \le R$.
    Detection,
    /// Farther than R.
    Outside,
}

/// Radii that delimit the regions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Regions {
    pub r_star: f64,
    pub r: f64,
    pub r_bar: f64,
    pub big_r: f64,
}

impl Regions {
    pub fn classify(&self, d: f64) -> Region {
        if d <= self.r_star {
            Region::Antitarget
        } else if d <= self.r {
            Region::Avoidance
        } else if d <= self.r_bar {
            Region::Conflict
        } else if d <= self.big_r {
            Region::Detection
        } else {
            Region::Outside
        }
    }
    /// In T_ij.
    #[inline]
    pub fn in_antitarget(&self, d: f64) -> bool {
        d <= self.r_star
    }
    /// In Omega_ij.
    #[inline]
    pub fn in_avoidance(&self, d: f64) -> bool {
        d <= self.r
    }
    /// In W_ij (empty when r_bar <= r).
    #[inline]
    pub fn in_conflict(&self, d: f64) -> bool {
        d > self.r && d <= self.r_bar
    }
    /// Within the conflict radius, d <= r_bar: in W_ij or nearer (when r_bar <= r, where W_ij is
    /// empty, only the part of Omega_ij within r_bar).
    #[inline]
    pub fn within_conflict_radius(&self, d: f64) -> bool {
        d <= self.r_bar
    }
    /// In D_ij.
    #[inline]
    pub fn in_detection(&self, d: f64) -> bool {
        d <= self.big_r
    }
    /// Farther than r (outside Omega_ij): the separation Theorem 5.1 proves. False for NaN.
    #[inline]
    pub fn separated(&self, d: f64) -> bool {
        d > self.r
    }
    /// Farther than r* (outside T_ij): no collision. False for NaN.
    #[inline]
    pub fn collision_free(&self, d: f64) -> bool {
        d > self.r_star
    }
}
