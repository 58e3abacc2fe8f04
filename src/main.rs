use clap::Parser;

fn main() {
    let cli = cavoid::cli::Cli::parse();
    std::process::exit(cavoid::cli::main_with(cli));
}
