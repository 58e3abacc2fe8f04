use clap::Parser;

/// The message of a panic of `print!`/`println!` ("failed printing to stdout: <error>"): a full
/// disk or a closed descriptor behind `> file`, reported as an error instead of a crash.
fn stdout_failure(msg: Option<&str>) -> Option<String> {
    msg?.strip_prefix("failed printing to stdout: ")
        .map(String::from)
}

fn main() {
    // Like any Unix filter: when the reader of stdout goes away (`cavoid ... | head`), end
    // quietly by SIGPIPE instead of failing on (or panicking at) the next write.
    // SAFETY: called first thing in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Ctrl-C / SIGTERM: remove the temporary files of unfinished writes, then exit 130 like a
    // shell does for SIGINT (nothing at a destination path is left half-written either way).
    let _ = ctrlc::set_handler(|| {
        cavoid::atomic::remove_pending();
        std::process::exit(130);
    });
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if stdout_failure(info.payload_as_str()).is_none() {
            default_hook(info)
        }
    }));
    let cli = cavoid::cli::Cli::parse();
    let code = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        cavoid::cli::main_with(cli)
    })) {
        Ok(code) => code,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied());
            match stdout_failure(msg) {
                Some(e) => {
                    cavoid::atomic::remove_pending();
                    eprintln!("cavoid: cannot write to standard output: {e}");
                    cavoid::error::EXIT_BAD_INPUT
                }
                None => std::panic::resume_unwind(payload),
            }
        }
    };
    std::process::exit(code);
}
