//! `interplay retarget` and `interplay bench retarget`: thin wrappers over
//! `interplay_retarget::pipeline` and `interplay_retarget::bench`.

use std::path::Path;

use anyhow::{Context, bail};
use interplay_retarget::pipeline::{PipelineOptions, run, select_clips};
use interplay_retarget::quality::{markdown_table, summary_table};
use interplay_retarget::{Method, RetargetContext, RetargetParams};

/// Parses `--method`: one method name, a comma-separated list, or `all`.
pub fn parse_methods(method: &str) -> anyhow::Result<Vec<Method>> {
    if method == "all" {
        return Ok(Method::all());
    }
    method
        .split(',')
        .map(|m| Method::parse(m.trim()).map_err(anyhow::Error::from))
        .collect()
}

/// Retargets the clips of `clips` (see `select_clips`) onto two `robot`s (a built-in name or
/// files, see [`interplay_robot::RobotTarget`]) with `method` into `out`, in parallel,
/// and returns the per-clip quality table, a methods × categories summary and any per-clip
/// errors. `params_json` optionally overrides settings (a JSON object merged over the
/// defaults, e.g. `{"motion_fit": {"iterations": 200}}`); `max_frames` crops clips.
/// Fails (after all clips ran) if any clip failed.
pub fn retarget(
    robot: &str,
    method: &str,
    clips: &str,
    out: &Path,
    params_json: Option<&str>,
    max_frames: Option<usize>,
    progress: bool,
) -> anyhow::Result<String> {
    let methods = parse_methods(method)?;
    let params = match params_json {
        Some(text) => {
            let mut base = serde_json::to_value(RetargetParams::default())?;
            let patch: serde_json::Value =
                serde_json::from_str(text).context("--params is not valid JSON")?;
            merge(&mut base, patch);
            serde_json::from_value(base).context("--params")?
        }
        None => RetargetParams::default(),
    };
    let selected = select_clips(clips);
    if selected.is_empty() {
        bail!("--clips `{clips}` selects no clips");
    }
    let robots = robot
        .split(',')
        .map(|name| {
            let target = interplay_robot::RobotTarget::resolve(name.trim())?;
            target.robot.ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: a URDF alone cannot be retargeted onto; give its robot config (SMPL correspondence, contact links)",
                    target.source
                )
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let body = std::sync::Arc::new(interplay_human::BuiltinBody::shared().clone());
    let ctx = match <[_; 2]>::try_from(robots) {
        Ok(pair) => RetargetContext::with_robots(pair, body),
        Err(mut one) if one.len() == 1 => RetargetContext::new(one.remove(0), body),
        Err(_) => bail!("--robot `{robot}`: give one robot, or two comma-separated (h1,g1)"),
    };
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let opts = PipelineOptions {
        methods,
        params,
        out_dir: out.to_path_buf(),
        progress,
        max_frames,
    };
    let outcomes = run(&ctx, selected, &opts);
    let reports: Vec<_> = outcomes
        .iter()
        .filter_map(|o| o.result.as_ref().ok().map(|r| r.report.clone()))
        .collect();
    let mut text = markdown_table(&reports);
    text += "\nSummary (mean per category and method):\n";
    text += &summary_table(&reports);
    let cached = outcomes
        .iter()
        .filter(|o| o.result.as_ref().is_ok_and(|r| r.cached))
        .count();
    text += &format!(
        "\n{} outputs in {} ({} from cache)\n",
        reports.len(),
        out.display(),
        cached
    );
    let errors: Vec<String> = outcomes
        .iter()
        .filter_map(|o| {
            o.result
                .as_ref()
                .err()
                .map(|e| format!("{} [{}]: {e}", o.clip, o.method.map_or("-", |m| m.name())))
        })
        .collect();
    if !errors.is_empty() {
        bail!(
            "{text}\n{} clip(s) failed:\n{}",
            errors.len(),
            errors.join("\n")
        );
    }
    Ok(text)
}

fn merge(base: &mut serde_json::Value, patch: serde_json::Value) {
    match (base, patch) {
        (serde_json::Value::Object(b), serde_json::Value::Object(p)) => {
            for (k, v) in p {
                merge(b.entry(k).or_insert(serde_json::Value::Null), v);
            }
        }
        (b, p) => *b = p,
    }
}

/// Frames/s per method (paper-default iteration counts) on 3 s hug, handshake and
/// linked-arms clips, with the per-frame cost of each stage.
pub fn bench_retarget() -> anyhow::Result<String> {
    let ctx = RetargetContext::h1_builtin();
    let rows = interplay_retarget::bench::run(
        &ctx,
        &RetargetParams::default(),
        &Method::all(),
        &["hug", "handshake", "linked_arms"],
        3.0,
    )?;
    Ok(interplay_retarget::bench::table(&rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_parse_and_params_merge() {
        assert_eq!(parse_methods("all").expect("all").len(), 4);
        assert_eq!(
            parse_methods("phc, harmanoid").expect("two"),
            vec![Method::PHC, Method::HARMANOID]
        );
        assert!(parse_methods("nope").is_err());
        let mut base = serde_json::json!({"a": {"b": 1, "c": 2}});
        merge(&mut base, serde_json::json!({"a": {"b": 5}}));
        assert_eq!(base, serde_json::json!({"a": {"b": 5, "c": 2}}));
    }

    #[test]
    fn retargets_a_short_clip_and_reports_bad_params() {
        let dir = tempfile::tempdir().expect("tempdir");
        let quick = r#"{"shape_fit": {"iterations": 100}, "motion_fit": {"iterations": 20}, "harmanoid": {"shape_fit": {"iterations": 100}, "root_offset": {"iterations": 20}, "refine": {"iterations": 5}}}"#;
        let text = retarget(
            "h1",
            "phc,harmanoid",
            "handshake_00",
            dir.path(),
            Some(quick),
            Some(12),
            false,
        )
        .expect("retarget");
        assert!(
            text.contains("handshake_00") && text.contains("harmanoid"),
            "{text}"
        );
        let err = retarget(
            "h1",
            "phc",
            "handshake_00",
            dir.path(),
            Some(r#"{"motion_fit": {"itrations": 3}}"#),
            Some(12),
            false,
        );
        assert!(err.is_err());
    }

    #[test]
    fn two_robots_retarget_a_mixed_pair_and_three_are_refused() {
        let dir = tempfile::tempdir().expect("tempdir");
        let quick = r#"{"shape_fit": {"iterations": 100}, "motion_fit": {"iterations": 20}}"#;
        retarget(
            "h1,g1",
            "phc",
            "handshake_00",
            dir.path(),
            Some(quick),
            Some(12),
            false,
        )
        .expect("mixed pair");
        let npz = dir.path().join("handshake_00").join("phc.npz");
        let mut z = interplay_human::npz::NpzIn::open(&npz).expect("npz");
        let robots = z.utf8("robot_names").expect("robot names");
        assert_eq!(robots, r#"["h1","g1"]"#);
        let err = retarget(
            "h1,g1,h1",
            "phc",
            "handshake_00",
            dir.path(),
            None,
            Some(12),
            false,
        )
        .expect_err("three robots");
        assert!(err.to_string().contains("two comma-separated"), "{err}");
    }
}
