//! The closest approach of a pair inside a step: the minimum over the cubic Hermite interpolant
//! of the relative motion, from positions and velocities at both ends (interpolation error
//! O(dt^4)).

/// Closest approach of pair (i, j) in the step [t - dt, t] that ends at distance d1, from the
/// positions and velocities at both ends (`[q_prev, qd_prev, q, qd]`): when the radial velocity
/// changes sign inside the step, the minimum of the cubic Hermite interpolant of the relative
/// motion (golden-section search).
pub(super) fn closest_in_step(
    n: usize,
    states: [&[f64]; 4],
    i: usize,
    j: usize,
    d1: f64,
    t: f64,
    dt: f64,
) -> (f64, f64) {
    // One body, compiled with the dimension a constant for n = 2, 3 (see `ContinuousRhs::eval`).
    match n {
        2 => closest_in_step_dim::<2>(n, states, i, j, d1, t, dt),
        3 => closest_in_step_dim::<3>(n, states, i, j, d1, t, dt),
        _ => closest_in_step_dim::<0>(n, states, i, j, d1, t, dt),
    }
}

/// [`closest_in_step`] with the dimension `D` (0: `n`, read at run time).
#[inline(always)]
fn closest_in_step_dim<const D: usize>(
    n: usize,
    [q_prev, qd_prev, q, qd]: [&[f64]; 4],
    i: usize,
    j: usize,
    d1: f64,
    t: f64,
    dt: f64,
) -> (f64, f64) {
    let n = if D == 0 { n } else { D };
    // The relative motion at both ends, read once: [z0, v0, z1, v1] per coordinate.
    let mut rel = [[0.0f64; 4]; crate::scenario::MAX_DIMENSION];
    let rel = &mut rel[..n];
    let mut g0 = 0.0;
    let mut g1 = 0.0;
    for (k, r) in rel.iter_mut().enumerate() {
        let z0 = q_prev[i * n + k] - q_prev[j * n + k];
        let v0 = qd_prev[i * n + k] - qd_prev[j * n + k];
        let z1 = q[i * n + k] - q[j * n + k];
        let v1 = qd[i * n + k] - qd[j * n + k];
        g0 += z0 * v0;
        g1 += z1 * v1;
        *r = [z0, v0, z1, v1];
    }
    if !(g0 < 0.0 && g1 > 0.0) {
        return (d1, t);
    }
    let rel: &[[f64; 4]] = rel;
    // |H(tau)|^2 for the cubic Hermite interpolant of z on [0, 1] (derivatives scaled by dt).
    let dist_at = |tau: f64| -> f64 {
        let t2 = tau * tau;
        let t3 = t2 * tau;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + tau;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let mut s = 0.0;
        for &[z0, v0, z1, v1] in rel {
            let z = h00 * z0 + h10 * dt * v0 + h01 * z1 + h11 * dt * v1;
            s += z * z;
        }
        s.sqrt()
    };
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (0.0f64, 1.0f64);
    let mut c = b - phi * (b - a);
    let mut dd = a + phi * (b - a);
    let (mut fc, mut fd) = (dist_at(c), dist_at(dd));
    for _ in 0..40 {
        if fc < fd {
            b = dd;
            dd = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = dist_at(c);
        } else {
            a = c;
            c = dd;
            fc = fd;
            dd = a + phi * (b - a);
            fd = dist_at(dd);
        }
    }
    let tau = 0.5 * (a + b);
    let dm = dist_at(tau);
    if dm < d1 {
        (dm, t - dt + tau * dt)
    } else {
        (d1, t)
    }
}
