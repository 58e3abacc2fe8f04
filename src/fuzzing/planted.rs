//! The planted defect of the fuzz suite, kept out of the production law: a wrapper
//! [`Controller`] around the paper's law whose theta term pushes *along* the velocity
//! (+gamma_i k_i/(N-1) q_dot_i/|q_dot_i| instead of minus). It declares the term with a negative
//! magnitude, which the simulator applies as written, without the Filippov treatment that only
//! a dissipative (Coulomb-like) term has. `Stress::ThetaWrongSign` selects it; the benchmark of
//! planted defects (`CAVOID_PLANTED=theta_wrong_sign`) must find it.

use crate::controller::{AgentView, ControlLaw, Controller, Neighbours, Output};
use crate::model::agent::Agent;

/// The paper's law with theta's sign flipped (a deliberately wrong controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrongSignTheta(pub ControlLaw);

impl Controller for WrongSignTheta {
    fn name(&self) -> &str {
        "paper with theta of the wrong sign (planted defect)"
    }

    fn input(&self, me: &AgentView<'_>, neighbours: &Neighbours<'_>, u: &mut [f64]) -> Output {
        let out = self.0.input(me, neighbours, u);
        Output {
            coulomb: -out.coulomb,
            ..out
        }
    }

    /// It poses as the paper's law, so V (14) is checked (and the benchmark must see it rise).
    fn claims_lyapunov(&self) -> bool {
        true
    }

    /// The wrong sign only acts on neighbours: alone it is the paper's law.
    fn alone_is_objective_control(&self) -> bool {
        self.0.alone_is_objective_control()
    }

    fn locks_neighbour_modes(&self, agents: &[Agent]) -> bool {
        self.0.locks_neighbour_modes(agents)
    }
}
