//! # cavoid — prove and break cooperative collision-avoidance controllers
//!
//! This crate implements the decentralized avoidance law of *Lyapunov-Based Cooperative
//! Avoidance Control for Multiple Lagrangian Systems with Bounded Sensing Uncertainties* and a
//! faithful simulator for it. Equation numbers in the docs are the paper's.
//!
//! The pieces, lowest layer first (`ARCHITECTURE.md` has the layer rules and a map from each
//! paper concept to its file):
//!
//! * [`model`]: the paper's model: the Lagrangian agent (1) with Properties 2.1/2.2, the point
//!   mass (16) and a model with configuration-dependent inertia ([`model::dynamics`]); the
//!   objective function (17) ([`model::objective`]); the avoidance function (5) and its gradient
//!   (6) ([`model::avoidance`]); the regions of Fig. 1 ([`model::regions`]); the Lyapunov
//!   function (14) and its rate ([`model::lyapunov`]); one named f64 definition per quantity of
//!   Theorem 5.1 ([`model::theory`], the interval twins in `cavoid_proofs::quantities`).
//! * [`hypothesis`]: the hypotheses of Theorem 5.1, one type for the ledger, the fuzzer's stress
//!   modes and the brackets.
//! * [`controller`]: the [`controller::Controller`] trait, the seam between the simulator and
//!   an avoidance law, and the [`controller::Law`] registry; the paper's law (2)-(6) in
//!   [`controller::paper`], and two peers: ORCA ([`controller::orca`]) and a CBF safety filter
//!   ([`controller::cbf`]).
//! * [`sensing`]: sensing-error models d_ij (uniform in the Delta-ball as in Section VI, bias,
//!   delay, quantization, explicit sequences, closed-loop worst-case adversaries).
//! * [`scenario`]: JSON scenarios, validated with errors that name the field, into a
//!   [`scenario::System`].
//! * [`sim`]: sampled-data and continuous-time closed loops, V (14) along the run, and a
//!   [`sim::Summary`] of what happened.
//! * [`check`]: `cavoid check`, the conditions of Theorem 5.1 / Corollary 5.1 evaluated in f64
//!   (numbers for a quick look; certificates come from the `cavoid-proofs` crate).
//! * `certify` and `design` (feature `certify`, on by default): the hypothesis ledger of a
//!   scenario certified with interval arithmetic, and parameters synthesized to satisfy it.
//! * `fuzzing`, `falsify`, `attack`, `bracket`: the search for violations (fuzz-target bodies,
//!   robustness-guided falsification, certify-then-attack, hypothesis brackets).
//!
//! ## Example: build a scenario, run it, read its summary
//!
//! ```
//! use cavoid::scenario::{Mode, Scenario};
//!
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper_example_b.json"))?;
//! let mut scenario = Scenario::from_json(&text)?;
//! scenario.simulation.mode = Mode::Sampled;
//! scenario.simulation.horizon = 10.0;
//! let system = scenario.validate()?; // rejects bad input with the field named
//! let summary = cavoid::sim::simulate(&system)?;
//! assert!(summary.separation_holds);
//! println!("closest approach {:?} m between agents {:?}", summary.min_distance, summary.min_distance_pair);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
// `.cargo/config.toml` lets the stable compiler accept nightly flags for this crate (for
// `cargo fuzz run` with AddressSanitizer): make sure no unstable feature creeps in that way.
#![forbid(unstable_features)]

pub mod atomic;
#[cfg(all(feature = "certify", feature = "falsify"))]
pub mod attack;
#[cfg(all(feature = "certify", feature = "falsify"))]
pub mod bracket;
#[cfg(feature = "certify")]
pub mod certify;
pub mod check;
#[cfg(feature = "cli")]
pub mod cli;
pub mod controller;
#[cfg(feature = "certify")]
pub mod design;
pub mod error;
#[cfg(feature = "falsify")]
pub mod falsify;
pub mod field;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
pub mod generators;
pub mod hypothesis;
pub mod json;
pub mod limits;
pub mod model;
pub mod scenario;
pub mod sensing;
pub mod sim;
pub mod vecops;
