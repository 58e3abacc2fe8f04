//! Statistics of the falsification benchmark: the median number of simulations to the first
//! violation, and a bootstrap confidence interval for the ratio of two methods' medians.
//!
//! Waiting times to a rare violation are heavy-tailed (close to exponential for both random
//! sampling and CMA-ES), so a median of 10 runs is good to about a factor of 2 and a ratio of two
//! such medians more loosely still. The interval says how far the benchmark's "Nx fewer
//! simulations" can be trusted: a percentile bootstrap (B. Efron and R. Tibshirani, *An
//! Introduction to the Bootstrap*, 1993, ch. 13) that resamples each method's runs independently
//! (the runs of the two methods are independent: different streams of the same seeds).

use crate::sensing::PairRng;
use rand::RngCore;

/// The median (mean of the two middle values for an even count); NaN for an empty slice.
pub fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// A ratio of medians with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RatioInterval {
    /// median(numerator) / median(denominator).
    pub ratio: f64,
    pub lower: f64,
    pub upper: f64,
    /// The two-sided level of [lower, upper] (e.g. 0.95).
    pub level: f64,
}

/// median(num) / median(den) and its two-sided percentile-bootstrap interval at `level`
/// (in (0, 1)) from `resamples` resamples drawn from stream `seed` (deterministic). None when a
/// sample is empty, a value is not a finite number > 0, `level` is outside (0, 1) or
/// `resamples` is 0.
pub fn ratio_of_medians(
    num: &[f64],
    den: &[f64],
    level: f64,
    resamples: usize,
    seed: u64,
) -> Option<RatioInterval> {
    let ok = |v: &[f64]| !v.is_empty() && v.iter().all(|x| x.is_finite() && *x > 0.0);
    if !(ok(num) && ok(den) && level > 0.0 && level < 1.0 && resamples > 0) {
        return None;
    }
    // Sorted copies: the interval depends on the two samples, not on the order of their runs.
    let sorted = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v
    };
    let (num, den) = (sorted(num), sorted(den));
    let mut rng = PairRng::new(seed, 0, 0, 0xb007);
    // Index below len, unbiased (Lemire's multiply-shift with rejection).
    let mut index = |len: usize| -> usize {
        let n = len as u64;
        loop {
            let m = (rng.next_u64() as u128) * (n as u128);
            if (m as u64) >= n.wrapping_neg() % n {
                return (m >> 64) as usize;
            }
        }
    };
    let (mut a, mut b) = (vec![0.0; num.len()], vec![0.0; den.len()]);
    let mut ratios: Vec<f64> = (0..resamples)
        .map(|_| {
            for x in a.iter_mut() {
                *x = num[index(num.len())];
            }
            for x in b.iter_mut() {
                *x = den[index(den.len())];
            }
            median(&a) / median(&b)
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    // Percentiles by the nearest-rank rule on the sorted resamples.
    let at = |p: f64| ratios[((p * resamples as f64).ceil() as usize).clamp(1, resamples) - 1];
    let tail = (1.0 - level) / 2.0;
    Some(RatioInterval {
        ratio: median(&num) / median(&den),
        lower: at(tail),
        upper: at(1.0 - tail),
        level,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_by_hand() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn constant_samples_give_a_point_interval() {
        let r = ratio_of_medians(&[10.0; 7], &[2.0; 5], 0.95, 500, 1).unwrap();
        assert_eq!((r.ratio, r.lower, r.upper), (5.0, 5.0, 5.0));
    }

    #[test]
    fn interval_brackets_the_ratio_and_is_deterministic() {
        // Exponential-like waiting times with medians 1000 and 100 (ratio 10).
        let num: Vec<f64> = (1..=40)
            .map(|k| -1442.7 * (1.0 - k as f64 / 41.0).ln())
            .collect();
        let den: Vec<f64> = num.iter().map(|x| x / 10.0).collect();
        let r = ratio_of_medians(&num, &den, 0.95, 4000, 7).unwrap();
        assert!((r.ratio - 10.0).abs() < 1e-9, "{r:?}");
        assert!(r.lower < 10.0 && r.upper > 10.0, "{r:?}");
        // 40 such runs per method do not pin the ratio to better than about a factor of 1.5.
        assert!(r.lower < 8.0 && r.upper > 12.5, "{r:?}");
        assert_eq!(Some(r), ratio_of_medians(&num, &den, 0.95, 4000, 7));
        // The order of the runs does not matter.
        let (mut rn, mut rd) = (num.clone(), den.clone());
        rn.reverse();
        rd.rotate_left(13);
        assert_eq!(Some(r), ratio_of_medians(&rn, &rd, 0.95, 4000, 7));
        assert_ne!(Some(r), ratio_of_medians(&num, &den, 0.95, 4000, 8));
        // A wider level gives a wider interval.
        let w = ratio_of_medians(&num, &den, 0.99, 4000, 7).unwrap();
        assert!(w.lower <= r.lower && w.upper >= r.upper);
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        assert!(ratio_of_medians(&[], &[1.0], 0.95, 10, 1).is_none());
        assert!(ratio_of_medians(&[1.0], &[0.0], 0.95, 10, 1).is_none());
        assert!(ratio_of_medians(&[f64::NAN], &[1.0], 0.95, 10, 1).is_none());
        assert!(ratio_of_medians(&[1.0], &[1.0], 1.0, 10, 1).is_none());
        assert!(ratio_of_medians(&[1.0], &[1.0], 0.95, 0, 1).is_none());
    }
}
