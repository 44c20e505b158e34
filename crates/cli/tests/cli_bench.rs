//! End-to-end: `interplay bench env` on the scripted experiment (no retargeting, so cheap).

mod common;

use common::{interplay, scripted};

/// A one-control-step run (`--seconds 0`) of two scenes on one thread.
fn tiny(extra: &[&str]) -> (i32, String, String) {
    let file = scripted();
    let mut args = vec![
        "bench",
        "env",
        file.as_str(),
        "--n-envs",
        "2",
        "--seconds",
        "0",
    ];
    args.extend(["--threads", "1"]);
    args.extend(extra);
    interplay(&args)
}

#[test]
fn bench_env_prints_env_and_agent_steps_per_second_for_both_backends() {
    let (code, out, err) = tiny(&[]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("interplay env benchmark: "), "{out}");
    assert!(
        out.contains("2 envs x 2 agents, 1 threads, zero actions"),
        "{out}"
    );
    let header = out.lines().nth(1).unwrap_or_default();
    assert_eq!(
        header.split_whitespace().collect::<Vec<_>>(),
        [
            "backend", "control", "steps", "env", "steps/s", "agent", "steps/s", "physics", "share"
        ]
    );
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(2)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    for (row, backend) in rows.iter().zip(["rapier", "articulated"]) {
        assert_eq!(row.len(), 5, "{row:?}");
        assert_eq!(row[0], backend);
        let num = |i: usize| row[i].trim_end_matches('%').parse::<f64>().unwrap_or(-1.0);
        assert!(num(1) >= 1.0, "control steps: {row:?}");
        assert!(num(2) > 0.0 && num(3) > 0.0, "rates: {row:?}");
        // Two robots per scene: agent steps are twice the env steps (rounded in the table).
        assert!((num(3) - 2.0 * num(2)).abs() <= 2.0, "{row:?}");
        assert!(num(4) > 0.0 && num(4) <= 100.0, "physics share: {row:?}");
    }
}

#[test]
fn bench_env_json_lines_and_bad_backend() {
    let (code, out, err) = tiny(&["--backend", "articulated", "--random", "--json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_default())
        .collect();
    assert_eq!(rows.len(), 1, "{out}");
    let r = &rows[0];
    assert_eq!(r["backend"], "articulated");
    assert_eq!(r["actions"], "random");
    assert_eq!(
        (r["n_envs"].as_u64(), r["n_agents"].as_u64()),
        (Some(2), Some(2))
    );
    assert!(r["env_steps_per_s"].as_f64().unwrap_or(0.0) > 0.0, "{r}");
    assert!(r["agent_steps_per_s"].as_f64().unwrap_or(0.0) > 0.0, "{r}");

    let (code, _, err) = tiny(&["--backend", "mujoco"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown backend `mujoco`"), "{err}");
}
