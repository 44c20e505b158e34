//! Errors of settings that a plugin parses itself: a reward term's parameters, a learner's
//! `learner.<name>` section. The plugin knows the key within its section; the caller knows
//! where the section is, so together they point at the parameter's own line.

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::node::join_path;

/// Why a plugin's settings were refused: the key within the section, when one is to blame,
/// and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError {
    /// Dotted key below the section (`sigma`, `network.hidden`); `None` for the section as a
    /// whole.
    pub key: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl ParamError {
    /// An error at the section's key `key`.
    pub fn at(key: impl Into<String>, message: impl Into<String>) -> Self {
        ParamError {
            key: Some(key.into()),
            message: message.into(),
        }
    }

    /// An error about the section as a whole.
    pub fn whole(message: impl Into<String>) -> Self {
        ParamError {
            key: None,
            message: message.into(),
        }
    }

    /// The full key path of the error in a config whose section sits at `section`.
    pub fn key_path(&self, section: &str) -> String {
        match &self.key {
            Some(k) => join_path(section, k),
            None => section.to_owned(),
        }
    }
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.key {
            Some(k) => write!(f, "{k}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for ParamError {}

/// A section parsed into its typed struct (use `#[serde(deny_unknown_fields)]` so a misspelt
/// key is refused); the error names the key at fault.
pub fn parse_params<P: DeserializeOwned>(section: &Value) -> Result<P, ParamError> {
    serde_path_to_error::deserialize(section).map_err(|e| {
        let (key, message) = located(&e);
        ParamError {
            key: (!key.is_empty()).then_some(key),
            message,
        }
    })
}

/// The key path a deserialization error is at (empty: the root) and its message. An unknown
/// key is blamed on itself, not on the map that holds it.
pub(crate) fn located(e: &serde_path_to_error::Error<serde_json::Error>) -> (String, String) {
    let message = e.inner().to_string();
    let mut key = e.path().to_string();
    if key == "." {
        key.clear();
    }
    if let Some(field) = backticked_after(&message, "unknown field ")
        && key.rsplit('.').next() != Some(field)
    {
        key = join_path(&key, field);
    }
    (key, message)
}

/// The text between backticks right after `prefix` in `message`.
pub(crate) fn backticked_after<'a>(message: &'a str, prefix: &str) -> Option<&'a str> {
    let rest = message.split_once(prefix)?.1.strip_prefix('`')?;
    Some(rest.split_once('`')?.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct P {
        #[allow(dead_code)]
        sigma: f64,
        #[allow(dead_code)]
        #[serde(default)]
        inner: Option<Inner>,
    }
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        #[allow(dead_code)]
        steps: u32,
    }

    #[test]
    fn errors_name_the_key_at_fault() {
        let e = parse_params::<P>(&serde_json::json!({"sigma": "x"})).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("sigma"));
        assert_eq!(e.key_path("env.rewards.pos"), "env.rewards.pos.sigma");
        let e = parse_params::<P>(&serde_json::json!({"sigma": 1.0, "sigmaa": 2.0})).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("sigmaa"), "{e}");
        let e = parse_params::<P>(&serde_json::json!({"sigma": 1.0, "inner": {"steps": -1}}))
            .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("inner.steps"));
        let e = parse_params::<P>(&serde_json::json!("text")).unwrap_err();
        assert_eq!(e.key, None);
        assert_eq!(e.key_path("learner.x"), "learner.x");
        assert_eq!(ParamError::at("k", "bad").to_string(), "k: bad");
    }
}
