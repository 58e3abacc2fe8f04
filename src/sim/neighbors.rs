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
        let mut offsets = Vec::new();
        let count = 3usize.pow(n as u32);
        for m in 0..count {
            let mut r = m;
            for _ in 0..n {
                offsets.push((r % 3) as i64 - 1);
                r /= 3;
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

    /// Call `f(i, j)` for every candidate pair i < j whose cells are adjacent (including
    /// the same cell). Each pair is produced exactly once; the caller filters by distance.
    pub fn for_each_candidate(&self, mut f: impl FnMut(usize, usize)) {
        let n = self.n;
        let na = self.coords.len() / n.max(1);
        let mut cell = vec![0i64; n];
        let mut seen_buckets: Vec<u32> = Vec::with_capacity(self.offsets.len() / n.max(1));
        for i in 0..na {
            let ci = &self.coords[i * n..(i + 1) * n];
            seen_buckets.clear();
            for off in self.offsets.chunks(n) {
                for k in 0..n {
                    cell[k] = ci[k] + off[k];
                }
                let b = (hash_cell(&cell) & self.mask) as u32;
                // Two neighbouring cells may hash to one bucket: visit each bucket once.
                if seen_buckets.contains(&b) {
                    continue;
                }
                seen_buckets.push(b);
                let (s, e) = (
                    self.starts[b as usize] as usize,
                    self.starts[b as usize + 1] as usize,
                );
                for &j in &self.order[s..e] {
                    let j = j as usize;
                    if j <= i {
                        continue;
                    }
                    // Only agents whose cell really is adjacent (buckets can collide).
                    let cj = &self.coords[j * n..(j + 1) * n];
                    if ci.iter().zip(cj).all(|(a, b)| (a - b).abs() <= 1) {
                        f(i, j);
                    }
                }
            }
        }
    }
}
