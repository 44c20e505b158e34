//! Keys that moved to a new place in a schema.
//!
//! A file (or a `--set` override) may still use a key's old name: each layer's old section is
//! moved to the new place as the layer is read, before layers merge, so precedence is the
//! same whichever name a layer used. The use is noted (the caller warns), and hashes are taken
//! with the section back at its old place, so moving a key changes no published hash.

use serde_json::{Map, Value};

use super::merge::Provenance;
use super::{ConfigError, Origin};

/// A section that moved: `old` is still read, as `new`. Both are dotted key paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MovedKey {
    /// Where the section was.
    pub old: &'static str,
    /// Where it is now.
    pub new: &'static str,
}

/// One use of an old name: which move, and where the old name was written.
#[derive(Debug, Clone, PartialEq)]
pub struct OldNameUse {
    /// The move.
    pub moved: MovedKey,
    /// The file and line, or the override, that used the old name.
    pub origin: Option<Origin>,
}

/// Moves every old section of one layer to its new place, with its provenance.
pub(super) fn move_layer(
    value: &mut Value,
    prov: &mut Provenance,
    moved: &[MovedKey],
    used: &mut Vec<OldNameUse>,
) -> Result<(), ConfigError> {
    for m in moved {
        let Some(section) = take(value, m.old) else {
            continue;
        };
        let origin = prov.get(m.old).cloned();
        // Both names in one layer (or a parent of the new place that is not a map): which
        // one was meant is not for us to guess.
        if get(value, m.new).is_some() || !put(value, m.new, section) {
            return Err(ConfigError::MovedTwice {
                old: m.old.into(),
                new: m.new.into(),
                origin: origin.map_or_else(|| "a config layer".into(), |o| o.to_string()),
            });
        }
        let under: Vec<String> = prov.keys().filter(|k| within(k, m.old)).cloned().collect();
        for key in under {
            if let Some(o) = prov.remove(&key) {
                prov.insert(format!("{}{}", m.new, &key[m.old.len()..]), o);
            }
        }
        // The new section's parents exist in this layer now: they were set where the old
        // name was.
        if let Some(o) = &origin {
            let mut parent = m.new;
            while let Some((p, _)) = parent.rsplit_once('.') {
                prov.entry(p.to_owned()).or_insert_with(|| o.clone());
                parent = p;
            }
        }
        used.push(OldNameUse { moved: *m, origin });
    }
    Ok(())
}

/// The override key path with an old name replaced by its new one (and whether it was).
pub(super) fn moved_path(path: &str, moved: &[MovedKey]) -> Option<(String, MovedKey)> {
    moved
        .iter()
        .find(|m| within(path, m.old))
        .map(|m| (format!("{}{}", m.new, &path[m.old.len()..]), *m))
}

/// `value` with every moved section put back at its old place (for hashing).
pub(super) fn with_old_layout(value: &Value, moved: &[MovedKey]) -> Value {
    let mut v = value.clone();
    for m in moved {
        if let Some(section) = take(&mut v, m.new) {
            prune_empty_parents(&mut v, m.new);
            put(&mut v, m.old, section);
        }
    }
    v
}

fn within(key: &str, path: &str) -> bool {
    key == path || key.strip_prefix(path).is_some_and(|r| r.starts_with('.'))
}

fn get<'a>(value: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.')
        .try_fold(value, |v, k| v.as_object()?.get(k))
}

fn take(value: &mut Value, path: &str) -> Option<Value> {
    let (parent, last) = match path.rsplit_once('.') {
        Some((p, l)) => (p, l),
        None => ("", path),
    };
    let mut node = value;
    if !parent.is_empty() {
        for k in parent.split('.') {
            node = node.as_object_mut()?.get_mut(k)?;
        }
    }
    node.as_object_mut()?.shift_remove(last)
}

/// Inserts `section` at `path`, creating parent maps; false when a parent is not a map.
fn put(value: &mut Value, path: &str, section: Value) -> bool {
    let mut node = value;
    let mut keys = path.split('.').peekable();
    while let Some(k) = keys.next() {
        let Some(map) = node.as_object_mut() else {
            return false;
        };
        if keys.peek().is_none() {
            map.insert(k.to_owned(), section);
            return true;
        }
        node = map
            .entry(k.to_owned())
            .or_insert_with(|| Value::Object(Map::new()));
    }
    false
}

fn prune_empty_parents(value: &mut Value, path: &str) {
    let mut parent = path;
    while let Some((p, _)) = parent.rsplit_once('.') {
        if get(value, p)
            .and_then(Value::as_object)
            .is_some_and(Map::is_empty)
        {
            take(value, p);
        }
        parent = p;
    }
}
