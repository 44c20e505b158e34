//! Configuration errors. Each names the file, the dotted key path and the line.

use std::fmt;
use std::path::PathBuf;

use super::Origin;

/// Everything that can go wrong while loading, layering or typing a config.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{}: cannot read config file: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not valid YAML.
    #[error("{}:{}: invalid YAML: {message}", path.display(), line_or_q(*line))]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line of the problem, if the parser knew it.
        line: Option<u32>,
        /// The parser's message.
        message: String,
    },
    /// An `extends:` entry names a file that does not exist.
    #[error("{}:{line}: extends: target `{target}` not found (looked for {})", path.display(), resolved.display())]
    ExtendsMissing {
        /// The file holding the `extends:` entry.
        path: PathBuf,
        /// Line of the entry.
        line: u32,
        /// The entry as written.
        target: String,
        /// Where it was looked for.
        resolved: PathBuf,
    },
    /// `extends:` chains lead back to a file already being loaded.
    #[error("{}:{line}: extends: cycle: {}", path.display(), chain_text(chain))]
    ExtendsCycle {
        /// The file whose `extends:` closes the cycle.
        path: PathBuf,
        /// Line of the entry.
        line: u32,
        /// The files of the cycle, in order, ending where it started.
        chain: Vec<PathBuf>,
    },
    /// `extends:` is neither a path nor a list of paths.
    #[error("{}:{line}: extends: expected a path or a list of paths", path.display())]
    ExtendsType {
        /// The file.
        path: PathBuf,
        /// Line of the entry.
        line: u32,
    },
    /// A `--set` override could not be parsed.
    #[error("--set {text}: {reason}")]
    BadOverride {
        /// The override as typed.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// One layer gives a moved section under both its old and its new name.
    #[error("{origin}: `{old}` is the old name of `{new}`: give the section once, as `{new}`")]
    MovedTwice {
        /// The old dotted key path.
        old: String,
        /// The new dotted key path.
        new: String,
        /// Where the old name was written.
        origin: String,
    },
    /// The layered value does not fit the typed schema (unknown key, wrong type, missing key).
    #[error("{origin}: {key_path}: {message}")]
    Schema {
        /// Where the offending key was set (file and line, or the `--set` override).
        origin: SchemaOrigin,
        /// Dotted key path of the offending key (`.` for the top level).
        key_path: String,
        /// What is wrong.
        message: String,
    },
}

/// Where a schema error points: a known origin, or just the top-level file.
#[derive(Debug, Clone, PartialEq)]
pub enum SchemaOrigin {
    /// The layer that set the key.
    Known(Origin),
    /// The key is missing; the error points at the top-level file.
    File(PathBuf),
}

impl fmt::Display for SchemaOrigin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SchemaOrigin::Known(o) => o.fmt(f),
            SchemaOrigin::File(p) => write!(f, "{}", p.display()),
        }
    }
}

fn line_or_q(line: Option<u32>) -> String {
    line.map_or_else(|| "?".into(), |l| l.to_string())
}

fn chain_text(chain: &[PathBuf]) -> String {
    chain
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(" -> ")
}
