//! Neighbour search and closest pairs: which unordered pairs (i < j) are within a radius, by
//! all pairs (small N) or by a uniform grid of cells with side = radius, hashed so that it works
//! in any dimension n; and the closest pair of a set of points ([`closest_pair`]).
//! Both return the same set of pairs; the simulator sorts each agent's neighbour list, so the
//! two methods give bit-identical simulations.

use crate::vecops::dist;

/// Uniform hashed grid. Rebuilt every step without allocation once warm.
#[derive(Debug, Clone, Default)]
pub struct Grid {
    n: usize,
    cell: f64,
    /// Integer cell coordinates per agent (n each).
    coords: Vec<i64>,
    /// Bucket of each agent.
    bucket_of: Vec<u32>,
    /// CSR over buckets: agents sorted by bucket.
    starts: Vec<u32>,
    order: Vec<u32>,
    mask: u64,
    /// Offsets of the 3^n neighbouring cells (n each).
    offsets: Vec<i64>,
    cursor: Vec<u32>,
}

#[inline]
fn hash_cell(c: &[i64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &x in c {
        h ^= x as u64;
        h = h.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        h ^= h >> 29;
    }
    h
}

impl Grid {
    pub fn new(n: usize, cell: f64) -> Self {
        // Half shell: the offsets o != 0 whose first nonzero component is positive. Each pair
        // of distinct adjacent cells is then visited once, from its lexicographically smaller end.
        let mut offsets = Vec::new();
        let count = 3usize.pow(n as u32);
        for m in 0..count {
            let mut r = m;
            let o: Vec<i64> = (0..n)
                .map(|_| {
                    let v = (r % 3) as i64 - 1;
                    r /= 3;
                    v
                })
                .collect();
            if o.iter().find(|&&v| v != 0).is_some_and(|&v| v > 0) {
                offsets.extend_from_slice(&o);
            }
        }
        Grid {
            n,
            cell,
            offsets,
            ..Default::default()
        }
    }

    /// Index the positions `q` (N * n).
    pub fn build(&mut self, q: &[f64]) {
        let n = self.n;
        let na = q.len() / n;
        let buckets = (2 * na).next_power_of_two().max(16);
        self.mask = buckets as u64 - 1;
        self.coords.resize(na * n, 0);
        self.bucket_of.resize(na, 0);
        self.starts.clear();
        self.starts.resize(buckets + 1, 0);
        for i in 0..na {
            for k in 0..n {
                self.coords[i * n + k] = (q[i * n + k] / self.cell).floor() as i64;
            }
            let b = (hash_cell(&self.coords[i * n..(i + 1) * n]) & self.mask) as u32;
            self.bucket_of[i] = b;
            self.starts[b as usize + 1] += 1;
        }
        for b in 0..buckets {
            self.starts[b + 1] += self.starts[b];
        }
        self.order.resize(na, 0);
        // Stable counting sort (agents in increasing index within a bucket).
        let mut fill: Vec<u32> = Vec::new();
        std::mem::swap(&mut fill, &mut self.bucket_of);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.starts);
        for (i, &b) in fill.iter().enumerate() {
            self.order[self.cursor[b as usize] as usize] = i as u32;
            self.cursor[b as usize] += 1;
        }
        std::mem::swap(&mut fill, &mut self.bucket_of);
    }

    /// Call `f(i, j)` (i < j) for every pair of agents in the same or in adjacent cells, until
    /// `f` returns false (then this returns false; true when every pair was visited).
    /// Each pair is produced exactly once; the caller filters by distance. Agents are visited
    /// bucket by bucket; the half-shell neighbour buckets are computed once per run of agents in
    /// the same cell.
    pub fn for_each_candidate(&self, mut f: impl FnMut(usize, usize) -> bool) -> bool {
        let n = self.n;
        let mut cell = vec![0i64; n];
        let mut cached: Vec<i64> = vec![i64::MIN; n];
        let mut buckets: Vec<(u32, usize)> = Vec::with_capacity(self.offsets.len() / n.max(1));
        let pair = |f: &mut dyn FnMut(usize, usize) -> bool, a: usize, b: usize| {
            if a < b {
                f(a, b)
            } else {
                f(b, a)
            }
        };
        for (pos, &i) in self.order.iter().enumerate() {
            let i = i as usize;
            let ci = &self.coords[i * n..(i + 1) * n];
            let same = |j: usize| self.coords[j * n..(j + 1) * n] == *ci;
            // Same cell: the agents after i in i's bucket that share its cell.
            let b_end = self.starts[self.bucket_of[i] as usize + 1] as usize;
            for &j in &self.order[pos + 1..b_end] {
                if same(j as usize) && !pair(&mut f, i, j as usize) {
                    return false;
                }
            }
            if ci != &cached[..] {
                cached.copy_from_slice(ci);
                buckets.clear();
                for (m, off) in self.offsets.chunks(n).enumerate() {
                    for k in 0..n {
                        cell[k] = ci[k] + off[k];
                    }
                    buckets.push(((hash_cell(&cell) & self.mask) as u32, m));
                }
            }
            for &(b, m) in &buckets {
                let off = &self.offsets[m * n..(m + 1) * n];
                let (s, e) = (
                    self.starts[b as usize] as usize,
                    self.starts[b as usize + 1] as usize,
                );
                for &j in &self.order[s..e] {
                    let j = j as usize;
                    // Only agents in exactly that cell (buckets can collide).
                    let cj = &self.coords[j * n..(j + 1) * n];
                    if (0..n).all(|k| cj[k] == ci[k] + off[k]) && !pair(&mut f, i, j) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// The least distance [`dist`] between two of the points `p(0)`, ..., `p(count - 1)` (each of
/// length n >= 1) and a pair (i < j) at it (the least such pair on ties); None for fewer than two
/// points. The same value as the all-pairs minimum, bit for bit:
/// - for n <= 6 and more than 256 points, a uniform grid ([`Grid`]) whose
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
    if n <= crate::limits::MAX_GRID_DIMENSION && count > 256 {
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
        let mut grid = Grid::new(n, cell);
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
    use crate::vecops::dist;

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
}
