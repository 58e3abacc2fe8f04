//! The closed-loop worst-case adversaries: which error on the sphere |d| = radius hurts most.

use super::SenseContext;

/// The closed-loop worst-case adversaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Adversary {
    /// d_ij = radius * (q_j - q_i)/|q_j - q_i|: every neighbour looks `radius` farther away,
    /// which weakens the repulsion (6) as much as a bounded error can along the line of sight.
    Farther,
    /// d_ij on the sphere |d| = radius that maximizes agent i's pair term of the Lyapunov rate
    /// in the proof of Theorem 5.1:
    /// (dV^a(q_i,q_j)/dq_i - dV^a(q_i,q^_j)/dq_i) q_dot_i - (eps/(N-1)) |q_dot_i| [theta_ij on].
    /// Maximized over a fixed set of directions followed by a deterministic pattern search.
    LyapunovAscent,
}

/// Deterministic unit directions: 64 angles for n = 2, a 128-point Fibonacci sphere for n = 3,
/// +-e_k and the 2^n diagonals (capped) otherwise.
pub(super) fn direction_set(n: usize) -> Vec<f64> {
    let mut v = Vec::new();
    match n {
        1 => v.extend_from_slice(&[1.0, -1.0]),
        2 => {
            for k in 0..64 {
                let a = std::f64::consts::TAU * k as f64 / 64.0;
                v.extend_from_slice(&[a.cos(), a.sin()]);
            }
        }
        3 => {
            let m = 128;
            let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            for k in 0..m {
                let y = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
                let rr = (1.0 - y * y).sqrt();
                let th = golden * k as f64;
                v.extend_from_slice(&[rr * th.cos(), y, rr * th.sin()]);
            }
        }
        _ => {
            for k in 0..n {
                for s in [1.0, -1.0] {
                    let mut e = vec![0.0; n];
                    e[k] = s;
                    v.extend_from_slice(&e);
                }
            }
            let diag = (1usize << n.min(8)).min(256);
            let inv = 1.0 / (n as f64).sqrt();
            for b in 0..diag {
                for k in 0..n {
                    v.push(if (b >> (k % 8)) & 1 == 1 { inv } else { -inv });
                }
            }
        }
    }
    v
}

/// The `lyapunov_ascent` search of [`Sensor::adversary`] for dimension N (see there); writes
/// `out` and returns true.
pub(super) fn ascent_fixed<const N: usize>(
    directions: &[f64],
    z: &[f64],
    qdi: &[f64],
    radius: f64,
    theta_w: f64,
    ctx: &SenseContext,
    out: &mut [f64],
) -> bool {
    let (Ok(z), Ok(qdi)) = (<[f64; N]>::try_from(z), <[f64; N]>::try_from(qdi)) else {
        return false;
    };
    let (avoidance, big_r) = (ctx.avoidance, ctx.big_r);
    let score = |dir: &[f64; N]| -> f64 {
        let mut zz2 = 0.0;
        let mut gq = 0.0;
        for k in 0..N {
            let zk = z[k] - radius * dir[k];
            zz2 += zk * zk;
            gq += zk * qdi[k];
        }
        let d = zz2.sqrt();
        let s = avoidance.gradient_factor(d);
        let theta = if d <= big_r { theta_w } else { 0.0 };
        -s * gq - theta
    };
    let mut best = f64::NEG_INFINITY;
    let mut bdir = [0.0f64; N];
    for dir in directions.chunks_exact(N) {
        let Ok(dir) = <[f64; N]>::try_from(dir) else {
            return false;
        };
        let s = score(&dir);
        if s > best {
            best = s;
            bdir = dir;
        }
    }
    let mut step = 0.1;
    for _ in 0..12 {
        let mut improved = false;
        for k in 0..N {
            for sgn in [1.0, -1.0] {
                let mut trial = bdir;
                trial[k] += sgn * step;
                let mut nt2 = 0.0;
                for t in &trial {
                    nt2 += t * t;
                }
                let nt = nt2.sqrt();
                trial.iter_mut().for_each(|t| *t /= nt);
                let s = score(&trial);
                if s > best {
                    best = s;
                    bdir = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    for k in 0..N {
        out[k] = radius * bdir[k];
    }
    true
}
