//! Neighbour search: which unordered pairs (i < j) are within a radius, by all pairs (small N)
//! or by a uniform grid of cells with side = radius, hashed so that it works in any dimension n.
//! Both return the same set of pairs; the simulator sorts each agent's neighbour list, so the
//! two methods give bit-identical simulations.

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
