//! The validated scenario, ready to simulate: what [`Scenario::validate`](super::Scenario::validate)
//! returns.

use super::{Mode, NeighborSearch};
use crate::controller::{ControlLaw, ControllerChoice};
use crate::model::agent::Agent;
use crate::model::regions::Regions;
use crate::sensing::SensingModel;

/// A validated scenario, ready to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub name: String,
    pub n: usize,
    pub law: ControlLaw,
    pub regions: Regions,
    pub delta: f64,
    pub r_delta: f64,
    pub h: f64,
    pub l_bar: Option<f64>,
    pub agents: Vec<Agent>,
    pub sensing: SensingModel,
    /// The avoidance law (the paper's unless the scenario says otherwise).
    pub controller: ControllerChoice,
    pub mode: Mode,
    pub horizon: f64,
    pub step: f64,
    pub steps: u64,
    pub seed: u64,
    pub tolerance: f64,
    pub neighbor_search: NeighborSearch,
}

impl System {
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }
}
