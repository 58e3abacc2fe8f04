//! The integrator's side of the continuous loop: the state (q, q_dot) it advances, the sensing
//! errors held over a step, the right-hand side, the Dormand-Prince stepper and its step size.

use super::dp54::Dp54;
use super::rhs::{ContinuousRhs, HeldErrors};
use crate::scenario::System;

/// The integrator's side of the continuous loop: the state it advances, the sensing errors
/// held, the right-hand side, the stepper and its next step size.
pub(super) struct Integrator<'s> {
    /// (q, q_dot) as one vector of 2 N n values.
    pub(super) y: Vec<f64>,
    pub(super) errs: HeldErrors,
    pub(super) rhs: ContinuousRhs<'s>,
    pub(super) dp: Dp54,
    /// The derivative at the last restart (the stepper's first stage).
    scratch: Vec<f64>,
    /// The next trial step size.
    pub(super) h: f64,
}

impl<'s> Integrator<'s> {
    pub(super) fn new(sys: &'s System, q: &[f64], qd: &[f64]) -> Self {
        let (n, na) = (sys.n(), sys.n_agents());
        let dim = na * n;
        let eta_max = sys.agents().iter().map(|a| a.eta).fold(1.0, f64::max);
        let mut y = vec![0.0; 2 * dim];
        y[..dim].copy_from_slice(q);
        y[dim..].copy_from_slice(qd);
        Integrator {
            y,
            errs: HeldErrors::new(na, n),
            rhs: ContinuousRhs {
                sys,
                v_band: 1e-6 * eta_max,
                n,
                na,
                u: vec![0.0; dim],
                force_norm: vec![0.0; na],
                friction: vec![0.0; na],
                zh: vec![0.0; na * n],
                neighbours_seen: false,
                modes: vec![false; na * na],
                locking: sys
                    .controller()
                    .locks_neighbour_modes(sys.law(), sys.agents()),
                nb_index: vec![0; na],
                nb_modes: vec![false; na],
            },
            dp: Dp54::new(2 * dim),
            scratch: vec![0.0; 2 * dim],
            h: sys.step().min(1e-3),
        }
    }

    /// The theta modes from the current state, and the right-hand side there as the next step's
    /// first stage (FSAL slot), which is therefore not evaluated again.
    pub(super) fn restart(&mut self) {
        self.rhs.set_modes(&self.y, &self.errs);
        self.rhs.eval(&self.y, &mut self.scratch, &self.errs);
        self.dp.set_first_derivative(&self.scratch);
    }

    /// A trial step of size hh from y (into `dp.y_new`); returns its error norm.
    #[inline]
    pub(super) fn try_step(&mut self, hh: f64, tol: f64) -> f64 {
        let (rhs, errs) = (&mut self.rhs, &self.errs);
        let mut f = |yy: &[f64], dy: &mut [f64]| rhs.eval(yy, dy, errs);
        self.dp.try_step(&mut f, &self.y, hh, tol)
    }
}
