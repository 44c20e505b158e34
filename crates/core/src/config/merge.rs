//! JSON Merge Patch (RFC 7396) that also carries key provenance.
//!
//! Maps merge deeply, scalars and lists replace, and `null` deletes. Every key
//! path in the result remembers which layer set it, so errors can name the file
//! and line even after layering.

use std::collections::BTreeMap;

use serde_json::Value;

use super::Origin;
use super::node::join_path;

/// Key path → where its value was set.
pub(crate) type Provenance = BTreeMap<String, Origin>;

/// Applies `patch` to `target` at key path `path` (RFC 7396), updating provenance.
pub(crate) fn merge_patch(
    target: &mut Value,
    prov: &mut Provenance,
    path: &str,
    patch: Value,
    patch_prov: &Provenance,
) {
    let Value::Object(patch_map) = patch else {
        replace(target, prov, path, patch, patch_prov);
        return;
    };
    if !target.is_object() {
        *target = Value::Object(Default::default());
        remove_subtree(prov, path);
    }
    copy_origin(prov, path, patch_prov);
    let Value::Object(target_map) = target else {
        return;
    };
    for (key, value) in patch_map {
        let child = join_path(path, &key);
        if value.is_null() {
            target_map.remove(&key);
            remove_subtree(prov, &child);
        } else {
            let slot = target_map.entry(key).or_insert(Value::Null);
            merge_patch(slot, prov, &child, value, patch_prov);
        }
    }
}

fn replace(target: &mut Value, prov: &mut Provenance, path: &str, new: Value, src: &Provenance) {
    *target = new;
    remove_subtree(prov, path);
    for (key, origin) in subtree(src, path) {
        prov.insert(key.clone(), origin.clone());
    }
}

fn copy_origin(prov: &mut Provenance, path: &str, src: &Provenance) {
    if let Some(origin) = src.get(path) {
        prov.insert(path.to_owned(), origin.clone());
    }
}

/// Entries of `prov` at `path` or below it.
fn subtree<'a>(
    prov: &'a Provenance,
    path: &'a str,
) -> impl Iterator<Item = (&'a String, &'a Origin)> {
    prov.range(path.to_owned()..)
        .take_while(move |(k, _)| k.starts_with(path))
        .filter(move |(k, _)| is_within(k, path))
}

fn is_within(key: &str, path: &str) -> bool {
    path.is_empty() || key == path || key.strip_prefix(path).is_some_and(|r| r.starts_with('.'))
}

pub(crate) fn remove_subtree(prov: &mut Provenance, path: &str) {
    let doomed: Vec<String> = subtree(prov, path).map(|(k, _)| k.clone()).collect();
    for key in doomed {
        prov.remove(&key);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use serde_json::json;

    fn origin(file: &str, line: u32) -> Origin {
        Origin::File {
            file: file.into(),
            line,
        }
    }

    fn merged(base: Value, patch: Value) -> Value {
        let mut target = base;
        merge_patch(
            &mut target,
            &mut Provenance::new(),
            "",
            patch,
            &Provenance::new(),
        );
        target
    }

    #[test]
    fn maps_merge_lists_replace_null_deletes() {
        let base = json!({"env": {"rewards": {"a": {"w": 1}, "b": {"w": 2}}, "obs": [1, 2, 3]}});
        let patch = json!({"env": {"rewards": {"a": {"std": 0.5}, "b": null}, "obs": [9]}});
        assert_eq!(
            merged(base, patch),
            json!({"env": {"rewards": {"a": {"w": 1, "std": 0.5}}, "obs": [9]}})
        );
    }

    #[test]
    fn provenance_follows_the_layer_that_set_each_key() {
        let mut target = json!({"a": {"x": 1, "y": 2}, "l": [1, 2]});
        let mut prov = Provenance::from([
            ("a".into(), origin("base", 1)),
            ("a.x".into(), origin("base", 2)),
            ("a.y".into(), origin("base", 3)),
            ("l".into(), origin("base", 4)),
            ("l.0".into(), origin("base", 4)),
            ("l.1".into(), origin("base", 4)),
        ]);
        let patch = json!({"a": {"y": 5}, "l": [7]});
        let patch_prov = Provenance::from([
            ("a".into(), origin("over", 1)),
            ("a.y".into(), origin("over", 2)),
            ("l".into(), origin("over", 3)),
            ("l.0".into(), origin("over", 3)),
        ]);
        merge_patch(&mut target, &mut prov, "", patch, &patch_prov);
        assert_eq!(prov["a.x"], origin("base", 2));
        assert_eq!(prov["a.y"], origin("over", 2));
        assert_eq!(prov["l"], origin("over", 3));
        assert!(!prov.contains_key("l.1"), "replaced list drops old items");
    }

    #[test]
    fn prefix_sibling_keys_are_not_confused() {
        let mut prov = Provenance::from([
            ("ab".into(), origin("f", 1)),
            ("a".into(), origin("f", 2)),
            ("a.b".into(), origin("f", 3)),
        ]);
        remove_subtree(&mut prov, "a");
        assert_eq!(prov.keys().collect::<Vec<_>>(), vec!["ab"]);
    }

    fn json_value() -> impl Strategy<Value = Value> {
        let leaf = prop_oneof![
            Just(Value::Null),
            any::<bool>().prop_map(Value::Bool),
            (-5i64..5).prop_map(|i| json!(i)),
            "[a-c]{1,2}".prop_map(Value::String),
        ];
        leaf.prop_recursive(3, 24, 4, |inner| {
            prop_oneof![
                prop::collection::vec(inner.clone(), 0..3).prop_map(Value::Array),
                prop::collection::btree_map("[a-d]", inner, 0..4)
                    .prop_map(|m| Value::Object(m.into_iter().collect())),
            ]
        })
    }

    proptest! {
        /// Our merge agrees with the json-patch crate's RFC 7396 implementation.
        #[test]
        fn agrees_with_reference_rfc7396(base in json_value(), patch in json_value()) {
            let mut expected = base.clone();
            json_patch::merge(&mut expected, &patch);
            prop_assert_eq!(merged(base, patch), expected);
        }

        /// Applying the same patch twice changes nothing the second time.
        #[test]
        fn patch_is_idempotent(base in json_value(), patch in json_value()) {
            let once = merged(base, patch.clone());
            prop_assert_eq!(merged(once.clone(), patch), once);
        }

        /// Every non-null key of a map patch is present after merging, every null key absent.
        #[test]
        fn patch_keys_win(base in json_value(), patch in json_value()) {
            let out = merged(base, patch.clone());
            if let (Value::Object(p), Value::Object(o)) = (&patch, &out) {
                for (k, v) in p {
                    if v.is_null() { prop_assert!(!o.contains_key(k)); }
                    else if !v.is_object() { prop_assert_eq!(&o[k], v); }
                }
            }
        }
    }
}
