//! The paper's model, independent of any simulator or proof: the Lagrangian agent (1)/(16), the
//! objective function (17), the avoidance function (5)-(6), the regions of Fig. 1, the Lyapunov
//! function (14), and one named f64 definition per quantity of Theorem 5.1.

pub mod agent;
pub mod avoidance;
pub mod dynamics;
pub mod lyapunov;
pub mod objective;
pub mod regions;
pub mod theory;
