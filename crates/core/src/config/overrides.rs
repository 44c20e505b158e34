//! `--set a.b.c=value` overrides, each value parsed as YAML.

use serde_json::Value;

use super::ConfigError;
use super::node::parse_yaml;

/// One parsed `--set` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key path, e.g. `learner.ppo.learning_rate`.
    pub path: String,
    /// The value; `null` deletes the key, as in the merge rules.
    pub value: Value,
    /// The original text, for error messages and provenance.
    pub text: String,
}

impl Override {
    /// Parses `a.b.c=value`; the value is YAML (`1e-3`, `true`, `[1, 2]`, `{std: 0.5}`).
    pub fn parse(text: &str) -> Result<Self, ConfigError> {
        let bad = |reason: &str| ConfigError::BadOverride {
            text: text.to_owned(),
            reason: reason.to_owned(),
        };
        let (path, raw) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY.PATH=VALUE"))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(str::is_empty) {
            return Err(bad(
                "the key path must be dot-separated names, e.g. learner.ppo.learning_rate",
            ));
        }
        // `key=` would parse as null and silently delete the key.
        if raw.trim().is_empty() {
            return Err(bad("empty value (write `null` to delete a key)"));
        }
        let value = parse_yaml(raw)
            .map_err(|e| bad(&format!("value is not valid YAML: {}", e.message)))?
            .value;
        Ok(Self {
            path: path.to_owned(),
            value,
            text: text.to_owned(),
        })
    }

    /// The override as a merge patch: `{a: {b: {c: value}}}`.
    pub(crate) fn as_patch(&self) -> Value {
        self.path
            .rsplit('.')
            .fold(self.value.clone(), |inner, key| {
                Value::Object([(key.to_owned(), inner)].into_iter().collect())
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn parses_scalars_lists_and_maps() {
        assert_eq!(Override::parse("a.b=1e-3").expect("ok").value, json!(1e-3));
        assert_eq!(Override::parse("a=true").expect("ok").value, json!(true));
        assert_eq!(
            Override::parse("a=[1, 2]").expect("ok").value,
            json!([1, 2])
        );
        assert_eq!(
            Override::parse("a={std: 0.5}").expect("ok").value,
            json!({"std": 0.5})
        );
        assert_eq!(
            Override::parse("a=hello").expect("ok").value,
            json!("hello")
        );
        assert_eq!(Override::parse("a=null").expect("ok").value, Value::Null);
    }

    #[test]
    fn patch_nests_the_path() {
        let o = Override::parse("env.rewards.pos.weight=2").expect("ok");
        assert_eq!(
            o.as_patch(),
            json!({"env": {"rewards": {"pos": {"weight": 2}}}})
        );
    }

    #[test]
    fn rejects_malformed() {
        for text in ["novalue", "=3", "a..b=1", ".a=1", "a=[1,", "a=", "a=  "] {
            let err = Override::parse(text).expect_err(text);
            assert!(err.to_string().contains(text), "{err}");
        }
    }
}
