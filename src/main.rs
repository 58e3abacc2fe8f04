//! The `cavoid` binary: signal and stdout-failure handling around [`cavoid::cli`]'s dispatch.

use clap::Parser;

fn main() {
    cavoid::cli::signals::install();
    cavoid::cli::stdout::install_panic_hook();
    let cli = cavoid::cli::Cli::parse();
    std::process::exit(cavoid::cli::stdout::exit_code_of(|| {
        cavoid::cli::main_with(cli)
    }));
}
