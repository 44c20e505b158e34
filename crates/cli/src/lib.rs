//! The `interplay` command-line tool, as a library so that the Python package's console
//! script runs the very same commands ([`run_from`]).
//!
//! Exit codes: 0 success, 2 configuration or input error, 1 runtime error.

mod bench_env;
mod bench_sim;
mod benchmark_cmd;
mod config_cmd;
mod eval_cmd;
mod motion_cmd;
mod render_cmd;
mod retarget_cmd;
mod robot_cmd;
mod train_cmd;

use std::path::PathBuf;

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
    /// Two-person human motion clips: the built-in library and dataset folders.
    #[command(subcommand)]
    Motion(MotionCommand),
    /// Per-frame mesh–mesh contacts between the two people of a clip.
    Contacts {
        /// A built-in clip name (see `interplay motion list`) or a clip file.
        clip: String,
    },
    /// Retarget two-person clips onto two robots (direct_copy | phc | phc_ic | harmanoid).
    Retarget(RetargetArgs),
    /// Render a robot (PNG still or GIF turntable), a run's policy on a clip (GIF), or a
    /// clip's reference motion (GIF).
    Render {
        /// A built-in robot (`interplay robot list`), a URDF file or a robot config `.yaml`; a run directory or
        /// checkpoint; or a clip name (`interplay motion list`, or a scripted clip).
        target: String,
        /// Output file: `.png` or `.gif` (runs and clips: `.gif`).
        #[arg(long)]
        out: PathBuf,
        /// For a run: the clip to roll out (default: the run's first clip).
        #[arg(long)]
        clip: Option<String>,
        /// For a clip: the experiment whose data and retargeting settings to use.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Image width in pixels.
        #[arg(long, default_value_t = 640)]
        width: u32,
        /// Image height in pixels.
        #[arg(long, default_value_t = 480)]
        height: u32,
    },
    /// The learners `learner.name` can select (built-in ones and any a program registered).
    Learners,
    /// Train one experiment: env from the YAML → the selected learner (PPO/MAPPO by default) →
    /// evaluation, into runs/<name>/<run-id>/.
    Train {
        /// The experiment YAML (optional with `--resume <run-dir>`).
        file: Option<PathBuf>,
        /// Continue a killed run from its newest valid checkpoint: `--resume <run-dir>`, or
        /// a bare `--resume` for the run directory of FILE and `--run-id`.
        // Option<Option<_>>: clap's "flag with an optional value" (an empty default value
        // would be refused by the path parser, so a bare `--resume` never parsed).
        #[arg(long, num_args = 0..=1, value_name = "RUN_DIR")]
        resume: Option<Option<PathBuf>>,
        /// Override a key: `--set run.iterations=10` (value parsed as YAML).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// Run id (directory name); default `seed<k>`.
        #[arg(long)]
        run_id: Option<String>,
        /// Replace the run already in the run directory (without `--resume`), or resume it
        /// although its config changed (the run then keeps both configs).
        #[arg(long)]
        force: bool,
    },
    /// Evaluate a run's policy (newest valid checkpoint, or the one given): metrics per
    /// category into `eval.json`, and one GIF per clip.
    Eval {
        /// A run directory or a checkpoint file.
        target: PathBuf,
        /// Comma-separated clip names (default: the run's clips).
        #[arg(long)]
        clips: Option<String>,
        /// Episodes to evaluate (default: the run's `run.eval_episodes`).
        #[arg(long)]
        episodes: Option<usize>,
        /// Output folder (default `<run>/eval/`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Skip the videos.
        #[arg(long)]
        no_video: bool,
        /// Override a key of the run's config (e.g. `env.episode_s=2`).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
    },
    /// Run a grid of experiments × axes × seeds (resume skips completed cells).
    Grid {
        /// The grid YAML.
        file: PathBuf,
        /// Override keys of the grid file.
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// List the cells and check their configs without running anything.
        #[arg(long)]
        dry_run: bool,
        /// Cells run at the same time (the cores are shared between them).
        #[arg(long, default_value_t = 1)]
        workers: usize,
        /// Rerun cells that already completed.
        #[arg(long)]
        force: bool,
    },
    /// Results of a grid run: table (mean ± 95 % CI over seeds) as Markdown and CSV,
    /// learning curves and per-category success as PNG.
    Report {
        /// The grid YAML (its summary is found where `interplay grid` wrote it), the grid's
        /// output folder, or its summary `<grid name>.grid.json`.
        grid: PathBuf,
        /// The grid summary, when the first argument is the grid YAML.
        summary: Option<PathBuf>,
    },
    /// Benchmarks (print side-by-side numbers; see benchmarks/README.md for the comparisons).
    #[command(subcommand)]
    Bench(BenchCommand),
    /// The multi-agent benchmark: versioned tasks, the evaluation protocol, the leaderboard.
    #[command(subcommand)]
    Benchmark(benchmark_cmd::BenchmarkCommand),
}

#[derive(Debug, Subcommand)]
enum MotionCommand {
    /// List the built-in clips (and the clips of a dataset folder).
    List {
        /// A dataset folder (Inter-X layout or our clip files).
        dir: Option<PathBuf>,
    },
    /// Frames, fps, category, shapes and source of a clip.
    Info {
        /// A built-in clip name or a clip file.
        clip: String,
    },
    /// Write a clip to our clip npz format.
    Export {
        /// A built-in clip name or a clip file.
        clip: String,
        /// The output `.npz` file.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Debug, Args)]
struct RetargetArgs {
    /// The robot both people are retargeted onto: a built-in name (`interplay robot list`),
    /// a robot config `.yaml`, or a URDF with its `.yaml` beside it; two, comma-separated
    /// (`h1,g1`), retarget person 0 onto the first and person 1 onto the second.
    #[arg(long, default_value = interplay_robot::DEFAULT_ROBOT)]
    robot: String,
    /// Method(s): direct_copy, phc, phc_ic, harmanoid (comma-separated) or `all`.
    #[arg(long, default_value = "harmanoid")]
    method: String,
    /// Clip selection: `all`, a category (`hug`), or comma-separated clip names.
    #[arg(long, default_value = "all")]
    clips: String,
    /// Output directory for reference motions and the quality report.
    #[arg(long)]
    out: PathBuf,
    /// JSON object merged over the method parameters, e.g. '{"motion_fit": {"iterations": 200}}'.
    #[arg(long)]
    params: Option<String>,
    /// Crop every clip to at most this many frames.
    #[arg(long)]
    max_frames: Option<usize>,
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Physics throughput of the standard H1 scenes (compare: benchmarks/mujoco_compare.py).
    Sim(bench_sim::BenchSimOpts),
    /// Training-env steps/s of an experiment (default: the quickstart) on each physics backend.
    Env(bench_env::BenchEnvOpts),
    /// Per-frame mesh–mesh contact query (compare: benchmarks/trimesh_compare.py).
    Contacts,
    /// Retargeting frames/s per method on the built-in library.
    Retarget,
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
    /// Override a key: `--set learner.ppo.learning_rate=3e-4` (value parsed as YAML; `null` deletes).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    set: Vec<String>,
    /// Print JSON instead of YAML (`show` only).
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Subcommand)]
enum RobotCommand {
    /// The built-in robots.
    List,
    /// Joints (order, axes, limits, effort, velocity, gains), links and masses, keypoints.
    Info {
        /// A built-in robot name (`interplay robot list`), a robot config `.yaml`, or a URDF
        /// file (a `.yaml` robot config with the same stem beside it is used when present).
        target: String,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// A failure with its exit code: 2 for input errors (a bad file, key or value: fix the input
/// and run again), 1 for runtime errors (the run itself failed).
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

    fn runtime(error: impl Into<anyhow::Error>) -> Self {
        Self {
            code: 1,
            error: error.into(),
        }
    }
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        Self { code: 1, error }
    }
}

/// The error and its causes, joined by `: `, each said once: most of our error messages
/// already end with their source's (`path: cannot read file: <io error>`), and anyhow's `{:#}`
/// would repeat it.
fn error_chain(error: &anyhow::Error) -> String {
    let mut text = error.to_string();
    for cause in error.chain().skip(1) {
        let cause = cause.to_string();
        if !text.ends_with(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

/// Parses `args` (the program name first) and runs the command; returns the exit code.
/// `--help`, `--version` and usage errors print and return as clap does.
pub fn run_from<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    init_logging();
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return u8::try_from(e.exit_code()).unwrap_or(2);
        }
    };
    match run(cli) {
        Ok(text) => write_stdout(&text),
        Err(f) => {
            eprintln!("error: {}", error_chain(&f.error));
            f.code
        }
    }
}

/// Writes a command's output. A reader that closed early (`interplay ... | head -1`) is not
/// an error: the rest is dropped and the exit code stays 0.
fn write_stdout(text: &str) -> u8 {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Ok(()) => 0,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => 0,
        Err(e) => {
            eprintln!("error: cannot write to stdout: {e}");
            1
        }
    }
}

/// Appends `line` and a newline.
fn outln(out: &mut String, line: &str) {
    out.push_str(line);
    out.push('\n');
}

/// Runs the command; returns what it prints on stdout.
fn run(cli: Cli) -> Result<String, Failure> {
    let mut printed = String::new();
    match cli.command {
        Command::Config(ConfigCommand::Show(a)) => {
            printed.push_str(&config_cmd::show(&a.file, &a.set, a.json).map_err(Failure::input)?);
        }
        Command::Config(ConfigCommand::Check(a)) => {
            outln(
                &mut printed,
                &config_cmd::check(&a.file, &a.set).map_err(Failure::input)?,
            );
        }
        Command::Robot(RobotCommand::List) => {
            outln(&mut printed, &robot_cmd::list());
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
            outln(&mut printed, &text);
        }
        Command::Motion(MotionCommand::List { dir }) => {
            printed.push_str(&motion_cmd::list(dir.as_deref()).map_err(Failure::input)?);
        }
        Command::Motion(MotionCommand::Info { clip }) => {
            printed.push_str(&motion_cmd::info(&clip).map_err(Failure::input)?);
        }
        Command::Motion(MotionCommand::Export { clip, out }) => {
            motion_cmd::export(&clip, &out).map_err(Failure::input)?;
            outln(&mut printed, &format!("wrote {}", out.display()));
        }
        Command::Learners => {
            for k in interplay_experiment::learner::learners() {
                outln(&mut printed, &format!("{:<18} {}", k.name, k.about));
            }
        }
        Command::Contacts { clip } => {
            printed.push_str(&motion_cmd::contacts(&clip).map_err(Failure::input)?)
        }
        Command::Retarget(a) => {
            let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
            let text = retarget_cmd::retarget(
                &a.robot,
                &a.method,
                &a.clips,
                &a.out,
                a.params.as_deref(),
                a.max_frames,
                progress,
            )
            .map_err(Failure::input)?;
            printed.push_str(&text);
        }
        Command::Render {
            target,
            out,
            clip,
            config,
            width,
            height,
        } => {
            let text = eval_cmd::render(
                &target,
                &out,
                clip.as_deref(),
                config.as_deref(),
                (width, height),
            )
            .map_err(Failure::input)?;
            outln(&mut printed, &text);
        }
        Command::Train {
            file,
            resume,
            set,
            run_id,
            force,
        } => {
            let text = train_cmd::train(
                file.as_deref(),
                &set,
                run_id.as_deref(),
                resume.as_ref().map(Option::as_deref),
                force,
            )?;
            printed.push_str(&text);
        }
        Command::Eval {
            target,
            clips,
            episodes,
            out,
            no_video,
            set,
        } => {
            let text = eval_cmd::eval(
                &target,
                clips.as_deref(),
                episodes,
                out.as_deref(),
                !no_video,
                &set,
            )
            .map_err(Failure::input)?;
            printed.push_str(&text);
        }
        Command::Grid {
            file,
            set,
            dry_run,
            workers,
            force,
        } => {
            let grid =
                train_cmd::grid(&file, &set, dry_run, workers, force).map_err(Failure::input)?;
            if grid.failed > 0 {
                // The table first (which cells failed, and why), then the exit code.
                write_stdout(&grid.text);
                let what = if dry_run { "invalid" } else { "failed" };
                return Err(Failure {
                    code: if dry_run { 2 } else { 1 },
                    error: anyhow::anyhow!("{} of {} cells {what}", grid.failed, grid.cells),
                });
            }
            printed.push_str(&grid.text);
        }
        Command::Report { grid, summary } => {
            printed.push_str(&train_cmd::report(&grid, summary.as_deref()).map_err(Failure::input)?)
        }
        Command::Bench(BenchCommand::Sim(opts)) => printed.push_str(&bench_sim::bench_sim(&opts)?),
        Command::Bench(BenchCommand::Env(opts)) => {
            printed.push_str(&bench_env::bench_env(&opts).map_err(Failure::input)?);
        }
        Command::Bench(BenchCommand::Contacts) => printed.push_str(&motion_cmd::bench_contacts()?),
        Command::Bench(BenchCommand::Retarget) => {
            printed.push_str(&retarget_cmd::bench_retarget()?)
        }
        Command::Benchmark(cmd) => {
            printed.push_str(&benchmark_cmd::run(&cmd).map_err(Failure::input)?)
        }
    }
    Ok(printed)
}

/// Logs go to stderr; `INTERPLAY_LOG` (or `RUST_LOG`) sets the filter, default `info`.
fn init_logging() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(init_subscriber);
}

fn init_subscriber() {
    let filter = std::env::var("INTERPLAY_LOG")
        .or_else(|_| std::env::var("RUST_LOG"))
        .unwrap_or_else(|_| "info".into());
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init()
        .ok();
}
