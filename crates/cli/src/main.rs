//! The `interplay` binary: see the library crate for the commands.

fn main() -> std::process::ExitCode {
    interplay_cli::run_from(std::env::args_os())
}
