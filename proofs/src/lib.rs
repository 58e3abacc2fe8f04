//! `cavoid-proofs`: interval-arithmetic certificates (inari, outward rounding) of the sufficient
//! conditions of the paper for a concrete design.
//!
//! Theorem 5.1 guarantees $\lVert q_i(t) - q_j(t) \rVert > r$ for all $t \ge 0$ for agents (1)
//! under the law (2)-(6) with sensing errors $\lVert d_{ij} \rVert \le \Delta$, initial speeds
//! $\lVert \dot q_i(0) \rVert \le \eta_i$ and initial separations at least R, when, for some
//! $\varepsilon \in [0, 1)$ and $\bar L \in (0, \varepsilon / ((N - 1) \Delta)]$,
//!
//! ```math
//! \begin{align}
//! & r^\ast \le \frac{3 + 2 \sqrt{n - 1}}{4 \bar L} + \Delta \le r < R_\Delta, \tag{i} \\
//! & r < \underline h \le h \le \bar h < R_\Delta, \tag{ii} \\
//! & \sum_{i=1}^N \alpha_i < \frac{R_\Delta + h}{2} - r
//!   - \sum_{i=1}^N \frac{\bar\lambda_i \eta_i^2}{2 \bar\mu_i}, \tag{iii}
//! \end{align}
//! ```
//!
//! with $R_\Delta = R - \Delta$, $\bar\mu_i = \mu_i / (N - 1 + \varepsilon + \beta_i)$ and
//! $\underline h$, $\bar h$ the printed roots of $L_{2a} = \bar L$ and $L_{2b} = \bar L$
//! ([`hbounds`]). Its proof rests on Lemma 4.1: the gradient (6) of the avoidance function is
//! Lipschitz in $q_j$ with constant $L = \max\lbrace L_1, \min\lbrace L_{2a}, L_{2b} \rbrace
//! \rbrace \le \bar L$ ([`lemma41`]), so that
//! $\dot V \le \sum_i \sum_{j \in \mathcal N_i} (L \Delta - \varepsilon / (N - 1))
//! \lVert \dot q_i \rVert \le 0$ for the Lyapunov function (14). This crate certifies each of
//! these relations, and every other one the proof uses, for the f64 parameters a controller runs
//! with:
//!
//! * [`bnb`]: branch and bound over boxes (exact dyadic bisection; prove `sup f <= c` or refute it
//!   with a witness; certified enclosures of a supremum).
//! * [`exact`]: exact (rational) decisions of norm comparisons between f64 data, where an
//!   enclosure of a square root cannot decide equality ($\lVert \dot q_i(0) \rVert = \eta_i$,
//!   $\lVert \text{bias} \rVert = \Delta$).
//! * [`objective`]: Properties 4.1 and 4.2 for the objective (17), $\beta$ over all of
//!   $\mathbb R^n$.
//! * [`avoidance`] and [`lemma41`]: Lemma 4.1, its intermediate claims, and the tight constant
//!   $L^\ast = \max\lbrace 1/(r - \Delta), 1/h, 1/(R_\Delta - h) \rbrace$ with its radial
//!   reduction.
//! * [`hbounds`]: condition (ii) as a certified union of intervals of admissible h.
//! * [`quantities`]: one named interval definition per quantity of Theorem 5.1 ($c(n)$,
//!   $\bar L$, law (4)'s gains, the (iii) budget, the bounds $\underline\lambda$, $\bar\lambda$).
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
