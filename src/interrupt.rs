//! Cancellation of long calls by a host that must not end the process: the Python package
//! raises `KeyboardInterrupt` on Ctrl-C and asks every running simulation, search and replay
//! to stop (the command-line tool exits instead, see `cli::signals`).
//!
//! The request is process-wide, like the signal it stands for. A host brackets each call with
//! [`enter`] and [`leave`]; [`request`] stops every call in flight (and any that enters before
//! they have all left), and the request ends when the last of them leaves. [`leave`] says
//! whether the call may have been cut short, so that a host never passes a partial result on
//! as a complete one. The loops check the request where they check their deadlines: the
//! simulator every 16 sample instants (and every 1024 attempts inside a chattering interval),
//! the falsifier between generations, the validated replay at every step. A call that was cut
//! short reports itself as interrupted
//! ([`SimError::Interrupted`](crate::error::SimError::Interrupted),
//! `falsify::Stop::Interrupted`). A run nobody interrupts computes exactly the same bits as
//! before: the checks only read a flag.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::SeqCst};

static REQUESTED: AtomicBool = AtomicBool::new(false);
/// Requests so far (a call that saw another count at its start may have been cut).
static EPOCH: AtomicU64 = AtomicU64::new(0);
/// Calls between [`enter`] and [`leave`].
static ACTIVE: AtomicUsize = AtomicUsize::new(0);

/// A call in flight, from [`enter`] to [`leave`].
#[derive(Debug)]
#[must_use = "a call must leave"]
pub struct Call {
    epoch: u64,
    requested: bool,
}

/// A call begins.
pub fn enter() -> Call {
    ACTIVE.fetch_add(1, SeqCst);
    // The epoch before the flag: [`request`] sets the flag before it counts, so a call cut by
    // a request either sees the flag here or sees the count change by its `leave`.
    let epoch = EPOCH.load(SeqCst);
    let requested = REQUESTED.load(SeqCst);
    Call { epoch, requested }
}

/// A call ends; true when a stop was requested while it ran (its result may be partial). The
/// last call to leave ends the request.
pub fn leave(call: Call) -> bool {
    let cut = call.requested || EPOCH.load(SeqCst) != call.epoch;
    if ACTIVE.fetch_sub(1, SeqCst) == 1 {
        REQUESTED.store(false, SeqCst);
    }
    cut
}

/// Ask every call in flight to stop at its next check. Without calls in flight there is
/// nothing to stop, and nothing is requested.
pub fn request() {
    if ACTIVE.load(SeqCst) == 0 {
        return;
    }
    REQUESTED.store(true, SeqCst);
    EPOCH.fetch_add(1, SeqCst);
}

/// Whether a stop is requested now (what the loops check).
#[inline]
pub fn requested() -> bool {
    REQUESTED.load(std::sync::atomic::Ordering::Relaxed)
}

// Tested from the Python package (python/tests/test_threads.py): a request here would stop the
// simulations of the other unit tests, which run in parallel in this process.
