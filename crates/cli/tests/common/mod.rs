//! Shared by the CLI end-to-end tests: run the real binary.

use std::path::Path;
use std::process::Command;

/// Runs `interplay args` (in `cwd` if given) with warnings-only logs; returns the exit code,
/// stdout and stderr.
pub fn interplay_in(args: &[&str], cwd: Option<&Path>) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_interplay"));
    cmd.args(args).env("INTERPLAY_LOG", "warn");
    if let Some(dir) = cwd {
        cmd.current_dir(dir);
    }
    let out = cmd.output().expect("run interplay");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `interplay` in the current directory.
#[allow(dead_code)] // not every test binary uses every helper
pub fn interplay(args: &[&str]) -> (i32, String, String) {
    interplay_in(args, None)
}

/// The scripted-pair experiment (the quickstart's recipe without retargeting, so cheap to
/// build), by a path that works from any working directory.
#[allow(dead_code)]
pub fn scripted() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../experiments/scripted.yaml")
        .display()
        .to_string()
}

/// `train <scripted> --set s ...` for each of `sets`, then `extra`.
#[allow(dead_code)]
pub fn scripted_train_args(sets: &[String], extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = vec!["train".into(), scripted()];
    for s in sets {
        a.push("--set".into());
        a.push(s.clone());
    }
    a.extend(extra.iter().map(|s| (*s).to_owned()));
    a
}
