//! Scenario files (JSON) and their validation.
//!
//! A [`Scenario`] is the document a user writes; [`Scenario::validate`] turns it into a
//! [`System`] the simulator runs, or rejects it with a [`ScenarioError`](crate::error::ScenarioError) that names the field
//! (as a JSON path) and the constraint. Only what makes the controller or the simulation
//! ill-defined is rejected here (N < 2, r >= R, h >= R - Delta, non-finite numbers, ...). The
//! hypotheses of Theorem 5.1 (initial separation >= R, |q_dot(0)| <= eta, conditions (i)-(iii))
//! are *checked and reported*, not enforced, because breaking them on purpose is how stress
//! tests are built.
//!
//! * [`format`](mod@format): the document's types (serde), field by field.
//! * `validate`: [`Scenario::validate`], every constraint, each law's and model's own checks
//!   called where they live (`controller`, `sensing::spec`).
//! * [`system`]: the validated [`System`].
//! * `schema` (feature `schema`): the JSON Schema of the format.

pub mod format;
#[cfg(feature = "schema")]
pub mod schema;
pub mod system;
mod validate;

pub use format::*;

/// The paper's Example A (Section VI.A), embedded so that `cavoid` runs with no files.
pub const EXAMPLE_A: &str = include_str!("../../scenarios/paper_example_a.json");
/// The paper's Example B (Section VI.B).
pub const EXAMPLE_B: &str = include_str!("../../scenarios/paper_example_b.json");
pub use system::System;

pub use crate::controller::{cbf::CbfSpec, orca::OrcaSpec, ControllerSpec};
pub use crate::json::{from_json_object, path_message};
pub use crate::limits::*;
pub use crate::model::agent::{Agent, Origin};
pub use crate::sensing::spec::{
    AdversarySpec, BiasSpec, DelaySpec, PairSequence, QuantizationSpec, SensingSpec, SequenceSpec,
    UniformBallSpec,
};
