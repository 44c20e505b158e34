//! `interplay config show|check`.

use std::path::Path;

/// The resolved config as YAML (or JSON) with a header naming its source and hash.
pub fn show(file: &Path, overrides: &[String], json: bool) -> anyhow::Result<String> {
    // Old names of moved sections print at their new places (an experiment or a grid).
    let config = interplay_experiment::load_config(file, overrides)?;
    let body = if json {
        format!("{}\n", serde_json::to_string_pretty(config.value())?)
    } else {
        let header = format!(
            "# resolved from {}\n# hash: {}\n",
            file.display(),
            config.hash()
        );
        format!("{header}{}", config.to_yaml())
    };
    Ok(body)
}

/// Loads, types and validates an experiment; returns a one-line summary.
pub fn check(file: &Path, overrides: &[String]) -> anyhow::Result<String> {
    let loaded = interplay_experiment::load(file, overrides)?;
    Ok(format!(
        "ok: {} (experiment `{}`, hash {})",
        file.display(),
        loaded.experiment.name,
        &loaded.config.hash()[..12]
    ))
}
