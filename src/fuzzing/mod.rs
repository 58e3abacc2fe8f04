//! What the fuzz targets and the corpus replay share (feature `fuzzing`): decoding raw bytes into
//! a [`Case`] with `arbitrary`, the oracle and its confirmation, the robustness feedback given to
//! libFuzzer, and the corpus format. Decoding lives here, not in `fuzz/`, so that `cargo test`
//! replays a saved input through exactly the code path the fuzzer ran.
//!
//! **Theorem mode** (the default): the decoded case satisfies the hypotheses of Theorem 5.1
//! (Delta > 0) or Corollary 5.1 (Delta = 0) by construction. The design is derived in f64 with
//! explicit safety margins (see [`theorem_design`]): (i) r = (3+2sqrt(n-1))/(4 L_bar) + Delta with
//! L_bar 1e-6 below its limit, (ii) h inside the printed [h_lower, h_upper] away from its ends,
//! (iii) sum alpha at 90% of the budget, beta 1e-6 above the numerical sup, mu_bar and gamma from
//! their formulas rounded down, initial separation >= R and |q_dot(0)| <= eta with margins.
//! A confirmed violation in theorem mode is a counterexample to the theorem or a bug here.
//!
//! **Stress modes** break one assumption on purpose ([`Stress`], each the stress of one
//! [`crate::hypothesis::Hypothesis`]), recorded in every counterexample.

pub mod case;
pub mod corpus;
pub mod oracle;
pub mod planted;
pub mod seeds;
pub mod targets;

pub use case::{decode, theorem_design, Case, Stress, Target};
pub use corpus::{CorpusEntry, ExpectedVerdict};
pub use oracle::{check, confirm, feedback, run, Violation, ViolationKind};
