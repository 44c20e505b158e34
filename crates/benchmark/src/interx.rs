//! The official Inter-X splits (`splits/{train,test}.txt` in the dataset folder), restricted to
//! a task's categories.

use std::path::{Path, PathBuf};

use interplay_core::config::Config;
use interplay_human::loaders::interx::category_of;

use crate::error::{BenchmarkError, Result};

/// Train and test sequence ids of one task.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OfficialSplit {
    /// Training sequences.
    pub train: Vec<String>,
    /// Test sequences.
    pub test: Vec<String>,
}

impl OfficialSplit {
    /// Reads the splits beside the config's `data.path`, keeping sequences whose category is one
    /// of `data.clips` (Inter-X category names, e.g. `Hug`, `Link arms`) and whose folder exists.
    pub fn read(task: &str, config: &Config) -> Result<Self> {
        let value = config.value();
        let folder = value
            .pointer("/data/path")
            .and_then(|v| v.as_str())
            .map(PathBuf::from)
            .ok_or_else(|| BenchmarkError::Env {
                task: task.to_owned(),
                message: "set data.path to your Inter-X folder (--set data.path=/path/to/interx)"
                    .into(),
            })?;
        let categories: Vec<String> = value
            .pointer("/data/clips")
            .and_then(|v| v.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|c| c.as_str().map(str::to_lowercase))
                    .collect()
            })
            .unwrap_or_default();
        let keep = |id: &String| {
            category_of(id).is_some_and(|c| categories.contains(&c.to_lowercase()))
                && folder.join(id).is_dir()
        };
        // `data.path` is the folder of sequences: the release's `motions/`, with `splits/`
        // beside it, or a folder holding both.
        let splits = [folder.join("splits"), folder.join("../splits")]
            .into_iter()
            .find(|p| p.is_dir())
            .unwrap_or_else(|| folder.join("splits"));
        let read = |name: &str| -> Result<Vec<String>> {
            Ok(read_ids(&splits.join(name))?
                .into_iter()
                .filter(keep)
                .collect())
        };
        Ok(Self {
            train: read("train.txt")?,
            test: read("test.txt")?,
        })
    }
}

/// One id per line; blank lines and `#` comments skipped.
fn read_ids(path: &Path) -> Result<Vec<String>> {
    let text = std::fs::read_to_string(path).map_err(|e| BenchmarkError::File {
        path: path.to_owned(),
        message: format!("{e} (the Inter-X release ships splits/train.txt and splits/test.txt)"),
    })?;
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_owned)
        .collect())
}
