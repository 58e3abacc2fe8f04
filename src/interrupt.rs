//! Cancellation of long calls by a host that must not end the process: the Python package
//! raises `KeyboardInterrupt` on Ctrl-C and asks every running simulation, search and replay
//! to stop (the command-line tool exits instead, see `cli::signals`).
//!
//! The request is process-wide, like the signal it stands for. The loops check it where they
//! check their deadlines: the simulator every 16 sample instants (and every 1024 attempts
//! inside a chattering interval), the falsifier between generations, the validated replay at
//! every step. A call that was cut short reports itself as interrupted
//! ([`SimError::Interrupted`](crate::error::SimError::Interrupted),
//! `falsify::Stop::Interrupted`); nothing it computed before is changed, and a run nobody
//! interrupts computes exactly the same bits as before (the check only reads a flag).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);
static EPOCH: AtomicU64 = AtomicU64::new(0);

/// Ask every running call to stop at its next check, until [`clear`].
pub fn request() {
    EPOCH.fetch_add(1, Ordering::SeqCst);
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Let calls run again (after the interrupted one has returned).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop is requested now.
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// How many requests there have been: a call that notes it at its start knows at its end
/// whether it may have been cut short (the count changed).
pub fn epoch() -> u64 {
    EPOCH.load(Ordering::SeqCst)
}

// Tested from the Python package (python/tests/test_threads.py: Ctrl-C ends a long falsify
// promptly and the next call runs): a request here would stop the simulations of the other
// unit tests, which run in parallel in this process.
