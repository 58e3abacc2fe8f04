//! The flags of a parallel search (`falsify`, `bracket`): `--threads` and `--shard i/N`.

use super::exit::{bad_input, Failure};

/// Most worker threads (`--threads`).
pub const MAX_THREADS: usize = 1024;

/// `--threads`, when given, in 1..=[`MAX_THREADS`].
pub(crate) fn check_threads(threads: Option<usize>) -> Result<(), Failure> {
    if let Some(t) = threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return Err(bad_input(format!(
                "--threads must be in 1..={MAX_THREADS}, got {t}"
            )));
        }
    }
    Ok(())
}

/// The worker pool of `--threads` (default: all cores).
pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Failure> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| bad_input(format!("cannot start threads: {e}")))
}

/// `--shard i/N`: shard i (0-based) of N, 0 <= i < N <= [`crate::falsify::MAX_SHARDS`].
pub(crate) fn parse_shard(s: &str) -> Result<(u64, u64), Failure> {
    let err = || bad_input(format!("--shard must be i/N with 0 <= i < N, got {s}"));
    let (a, b) = s.split_once('/').ok_or_else(err)?;
    let (i, n) = (
        a.trim().parse::<u64>().map_err(|_| err())?,
        b.trim().parse::<u64>().map_err(|_| err())?,
    );
    if n == 0 || i >= n {
        return Err(err());
    }
    if n > crate::falsify::MAX_SHARDS {
        return Err(bad_input(format!(
            "--shard N must be <= {}, got {n}",
            crate::falsify::MAX_SHARDS
        )));
    }
    Ok((i, n))
}

/// `--shard`, or the whole sweep (0/1) without it.
pub(crate) fn shard(s: Option<&str>) -> Result<(u64, u64), Failure> {
    s.map(parse_shard).transpose().map(|s| s.unwrap_or((0, 1)))
}
