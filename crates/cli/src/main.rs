//! The `interplay` command-line tool.
//!
//! Exit codes: 0 success, 2 configuration or input error, 1 runtime error.

mod config_cmd;
mod robot_cmd;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

/// interplay: multi-agent RL for interacting humanoid robots.
///
/// Every experiment is one YAML file (presets compose with `extends:`). Start with
/// `interplay config show experiments/base.yaml` to see every key, and
/// `interplay robot info h1` to see the robot.
#[derive(Debug, Parser)]
#[command(name = "interplay", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Resolve, print and check experiment configs.
    #[command(subcommand)]
    Config(ConfigCommand),
    /// Inspect robot models.
    #[command(subcommand)]
    Robot(RobotCommand),
}

#[derive(Debug, Subcommand)]
enum ConfigCommand {
    /// Print the fully resolved config (after `extends:` and `--set`) and its hash.
    Show(ConfigArgs),
    /// Check a config: YAML, `extends:` chain, types, unknown keys, robot files.
    ///
    /// Errors name the file, the dotted key path and the line, e.g.
    /// `experiments/my.yaml:12: env.rewards.pos.sdt: unknown field `sdt``.
    Check(ConfigArgs),
}

#[derive(Debug, Args)]
struct ConfigArgs {
    /// The experiment YAML file.
    file: PathBuf,
    /// Override a key: `--set algo.lr=3e-4` (value parsed as YAML; `null` deletes).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    set: Vec<String>,
    /// Print JSON instead of YAML (`show` only).
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Subcommand)]
enum RobotCommand {
    /// Joints (order, axes, limits, effort, velocity, gains), links and masses, keypoints.
    Info {
        /// A built-in robot name (`h1`) or a URDF file (a `.yaml` robot config
        /// with the same stem beside it is used when present).
        target: String,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl Failure {
    fn input(error: impl Into<anyhow::Error>) -> Self {
        Self {
            code: 2,
            error: error.into(),
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Self { code: 1, error }
    }
}

fn main() -> ExitCode {
    init_logging();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Config(ConfigCommand::Show(a)) => {
            print!(
                "{}",
                config_cmd::show(&a.file, &a.set, a.json).map_err(Failure::input)?
            );
        }
        Command::Config(ConfigCommand::Check(a)) => {
            println!(
                "{}",
                config_cmd::check(&a.file, &a.set).map_err(Failure::input)?
            );
        }
        Command::Robot(RobotCommand::Info { target, json }) => {
            let text = if json {
                serde_json::to_string_pretty(
                    &robot_cmd::info_json(&target).map_err(Failure::input)?,
                )
                .map_err(|e| Failure::from(anyhow::Error::from(e)))?
            } else {
                robot_cmd::info(&target).map_err(Failure::input)?
            };
            println!("{text}");
        }
    }
    Ok(())
}

/// Logs go to stderr; `INTERPLAY_LOG` (or `RUST_LOG`) sets the filter, default `info`.
fn init_logging() {
    let filter = std::env::var("INTERPLAY_LOG")
        .or_else(|_| std::env::var("RUST_LOG"))
        .unwrap_or_else(|_| "info".into());
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
}
