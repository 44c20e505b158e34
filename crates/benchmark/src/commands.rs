//! What the `interplay benchmark ...` subcommands do; each returns the text to print.

use std::path::{Path, PathBuf};

use crate::error::{BenchmarkError, Result};
use crate::leaderboard::{Entry, Leaderboard, SeedMetrics};
use crate::policy::{Policy, RandomPolicy, TrainedPolicy, ZeroPolicy};
use crate::protocol::{ProtocolResult, ProtocolRun, run_policy};
use crate::task::{TASKS, task};

/// The leaderboard file of the repository (its Markdown is written beside it).
pub const LEADERBOARD: &str = "docs/leaderboard.json";

/// Seeds of the random baseline's rows.
pub const BASELINE_SEEDS: [u64; 3] = [0, 1, 2];

/// Relative tolerance when checking recomputed rows against the leaderboard file.
const CHECK_TOLERANCE: f64 = 1e-6;

/// `benchmark list`: every task with its summary.
pub fn list() -> String {
    let mut out = String::new();
    for t in TASKS {
        out.push_str(&format!("{:32} {}\n", t.id, t.summary));
    }
    out
}

/// `benchmark show`: the resolved definition, its hash and the splits.
pub fn show(id: &str, overrides: &[String]) -> Result<String> {
    let t = task(id)?.load(overrides)?;
    let value = serde_json::json!({
        "definition_hash": t.definition_hash(),
        "frozen_hash": t.info.frozen_hash,
        "train_clips": t.train.experiment.data.clips,
        "test_clips": t.test_clips,
        "definition": t.definition(),
    });
    Ok(serde_json::to_string_pretty(&value).unwrap_or_default() + "\n")
}

/// A policy from the command line: `zero`, `random`, a run directory (its newest checkpoint)
/// or a checkpoint file.
pub fn policy_from_spec(spec: &str, seed: u64, run: &ProtocolRun) -> Result<Box<dyn Policy>> {
    match spec {
        "zero" => Ok(Box::new(ZeroPolicy)),
        "random" => Ok(Box::new(RandomPolicy::new(seed))),
        path => {
            let path = Path::new(path);
            let ckpt = if path.is_dir() {
                newest_checkpoint(path)?
            } else {
                path.to_owned()
            };
            Ok(Box::new(TrainedPolicy::for_protocol(&ckpt, run, spec)?))
        }
    }
}

/// The newest valid checkpoint of a run directory (corrupt or partial ones are skipped).
pub(crate) fn newest_checkpoint(run: &Path) -> Result<PathBuf> {
    let dir = run.join("checkpoints");
    match interplay_algos::checkpoint::latest_valid(&dir) {
        (Some((path, _)), _) => Ok(path),
        (None, _) => Err(BenchmarkError::File {
            path: dir,
            message: "no valid checkpoint (is this a run directory?)".into(),
        }),
    }
}

/// Runs the protocol of `id` for the policy `spec`.
pub fn evaluate(id: &str, spec: &str, seed: u64, overrides: &[String]) -> Result<ProtocolResult> {
    let t = task(id)?.load(overrides)?;
    let run = t.start_protocol()?;
    let mut policy = policy_from_spec(spec, seed, &run)?;
    run_policy(run, policy.as_mut())
}

/// `benchmark eval`: the protocol's metrics JSON (also written to `out`).
pub fn eval(
    id: &str,
    spec: &str,
    seed: u64,
    overrides: &[String],
    out: Option<&Path>,
) -> Result<String> {
    let result = evaluate(id, spec, seed, overrides)?;
    let text = serde_json::to_string_pretty(&result).unwrap_or_default() + "\n";
    if let Some(path) = out {
        interplay_core::io::write_atomic(path, &text).map_err(|e| BenchmarkError::File {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    }
    Ok(text)
}

/// The zero and random baseline entries of a task, computed by the protocol.
pub fn baseline_entries(id: &str, hardware: &str, date: &str) -> Result<[Entry; 2]> {
    let zero = evaluate(id, "zero", 0, &[])?;
    let random: Vec<ProtocolResult> = BASELINE_SEEDS
        .iter()
        .map(|&s| evaluate(id, "random", s, &[]))
        .collect::<Result<_>>()?;
    let entry = |method: &str, results: Vec<(u64, &ProtocolResult)>, notes: &str| Entry {
        task: id.to_owned(),
        definition_hash: results[0].1.definition_hash.clone(),
        method: method.to_owned(),
        seeds: results
            .iter()
            .map(|(s, r)| SeedMetrics::from_result(*s, r))
            .collect(),
        budget_env_steps: 0,
        hardware: hardware.to_owned(),
        date: date.to_owned(),
        notes: notes.to_owned(),
    };
    Ok([
        entry(
            "zero-action",
            vec![(0, &zero)],
            "untrained: every joint holds its default pose (deterministic, one seed)",
        ),
        entry(
            "random",
            BASELINE_SEEDS.iter().copied().zip(random.iter()).collect(),
            "untrained: uniform actions in [-1, 1], one policy seed per row seed",
        ),
    ])
}

/// `benchmark baselines`: recomputes the zero and random rows of `tasks`; with `check`, compares
/// them with the leaderboard file and fails on a difference, otherwise writes them into it.
pub fn baselines(tasks: &[String], file: &Path, check: bool) -> Result<String> {
    let mut board = Leaderboard::load(file)?;
    let mut out = String::new();
    let (hardware, date) = (hardware(), today());
    for id in tasks {
        for fresh in baseline_entries(id, &hardware, &date)? {
            if check {
                let kept = board
                    .get(id, &fresh.method)
                    .ok_or_else(|| BenchmarkError::File {
                        path: file.to_owned(),
                        message: format!("no `{}` row for {id}", fresh.method),
                    })?;
                compare(file, kept, &fresh)?;
                out.push_str(&format!("{id} {}: matches the leaderboard\n", fresh.method));
            } else {
                out.push_str(&format!("{id} {}: written\n", fresh.method));
                board.upsert(fresh);
            }
        }
    }
    if !check {
        board.save(file, Some(&file.with_extension("md")))?;
    }
    Ok(out)
}

fn compare(file: &Path, kept: &Entry, fresh: &Entry) -> Result<()> {
    let differs = |what: String| BenchmarkError::File {
        path: file.to_owned(),
        message: format!("{} {}: {what}", fresh.task, fresh.method),
    };
    if kept.definition_hash != fresh.definition_hash {
        return Err(differs(format!(
            "definition hash {} in the file, {} now",
            kept.definition_hash, fresh.definition_hash
        )));
    }
    if kept.seeds.len() != fresh.seeds.len() {
        return Err(differs("a different number of seeds".into()));
    }
    let close = |a: f64, b: f64| (a - b).abs() <= CHECK_TOLERANCE * a.abs().max(b.abs()).max(1.0);
    for (k, f) in kept.seeds.iter().zip(&fresh.seeds) {
        let pairs = [
            ("success_rate", k.success_rate, f.success_rate),
            ("g_mpjpe_mm", k.g_mpjpe_mm, f.g_mpjpe_mm),
            ("mpjpe_mm", k.mpjpe_mm, f.mpjpe_mm),
            (
                "contact_f1",
                k.contact_f1.unwrap_or(-1.0),
                f.contact_f1.unwrap_or(-1.0),
            ),
        ];
        for (name, a, b) in pairs {
            if !close(a, b) {
                return Err(differs(format!(
                    "seed {}: {name} is {a} in the file, {b} now",
                    k.seed
                )));
            }
        }
    }
    Ok(())
}

/// `benchmark add`: an entry from protocol result files (one per seed).
pub fn leaderboard_add(
    results: &[PathBuf],
    method: &str,
    budget_env_steps: u64,
    notes: &str,
    file: &Path,
) -> Result<String> {
    let mut first: Option<(String, String)> = None;
    let mut seeds = Vec::new();
    for (i, path) in results.iter().enumerate() {
        let (task_id, hash, metrics) = result_metrics(&read_json(path)?, i as u64);
        let (want_task, want_hash) = first.get_or_insert_with(|| (task_id.clone(), hash.clone()));
        if task_id != *want_task || hash != *want_hash {
            return Err(BenchmarkError::File {
                path: path.clone(),
                message: format!("not a result of {want_task} with definition {want_hash}"),
            });
        }
        seeds.push(metrics);
    }
    let Some((task_id, hash)) = first else {
        return Err(BenchmarkError::Policy {
            policy: method.to_owned(),
            message: "give at least one result file".into(),
        });
    };
    let mut board = Leaderboard::load(file)?;
    board.upsert(Entry {
        task: task_id.clone(),
        definition_hash: hash,
        method: method.to_owned(),
        seeds,
        budget_env_steps,
        hardware: hardware(),
        date: today(),
        notes: notes.to_owned(),
    });
    board.save(file, Some(&file.with_extension("md")))?;
    Ok(format!("{task_id} {method}: added to {}\n", file.display()))
}

/// `(task, definition hash, metrics)` of a protocol result JSON (`benchmark eval --out`).
fn result_metrics(v: &serde_json::Value, seed: u64) -> (String, String, SeedMetrics) {
    let field = |key: &str| v[key].as_str().unwrap_or_default().to_owned();
    let all = &v["report"]["all"];
    let num = |k: &str| all[k].as_f64().unwrap_or(f64::NAN);
    let metrics = SeedMetrics {
        seed,
        success_rate: num("success_rate"),
        g_mpjpe_mm: num("g_mpjpe_mm"),
        mpjpe_mm: num("mpjpe_mm"),
        contact_f1: all["contact_f1"].as_f64(),
    };
    (field("task"), field("definition_hash"), metrics)
}

/// Reads a JSON file, naming it and the line in errors.
fn read_json(path: &Path) -> Result<serde_json::Value> {
    let text = std::fs::read_to_string(path).map_err(|e| BenchmarkError::File {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    serde_json::from_str(&text).map_err(|e| BenchmarkError::File {
        path: path.to_owned(),
        message: format!("line {}: {e}", e.line()),
    })
}

/// CPU model and core count of this machine.
pub fn hardware() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_owned())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_owned());
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    format!("{model}, {cores} cores")
}

/// Today's date (UTC) as `YYYY-MM-DD`.
pub fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    civil_date(secs / 86_400)
}

/// The proleptic Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_date(days: u64) -> String {
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The method label of a PPO run from its resolved config: `ippo` (local critic) or `mappo`
/// (centralized critic), with `-separate-actors` when the actor is not shared.
fn ppo_method(run_dir: &Path) -> Result<String> {
    let path = run_dir.join("config.resolved.yaml");
    let config = interplay_experiment::load_config(&path, &[] as &[&str]).map_err(|e| {
        BenchmarkError::File {
            path: path.clone(),
            message: e.to_string(),
        }
    })?;
    let network = config.value().pointer("/learner/ppo/network");
    let field = |k: &str| network.and_then(|n| n.get(k)).cloned();
    let critic = field("critic_input").and_then(|v| v.as_str().map(str::to_owned));
    let shared = field("share_parameters")
        .and_then(|v| v.as_bool())
        .unwrap_or(true);
    let base = match critic.as_deref() {
        Some("centralized") => "mappo",
        _ => "ippo",
    };
    Ok(if shared {
        base.to_owned()
    } else {
        format!("{base}-separate-actors")
    })
}

/// `benchmark add-grid`: one leaderboard entry per task and method from a grid run of task
/// files (`<output_dir>/<grid>.grid.json`): each completed cell's `benchmark.json` is one seed,
/// the budget is the cells' env steps.
pub fn leaderboard_add_grid(summary: &Path, notes: &str, file: &Path) -> Result<String> {
    let grid = read_json(summary)?;
    let mut groups: std::collections::BTreeMap<(String, String), Entry> = Default::default();
    let cells = grid["cells"].as_array().cloned().unwrap_or_default();
    for cell in cells.iter().filter(|c| c["status"] != "failed") {
        let Some(run_dir) = cell["run_dir"].as_str().map(PathBuf::from) else {
            continue;
        };
        let bench_path = run_dir.join("benchmark.json");
        if !bench_path.exists() {
            continue; // not a task run
        }
        let (task_id, hash, metrics) = result_metrics(&read_json(&bench_path)?, seed_of(&run_dir));
        let method = ppo_method(&run_dir)?;
        let steps = cell["detail"]["env_steps"].as_u64().unwrap_or(0);
        let entry = groups
            .entry((task_id.clone(), method.clone()))
            .or_insert_with(|| Entry {
                task: task_id,
                definition_hash: hash.clone(),
                method,
                seeds: Vec::new(),
                budget_env_steps: steps,
                hardware: hardware(),
                date: today(),
                notes: notes.to_owned(),
            });
        if entry.definition_hash != hash {
            return Err(BenchmarkError::File {
                path: bench_path,
                message: format!(
                    "definition {hash} differs from the other seeds' {}",
                    entry.definition_hash
                ),
            });
        }
        entry.budget_env_steps = entry.budget_env_steps.max(steps);
        entry.seeds.push(metrics);
    }
    let mut board = Leaderboard::load(file)?;
    let mut out = String::new();
    for ((task_id, method), mut entry) in groups {
        entry.seeds.sort_by_key(|s| s.seed);
        out.push_str(&format!(
            "{task_id} {method}: {} seeds added to {}\n",
            entry.seeds.len(),
            file.display()
        ));
        board.upsert(entry);
    }
    board.save(file, Some(&file.with_extension("md")))?;
    Ok(out)
}

/// The seed of a run from its resolved config (`run.seeds[0]`), 0 if unreadable.
fn seed_of(run_dir: &Path) -> u64 {
    interplay_core::config::Config::load(run_dir.join("config.resolved.yaml"))
        .ok()
        .and_then(|c| c.value().pointer("/run/seeds/0").and_then(|v| v.as_u64()))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::civil_date;

    #[test]
    fn civil_dates_match_known_days() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(11_016), "2000-02-29"); // a leap day of a century leap year
        assert_eq!(civil_date(20_801), "2026-12-14");
    }
}
