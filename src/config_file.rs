//! Experiment config files (`paper`, `safety`, `study`): a TOML or JSON file merged onto a
//! config's `Default`, so that a file sets only what it changes — whole sections and single
//! fields alike.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

/// Reads `path` (`.toml` or `.json`) and deep-merges it onto `T::default()`: tables key by key,
/// anything else (arrays included) replaced, and a table whose `kind` differs from the
/// default's replaced whole (its fields belong to the other kind). Not validated: the caller
/// validates the result.
pub(crate) fn read_onto_default<T: Default + Serialize + DeserializeOwned>(
    path: &Path,
) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let parse = |message: String| Error::Parse {
        path: path.to_path_buf(),
        message,
    };
    let file: toml::Value = match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => toml::from_str(&text).map_err(|e| parse(e.to_string()))?,
        // JSON merges as JSON: its `null` (an option's "none", which TOML cannot write) is
        // a value here.
        Some("json") => {
            let file: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| parse(e.to_string()))?;
            let mut merged = serde_json::to_value(T::default())
                .map_err(|e| parse(format!("cannot represent the defaults: {e}")))?;
            merge_json(&mut merged, file);
            return serde_json::from_value(merged).map_err(|e| parse(e.to_string()));
        }
        _ => {
            return Err(parse(
                "unknown format, use a .toml or .json file".to_string(),
            ));
        }
    };
    let mut merged = toml::Value::try_from(T::default())
        .map_err(|e| parse(format!("cannot represent the defaults: {e}")))?;
    merge(&mut merged, file);
    merged.try_into().map_err(|e| parse(e.to_string()))
}

/// [`merge`] for JSON values.
fn merge_json(base: &mut serde_json::Value, over: serde_json::Value) {
    use serde_json::Value;
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            if o.get("kind").is_some_and(|k| b.get("kind") != Some(k)) {
                *b = o;
                return;
            }
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge_json(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            if o.get("kind").is_some_and(|k| b.get("kind") != Some(k)) {
                *b = o;
                return;
            }
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}
