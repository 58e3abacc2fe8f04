//! The validated scenario, ready to simulate: what [`Scenario::validate`](super::Scenario::validate)
//! returns.

use super::{Mode, NeighborSearch};
use crate::controller::{ControlLaw, Controller, ControllerChoice};
use crate::error::ScenarioError;
use crate::model::agent::Agent;
use crate::model::regions::Regions;
use crate::sensing::SensingModel;
use std::sync::Arc;

/// A validated scenario, ready to simulate.
///
/// The only ways to get one are [`Scenario::validate`](super::Scenario::validate) and the
/// `with_*` builders below, which check what they change; the fields are private and every
/// derived quantity is computed from one stored value (h and R_Delta from the avoidance
/// function, the step count from the horizon and the step).
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub(super) name: String,
    pub(super) n: usize,
    pub(super) law: ControlLaw,
    pub(super) regions: Regions,
    pub(super) delta: f64,
    pub(super) l_bar: Option<f64>,
    pub(super) agents: Vec<Agent>,
    pub(super) sensing: SensingModel,
    pub(super) controller: ControllerChoice,
    pub(super) mode: Mode,
    pub(super) horizon: f64,
    pub(super) step: f64,
    pub(super) seed: u64,
    pub(super) tolerance: f64,
    pub(super) neighbor_search: NeighborSearch,
}

impl System {
    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Dimension n.
    pub fn n(&self) -> usize {
        self.n
    }
    /// N, the number of agents.
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }
    /// The group-wide part of law (2)-(6): N, R, epsilon and the avoidance function (5).
    pub fn law(&self) -> &ControlLaw {
        &self.law
    }
    /// The radii of Fig. 1: r*, r, r_bar = h - Delta, R.
    pub fn regions(&self) -> &Regions {
        &self.regions
    }
    /// The sensing error bound Delta.
    pub fn delta(&self) -> f64 {
        self.delta
    }
    /// R_Delta = R - Delta, as the avoidance function (5) holds it.
    pub fn r_delta(&self) -> f64 {
        self.law.avoidance.r_delta
    }
    /// h of the avoidance function (5).
    pub fn h(&self) -> f64 {
        self.law.avoidance.h
    }
    /// The stated Lipschitz bound L_bar of Lemma 4.1, if any.
    pub fn l_bar(&self) -> Option<f64> {
        self.l_bar
    }
    /// The validated agents.
    pub fn agents(&self) -> &[Agent] {
        &self.agents
    }
    /// The sensing-error model.
    pub fn sensing(&self) -> &SensingModel {
        &self.sensing
    }
    /// The avoidance law (the paper's unless the scenario says otherwise).
    pub fn controller(&self) -> &ControllerChoice {
        &self.controller
    }
    /// Sampled (zero-order hold) or continuous closed loop.
    pub fn mode(&self) -> Mode {
        self.mode
    }
    /// The horizon in seconds, a whole number of steps.
    pub fn horizon(&self) -> f64 {
        self.horizon
    }
    /// The sampling period in seconds.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// The number of sampling periods in the horizon.
    pub fn steps(&self) -> u64 {
        (self.horizon / self.step).round() as u64
    }
    /// The seed of the random sensing models.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// The continuous loop's error tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
    /// How the simulator finds the pairs within R.
    pub fn neighbor_search(&self) -> NeighborSearch {
        self.neighbor_search
    }

    /// The same system driven by a law of the caller's (see `examples/my_controller.rs`); the
    /// law has no spec to validate, and nothing validated depends on the law.
    pub fn with_controller(mut self, controller: Arc<dyn Controller>) -> System {
        self.controller = ControllerChoice::Custom(controller);
        self
    }

    /// The same system with another continuous-loop tolerance, validated as
    /// `simulation.tolerance` is (the confirmation of a violation reruns at a finer one).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<System, ScenarioError> {
        self.tolerance = super::validate::tolerance(tolerance)?;
        Ok(self)
    }
}
