//! The counter-based random streams of the random models: d_ij at sample k is a pure function
//! of (seed, k, i, j), whatever order the pairs are visited in.

use rand::{Rng, RngCore};

/// SplitMix64 finalizer.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A small counter-based random stream: SplitMix64 started from a hash of (seed, k, i, j).
#[derive(Debug, Clone)]
pub struct PairRng {
    state: u64,
}

impl PairRng {
    #[inline]
    pub fn new(seed: u64, k: u64, i: usize, j: usize) -> Self {
        let s = mix64(seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x6a09_e667_f3bc_c909);
        PairRng {
            state: mix64(s ^ ((i as u64) << 32 | j as u64)),
        }
    }
}

impl RngCore for PairRng {
    #[inline]
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }
    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix64(self.state)
    }
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        for chunk in dst.chunks_mut(8) {
            let v = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
    }
}

/// A point uniformly distributed in the ball of radius `radius` in R^n.
/// n <= 3: rejection from the cube (acceptance pi/4 resp. pi/6); larger n: Gaussian direction
/// (Box-Muller) and radius U^{1/n}.
#[inline]
pub fn uniform_in_ball(rng: &mut impl Rng, radius: f64, out: &mut [f64]) {
    let n = out.len();
    if n <= 3 {
        loop {
            let mut s = 0.0;
            for o in out.iter_mut() {
                let x = 2.0 * rng.random::<f64>() - 1.0;
                *o = x;
                s += x * x;
            }
            if s <= 1.0 {
                break;
            }
        }
        out.iter_mut().for_each(|o| *o *= radius);
    } else {
        let mut s = 0.0;
        let mut k = 0;
        while k < n {
            let u1 = 1.0 - rng.random::<f64>(); // (0, 1]
            let u2 = rng.random::<f64>();
            let rr = (-2.0 * u1.ln()).sqrt();
            let (sn, cs) = (std::f64::consts::TAU * u2).sin_cos();
            out[k] = rr * cs;
            s += out[k] * out[k];
            if k + 1 < n {
                out[k + 1] = rr * sn;
                s += out[k + 1] * out[k + 1];
            }
            k += 2;
        }
        let rad =
            radius * rng.random::<f64>().powf(1.0 / n as f64) / s.sqrt().max(f64::MIN_POSITIVE);
        out.iter_mut().for_each(|o| *o *= rad);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vecops;

    #[test]
    fn uniform_ball_stays_in_ball_and_fills_it() {
        for n in 1..=5 {
            let mut inside_half = 0;
            let m = 20_000;
            for k in 0..m {
                let mut rng = PairRng::new(7, k, 1, 2);
                let mut d = vec![0.0; n];
                uniform_in_ball(&mut rng, 0.15, &mut d);
                let r = vecops::norm(&d);
                assert!(r <= 0.15 * (1.0 + 1e-15));
                if r <= 0.075 {
                    inside_half += 1;
                }
            }
            // P(|d| <= R/2) = 2^-n for a uniform distribution in the ball.
            let p = inside_half as f64 / m as f64;
            let expect = 0.5f64.powi(n as i32);
            assert!((p - expect).abs() < 0.02, "n={n}: {p} vs {expect}");
        }
    }

    #[test]
    fn pair_rng_is_a_pure_function_of_its_key() {
        let a: Vec<u64> = (0..4)
            .map(|_| PairRng::new(1, 2, 3, 4).next_u64())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(
            PairRng::new(1, 2, 3, 4).next_u64(),
            PairRng::new(1, 2, 4, 3).next_u64()
        );
    }
}
