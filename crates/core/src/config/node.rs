//! Parsing one YAML file into a JSON value plus a map of where each key was set.
//!
//! serde-saphyr gives us line numbers through `Spanned<T>`; we deserialize every
//! node as `Spanned<Node>` and flatten the tree into a `serde_json::Value` and a
//! provenance map `dotted.key.path -> line`.

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;
use serde::de::{self, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Number, Value};
use serde_saphyr::Spanned;

/// One YAML node with its children carrying their own source spans.
#[derive(Debug)]
enum Node {
    Null,
    Bool(bool),
    Int(i64),
    UInt(u64),
    Float(f64),
    Str(String),
    Seq(Vec<Spanned<Node>>),
    Map(Vec<(Spanned<Key>, Spanned<Node>)>),
}

/// A mapping key; YAML allows scalars of any type as keys, configs use them as text.
#[derive(Debug)]
struct Key(String);

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

struct NodeVisitor;

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = Node;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any YAML value")
    }
    fn visit_unit<E>(self) -> Result<Node, E> {
        Ok(Node::Null)
    }
    fn visit_none<E>(self) -> Result<Node, E> {
        Ok(Node::Null)
    }
    fn visit_some<D: de::Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        Node::deserialize(d)
    }
    fn visit_bool<E>(self, v: bool) -> Result<Node, E> {
        Ok(Node::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Node, E> {
        Ok(Node::Int(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Node, E> {
        Ok(Node::UInt(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Node, E> {
        Ok(Node::Float(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Node, E> {
        Ok(Node::Str(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Node, E> {
        Ok(Node::Str(v))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<Spanned<Node>>()? {
            items.push(item);
        }
        Ok(Node::Seq(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let mut entries = Vec::new();
        while let Some(entry) = map.next_entry::<Spanned<Key>, Spanned<Node>>()? {
            entries.push(entry);
        }
        Ok(Node::Map(entries))
    }
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match Node::deserialize(d)? {
            Node::Str(s) => Ok(Key(s)),
            Node::Int(i) => Ok(Key(i.to_string())),
            Node::UInt(u) => Ok(Key(u.to_string())),
            Node::Bool(b) => Ok(Key(b.to_string())),
            Node::Float(x) => Ok(Key(x.to_string())),
            Node::Null => Ok(Key("null".into())),
            Node::Seq(_) | Node::Map(_) => Err(de::Error::custom(
                "mapping keys must be scalars (text or numbers)",
            )),
        }
    }
}

/// A parsed YAML document: its value and the line of every key path it sets.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ParsedYaml {
    pub value: Value,
    pub lines: BTreeMap<String, u32>,
}

/// Why a YAML text could not be parsed: message and (when known) line.
#[derive(Debug)]
pub(crate) struct YamlSyntaxError {
    pub message: String,
    pub line: Option<u32>,
}

/// Parses a YAML text (one document) into a value and a key-path → line map.
pub(crate) fn parse_yaml(text: &str) -> Result<ParsedYaml, YamlSyntaxError> {
    let options = serde_saphyr::options! {
        duplicate_keys: serde_saphyr::DuplicateKeyPolicy::Error,
        strict_booleans: true,
    };
    if text.trim().is_empty() {
        return Ok(ParsedYaml {
            value: Value::Null,
            lines: BTreeMap::new(),
        });
    }
    let root: Spanned<Node> =
        serde_saphyr::from_str_with_options(text, options).map_err(|e| YamlSyntaxError {
            line: e.location().map(|l| l.line() as u32).filter(|&l| l > 0),
            message: first_line(&e.to_string()),
        })?;
    let mut lines = BTreeMap::new();
    let value = flatten(root.value, "", &mut lines)?;
    Ok(ParsedYaml { value, lines })
}

fn first_line(message: &str) -> String {
    message.lines().next().unwrap_or(message).trim().to_owned()
}

/// Joins a parent key path and a child key with a dot.
pub(crate) fn join_path(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_owned()
    } else {
        format!("{parent}.{key}")
    }
}

fn flatten(
    node: Node,
    path: &str,
    lines: &mut BTreeMap<String, u32>,
) -> Result<Value, YamlSyntaxError> {
    Ok(match node {
        Node::Null => Value::Null,
        Node::Bool(b) => Value::Bool(b),
        Node::Int(i) => Value::Number(i.into()),
        Node::UInt(u) => Value::Number(u.into()),
        Node::Float(x) => match Number::from_f64(x) {
            Some(n) => Value::Number(n),
            None => {
                return Err(YamlSyntaxError {
                    message: format!("`{path}`: non-finite number {x} is not allowed in configs"),
                    line: None,
                });
            }
        },
        Node::Str(s) => Value::String(s),
        Node::Seq(items) => {
            let mut out = Vec::with_capacity(items.len());
            for (i, item) in items.into_iter().enumerate() {
                let child = join_path(path, &i.to_string());
                lines.insert(child.clone(), item.referenced.line() as u32);
                out.push(flatten(item.value, &child, lines)?);
            }
            Value::Array(out)
        }
        Node::Map(entries) => {
            let mut out = Map::new();
            for (key, item) in entries {
                let child = join_path(path, &key.value.0);
                lines.insert(child.clone(), key.referenced.line() as u32);
                let value = flatten(item.value, &child, lines)?;
                out.insert(key.value.0, value);
            }
            Value::Object(out)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn values_and_key_lines() {
        let text = "name: demo\nenv:\n  rewards:\n    body_pos:\n      weight: 1.5\n  list: [1, 2]\nflag: true\nnothing: null\n";
        let parsed = parse_yaml(text).expect("parses");
        assert_eq!(
            parsed.value,
            json!({"name": "demo", "env": {"rewards": {"body_pos": {"weight": 1.5}}, "list": [1, 2]}, "flag": true, "nothing": null})
        );
        assert_eq!(parsed.lines["name"], 1);
        assert_eq!(parsed.lines["env"], 2);
        assert_eq!(parsed.lines["env.rewards.body_pos"], 4);
        assert_eq!(parsed.lines["env.rewards.body_pos.weight"], 5);
        assert_eq!(parsed.lines["env.list.1"], 6);
        assert_eq!(parsed.lines["nothing"], 8);
    }

    #[test]
    fn anchors_and_merge_keys_resolve() {
        let text = "base: &b\n  a: 1\n  b: 2\nderived:\n  <<: *b\n  b: 3\n";
        let parsed = parse_yaml(text).expect("parses");
        assert_eq!(parsed.value["derived"], json!({"a": 1, "b": 3}));
    }

    #[test]
    fn duplicate_keys_are_errors_with_line() {
        let err = parse_yaml("a: 1\nb: 2\na: 3\n").expect_err("duplicate");
        assert!(
            err.message.to_lowercase().contains("duplicate"),
            "{}",
            err.message
        );
        assert_eq!(err.line, Some(3));
    }

    #[test]
    fn syntax_error_has_line() {
        let err = parse_yaml("a: 1\nb: [1, 2\nc: 3\n").expect_err("bad yaml");
        assert!(err.line.is_some());
    }

    #[test]
    fn yaml_1_1_booleans_stay_strings() {
        let parsed = parse_yaml("y: on\nn: yes\nt: true\n").expect("parses");
        assert_eq!(parsed.value, json!({"y": "on", "n": "yes", "t": true}));
    }

    #[test]
    fn empty_text_is_null() {
        assert_eq!(parse_yaml("  \n").expect("empty").value, Value::Null);
    }
}
