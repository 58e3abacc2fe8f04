//! Small allocation-free helpers on `&[f64]` vectors of runtime length n (the DOF of an agent).
//! One implementation serves every dimension; the hot loops of the simulator use these.

#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    // b (and out below) re-sliced to a's length: one bounds check, none in the loop.
    let b = &b[..a.len()];
    let mut s = 0.0;
    for k in 0..a.len() {
        s += a[k] * b[k];
    }
    s
}

#[inline(always)]
pub fn norm2(a: &[f64]) -> f64 {
    dot(a, a)
}

/// |a|, without overflow or underflow: the plain sum of squares, and where it overflows (a
/// component above ~1e154) or underflows (below ~1e-154) a sum scaled by the largest component.
/// Bit-identical to `norm2(a).sqrt()` wherever that is finite and normal.
#[inline(always)]
pub fn norm(a: &[f64]) -> f64 {
    let s = norm2(a);
    if s.is_finite() && s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        scaled_norm(a.len(), |k| a[k])
    }
}

/// sqrt(sum_k x(k)^2) scaled by max_k |x(k)| (the LAPACK dnrm2 idea, in two passes).
#[cold]
#[inline(never)]
fn scaled_norm(len: usize, x: impl Fn(usize) -> f64) -> f64 {
    let m = (0..len).map(|k| x(k).abs()).fold(0.0, f64::max);
    if m == 0.0 || !m.is_finite() {
        return if (0..len).any(|k| x(k).is_nan()) {
            f64::NAN
        } else {
            m
        };
    }
    let s: f64 = (0..len).map(|k| (x(k) / m) * (x(k) / m)).sum();
    m * s.sqrt()
}

/// out = a - b
#[inline]
pub fn sub(a: &[f64], b: &[f64], out: &mut [f64]) {
    let (b, out) = (&b[..a.len()], &mut out[..a.len()]);
    for k in 0..a.len() {
        out[k] = a[k] - b[k];
    }
}

/// |a - b|
#[inline(always)]
pub fn dist(a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    let mut s = 0.0;
    for k in 0..a.len() {
        let d = a[k] - b[k];
        s += d * d;
    }
    if s.is_finite() && s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        // Overflow or underflow of the squares: see [`norm`]. (A difference that overflows
        // itself, e.g. 1e308 - (-1e308), is infinite: the distance is too.)
        scaled_norm(a.len(), |k| a[k] - b[k])
    }
}

/// out += s * a
#[inline(always)]
pub fn axpy(s: f64, a: &[f64], out: &mut [f64]) {
    let out = &mut out[..a.len()];
    for k in 0..a.len() {
        out[k] += s * a[k];
    }
}

pub fn all_finite(a: &[f64]) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// The least distance [`dist`] between two of the points `p(0)`, ..., `p(count - 1)` (each of
/// length n >= 1) and a pair (i < j) at it (the least such pair on ties); None for fewer than two
/// points. The same value as the all-pairs minimum, bit for bit:
/// - for n <= 6 and more than 256 points, a uniform grid ([`crate::sim::neighbors::Grid`]) whose
///   cell starts at the mean spacing: the pairs in the same or adjacent cells are compared, and
///   a minimum d below (1 - 1e-9) x the cell is the answer (every pair closer than the cell is
///   among them; the grid indexes q - (lowest corner), and the margin covers the rounding of that
///   difference and of its quotient by the cell, 2^-32 cells at most for a spread within 2^20
///   cells, beyond which the sweep is used); else the grid is rebuilt with cell d (1 + 1e-6), or twice as
///   large if no pair was compared;
/// - otherwise a sweep along the coordinate of largest spread that stops scanning once the
///   computed coordinate difference alone reaches the best distance so far (the computed
///   [`dist`] is never below it: the rounded sum of squares only grows and sqrt(fl(d^2)) = |d|).
pub fn closest_pair<'a>(count: usize, p: impl Fn(usize) -> &'a [f64]) -> Option<(f64, [usize; 2])> {
    if count < 2 {
        return None;
    }
    let n = p(0).len();
    if n <= crate::scenario::MAX_GRID_DIMENSION && count > 256 {
        if let Some(best) = closest_pair_grid(count, &p) {
            return Some(best);
        }
    }
    Some(closest_pair_sweep(count, &p))
}

fn better(best: &mut (f64, [usize; 2]), d: f64, i: usize, j: usize) {
    let pair = if i < j { [i, j] } else { [j, i] };
    if d < best.0 || (d == best.0 && pair < best.1) {
        *best = (d, pair);
    }
}

fn closest_pair_grid<'a>(
    count: usize,
    p: &impl Fn(usize) -> &'a [f64],
) -> Option<(f64, [usize; 2])> {
    let n = p(0).len();
    let (mut lo, mut hi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    for i in 0..count {
        for (k, &x) in p(i).iter().enumerate() {
            lo[k] = lo[k].min(x);
            hi[k] = hi[k].max(x);
        }
    }
    // The grid indexes positions relative to the lowest corner (cells stay small integers far
    // from the origin); distances are computed on the points themselves.
    let mut flat = Vec::with_capacity(count * n);
    for i in 0..count {
        flat.extend(p(i).iter().zip(&lo).map(|(x, l)| x - l));
    }
    let extent = (0..n).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let volume: f64 = (0..n).map(|k| (hi[k] - lo[k]).max(extent * 1e-9)).product();
    let mut cell = (volume / count as f64).powf(1.0 / n as f64);
    for _ in 0..64 {
        if !(cell.is_finite() && cell > 0.0) || extent / cell > (1u64 << 20) as f64 {
            return None;
        }
        let mut grid = crate::sim::neighbors::Grid::new(n, cell);
        grid.build(&flat);
        let mut best = (f64::INFINITY, [0, 1]);
        grid.for_each_candidate(|i, j| {
            better(&mut best, dist(p(i), p(j)), i, j);
            true
        });
        if best.0 < cell * (1.0 - 1e-9) {
            return Some(best);
        }
        cell = if best.0.is_finite() {
            best.0 * (1.0 + 1e-6)
        } else {
            cell * 2.0
        };
    }
    None
}

fn closest_pair_sweep<'a>(count: usize, p: &impl Fn(usize) -> &'a [f64]) -> (f64, [usize; 2]) {
    let n = p(0).len();
    let spread = |k: usize| {
        let (lo, hi) = (0..count).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
            (lo.min(p(i)[k]), hi.max(p(i)[k]))
        });
        hi - lo
    };
    let axis = (0..n)
        .max_by(|&a, &b| spread(a).total_cmp(&spread(b)))
        .unwrap_or(0);
    let mut order: Vec<u32> = (0..count as u32).collect();
    order.sort_by(|&a, &b| p(a as usize)[axis].total_cmp(&p(b as usize)[axis]));
    let mut best = (f64::INFINITY, [0, 1]);
    for (a, &i) in order.iter().enumerate() {
        let pi = p(i as usize);
        for &j in &order[a + 1..] {
            let pj = p(j as usize);
            if pj[axis] - pi[axis] >= best.0 {
                break;
            }
            better(&mut best, dist(pi, pj), i as usize, j as usize);
        }
    }
    if best.0 == f64::INFINITY {
        // Every difference overflowed: any pair is at infinite distance.
        best = (dist(p(0), p(1)), [0, 1]);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_pair_is_the_all_pairs_minimum() {
        let mut s = 12345u64;
        let mut r = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for (count, n) in [
            (2, 1),
            (3, 2),
            (50, 2),
            (200, 3),
            (300, 1),
            (100, 5),
            (2000, 2),
            (1500, 3),
            (600, 7),
            (3000, 1),
        ] {
            let pts: Vec<Vec<f64>> = (0..count)
                .map(|_| (0..n).map(|_| 100.0 * r()).collect())
                .collect();
            let (d, [i, j]) = closest_pair(count, |i| &pts[i]).unwrap();
            let mut brute = f64::INFINITY;
            for a in 0..count {
                for b in a + 1..count {
                    brute = brute.min(dist(&pts[a], &pts[b]));
                }
            }
            assert_eq!(d.to_bits(), brute.to_bits(), "{count} points in R^{n}");
            assert_eq!(dist(&pts[i], &pts[j]).to_bits(), d.to_bits());
            assert!(i < j);
        }
        // A lattice (the sweep's worst case, the grid's best) and clustered points.
        let lattice: Vec<Vec<f64>> = (0..4000)
            .map(|k| vec![(k % 63) as f64 * 14.5 + 0.01 * r(), (k / 63) as f64 * 14.5])
            .collect();
        let clustered: Vec<Vec<f64>> = (0..1000)
            .map(|k| vec![if k < 500 { 1e-3 * r() } else { 1e6 + r() }, r()])
            .collect();
        let far: Vec<Vec<f64>> = (0..2000)
            .map(|_| vec![1e13 + 1e3 * r(), -1e13 + 1e3 * r()])
            .collect();
        for pts in [&lattice, &clustered, &far] {
            let got = closest_pair(pts.len(), |i| &pts[i]).unwrap();
            let sweep = closest_pair_sweep(pts.len(), &|i| &pts[i][..]);
            assert_eq!(got.0.to_bits(), sweep.0.to_bits());
            assert_eq!(got.1, sweep.1);
        }
        let dup = [vec![1.0, 2.0], vec![5.0, 5.0], vec![1.0, 2.0]];
        assert_eq!(closest_pair(3, |i| &dup[i]), Some((0.0, [0, 2])));
        assert_eq!(closest_pair(1, |i| &dup[i]), None);
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{a} vs {b}");
    }

    #[test]
    fn norm_and_dist_do_not_overflow_or_underflow() {
        assert_eq!(norm(&[3.0, 4.0]), 5.0);
        close(norm(&[3e200, 4e200]), 5e200);
        close(norm(&[3e-200, 4e-200]), 5e-200);
        close(dist(&[1e300, 0.0], &[-1e300, 0.0]), 2e300);
        close(dist(&[3e-170, 0.0], &[0.0, 4e-170]), 5e-170);
        assert_eq!(norm(&[0.0, 0.0]), 0.0);
        assert!(norm(&[f64::NAN, 1.0]).is_nan());
        assert_eq!(norm(&[f64::INFINITY, 1.0]), f64::INFINITY);
        // The fast path is untouched where it is finite and normal.
        let v = [0.1, 0.2, 0.3];
        assert_eq!(norm(&v).to_bits(), norm2(&v).sqrt().to_bits());
    }
}
