//! How the process meets signals: SIGPIPE ends it quietly like any Unix filter, Ctrl-C and
//! SIGTERM remove the temporary files of unfinished writes and exit 130.

/// Install the signal handling. Call first thing in `main`, before any thread exists.
pub fn install() {
    // Like any Unix filter: when the reader of stdout goes away (`cavoid ... | head`), end
    // quietly by SIGPIPE instead of failing on (or panicking at) the next write.
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Ctrl-C / SIGTERM: remove the temporary files of unfinished writes, then exit 130 like a
    // shell does for SIGINT (nothing at a destination path is left half-written either way).
    let _ = ctrlc::set_handler(|| {
        crate::atomic::remove_pending();
        std::process::exit(130);
    });
}
