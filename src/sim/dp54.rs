//! Dormand-Prince 5(4) embedded Runge-Kutta stepper (the integrator of MATLAB's ode45), used
//! for agents other than (16) and for the continuous-time closed loop. The caller owns the
//! step-size loop so that it can add event logic (the theta discontinuity) between a trial
//! step and its acceptance.
#![allow(clippy::needless_range_loop)] // stage formulas read best indexed like the tableau

const C2: f64 = 1.0 / 5.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const _: f64 = C2;

/// Workspace for one system size.
#[derive(Debug, Clone)]
pub struct Dp54 {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    /// The trial solution of the last [`Dp54::try_step`].
    pub y_new: Vec<f64>,
    /// k1 of the next step (FSAL): f(y_new) after an accepted step.
    fsal_valid: bool,
}

impl Dp54 {
    pub fn new(dim: usize) -> Self {
        Dp54 {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            tmp: vec![0.0; dim],
            y_new: vec![0.0; dim],
            fsal_valid: false,
        }
    }

    /// Supply f(y) for the next step's first stage (the caller has just evaluated it at the
    /// state the next step starts from).
    pub fn set_first_derivative(&mut self, dy: &[f64]) {
        self.k[0].copy_from_slice(dy);
        self.fsal_valid = true;
    }

    /// Forget the cached derivative (call after the state or the right-hand side changed).
    pub fn invalidate(&mut self) {
        self.fsal_valid = false;
    }

    /// One trial step of size h from y with an autonomous right-hand side f(y, dy).
    /// Returns the scaled error norm (accept if <= 1); the trial solution is in `y_new`.
    pub fn try_step(
        &mut self,
        f: &mut impl FnMut(&[f64], &mut [f64]),
        y: &[f64],
        h: f64,
        tol: f64,
    ) -> f64 {
        let d = y.len();
        if !self.fsal_valid {
            f(y, &mut self.k[0]);
            self.fsal_valid = true;
        }
        // Every vector is taken as a slice of length d once, so the loops below carry no bounds
        // checks and reload no vector headers (which matters most under the fuzzers'
        // instrumentation, where every load and compare is a call); the arithmetic is unchanged.
        let y = &y[..d];
        macro_rules! stage {
            ($out:expr, $($c:expr => $kk:expr),+) => {{
                {
                    let tmp = &mut self.tmp[..d];
                    let k: [&[f64]; 7] = std::array::from_fn(|j| &self.k[j][..d]);
                    for i in 0..d {
                        tmp[i] = y[i] + h * (0.0 $(+ $c * k[$kk][i])+);
                    }
                }
                let (tmp, ks) = (&self.tmp, &mut self.k);
                f(tmp, &mut ks[$out]);
            }};
        }
        stage!(1, A21 => 0);
        stage!(2, A31 => 0, A32 => 1);
        stage!(3, A41 => 0, A42 => 1, A43 => 2);
        stage!(4, A51 => 0, A52 => 1, A53 => 2, A54 => 3);
        stage!(5, A61 => 0, A62 => 1, A63 => 2, A64 => 3, A65 => 4);
        {
            // The fifth-order solution, and in `tmp` (free now) the error combination's first
            // five terms, summed left to right as the full sum below would be: bit for bit the
            // same error, with five fewer loads per component after the last stage.
            let [k0, _, k2, k3, k4, k5, _] = &self.k;
            let (k0, k2, k3, k4, k5) = (&k0[..d], &k2[..d], &k3[..d], &k4[..d], &k5[..d]);
            let yn = &mut self.y_new[..d];
            let partial = &mut self.tmp[..d];
            for i in 0..d {
                yn[i] = y[i] + h * (B1 * k0[i] + B3 * k2[i] + B4 * k3[i] + B5 * k4[i] + B6 * k5[i]);
                partial[i] = E1 * k0[i] + E3 * k2[i] + E4 * k3[i] + E5 * k4[i] + E6 * k5[i];
            }
        }
        {
            let (yn, ks) = (&self.y_new, &mut self.k);
            f(yn, &mut ks[6]);
        }
        let mut err: f64 = 0.0;
        {
            let k6 = &self.k[6][..d];
            let (yn, partial) = (&self.y_new[..d], &self.tmp[..d]);
            for i in 0..d {
                // h (E1 k0 + E3 k2 + E4 k3 + E5 k4 + E6 k5 + E7 k6), the 5(4) error estimate.
                let e = h * (partial[i] + E7 * k6[i]);
                let sc = tol + tol * y[i].abs().max(yn[i].abs());
                err = err.max(e.abs() / sc);
            }
        }
        if err.is_nan() {
            f64::INFINITY
        } else {
            err
        }
    }

    /// Accept the last trial: y = y_new, and k7 becomes the next k1 (FSAL).
    pub fn accept(&mut self, y: &mut [f64]) {
        y.copy_from_slice(&self.y_new);
        self.k.swap(0, 6);
        self.fsal_valid = true;
    }

    /// Step-size factor from an error norm (safety 0.9, clamped to [0.2, 5]).
    pub fn factor(err: f64) -> f64 {
        if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        }
    }
}

/// Why [`integrate`] stopped short of its end (times from its start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stall {
    /// The step fell below 1e-14 of the interval.
    Underflow { time: f64 },
    /// [`super::MAX_TRIALS_PER_PERIOD`] trial steps did not reach the end.
    NoProgress { time: f64, trials: u64 },
}

/// Integrate the autonomous system f over [0, t_end] with adaptive steps; `h` is the initial
/// step guess and is updated to the last successful step size. Returns (accepted, rejected).
pub fn integrate(
    dp: &mut Dp54,
    f: &mut impl FnMut(&[f64], &mut [f64]),
    y: &mut [f64],
    t_end: f64,
    h: &mut f64,
    tol: f64,
) -> Result<(u64, u64), Stall> {
    let mut t = 0.0;
    let (mut acc, mut rej) = (0u64, 0u64);
    dp.invalidate();
    while t < t_end {
        if acc + rej >= super::MAX_TRIALS_PER_PERIOD {
            return Err(Stall::NoProgress {
                time: t,
                trials: acc + rej,
            });
        }
        let mut hh = h.min(t_end - t);
        let last = hh >= t_end - t;
        if last {
            hh = t_end - t;
        }
        let err = dp.try_step(f, y, hh, tol);
        if err <= 1.0 {
            dp.accept(y);
            t = if last { t_end } else { t + hh };
            acc += 1;
            *h = hh * Dp54::factor(err);
        } else {
            rej += 1;
            *h = hh * Dp54::factor(err);
            if *h < 1e-14 * t_end.max(1.0) {
                return Err(Stall::Underflow { time: t });
            }
        }
    }
    Ok((acc, rej))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_oscillator_to_tolerance() {
        let mut dp = Dp54::new(2);
        let mut y = vec![1.0, 0.0];
        let mut h = 0.1;
        let mut f = |y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = -y[0];
        };
        let t = 10.0;
        integrate(&mut dp, &mut f, &mut y, t, &mut h, 1e-10).unwrap();
        assert!(
            (y[0] - t.cos()).abs() < 1e-8 && (y[1] + t.sin()).abs() < 1e-8,
            "{y:?}"
        );
    }
}
