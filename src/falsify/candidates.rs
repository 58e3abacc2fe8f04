//! Where candidates come from: counter-based uniform streams and the kinematic prior of
//! CMA-ES's starts (the least ballistic closest approaches of a uniform pool).

use super::SearchSpace;
use crate::sensing::PairRng;
use rand::RngCore;
use rayon::prelude::*;

/// A uniform point of the cube from stream (seed, k).
pub(super) fn uniform(seed: u64, k: u64, stream: usize, d: usize) -> Vec<f64> {
    let mut rng = PairRng::new(seed, k, stream, 0x5eed);
    (0..d)
        .map(|_| ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64)
        .collect()
}

/// Uniform candidates drawn per candidate the kinematic prior of CMA-ES's starts selects (the
/// separation requirement; see `falsify`): it simulates the 1/64 of them whose pairs would come
/// closest at their initial velocities. Fixed before measuring, not tuned.
pub const PRIOR_POOL: usize = 64;

/// The `count` of `PRIOR_POOL * count` uniform candidates (stream (seed, index0 + b, 4)) whose
/// ballistic closest approach ([`SearchSpace::ballistic_closest_approach`]) is least, repaired
/// onto the feasible set first (candidates that cannot be repaired are left out); ties in pool
/// order. Costs no simulation: O(PRIOR_POOL count N^2 n) plus the repairs.
pub(super) fn critical(space: &SearchSpace, seed: u64, index0: u64, count: usize) -> Vec<Vec<f64>> {
    let d = space.dim();
    let mut pool: Vec<(f64, Vec<f64>)> = (0..(PRIOR_POOL * count) as u64)
        .into_par_iter()
        .filter_map(|b| {
            let x = space.repair(&uniform(seed, index0 + b, 4, d))?;
            Some((space.ballistic_closest_approach(&x), x))
        })
        .collect();
    pool.sort_by(|a, b| a.0.total_cmp(&b.0));
    pool.truncate(count);
    pool.into_iter().map(|(_, x)| x).collect()
}

#[cfg(test)]
mod tests {
    use super::super::space_of;
    use super::*;

    /// The prior's batch: `count` feasible candidates, the least closest approaches of the pool,
    /// in ascending order, the same on every call.
    #[test]
    fn critical_takes_the_least_closest_approaches_of_its_pool() {
        let space = space_of(include_str!(
            "../../scenarios/planted/hard/speed_above_eta.json"
        ));
        let d = space.dim();
        let got = critical(&space, 4, 77, 5);
        assert_eq!(got, critical(&space, 4, 77, 5));
        assert_eq!(got.len(), 5);
        let mut pool: Vec<f64> = (0..(PRIOR_POOL * 5) as u64)
            .filter_map(|b| space.repair(&uniform(4, 77 + b, 4, d)))
            .map(|x| space.ballistic_closest_approach(&x))
            .collect();
        pool.sort_by(f64::total_cmp);
        let cpa: Vec<f64> = got
            .iter()
            .map(|x| space.ballistic_closest_approach(x))
            .collect();
        assert_eq!(cpa, pool[..5].to_vec());
        assert!(got.iter().all(|x| space.case(x).is_ok()));
    }
}
