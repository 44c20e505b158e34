//! The `interplay` binary: see the library crate for the commands.

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(interplay_cli::run_from(std::env::args_os()))
}
