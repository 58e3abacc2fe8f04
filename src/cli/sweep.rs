//! The flags of a parallel search (`falsify`, `bracket`): `--threads` and `--shard i/N`
//! (their checks are [`crate::falsify::sweep`]'s, shared with the Python package).

use super::exit::{bad_input, Failure};
use crate::falsify::sweep;

/// `--threads`, when given, in 1..=[`sweep::MAX_THREADS`].
pub(crate) fn check_threads(threads: Option<usize>) -> Result<(), Failure> {
    sweep::check_threads(threads).map_err(|e| bad_input(format!("--{e}")))
}

/// The worker pool of `--threads` (default: all cores).
pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Failure> {
    sweep::pool(threads).map_err(bad_input)
}

/// `--shard`, or the whole sweep (0/1) without it.
pub(crate) fn shard(s: Option<&str>) -> Result<(u64, u64), Failure> {
    s.map(|s| sweep::parse_shard(s).map_err(|e| bad_input(format!("--{e}"))))
        .transpose()
        .map(|s| s.unwrap_or((0, 1)))
}
