//! ORCA (optimal reciprocal collision avoidance; van den Berg, Guy, Lin and Manocha, "Reciprocal
//! n-body collision avoidance", 2011), a peer of the paper's law, for n = 2.
//!
//! ORCA is a velocity planner: for every neighbour j it builds the half-plane ORCA^tau_{i|j} of
//! velocities that keep the pair collision-free for a time horizon tau if j takes its half of
//! the avoidance (Sections 4.1-4.2: u is the smallest change of the relative velocity that
//! leaves the truncated velocity obstacle VO^tau, the half-plane is
//! {v : (v - (v_i + u/2)).n >= 0}), intersects them with the speed disc |v| <= v_max and picks
//! the velocity closest to the preferred one by the small 2-D linear program of Section 4.3
//! (RVO2's linearProgram1/2, with linearProgram3 for the densely packed case of Section 4.4,
//! when the half-planes have no common point).
//!
//! **The planner** is a faithful port of RVO2 (<https://gamma.cs.unc.edu/RVO2/>, Apache-2.0,
//! (c) 2008 University of North Carolina at Chapel Hill), agents only, one file per RVO2 source:
//! [`vector2`] (`Vector2.h`), [`line`](mod@line) (`Line.h`), [`agent`] (`Agent.cc`: linearProgram1/2/3,
//! the ORCA half-planes and `computeNewVelocity`), [`kd_tree`] (`KdTree.cc`) and [`simulator`]
//! (`RVOSimulator.cc`), over the scalar [`real`] (`float`, `RVO_EPSILON`). The arithmetic follows
//! RVO2's operation order (including `std::min`/`std::max` tie semantics), so the `f32`
//! instantiation reproduces RVO2 bit for bit when fed the same inputs in the same order: the
//! simulator replays the C++ library's Circle example step for step (its tests).
//!
//! **Driving a Lagrangian agent.** ORCA assumes the agent takes the new velocity at once; our
//! agents have inertia and a bounded input. The velocity is tracked by
//! u_i = sat_{mu_i}(lambda_max (v_orca - q_dot_i)/tau_track + rho_i q_dot_i) (saturated to
//! |u_i| <= mu_i along its direction), with lambda_max the model's inertia bound. The preferred
//! velocity points at the objective's target q_i^d: v_pref = g min(v_max/|g|, 1/tau_settle),
//! g = q_i^d - q_i. Neighbours are seen at their sensed positions (relative position -z^_j)
//! with their exact velocities; every agent has radius r_a (`radius`, by default r/2, so a
//! pair keeps r apart).

pub mod agent;
pub mod kd_tree;
pub mod line;
pub mod real;
pub mod simulator;
#[cfg(test)]
mod testing;
pub mod vector2;

use super::{AgentView, Controller, Law, LawContext, Neighbours, Output};
use crate::error::{num, ScenarioError};
use crate::limits::MIN_POSITIVE_MAGNITUDE;
use agent::Neighbour;
use line::Line;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// ORCA's parameters (validated by the scenario).
#[derive(Debug, Clone, PartialEq)]
pub struct Orca {
    /// Agent radius r_a (a pair is in collision below 2 r_a).
    pub radius: f64,
    /// ORCA's time horizon tau.
    pub time_horizon: f64,
    /// The period used in ORCA's "already colliding" case (RVO2's timeStep): the sample period.
    pub time_step: f64,
    /// Largest speed of a planned velocity, per agent.
    pub max_speed: Vec<f64>,
    /// Time constant of the velocity-tracking law, per agent.
    pub tracking_time: Vec<f64>,
    /// Time scale of the preferred velocity's slow-down near the target, per agent.
    pub settle_time: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<(Vec<Neighbour<f64>>, Vec<Line<f64>>, Vec<Line<f64>>)> =
        const { RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

impl Controller for Orca {
    fn name(&self) -> &str {
        "orca"
    }

    fn input(&self, me: &AgentView<'_>, nb: &Neighbours<'_>, u: &mut [f64]) -> Output {
        let a = me.agent;
        let i = me.index;
        let (q, qd) = (me.q, me.qd);
        let target = &a.objective.target;
        let g = [target[0] - q[0], target[1] - q[1]];
        let dist = (g[0] * g[0] + g[1] * g[1]).sqrt();
        let vmax = self.max_speed[i];
        let scale = if dist > 0.0 {
            (vmax / dist).min(1.0 / self.settle_time[i])
        } else {
            0.0
        };
        let pref = [g[0] * scale, g[1] * scale];
        let params = agent::Params {
            radius: self.radius,
            time_horizon: self.time_horizon,
            time_step: self.time_step,
            max_speed: vmax,
        };
        let v_new = SCRATCH.with(|s| {
            let (others, lines, proj) = &mut *s.borrow_mut();
            others.clear();
            for k in 0..nb.len() {
                let z = nb.sensed(k);
                let v = nb.velocity(k);
                others.push(Neighbour {
                    rel_position: [-z[0], -z[1]],
                    velocity: [v[0], v[1]],
                    radius: self.radius,
                });
            }
            agent::new_velocity(&params, [qd[0], qd[1]], pref, others, lines, proj)
        });
        let lambda = a.dynamics.inertia_bounds().lambda_max;
        let rho = a.dynamics.as_lagrangian().dissipation();
        for c in 0..2 {
            u[c] = lambda * (v_new[c] - qd[c]) / self.tracking_time[i] + rho * qd[c];
        }
        super::saturate(u, a.gains.mu);
        Output::default()
    }
}

/// The parameters of `"law": "orca"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct OrcaSpec {
    /// Agent radius r_a; default r/2 (a pair keeps r apart).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub radius: Option<f64>,
    /// ORCA's time horizon tau; default (R - 2 r_a) / (2 v_max), the time two agents at the
    /// largest v_max need to close the gap between R and contact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub time_horizon: Option<f64>,
    /// Largest planned speed, one value for every agent; default per agent
    /// sqrt(mu_i (R - r) / (4 lambda_max_i)), the speed from which agent i can stop within
    /// (R - r)/8 at full input (ORCA assumes velocities change at once; an inertial agent
    /// needs the margin for its tracking lag).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub max_speed: Option<f64>,
    /// Time constant of the velocity-tracking law; default per agent
    /// lambda_max_i v_max_i / (4 mu_i) (a quarter of the time to reach v_max at full input).
    /// In mode "continuous" 1 / tracking_time x step is at most [`MAX_STIFFNESS_PER_STEP`](crate::limits::MAX_STIFFNESS_PER_STEP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub tracking_time: Option<f64>,
    /// Slow-down time scale of the preferred velocity near the target; default 4 x the
    /// tracking time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "schema", schemars(transform = crate::field::schema::positive))]
    pub settle_time: Option<f64>,
}

impl Law for Orca {
    const NAME: &'static str = "orca";
    type Spec = OrcaSpec;

    /// The defaults of [`OrcaSpec`], derived per agent; refused: n != 2, 2 r_a >= R, a
    /// non-positive or non-finite derived value, a tracking rate too stiff for the continuous
    /// loop.
    fn build(spec: &OrcaSpec, ctx: &LawContext<'_>) -> Result<Orca, ScenarioError> {
        let OrcaSpec {
            radius,
            time_horizon,
            max_speed,
            tracking_time,
            settle_time,
        } = spec;
        let LawContext {
            n,
            big_r,
            r,
            step,
            agents,
            ..
        } = *ctx;
        if n != 2 {
            return Err(ScenarioError::invalid(
                "controller.law",
                "\"orca\" only for dimension 2 (ORCA's linear program is planar)",
                format!("dimension {n}"),
            ));
        }
        let radius = ctx.positive("radius", *radius)?.unwrap_or(r / 2.0);
        if !(2.0 * radius < big_r) {
            return Err(ScenarioError::invalid(
                "controller.radius",
                format!("< detection_radius / 2 ({})", big_r / 2.0),
                num(radius),
            ));
        }
        let max_speed_all = ctx.positive("max_speed", *max_speed)?;
        let speeds: Vec<f64> = agents
            .iter()
            .map(|a| {
                max_speed_all.unwrap_or_else(|| {
                    (a.gains.mu * (big_r - r) / (4.0 * a.dynamics.inertia_bounds().lambda_max))
                        .sqrt()
                })
            })
            .collect();
        let vmax = speeds.iter().cloned().fold(0.0, f64::max);
        let time_horizon = ctx
            .positive("time_horizon", *time_horizon)?
            .unwrap_or((big_r - 2.0 * radius) / (2.0 * vmax));
        let tracking = ctx.positive("tracking_time", *tracking_time)?;
        let tracking_time: Vec<f64> = agents
            .iter()
            .zip(&speeds)
            .map(|(a, v)| {
                tracking.unwrap_or_else(|| {
                    a.dynamics.inertia_bounds().lambda_max * v / (4.0 * a.gains.mu)
                })
            })
            .collect();
        let settle = ctx.positive("settle_time", *settle_time)?;
        let settle_time: Vec<f64> = tracking_time
            .iter()
            .map(|t| settle.unwrap_or(4.0 * t))
            .collect();
        for (field, x) in [("max_speed", vmax), ("time_horizon", time_horizon)]
            .into_iter()
            .chain(speeds.iter().map(|v| ("max_speed", *v)))
            .chain(tracking_time.iter().map(|t| ("tracking_time", *t)))
            .chain(settle_time.iter().map(|t| ("settle_time", *t)))
        {
            if !(x.is_finite() && x >= MIN_POSITIVE_MAGNITUDE) {
                return Err(ScenarioError::invalid(
                    format!("controller.{field}"),
                    "a positive finite value (the default derived from the scenario is not; state it)",
                    num(x),
                ));
            }
        }
        for t in &tracking_time {
            ctx.stiffness(
                "tracking_time",
                *t,
                tracking.is_some(),
                1.0 / t,
                "the tracking rate 1 / tracking_time",
            )?;
        }
        Ok(Orca {
            radius,
            time_horizon,
            time_step: step,
            max_speed: speeds,
            tracking_time,
            settle_time,
        })
    }
}
