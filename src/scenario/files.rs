//! Scenario files: TOML text read into an input table, and a scenario written as TOML.

use std::string::{String, ToString};

use serde_json::Value;

use super::overrides::to_value;
use super::{Input, ParameterError, Scenario};

fn from_toml_value(v: toml::Value) -> Input {
    match v {
        toml::Value::String(s) => Input::Str(s),
        toml::Value::Integer(i) => Input::Int(i.into()),
        toml::Value::Float(x) => Input::Float(x),
        toml::Value::Boolean(b) => Input::Bool(b),
        toml::Value::Datetime(d) => Input::Unsupported(std::format!("a date {d}")),
        toml::Value::Array(a) => Input::List(a.into_iter().map(from_toml_value).collect()),
        toml::Value::Table(t) => Input::Map(
            t.into_iter()
                .map(|(k, v)| (k, from_toml_value(v)))
                .collect(),
        ),
    }
}

/// TOML text as an input table.
pub(super) fn parse_toml(text: &str) -> Result<Input, ParameterError> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| ParameterError {
        field: String::new(),
        value: None,
        expected: std::format!("valid TOML ({})", toml_words(e.to_string().trim_end())),
    })?;
    Ok(from_toml_value(toml::Value::Table(table)))
}

/// A scenario's value without its `Null`s (TOML has none: a missing key is `None`).
fn strip_nulls(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|_, x| !x.is_null());
            m.values_mut().for_each(strip_nulls);
        }
        Value::Array(a) => a.iter_mut().for_each(strip_nulls),
        _ => {}
    }
}

pub(super) fn write_toml(
    s: &Scenario,
    extra: &[(String, Input)],
) -> Result<String, ParameterError> {
    let mut v = s.to_value();
    if let Value::Object(m) = &mut v {
        for (k, x) in extra {
            m.insert(k.clone(), to_value(x, k)?);
        }
    }
    strip_nulls(&mut v);
    toml::to_string(&v).map_err(|e| ParameterError {
        field: String::new(),
        value: None,
        expected: std::format!("a value TOML can hold ({e})"),
    })
}

/// The toml crate's message in the user's words: an integer beyond 64 bits is said to be so,
/// not a type error of its parser's ("as i128, expected any valid TOML value").
fn toml_words(message: &str) -> String {
    message
        .lines()
        .map(|line| {
            if line.contains("as i128, expected any valid TOML value") {
                String::from("an integer beyond the 64 bits TOML allows")
            } else if line.trim() == "u64 value was too large" {
                // TOML's integers are signed 64-bit: up to 2**63 − 1 (a seed's range too).
                String::from("an integer beyond TOML's range, ±(2**63 − 1)")
            } else {
                String::from(line)
            }
        })
        .collect::<std::vec::Vec<_>>()
        .join("\n")
}
