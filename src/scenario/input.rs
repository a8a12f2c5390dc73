//! The value of an input as the user gave it ([`Input`]: from Python, TOML or Rust), and its
//! conversion from the generic values serde reads a scenario from (the other way, with its
//! checks, is the override rules' `overrides::to_value`).

use core::fmt;
use std::string::String;
use std::vec::Vec;

use serde_json::Value;

/// A value as the user gave it: what a Python object, a TOML value or a Rust literal becomes
/// before it is read into a [`Scenario`](super::Scenario).
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    /// `None`: unsets an optional field.
    Null,
    /// A boolean.
    Bool(bool),
    /// A whole number.
    Int(i128),
    /// A floating-point number (non-finite ones are refused when read).
    Float(f64),
    /// A string.
    Str(String),
    /// A sequence.
    List(Vec<Input>),
    /// A table, in the order given.
    Map(Vec<(String, Input)>),
    /// Something no scenario field can hold, by its description (e.g. a Python `repr`).
    Unsupported(String),
}

impl Input {
    /// A table from `(key, value)` pairs.
    pub fn map<K: Into<String>>(entries: impl IntoIterator<Item = (K, Input)>) -> Self {
        Self::Map(entries.into_iter().map(|(k, v)| (k.into(), v)).collect())
    }
}

impl From<&str> for Input {
    fn from(s: &str) -> Self {
        Self::Str(String::from(s))
    }
}

impl From<&Value> for Input {
    fn from(v: &Value) -> Self {
        match v {
            Value::Null => Self::Null,
            Value::Bool(b) => Self::Bool(*b),
            Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
                (Some(i), _, _) => Self::Int(i.into()),
                (_, Some(u), _) => Self::Int(u.into()),
                (_, _, f) => Self::Float(f.unwrap_or(f64::NAN)),
            },
            Value::String(s) => match unsupported(s) {
                Some(desc) => Self::Unsupported(String::from(desc)),
                None => Self::Str(s.clone()),
            },
            Value::Array(a) => Self::List(a.iter().map(Self::from).collect()),
            Value::Object(m) => Self::Map(m.iter().map(|(k, v)| (k.clone(), v.into())).collect()),
        }
    }
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Null => f.write_str("None"),
            Self::Bool(b) => f.write_str(if *b { "True" } else { "False" }),
            Self::Int(i) => write!(f, "{i}"),
            Self::Float(x) => write!(f, "{}", crate::Num(*x)),
            Self::Str(s) => write!(f, "{s:?}"),
            Self::Unsupported(s) => f.write_str(s),
            Self::List(items) => {
                f.write_str("[")?;
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{v}")?;
                }
                f.write_str("]")
            }
            Self::Map(entries) => {
                f.write_str("{")?;
                for (i, (k, v)) in entries.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{k:?}: {v}")?;
                }
                f.write_str("}")
            }
        }
    }
}

/// The mark of a value no field can hold ([`Input::Unsupported`]) in a generic value: serde then
/// refuses it as the field would any wrong value, and its error says what the field takes.
pub(super) const UNSUPPORTED: char = '\u{0}';

/// The description of the value no field can hold that a generic string marks, if it is one.
pub(super) fn unsupported(s: &str) -> Option<&str> {
    s.strip_prefix(UNSUPPORTED)
}
