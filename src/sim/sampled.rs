//! The sampled loop (a digital implementation): the input held over each period, the plant
//! advanced by its exact zero-order-hold solution for (16), by Dormand-Prince 5(4) otherwise.

use super::dp54::{self, Dp54};
use super::Engine;
use super::RunOptions;
use crate::error::SimError;
use crate::model::dynamics::{Dynamics, ZohCoefficients};
use crate::scenario::{Mode, System};

/// How the sampled loop advances each agent with its input held: by the exact zero-order-hold
/// solution of (16), or by adaptive Dormand-Prince 5(4) for other dynamics.
pub(super) struct ZohPlant {
    /// Per agent: the exact solution's coefficients over one period (None: not (16), or not the
    /// sampled loop).
    zoh: Vec<Option<ZohCoefficients>>,
    /// The integrator of the agents without one, and each one's step size carried over.
    agent_dp: Option<Dp54>,
    agent_h: Vec<f64>,
}

impl ZohPlant {
    pub(super) fn new(sys: &System) -> Self {
        let zoh = sys
            .agents()
            .iter()
            .map(|a| match (&a.dynamics, sys.mode()) {
                (Dynamics::PointMass(p), Mode::Sampled) => Some(p.zoh_coefficients(sys.step())),
                _ => None,
            })
            .collect::<Vec<_>>();
        let needs_agent_dp = sys.mode() == Mode::Sampled && zoh.iter().any(|z| z.is_none());
        ZohPlant {
            zoh,
            agent_dp: if needs_agent_dp {
                Some(Dp54::new(2 * sys.n()))
            } else {
                None
            },
            agent_h: vec![sys.step(); sys.n_agents()],
        }
    }

    /// Some agent is advanced by the integrator (sampled loop only).
    pub(super) fn has_general_agents(&self) -> bool {
        self.agent_dp.is_some()
    }
}

impl Engine<'_> {
    pub(super) fn run_sampled(&mut self, opts: &mut RunOptions<'_>) -> Result<(), SimError> {
        let sys = self.sys;
        let (n, dt, steps) = (self.n, sys.step(), sys.steps());
        self.pair_pass(0.0, None);
        for k in 0..=steps {
            let t = k as f64 * dt;
            self.control_pass(k, t);
            if self.at_sample(opts, k, t) {
                break;
            }
            // The state at t_k becomes the previous one (buffers swapped, not copied), and the
            // new state is written from it: q' = q + (phi_q v + b_q u), v' = phi_v v + b_v u.
            std::mem::swap(&mut self.q, &mut self.q_prev);
            std::mem::swap(&mut self.qd, &mut self.qd_prev);
            let mut finite = true;
            let mut general = false;
            {
                let (q, qd) = (&mut self.q, &mut self.qd);
                let (qp, qdp, u) = (&self.q_prev, &self.qd_prev, &self.u);
                for (i, zoh) in self.plant.zoh.iter().enumerate() {
                    let Some(c) = zoh else {
                        general = true;
                        continue;
                    };
                    for k in i * n..(i + 1) * n {
                        let v = qdp[k];
                        let (qn, vn) = (
                            qp[k] + (c.phi_q * v + c.b_q * u[k]),
                            c.phi_v * v + c.b_v * u[k],
                        );
                        q[k] = qn;
                        qd[k] = vn;
                        finite &= qn.is_finite() & vn.is_finite();
                    }
                }
            }
            if general {
                for i in 0..self.na {
                    if self.plant.zoh[i].is_none() {
                        let r = i * n..(i + 1) * n;
                        self.q[r.clone()].copy_from_slice(&self.q_prev[r.clone()]);
                        self.qd[r.clone()].copy_from_slice(&self.qd_prev[r]);
                        self.step_agent_held(i, dt, t)?;
                    }
                }
            }
            self.stats.integ.accepted_steps += 1;
            if general || !finite {
                self.check_finite(t + dt)?;
            }
            self.pair_pass((k + 1) as f64 * dt, Some(dt));
        }
        Ok(())
    }

    /// Advance a general Lagrangian agent over dt with its input held (adaptive DP5(4)).
    fn step_agent_held(&mut self, i: usize, dt: f64, t: f64) -> Result<(), SimError> {
        let n = self.n;
        let sys = self.sys;
        let dynm = &sys.agents()[i].dynamics;
        let dp = self.plant.agent_dp.as_mut().expect("allocated when needed");
        let mut y = [0.0f64; 2 * crate::scenario::MAX_DIMENSION];
        let y = &mut y[..2 * n];
        y[..n].copy_from_slice(&self.q[i * n..(i + 1) * n]);
        y[n..].copy_from_slice(&self.qd[i * n..(i + 1) * n]);
        let u = &self.u[i * n..(i + 1) * n];
        let mut f = |y: &[f64], dy: &mut [f64]| {
            dy[..n].copy_from_slice(&y[n..]);
            dynm.acceleration(&y[..n], &y[n..], u, &mut dy[n..]);
        };
        let (acc, rej) = dp54::integrate(
            dp,
            &mut f,
            y,
            dt,
            &mut self.plant.agent_h[i],
            self.sys.tolerance(),
        )
        .map_err(|s| match s {
            dp54::Stall::Underflow { time } => SimError::StepUnderflow {
                time: t + time,
                step: self.plant.agent_h[i],
            },
            dp54::Stall::NoProgress { time, trials } => SimError::NoProgress {
                start: t,
                time: t + time,
                step: self.plant.agent_h[i],
                trials,
            },
        })?;
        self.stats.integ.rejected_steps += rej;
        let _ = acc;
        self.q[i * n..(i + 1) * n].copy_from_slice(&y[..n]);
        self.qd[i * n..(i + 1) * n].copy_from_slice(&y[n..]);
        Ok(())
    }
}
