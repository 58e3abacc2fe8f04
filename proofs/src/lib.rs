//! `cavoid-proofs`: interval-arithmetic certificates (inari, outward rounding) of the sufficient
//! conditions of the paper for a concrete design.
//!
//! * [`bnb`]: branch and bound over boxes (exact dyadic bisection; prove `sup f <= c` or refute it
//!   with a witness; certified enclosures of a supremum).
//! * [`exact`]: exact (rational) decisions of norm comparisons between f64 data, where an
//!   enclosure of a square root cannot decide equality (||q_dot_i(0)|| = eta_i, |bias| = Delta).
//! * [`objective`]: Properties 4.1 and 4.2 for the objective (17), beta over all of R^n.
//! * [`avoidance`] and [`lemma41`]: Lemma 4.1, its intermediate claims, and the tight constant
//!   L* = max(1/(r - Delta), 1/h, 1/(R_Delta - h)) with its radial reduction.
//! * [`hbounds`]: condition (ii) as a certified union of intervals of admissible h.
//! * [`quantities`]: one named interval definition per quantity of Theorem 5.1 (c(n), L_bar,
//!   law (4)'s gains, the (iii) budget, lambda bounds).
//! * [`theorem`]: the hypothesis ledger of Theorem 5.1 / Corollary 5.1: every relation the proof
//!   uses, on the design and on the scenario file (initial state, sensing bound, loop).
//!
//! Every verdict is three-valued ([`certificate::Verdict`]); nothing here is decided by an f64
//! comparison of f64 results. This crate knows nothing of the simulator: the core crate converts
//! a scenario into a [`theorem::Design`].

pub mod avoidance;
pub mod bnb;
pub mod certificate;
pub mod exact;
pub mod hbounds;
pub mod lemma41;
pub mod objective;
pub mod quantities;
pub mod theorem;

pub use certificate::{Certificate, Verdict};
pub use certificate::{Role, Route, Scope};
pub use theorem::{AgentDesign, CertifyReport, Design, Model, SensingBound, Theorem, Variant};
