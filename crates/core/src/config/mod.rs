//! Layered YAML configuration.
//!
//! Resolution of one config file:
//! 1. parse the YAML (serde-saphyr) into a JSON value, recording the line of every key;
//! 2. resolve `extends:` (a path or a list of paths, relative to the file), depth first,
//!    left to right, then the file's own keys, detecting cycles;
//! 3. merge layers with JSON Merge Patch (RFC 7396): maps merge, lists and scalars
//!    replace, `null` deletes;
//! 4. apply `--set a.b.c=VALUE` overrides (values parsed as YAML) the same way;
//! 5. deserialize into typed structs that reject unknown keys; errors carry the file,
//!    dotted key path and line of the layer that set the key.
//!
//! The resolved config prints as YAML and has a stable content hash (SHA-256 of the
//! canonical, key-sorted JSON).
//!
//! ```
//! use interplay_core::config::{Config, Override};
//! let mut cfg = Config::from_yaml_str("algo:\n  lr: 0.001\n", "inline.yaml").unwrap();
//! cfg.apply(&Override::parse("algo.lr=3e-4").unwrap());
//! assert_eq!(cfg.value()["algo"]["lr"], 3e-4);
//! ```

mod error;
mod merge;
mod moved;
mod node;
mod overrides;
mod params;

use std::fmt;
use std::path::{Path, PathBuf};

use crate::io::read_to_string_limited;
use serde::de::DeserializeOwned;
use serde_json::Value;
use sha2::{Digest, Sha256};

pub use error::{ConfigError, SchemaOrigin};
pub use moved::{MovedKey, OldNameUse};
pub use overrides::Override;
pub use params::{ParamError, parse_params};

use merge::{Provenance, merge_patch};
use node::parse_yaml;

/// The key that composes files.
const EXTENDS: &str = "extends";

/// The largest config file read (1 MiB; base.yaml, which documents every key, is ~30 KiB).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Where a key's value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// Set in a file, at a line.
    File {
        /// The file, as it was named when loading.
        file: PathBuf,
        /// 1-based line of the key.
        line: u32,
    },
    /// Set by a `--set` override.
    Override(String),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File { file, line } => write!(f, "{}:{line}", file.display()),
            Origin::Override(text) => write!(f, "--set {text}"),
        }
    }
}

/// A resolved, layered configuration: the merged value and where each key came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    value: Value,
    provenance: Provenance,
    source: PathBuf,
    /// Sections of the schema that moved (see [`MovedKey`]).
    moved: &'static [MovedKey],
    /// Where an old name of a moved section was used.
    old_names: Vec<OldNameUse>,
}

impl Config {
    /// Loads a YAML file and everything it `extends`.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        Self::load_with_moved_keys(path, &[] as &[&str], &[])
    }

    /// Loads a file, then applies `--set` overrides given as `KEY.PATH=VALUE` texts.
    pub fn load_with_overrides(
        path: impl AsRef<Path>,
        overrides: &[impl AsRef<str>],
    ) -> Result<Self, ConfigError> {
        Self::load_with_moved_keys(path, overrides, &[])
    }

    /// [`Config::load_with_overrides`] for a schema whose `moved` sections may still be
    /// written under their old names, in any layer or override.
    pub fn load_with_moved_keys(
        path: impl AsRef<Path>,
        overrides: &[impl AsRef<str>],
        moved: &'static [MovedKey],
    ) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let mut stack = Vec::new();
        let mut old_names = Vec::new();
        let (value, provenance) = load_layered(path, &mut stack, moved, &mut old_names)?;
        let mut cfg = Self {
            value,
            provenance,
            source: path.to_owned(),
            moved,
            old_names,
        };
        for text in overrides {
            cfg.try_apply(&Override::parse(text.as_ref())?)?;
        }
        Ok(cfg)
    }

    /// Parses a YAML text that has no `extends:` (relative paths need a file).
    pub fn from_yaml_str(text: &str, name: impl Into<PathBuf>) -> Result<Self, ConfigError> {
        Self::from_yaml_str_with_moved_keys(text, name, &[])
    }

    /// [`Config::from_yaml_str`] for a schema with `moved` sections.
    pub fn from_yaml_str_with_moved_keys(
        text: &str,
        name: impl Into<PathBuf>,
        moved: &'static [MovedKey],
    ) -> Result<Self, ConfigError> {
        let name = name.into();
        let (mut value, mut provenance) = parse_layer(text, &name)?;
        if value.get(EXTENDS).is_some() {
            let line = line_of(&provenance, EXTENDS);
            return Err(ConfigError::ExtendsType { path: name, line });
        }
        let mut old_names = Vec::new();
        moved::move_layer(&mut value, &mut provenance, moved, &mut old_names)?;
        Ok(Self {
            value,
            provenance,
            source: name,
            moved,
            old_names,
        })
    }

    /// Where a file or an override used the old name of a moved section (callers warn).
    pub fn old_names(&self) -> &[OldNameUse] {
        &self.old_names
    }

    /// [`Config::apply`] for overrides a user typed: one that would replace a section with a
    /// value (`--set run=3`) or a value with a section (`--set run.seeds.x=1`) is an error
    /// rather than a silent change of the config's shape. `null` may replace or be replaced
    /// by anything.
    pub fn try_apply(&mut self, o: &Override) -> Result<(), ConfigError> {
        let moved = self.moved_override(o);
        let o = moved.as_ref().unwrap_or(o);
        let mut node = &self.value;
        let mut prefix = String::new();
        for key in o.path.split('.') {
            prefix = node::join_path(&prefix, key);
            let Some(next) = node.as_object().and_then(|m| m.get(key)) else {
                break;
            };
            let last = prefix == o.path;
            let replaced = match (next, last) {
                (Value::Null, _) => None,
                // A value on the way to the key: the override would turn it into a section.
                (v, false) if !v.is_object() => Some("a value with a section"),
                (Value::Object(_), true) if !(o.value.is_object() || o.value.is_null()) => {
                    Some("a section with a value")
                }
                (v, true) if !v.is_object() && o.value.is_object() => {
                    Some("a value with a section")
                }
                _ => None,
            };
            if let Some(what) = replaced {
                let at = self
                    .origin(&prefix)
                    .map_or_else(String::new, |origin| format!(" (set at {origin})"));
                return Err(ConfigError::BadOverride {
                    text: o.text.clone(),
                    reason: format!("`{prefix}` would replace {what}{at}"),
                });
            }
            node = next;
        }
        self.apply(o);
        Ok(())
    }

    /// Applies one `--set` override (merge-patch semantics: `null` deletes).
    pub fn apply(&mut self, o: &Override) {
        let moved = self.moved_override(o);
        let o = moved.as_ref().unwrap_or(o);
        let patch = o.as_patch();
        let mut patch_prov = Provenance::new();
        let mut prefix = String::new();
        for key in o.path.split('.') {
            prefix = node::join_path(&prefix, key);
            patch_prov.insert(prefix.clone(), Origin::Override(o.text.clone()));
        }
        let deep = subkeys(&o.value, &o.path);
        for key in deep {
            patch_prov.insert(key, Origin::Override(o.text.clone()));
        }
        merge_patch(
            &mut self.value,
            &mut self.provenance,
            "",
            patch,
            &patch_prov,
        );
    }

    /// The override at the new name of a moved section, if it used an old one (noted).
    fn moved_override(&mut self, o: &Override) -> Option<Override> {
        let (path, m) = moved::moved_path(&o.path, self.moved)?;
        let use_ = OldNameUse {
            moved: m,
            origin: Some(Origin::Override(o.text.clone())),
        };
        if !self.old_names.contains(&use_) {
            self.old_names.push(use_);
        }
        Some(Override { path, ..o.clone() })
    }

    /// The merged value.
    pub fn value(&self) -> &Value {
        &self.value
    }

    /// The top-level file this config was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Where the value at a dotted key path was set, if it exists.
    pub fn origin(&self, key_path: &str) -> Option<&Origin> {
        self.provenance.get(key_path)
    }

    /// Where a value named in an error sits: under the deepest existing ancestor of
    /// `key_path` (itself included), the entry whose value is the string `value`, else that
    /// ancestor itself. For checks made after typing, which know a key path and a name but
    /// not the list index (`feet` and `left_ankle_link` → `feet.1`).
    pub fn locate(&self, key_path: &str, value: &str) -> Option<&Origin> {
        let mut prefix = key_path;
        while !self.provenance.contains_key(prefix) {
            prefix = prefix.rsplit_once('.')?.0;
        }
        let under = format!("{prefix}.");
        let pointer = |path: &str| format!("/{}", path.replace('.', "/"));
        self.provenance
            .iter()
            .filter(|(path, _)| *path == prefix || path.starts_with(&under))
            .filter(|(path, _)| {
                self.value.pointer(&pointer(path)).and_then(Value::as_str) == Some(value)
            })
            .map(|(_, origin)| origin)
            .min_by_key(|origin| match origin {
                Origin::File { line, .. } => *line,
                Origin::Override(_) => u32::MAX,
            })
            .or_else(|| self.provenance.get(prefix))
    }

    /// Deserializes into a typed schema; errors name file, key path and line.
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, ConfigError> {
        serde_path_to_error::deserialize(&self.value).map_err(|e| self.schema_error(e))
    }

    /// The resolved config as YAML text (keys in the order the layers gave them).
    pub fn to_yaml(&self) -> String {
        serde_saphyr::to_string(&self.value).unwrap_or_else(|e| format!("# cannot print: {e}\n"))
    }

    /// Stable content hash: SHA-256 (hex) of the key-sorted, compact JSON, taken with every
    /// moved section at its old place (so a config hashes the same before and after a move).
    pub fn hash(&self) -> String {
        if self.moved.is_empty() {
            content_hash(&self.value)
        } else {
            content_hash(&moved::with_old_layout(&self.value, self.moved))
        }
    }

    fn schema_error(&self, e: serde_path_to_error::Error<serde_json::Error>) -> ConfigError {
        let (key_path, message) = params::located(&e);
        let origin = self.nearest_origin(&key_path).cloned().map_or_else(
            || SchemaOrigin::File(self.source.clone()),
            SchemaOrigin::Known,
        );
        ConfigError::Schema {
            origin,
            key_path: if key_path.is_empty() {
                ".".into()
            } else {
                key_path
            },
            message,
        }
    }

    /// The origin of the key, or of its nearest ancestor that has one. A list item may be
    /// written `a.b[3]` or, as provenance stores it, `a.b.3`.
    pub fn nearest_origin(&self, key_path: &str) -> Option<&Origin> {
        let dotted = key_path.replace('[', ".").replace(']', "");
        let mut path = dotted.as_str();
        loop {
            if let Some(o) = self.provenance.get(path) {
                return Some(o);
            }
            path = path.rsplit_once('.')?.0;
        }
    }
}

/// SHA-256 (hex) of a value's canonical JSON: object keys sorted, no whitespace.
pub fn content_hash(value: &Value) -> String {
    let mut text = String::new();
    write_canonical(value, &mut text);
    let digest = Sha256::digest(text.as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

fn write_canonical(value: &Value, out: &mut String) {
    match value {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, key) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(key.clone()).to_string());
                out.push(':');
                write_canonical(&map[key], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_canonical(item, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

/// All key paths below `path` inside `value` (for override provenance).
fn subkeys(value: &Value, path: &str) -> Vec<String> {
    let mut out = Vec::new();
    let children: Vec<(String, &Value)> = match value {
        Value::Object(m) => m.iter().map(|(k, v)| (k.clone(), v)).collect(),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, v)| (i.to_string(), v))
            .collect(),
        _ => return out,
    };
    for (key, child) in children {
        let child_path = node::join_path(path, &key);
        out.extend(subkeys(child, &child_path));
        out.push(child_path);
    }
    out
}

fn line_of(prov: &Provenance, key: &str) -> u32 {
    match prov.get(key) {
        Some(Origin::File { line, .. }) => *line,
        _ => 0,
    }
}

/// Parses one file's text into its value and provenance (no `extends` handling).
fn parse_layer(text: &str, path: &Path) -> Result<(Value, Provenance), ConfigError> {
    let parsed = parse_yaml(text).map_err(|e| ConfigError::Syntax {
        path: path.to_owned(),
        line: e.line,
        message: e.message,
    })?;
    let provenance = parsed
        .lines
        .into_iter()
        .map(|(k, line)| {
            let file = path.to_owned();
            (k, Origin::File { file, line })
        })
        .collect();
    let value = match parsed.value {
        Value::Null => Value::Object(Default::default()),
        Value::Object(map) => Value::Object(map),
        _ => {
            return Err(ConfigError::Syntax {
                path: path.to_owned(),
                line: Some(1),
                message: "a config file must be a mapping of keys to values".into(),
            });
        }
    };
    Ok((value, provenance))
}

/// Loads `path`, resolving its `extends:` chain; `stack` holds the files being loaded.
fn load_layered(
    path: &Path,
    stack: &mut Vec<PathBuf>,
    moved: &[MovedKey],
    old_names: &mut Vec<OldNameUse>,
) -> Result<(Value, Provenance), ConfigError> {
    let text =
        read_to_string_limited(path, MAX_CONFIG_BYTES).map_err(|source| ConfigError::Io {
            path: path.to_owned(),
            source,
        })?;
    let (mut own, mut own_prov) = parse_layer(&text, path)?;
    let parents = extends_targets(&mut own, &own_prov, path)?;
    moved::move_layer(&mut own, &mut own_prov, moved, old_names)?;
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned());
    stack.push(canonical);
    let mut value = Value::Object(Default::default());
    let mut prov = Provenance::new();
    for (target, line) in parents {
        let resolved = path.parent().unwrap_or(Path::new(".")).join(&target);
        let Ok(key) = std::fs::canonicalize(&resolved) else {
            return Err(ConfigError::ExtendsMissing {
                path: path.to_owned(),
                line,
                target,
                resolved,
            });
        };
        if let Some(start) = stack.iter().position(|p| *p == key) {
            let mut chain = stack[start..].to_vec();
            chain.push(key);
            return Err(ConfigError::ExtendsCycle {
                path: path.to_owned(),
                line,
                chain,
            });
        }
        let (parent, parent_prov) = load_layered(&resolved, stack, moved, old_names)?;
        merge_patch(&mut value, &mut prov, "", parent, &parent_prov);
    }
    stack.pop();
    merge_patch(&mut value, &mut prov, "", own, &own_prov);
    Ok((value, prov))
}

/// Removes `extends` from a layer and returns its targets with their lines.
fn extends_targets(
    own: &mut Value,
    prov: &Provenance,
    path: &Path,
) -> Result<Vec<(String, u32)>, ConfigError> {
    let Some(entry) = own.as_object_mut().and_then(|m| m.remove(EXTENDS)) else {
        return Ok(Vec::new());
    };
    let line = line_of(prov, EXTENDS);
    let bad = || ConfigError::ExtendsType {
        path: path.to_owned(),
        line,
    };
    match entry {
        Value::String(s) => Ok(vec![(s, line)]),
        Value::Array(items) => items
            .into_iter()
            .enumerate()
            .map(|(i, item)| match item {
                Value::String(s) => Ok((s, line_of(prov, &format!("{EXTENDS}.{i}")))),
                _ => Err(bad()),
            })
            .collect(),
        Value::Null => Ok(Vec::new()),
        _ => Err(bad()),
    }
}

#[cfg(test)]
mod tests;
