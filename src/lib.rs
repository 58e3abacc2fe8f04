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
//! * `fuzzing`, `falsify`, `attack`, `bracket` (features `fuzzing` and `falsify`, see below):
//!   the search for violations (fuzz-target bodies, robustness-guided falsification,
//!   certify-then-attack, hypothesis brackets).
//!
//! The doc pages state the paper's equations as math: the law (2)-(6) in [`controller::paper`],
//! the dynamics (1) and (16) in [`model::dynamics`], V (14) and its rate in [`model::lyapunov`],
//! Lemma 4.1's constants (7)-(10) and the conditions (i)-(iii) of Theorem 5.1 in
//! [`model::theory`].
//!
//! ## Features
//!
//! | feature | default | what it adds |
//! |---|---|---|
//! | `cli` | yes | the `cavoid` binary's modules (`cli`, with the embedded scenarios `cli::EXAMPLE_A` and `cli::EXAMPLE_B`); turns on `certify`, `fuzzing`, `falsify` and `schema` |
//! | `certify` | yes | `certify` and `design`: the hypothesis ledger in interval arithmetic, through the `cavoid-proofs` crate (inari, which builds GMP/MPFR) |
//! | `fuzzing` | yes | `fuzzing`: fuzz-target bodies, the decoder of fuzzer inputs into cases, the oracle and the corpus format |
//! | `falsify` | with `cli` | `falsify` (robustness-guided falsification, parallel over cores); with `certify` also `attack` and `bracket` |
//! | `schema` | with `cli` | `scenario::schema`: the JSON Schema of the scenario format (schemars), as `cavoid scenario --schema` prints it |
//!
//! The examples below run with the default features (they are doctests of `cargo test`). Items
//! behind a feature are plain names here, not links, so that the docs build without it too.
//!
//! ## Simulate Example A
//!
//! A [`scenario::Scenario`] is the file as read and may be edited; [`scenario::Scenario::validate`]
//! checks every constraint and returns the [`scenario::System`] that [`sim::simulate`] runs.
//!
//! ```
//! use cavoid::scenario::Scenario;
//!
//! // The paper's Example A (four agents, |d_ij| <= 0.15 m), embedded in the binary as
//! // `example-a` (feature `cli`).
//! let mut scenario = Scenario::from_json(cavoid::cli::EXAMPLE_A)?;
//! scenario.simulation.horizon = 60.0; // s; edit before validation
//! let system = scenario.validate()?; // rejects bad input with the field named
//! let summary = cavoid::sim::simulate(&system)?;
//! assert!(summary.separation_holds && summary.collision_free && summary.input_bound_holds);
//! println!(
//!     "closest approach {:?} m between agents {:?} at t = {:?} s",
//!     summary.min_distance, summary.min_distance_pair, summary.min_distance_time
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Certify it (feature `certify`)
//!
//! `certify::certify` evaluates every hypothesis of Theorem 5.1 with outward-rounded interval
//! arithmetic; each ledger entry is `holds`, `fails` or `undecided`. The printed Example A is not
//! certified: among other entries, its stated $\beta_i$ lie below the certified supremum of
//! $\lVert \partial V_i^o / \partial q_i \rVert$ (Property 4.2). `Variant` and `Verdict` are types
//! of the `cavoid-proofs` crate.
//!
//! ```
//! use cavoid::scenario::Scenario;
//! use cavoid_proofs::{Variant, Verdict};
//!
//! let system = Scenario::from_json(cavoid::cli::EXAMPLE_A)?.validate()?;
//! let report = cavoid::certify::certify(&system, Variant::Paper);
//! assert!(!report.all_hold);
//! assert!(report.not_holding.iter().any(|id| id == "objective_gradient_bound"));
//! let beta: Vec<_> = report.ledger.iter().filter(|c| c.id == "objective_gradient_bound").collect();
//! assert_eq!(beta.len(), 4); // one entry per agent
//! assert!(beta.iter().all(|c| c.verdict == Verdict::Fails));
//! println!("agent 1: {} (margin {:?})", beta[0].claim, beta[0].margin);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The same agents with parameters synthesized by `cavoid design` for the paper's route are
//! certified: Theorem 5.1 then applies, and no pair of the continuous closed loop comes closer
//! than r.
//!
//! ```
//! # use cavoid::scenario::Scenario;
//! # use cavoid_proofs::Variant;
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/designed_example_a_paper.json");
//! let system = Scenario::from_json(&std::fs::read_to_string(path)?)?.validate()?;
//! let report = cavoid::certify::certify(&system, Variant::Paper);
//! assert!(report.all_hold && report.not_holding.is_empty());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Falsify a planted defect (feature `falsify`)
//!
//! A planted case breaks one hypothesis on purpose; here theta's sign is flipped, which breaks
//! the proof's $\dot V \le 0$ step. `falsify::falsify` searches initial conditions and sensing
//! errors for a violation and confirms it with a refined integrator.
//!
//! ```
//! use cavoid::falsify::{self, Options, SearchSpace, SpaceOptions};
//! use cavoid::fuzzing::{Case, ViolationKind};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/planted/theta_wrong_sign.json");
//! let case: Case = serde_json::from_str(&std::fs::read_to_string(path)?)?;
//! let space = SearchSpace::new(case, &SpaceOptions::default())?;
//! let opts = Options {
//!     budget: 30,
//!     property: falsify::default_property(space.base().stress), // the decrease of V here
//!     ..Options::default()
//! };
//! let outcome = falsify::falsify(&space, &opts, &|_progress| {})?;
//! let found = outcome.found.expect("a confirmed violation within 30 candidates");
//! assert_eq!(found.violation.kind, ViolationKind::LyapunovIncrease);
//! println!("V rose at t = {} s, simulation {}", found.violation.time, found.simulations);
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
pub mod interrupt;
pub mod json;
pub mod limits;
pub mod model;
pub mod scenario;
pub mod sensing;
pub mod sim;
#[cfg(all(feature = "certify", feature = "fuzzing"))]
pub mod validate;
pub mod vecops;
