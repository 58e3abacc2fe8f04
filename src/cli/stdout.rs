//! A standard output that cannot be written (a full disk or a closed descriptor behind
//! `> file`) is reported as an error with exit 2, not as a crash.

/// The message of a panic of `print!`/`println!` ("failed printing to stdout: <error>"): a full
/// disk or a closed descriptor behind `> file`, reported as an error instead of a crash.
fn stdout_failure(msg: Option<&str>) -> Option<String> {
    msg?.strip_prefix("failed printing to stdout: ")
        .map(String::from)
}

/// Silence the default panic message for failed writes to standard output (every other panic
/// is reported as before).
pub fn install_panic_hook() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if stdout_failure(info.payload_as_str()).is_none() {
            default_hook(info)
        }
    }));
}

/// Run `f` (a command; returns its exit code); a failed write to standard output removes the
/// temporary files of unfinished writes and becomes exit 2 with a message. Any other panic
/// goes on unwinding.
pub fn exit_code_of(f: impl FnOnce() -> i32) -> i32 {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(code) => code,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied());
            match stdout_failure(msg) {
                Some(e) => {
                    crate::atomic::remove_pending();
                    eprintln!("cavoid: cannot write to standard output: {e}");
                    crate::error::EXIT_BAD_INPUT
                }
                None => std::panic::resume_unwind(payload),
            }
        }
    }
}
