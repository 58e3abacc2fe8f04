//! The controller seam: [`Controller`] is what the simulator, the falsifier and the fuzz targets
//! call for an agent's input, so any avoidance law can be simulated, attacked and compared.
//!
//! * [`paper`]: the paper's law (2)-(6), the one Theorem 5.1 is about (and the only one
//!   `cavoid certify` certifies).
//! * [`orca`]: optimal reciprocal collision avoidance (van den Berg, Guy, Lin, Manocha 2011),
//!   a velocity planner, driven through a bounded-input velocity-tracking law.
//! * [`cbf`]: a control-barrier-function safety filter (pairwise h_ij = |z|^2 - r^2, exponential
//!   CBF condition for double integrators, min-norm QP around the objective control (3)).
//!
//! **What a controller sees.** Agent i's own state and its validated parameters ([`AgentView`]),
//! and its neighbours N_i = {j : |q_i - q_j| <= R} as sensed: the sensed relative positions
//! z^_j = q_i - q^_j = q_i - q_j - d_ij, and the neighbours' velocities (exact: the paper's
//! sensing errors are on positions only). See [`Neighbours`].
//!
//! **What it declares.** Its input goes to `u` without its Coulomb-like part; the magnitude f_i
//! of a term -f_i q_dot_i/|q_dot_i| (theta in (4)) is returned in [`Output::coulomb`]. The
//! simulator adds it, and in the continuous loop uses the Filippov solution at q_dot_i = 0
//! (stick/slip, see `sim`), which an explicit integrator could not get right by itself.
//! A controller whose input switches per neighbour where |z| or |z^| crosses R (as theta's
//! neighbour count does) says so with [`Controller::locks_neighbour_modes`]; the continuous
//! loop then freezes these modes over each step, locates the switching instants, and passes
//! the frozen modes in [`Neighbours::mode`] (discontinuity locking). Other jumps are left to
//! the integrator's error control.
//!
//! **Adding a law.** One file holding a type that implements [`Controller`] and [`Law`] (its
//! `"law"` name, its serde spec, defaults and validation), and one line in the `laws!` list at
//! the end of this file; see [`law`]. A law used from Rust only needs no registration:
//! `System::with_controller` takes any `Arc<dyn Controller>`.

pub mod cbf;
pub mod law;
pub mod orca;
pub mod paper;

pub use crate::model::agent::Gains;
pub use crate::model::avoidance::AvoidanceFunction;
pub use paper::{ControlLaw, ControlTerms};

pub use law::{Law, LawContext};

use crate::model::agent::Agent;

/// Agent i as its controller sees it.
#[derive(Debug, Clone, Copy)]
pub struct AgentView<'a> {
    /// 0-based index i.
    pub index: usize,
    /// The validated agent: dynamics, gains (mu_i, mu_bar_i, gamma_i), eta_i, objective (17).
    pub agent: &'a Agent,
    pub q: &'a [f64],
    pub qd: &'a [f64],
}

/// Agent i's sensed neighbours j in N_i (true distance <= R), in increasing j.
#[derive(Debug, Clone, Copy)]
pub struct Neighbours<'a> {
    /// Dimension n.
    pub n: usize,
    /// The neighbours' indices j.
    pub index: &'a [u32],
    /// z^_j = q_i - q^_j, n values per neighbour, in the order of `index`.
    pub sensed_rel: &'a [f64],
    /// Every agent's velocity (N n values); a neighbour's is `velocity(k)`.
    pub velocities: &'a [f64],
    /// The frozen per-neighbour modes (continuous loop, for a controller that
    /// [locks them](Controller::locks_neighbour_modes)): true when j counts as within R on both
    /// the true and the sensed distance. None: decide from `sensed_rel` (sampled loop).
    pub modes: Option<&'a [bool]>,
}

impl<'a> Neighbours<'a> {
    /// No neighbours.
    pub fn empty(n: usize, velocities: &'a [f64]) -> Self {
        Neighbours {
            n,
            index: &[],
            sensed_rel: &[],
            velocities,
            modes: None,
        }
    }
    pub fn len(&self) -> usize {
        self.index.len()
    }
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
    /// The k-th neighbour's index j.
    #[inline]
    pub fn j(&self, k: usize) -> usize {
        self.index[k] as usize
    }
    /// The k-th neighbour's sensed relative position z^_j = q_i - q^_j.
    #[inline]
    pub fn sensed(&self, k: usize) -> &'a [f64] {
        &self.sensed_rel[k * self.n..(k + 1) * self.n]
    }
    /// The k-th neighbour's velocity q_dot_j.
    #[inline]
    pub fn velocity(&self, k: usize) -> &'a [f64] {
        let j = self.j(k);
        &self.velocities[j * self.n..(j + 1) * self.n]
    }
    /// The k-th neighbour's frozen mode, if the loop freezes them.
    #[inline]
    pub fn mode(&self, k: usize) -> Option<bool> {
        self.modes.map(|m| m[k])
    }
    /// Every sensed relative position, in order.
    pub fn sensed_iter(&self) -> std::slice::ChunksExact<'a, f64> {
        self.sensed_rel.chunks_exact(self.n)
    }
}

/// What a controller returns besides the input it wrote.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output {
    /// f_i >= 0 of the declared Coulomb-like term -f_i q_dot_i/|q_dot_i| that the simulator adds
    /// (0 at q_dot_i = 0 in the sampled loop; the Filippov selection in the continuous loop).
    /// A negative value is applied as written, with no Filippov treatment.
    pub coulomb: f64,
    /// V^o_i(q_i) when the controller computed it on the way (the simulator's V (14) needs it);
    /// None: the simulator evaluates it.
    pub objective_value: Option<f64>,
}

/// An avoidance law: agent i's input u_i from its own state and its sensed neighbours.
///
/// Implementations must be deterministic (same arguments, same bits) and must not allocate in
/// `input` on the hot path if they care about speed. They are `Send + Sync`: the falsifier runs
/// simulations on all cores.
pub trait Controller: Send + Sync + std::fmt::Debug {
    /// A short name for summaries and tables ("paper", "orca", ...).
    fn name(&self) -> &str;
    /// Write u_i without its Coulomb-like part to `u` (length n) and declare that part.
    fn input(&self, me: &AgentView<'_>, neighbours: &Neighbours<'_>, u: &mut [f64]) -> Output;
    /// True when the input switches per neighbour where |q_i - q_j| or |z^_j| crosses R (see the
    /// module docs). Default: false.
    fn locks_neighbour_modes(&self, _agents: &[Agent]) -> bool {
        false
    }
    /// True when, with no neighbour, the input is exactly the objective control (3),
    /// u_i = -mu_bar_i dV^o_i/dq_i, with no Coulomb term. `sim::isolation_certificate` (which
    /// ends verdict-only runs early) is proved for such controllers only. Default: false.
    fn alone_is_objective_control(&self) -> bool {
        false
    }
    /// True when the law claims that V (14) never increases along the continuous closed loop
    /// (Theorem 5.1's argument): the fuzz oracle and `falsify --property lyapunov` then check it.
    /// Other controllers are checked for separation, collision and the input bound only.
    /// Default: false.
    fn claims_lyapunov(&self) -> bool {
        false
    }
}

/// Scale `u` onto the ball |u| <= mu when it lies outside, so that |u| <= mu holds in f64 (the
/// simulator's input-bound check is exact: scaling by mu/|u| alone can leave |u| one ulp above
/// mu).
pub fn saturate(u: &mut [f64], mu: f64) {
    let norm = crate::vecops::norm(u);
    if norm > mu {
        let s = mu / norm;
        u.iter_mut().for_each(|x| *x *= s);
        while crate::vecops::norm(u) > mu {
            u.iter_mut().for_each(|x| *x *= 1.0 - f64::EPSILON);
        }
    }
}

// The laws a scenario file can name besides the paper's: one line per law (see [`law`]).
crate::laws! {
    Orca => orca::Orca,
    Cbf => cbf::Cbf,
}
