//! Hostile and careless input through the real binary (issue 18): every case is a clear
//! error with exit code 2 (or the documented behaviour), never a panic, an abort, a silent
//! success or a changed run. `docs/reliability.md` lists the cases.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::{interplay, scripted, scripted_train_args};
use interplay_human::npz::NpzOut;

/// Asserts exit code 2, an `error:` line containing every one of `want`, and no panic.
fn assert_input_error(args: &[&str], want: &[&str]) -> String {
    let (code, stdout, stderr) = interplay(args);
    assert_eq!(code, 2, "{args:?}\n{stdout}\n{stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    for w in want {
        assert!(stderr.contains(w), "{args:?}: want `{w}` in\n{stderr}");
    }
    stderr
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().expect("parent")).expect("mkdir");
    std::fs::write(&path, text).expect("write");
    path
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

// ---- panics and aborts ---------------------------------------------------------------

#[test]
fn n_envs_beyond_memory_is_refused_before_allocating() {
    let exp = scripted();
    for cmd in ["train", "config check"] {
        let mut args: Vec<&str> = cmd.split(' ').collect();
        args.extend([exp.as_str(), "--set", "run.n_envs=1000000000000"]);
        assert_input_error(&args, &["run.n_envs", "--set run.n_envs=1000000000000"]);
    }
}

#[test]
fn a_zero_width_network_is_an_error_not_a_panic() {
    let exp = scripted();
    for cmd in ["train", "config check"] {
        let mut args: Vec<&str> = cmd.split(' ').collect();
        args.extend([
            exp.as_str(),
            "--set",
            "learner.ppo.network.actor_hidden=[0]",
        ]);
        assert_input_error(&args, &["learner.ppo.network.actor_hidden", "1..="]);
    }
}

/// An npz of one stored `.npy` member whose header claims `shape` over 8 bytes of data.
fn npz_with_lying_header(path: &Path, key: &str, shape: &str) {
    let header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
    let mut npy = b"\x93NUMPY\x01\x00".to_vec();
    let pad = 64 - (10 + header.len() + 1) % 64;
    let text = format!("{header}{}\n", " ".repeat(pad));
    npy.extend((text.len() as u16).to_le_bytes());
    npy.extend(text.as_bytes());
    npy.extend(1.0f64.to_le_bytes());
    let file = std::fs::File::create(path).expect("create");
    let mut zip = zip::ZipWriter::new(file);
    let opts =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file(format!("{key}.npy"), opts).expect("member");
    zip.write_all(&npy).expect("write");
    zip.finish().expect("finish");
}

#[test]
fn an_npy_header_larger_than_its_file_is_an_error_not_an_abort() {
    let dir = tempfile::tempdir().expect("tmp");
    let clip = dir.path().join("huge.npz");
    npz_with_lying_header(&clip, "p0_root_orient", "(999999999999, 3)");
    let clip = s(&clip);
    assert_input_error(&["motion", "info", &clip], &["p0_root_orient", "needs"]);
    assert_input_error(&["contacts", &clip], &["needs"]);
    // Overflowing products too.
    let other = dir.path().join("overflow.npz");
    npz_with_lying_header(&other, "fps", "(4294967296, 4294967296, 4294967296)");
    assert_input_error(&["motion", "info", &s(&other)], &["overflows"]);
}

/// A clip file written without validation (as a broken exporter would).
fn raw_clip(path: &Path, frames: usize, fps: f64, betas: f64, root: f64, name: &str) {
    let mut out = NpzOut::new();
    let meta = serde_json::json!({
        "schema": "interplay.clip/1", "name": name, "category": "hug", "source": "test",
    });
    out.utf8("meta", &meta.to_string());
    out.f64("fps", &[], vec![fps]).expect("fps");
    for i in 0..2 {
        out.f64(
            &format!("p{i}_root_orient"),
            &[frames, 3],
            vec![root; frames * 3],
        )
        .expect("root");
        out.f64(
            &format!("p{i}_pose_body"),
            &[frames, 63],
            vec![0.0; frames * 63],
        )
        .expect("body");
        let trans: Vec<f64> = (0..frames)
            .flat_map(|_| [i as f64 * 0.8, 0.0, 0.9])
            .collect();
        out.f64(&format!("p{i}_trans"), &[frames, 3], trans)
            .expect("trans");
        out.f64(&format!("p{i}_betas"), &[10], vec![betas; 10])
            .expect("betas");
    }
    out.write(path).expect("write clip");
}

#[test]
fn implausible_clip_values_are_errors_not_panics_or_garbage() {
    let dir = tempfile::tempdir().expect("tmp");
    let cases = [
        ("orient", 3, 30.0, 0.0, 1e200, "rotation beyond"),
        ("betas", 3, 30.0, 1e300, 0.0, "shape parameter"),
        ("fps", 3, 1e-300, 0.0, 0.0, "fps must be in"),
        ("empty", 0, 30.0, 0.0, 0.0, "no frames"),
    ];
    for (name, frames, fps, betas, root, want) in cases {
        let path = dir.path().join(format!("{name}.npz"));
        raw_clip(&path, frames, fps, betas, root, name);
        for cmd in ["motion info", "contacts"] {
            let mut args: Vec<&str> = cmd.split(' ').collect();
            let p = s(&path);
            args.push(&p);
            assert_input_error(&args, &[want]);
        }
    }
    // A sane clip still loads.
    let ok = dir.path().join("ok.npz");
    raw_clip(&ok, 3, 30.0, 0.0, 0.1, "ok");
    let (code, out, err) = interplay(&["motion", "info", &s(&ok)]);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn an_interx_sequence_of_no_frames_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().expect("tmp");
    let seq = dir.path().join("G001T000A001R000");
    std::fs::create_dir_all(&seq).expect("mkdir");
    for p in ["P1", "P2"] {
        let mut out = NpzOut::new();
        out.f64("root_orient", &[0, 3], vec![]).expect("root");
        out.f64("pose_body", &[0, 63], vec![]).expect("body");
        out.f64("trans", &[0, 3], vec![]).expect("trans");
        out.f64("betas", &[10], vec![0.0; 10]).expect("betas");
        out.write(&seq.join(format!("{p}.npz"))).expect("write");
    }
    assert_input_error(&["motion", "info", &s(&seq)], &["no frames"]);
}

fn chain_urdf(links: usize) -> String {
    let mut t = String::from("<robot name=\"chain\">\n");
    for i in 0..links {
        t.push_str(&format!("<link name=\"l{i}\"/>\n"));
        if i > 0 {
            t.push_str(&format!(
                "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
                i - 1
            ));
        }
    }
    t.push_str("</robot>\n");
    t
}

#[test]
fn huge_or_deep_urdfs_are_refused_before_parsing() {
    let dir = tempfile::tempdir().expect("tmp");
    let chain = write(dir.path(), "chain.urdf", &chain_urdf(5000));
    assert_input_error(&["robot", "info", &s(&chain)], &["more than 1024 links"]);
    let deep = format!(
        "<robot name=\"deep\">{}{}</robot>",
        "<a>".repeat(100_000),
        "</a>".repeat(100_000)
    );
    let deep = write(dir.path(), "deep.urdf", &deep);
    assert_input_error(&["robot", "info", &s(&deep)], &["nested deeper"]);
}

#[test]
fn a_reader_that_closes_early_is_not_a_panic() {
    // `interplay config show base.yaml | head -1`: the reader is gone before the output.
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/base.yaml");
    for args in [
        vec!["robot", "info", "h1"],
        vec!["config", "show", &s(&base)],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_interplay"))
            .args(&args)
            .env("INTERPLAY_LOG", "warn")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn");
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("wait");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    }
}

// ---- accepted nonsense -----------------------------------------------------------------

/// The H1 URDF with one substitution, beside a copy of its robot config.
fn h1_variant(dir: &Path, from: &str, to: &str) -> PathBuf {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots/h1");
    let urdf = std::fs::read_to_string(assets.join("h1.urdf")).expect("urdf");
    assert!(urdf.contains(from), "{from}");
    let cfg = std::fs::read_to_string(assets.join("h1.yaml")).expect("cfg");
    write(dir, "h1.yaml", &cfg);
    write(dir, "h1.urdf", &urdf.replacen(from, to, 1))
}

#[test]
fn robot_info_rejects_impossible_physical_values() {
    let cases = [
        (
            "mass value=\"17.789\"",
            "mass value=\"-17.789\"",
            "must be > 0",
        ),
        ("mass value=\"17.789\"", "mass value=\"0\"", "must be > 0"),
        ("ixx=\"", "ixx=\"-", "must be >= 0"),
        ("effort=\"", "effort=\"-", "must be >= 0"),
        ("rpy=\"0 0 0\"", "rpy=\"inf 0 0\"", "finite"),
    ];
    for (from, to, want) in cases {
        let dir = tempfile::tempdir().expect("tmp");
        let urdf = h1_variant(dir.path(), from, to);
        assert_input_error(&["robot", "info", &s(&urdf)], &[want]);
    }
}

#[test]
fn config_check_rejects_what_train_rejects_at_the_line_that_set_it() {
    let dir = tempfile::tempdir().expect("tmp");
    let exp = scripted();
    let cases = [
        ("run:\n  n_envs: 0\n", "run.n_envs", ":3:"),
        ("env:\n  episode_s: 0\n", "env.episode_s", ":3:"),
        (
            "algo:\n  learning_rate: -1\n",
            "learner.ppo.learning_rate",
            ":3:",
        ),
        (
            "algo:\n  network:\n    critic_hidden: [0]\n",
            "learner.ppo.network.critic_hidden",
            ":4:",
        ),
        (
            "env:\n  rewards:\n    odd: {fn: no_such_fn, weight: 1}\n",
            "env.rewards.odd",
            ":4:",
        ),
        ("run:\n  eval_episodes: 0\n", "run.eval_episodes", ":3:"),
        (
            "env:\n  sim:\n    gravity: [0, 0, 1e300]\n",
            "env.sim.gravity",
            ":4:",
        ),
        ("data:\n  source: clips\n", "data.path", ":3:"),
    ];
    for (i, (yaml, key, line)) in cases.into_iter().enumerate() {
        let f = write(
            dir.path(),
            &format!("case{i}.yaml"),
            &format!("extends: {exp}\n{yaml}"),
        );
        for cmd in ["config check", "train"] {
            let mut args: Vec<&str> = cmd.split(' ').collect();
            let f = s(&f);
            args.push(&f);
            let err = assert_input_error(&args, &[key]);
            assert!(
                err.contains(&format!("case{i}.yaml{line}")),
                "{yaml}: {err}"
            );
        }
    }
    // An unknown reward parameter; a URDF with a negative mass.
    let f = write(
        dir.path(),
        "param.yaml",
        &format!(
            "extends: {exp}\nenv:\n  rewards:\n    extra: {{fn: action_rate_l2, weight: -1, nope: 3}}\n"
        ),
    );
    assert_input_error(&["config", "check", &s(&f)], &["nope"]);
    let robot = tempfile::tempdir().expect("tmp");
    let urdf = h1_variant(robot.path(), "mass value=\"17.789\"", "mass value=\"-1\"");
    let f = write(
        dir.path(),
        "urdf.yaml",
        &format!(
            "extends: {exp}\nrobot:\n  urdf: {}\n  config: {}\n",
            s(&urdf),
            s(&robot.path().join("h1.yaml"))
        ),
    );
    assert_input_error(&["config", "check", &s(&f)], &["must be > 0"]);
}

#[test]
fn set_show_and_extends_limits() {
    let exp = scripted();
    assert_input_error(
        &["config", "check", &exp, "--set", "run.iterations="],
        &["empty value"],
    );
    assert_input_error(
        &["config", "show", &exp, "--set", "run=3"],
        &["would replace a section with a value"],
    );
    let dir = tempfile::tempdir().expect("tmp");
    let f = write(dir.path(), "zero.yaml", "extends: /dev/zero\nname: x\n");
    assert_input_error(&["config", "show", &s(&f)], &["not a regular file"]);
    assert_input_error(
        &["eval", &s(dir.path()), "--episodes", "0"],
        &["--episodes must be >= 1"],
    );
}

#[test]
fn retarget_input_errors_exit_2() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = s(&dir.path().join("out"));
    assert_input_error(
        &[
            "retarget",
            "--method",
            "nope",
            "--clips",
            "handshake_00",
            "--out",
            &out,
        ],
        &["nope"],
    );
    assert_input_error(
        &["retarget", "--clips", "no_such_clip", "--out", &out],
        &["no_such_clip"],
    );
    assert_input_error(
        &["retarget", "--robot", "t800", "--out", &out],
        &["unknown robot 't800'", "h1, g1"],
    );
    let urdf = dir.path().join("bare.urdf");
    std::fs::write(&urdf, interplay_robot::H1_URDF).expect("write");
    assert_input_error(
        &["retarget", "--robot", &s(&urdf), "--out", &out],
        &["a URDF alone cannot be retargeted onto"],
    );
}

#[test]
fn a_clip_named_like_a_path_stays_inside_the_output_folder() {
    let dir = tempfile::tempdir().expect("tmp");
    let clip = dir.path().join("evil.npz");
    raw_clip(&clip, 3, 30.0, 0.0, 0.1, "../../../escaped");
    let out = dir.path().join("a/b/out");
    let (code, stdout, stderr) = interplay(&[
        "retarget",
        "--method",
        "direct_copy",
        "--clips",
        &s(&clip),
        "--out",
        &s(&out),
    ]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(!dir.path().join("escaped").exists());
    assert!(!dir.path().join("a/escaped").exists());
    assert!(out.join("___.._.._escaped").is_dir(), "{stdout}");
}

// ---- grids -------------------------------------------------------------------------------

#[test]
fn grids_with_invalid_or_failed_cells_exit_non_zero() {
    let dir = tempfile::tempdir().expect("tmp");
    let runs = s(&dir.path().join("runs"));
    let empty = dir.path().join("no_clips");
    std::fs::create_dir_all(&empty).expect("mkdir");
    let grid = write(
        dir.path(),
        "g.yaml",
        &format!(
            "name: g\nexperiments: [{}]\nseeds: [0]\nset: [\"run.output_dir={runs}\", \"run.iterations=1\"]\naxes:\n  run.n_envs: [1, 0]\n",
            scripted()
        ),
    );
    let (code, stdout, stderr) = interplay(&["grid", &s(&grid), "--dry-run"]);
    assert_eq!(code, 2, "{stdout}\n{stderr}");
    assert!(stdout.contains("INVALID"), "{stdout}");
    assert!(stderr.contains("1 of 2 cells invalid"), "{stderr}");
    // Cells that fail at run time: data from a folder without clips.
    let grid = write(
        dir.path(),
        "h.yaml",
        &format!(
            "name: h\nexperiments: [{}]\nseeds: [0]\nset: [\"run.output_dir={runs}\", \"data.source=clips\", \"data.path={}\"]\n",
            scripted(),
            s(&empty)
        ),
    );
    let (code, stdout, stderr) = interplay(&["grid", &s(&grid)]);
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    assert!(stdout.contains("failed"), "{stdout}");
}

// ---- run directories ---------------------------------------------------------------------

/// `train` of 1 iteration × 4 steps, 1 env, into `out`.
fn tiny_train(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let sets = [
        format!("run.output_dir={}", out.display()),
        "run.iterations=1".into(),
        "run.n_envs=1".into(),
        "run.threads=100000".into(),
        "run.eval_episodes=1".into(),
        "run.eval_video=false".into(),
        "learner.ppo.n_steps=4".into(),
        "learner.ppo.n_minibatches=1".into(),
        "env.episode_s=0.2".into(),
    ];
    let a = scripted_train_args(&sets, extra);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    interplay(&a)
}

#[test]
fn a_run_that_fails_once_started_exits_1_and_says_why() {
    // The experiment is valid, so this is not an input error: a learning rate of 1e30 makes
    // the first update's loss non-finite, and the run stops there.
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("runs");
    let (code, stdout, stderr) = tiny_train(&out, &["--set", "learner.ppo.learning_rate=1.0e30"]);
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    assert!(stderr.contains("non-finite"), "{stderr}");
    let status = std::fs::read_to_string(out.join("scripted/seed0/status.json")).expect("status");
    assert!(
        status.contains("failed"),
        "the run directory records the failure: {status}"
    );
    // The same command again meets a run directory that holds a run: an input error.
    let (code, _, stderr) = tiny_train(&out, &["--set", "learner.ppo.learning_rate=1.0e30"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
}

#[test]
fn runs_are_never_overwritten_or_shared() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("runs");
    // threads 100000 is clamped to the cores, not spawned.
    let (code, stdout, stderr) = tiny_train(&out, &[]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let run = out.join("scripted/seed0");
    let hash = std::fs::read_to_string(run.join("config.hash")).expect("hash");
    let metrics = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");

    // Again with other values: refused, naming the ways out; nothing changed.
    let (code, _, stderr) = tiny_train(&out, &["--set", "learner.ppo.gamma=0.5"]);
    assert_eq!(code, 2, "{stderr}");
    for w in [
        "holds a run already (completed)",
        "--resume",
        "--force",
        "--run-id",
    ] {
        assert!(stderr.contains(w), "{w}: {stderr}");
    }
    // A bad config with --force: refused by validation before the run is touched.
    let (code, _, stderr) = tiny_train(&out, &["--set", "run.n_envs=0", "--force"]);
    assert_eq!(code, 2, "{stderr}");
    assert_eq!(
        std::fs::read_to_string(run.join("config.hash")).expect("hash"),
        hash
    );
    assert_eq!(
        std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics"),
        metrics
    );

    // Resume with a changed network: refused unless forced, then both configs are kept.
    let changed = ["--resume", "--set", "learner.ppo.network.actor_hidden=[8]"];
    let (code, _, stderr) = tiny_train(&out, &changed);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("learner.ppo.network.actor_hidden"),
        "{stderr}"
    );
    assert!(stderr.contains("--force"), "{stderr}");
    // More iterations are no change of what was computed: allowed.
    let (code, _, stderr) = tiny_train(&out, &["--resume", "--set", "run.iterations=2"]);
    assert_eq!(code, 0, "{stderr}");
    let old = format!("config.{}.yaml", &hash.trim()[..12]);
    assert!(run.join(&old).is_file(), "previous config kept as {old}");
    // Any other change resumes only when forced, and the run keeps both configs (an env
    // change takes effect; the learner's own settings come from its checkpoint).
    let hash2 = std::fs::read_to_string(run.join("config.hash")).expect("hash");
    let longer = [
        "--resume",
        "--set",
        "run.iterations=3",
        "--set",
        "env.episode_s=0.3",
    ];
    let (code, _, stderr) = tiny_train(&out, &longer);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("env.episode_s: `0.2` -> `0.3`"), "{stderr}");
    let (code, _, stderr) = tiny_train(&out, &[&longer[..], &["--force"]].concat());
    assert_eq!(code, 0, "{stderr}");
    let rows = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");
    assert_eq!(rows.lines().count(), 3, "resumed, not restarted: {rows}");
    let kept = format!("config.{}.yaml", &hash2.trim()[..12]);
    assert!(run.join(&old).is_file() && run.join(&kept).is_file());
    let resolved = std::fs::read_to_string(run.join("config.resolved.yaml")).expect("config");
    assert!(resolved.contains("episode_s: 0.3"), "{resolved}");

    // A second writer fails at once while the first holds the lock.
    let lock = std::fs::OpenOptions::new()
        .write(true)
        .open(run.join("run.lock"))
        .expect("lock file");
    lock.try_lock().expect("lock");
    let (code, _, stderr) = tiny_train(&out, &["--force"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("another process is writing this run"),
        "{stderr}"
    );
    drop(lock);

    // --force replaces the run: the old checkpoints and metrics are gone first.
    let (code, _, stderr) = tiny_train(&out, &["--force", "--set", "learner.ppo.gamma=0.5"]);
    assert_eq!(code, 0, "{stderr}");
    let rows = std::fs::read_to_string(run.join("metrics.jsonl")).expect("metrics");
    assert_eq!(rows.lines().count(), 1, "{rows}");
    assert!(!run.join(&old).exists());
}

#[test]
fn run_ids_are_one_plain_name() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("runs");
    for bad in ["", "..", "../../../x", "a/b", "/abs"] {
        let (code, _, stderr) = tiny_train(&out, &["--run-id", bad]);
        assert_eq!(code, 2, "{bad:?}: {stderr}");
        assert!(stderr.contains("--run-id"), "{bad:?}: {stderr}");
    }
    assert!(!out.exists(), "nothing written");
}

#[test]
fn an_error_says_its_cause_once() {
    let dir = tempfile::tempdir().expect("tmp");
    let missing = s(&dir.path().join("missing.yaml"));
    let stderr = assert_input_error(&["config", "check", &missing], &[&missing, "os error 2"]);
    assert_eq!(stderr.matches("os error 2").count(), 1, "{stderr}");
    // A task's experiment error says what is wrong once.
    let stderr = assert_input_error(
        &[
            "benchmark",
            "eval",
            "Hug-H1-v1",
            "--policy",
            "zero",
            "--set",
            "env.episode_s=-1",
        ],
        &["Hug-H1-v1", "env.episode_s"],
    );
    assert_eq!(stderr.matches("must be finite").count(), 1, "{stderr}");
}
