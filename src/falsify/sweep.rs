//! The settings of a parallel search that front ends share (the command line's `--threads` and
//! `--shard i/N`, the Python package's `threads=` and `shard=`): their checks, with messages
//! that start with the setting's name, and the worker pool.

/// Most worker threads.
pub const MAX_THREADS: usize = 1024;

/// `threads`, when given, in 1..=[`MAX_THREADS`].
pub fn check_threads(threads: Option<usize>) -> Result<(), String> {
    match threads {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => {
            Err(format!("threads must be in 1..={MAX_THREADS}, got {t}"))
        }
        _ => Ok(()),
    }
}

/// The worker pool of `threads` (default: all cores).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| format!("cannot start threads: {e}"))
}

/// `i/N`: shard i (0-based) of N, 0 <= i < N <= [`super::MAX_SHARDS`].
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let err = || format!("shard must be i/N with 0 <= i < N, got {s}");
    let (a, b) = s.split_once('/').ok_or_else(err)?;
    let (i, n) = (
        a.trim().parse::<u64>().map_err(|_| err())?,
        b.trim().parse::<u64>().map_err(|_| err())?,
    );
    if n == 0 || i >= n {
        return Err(err());
    }
    if n > super::MAX_SHARDS {
        return Err(format!("shard N must be <= {}, got {n}", super::MAX_SHARDS));
    }
    Ok((i, n))
}
