//! Generic input values (from Python, TOML or Rust), the override rules, and the conversion of
//! serde's errors into [`ParameterError`]s that name the field.

use core::fmt;
use std::string::{String, ToString};
use std::vec::Vec;

use serde::{de::DeserializeOwned, Serialize};
use serde_json::{Map, Number, Value};

use super::{controller::ControllerSpec, error::join, ParameterError, Scenario};

/// A value as the user gave it: what a Python object, a TOML value or a Rust literal becomes
/// before it is read into a [`Scenario`].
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
            Value::String(s) => Self::Str(s.clone()),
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
            Self::Float(x) => write!(f, "{x:?}"),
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

/// The generic value of an input; every number must be finite and every integer must fit
/// 64 bits (a scenario holds nothing else).
fn to_value(input: &Input, path: &str) -> Result<Value, ParameterError> {
    let bad = |expected: &str| ParameterError::new(path, input.clone(), expected);
    Ok(match input {
        Input::Null => Value::Null,
        Input::Bool(b) => Value::Bool(*b),
        Input::Int(i) => {
            if let Ok(v) = i64::try_from(*i) {
                Value::Number(v.into())
            } else if let Ok(v) = u64::try_from(*i) {
                Value::Number(v.into())
            } else {
                return Err(bad("a whole number that fits in 64 bits"));
            }
        }
        Input::Float(x) => {
            Value::Number(Number::from_f64(*x).ok_or_else(|| bad("a finite number"))?)
        }
        Input::Str(s) => Value::String(s.clone()),
        Input::List(items) => Value::Array(
            items
                .iter()
                .enumerate()
                .map(|(i, v)| to_value(v, &std::format!("{path}[{i}]")))
                .collect::<Result<_, _>>()?,
        ),
        Input::Map(entries) => {
            let mut m = Map::new();
            for (k, v) in entries {
                m.insert(k.clone(), to_value(v, &join(path, k))?);
            }
            Value::Object(m)
        }
        Input::Unsupported(_) => return Err(bad("a number, a string, a list or a table")),
    })
}

/// The override rules: a table merges into a table that has every one of its keys; anything
/// else replaces the current value.
fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) if p.keys().all(|k| b.contains_key(k)) => {
            for (k, v) in p {
                if let Some(slot) = b.get_mut(&k) {
                    merge(slot, v);
                }
            }
        }
        (b, p) => *b = p,
    }
}

/// `scenario` with `patch` applied (not yet validated).
pub(super) fn apply(scenario: &Scenario, input: &Input) -> Result<Scenario, ParameterError> {
    let mut patch = to_value(input, "")?;
    let Value::Object(fields) = &mut patch else {
        return Err(ParameterError::new(
            "",
            input.clone(),
            "a table of scenario fields",
        ));
    };
    // A preset name stands for the preset's whole value.
    if let Some(Value::String(name)) = fields.get("controller") {
        let preset = ControllerSpec::preset(name).ok_or_else(|| {
            ParameterError::new(
                "controller",
                Input::from(name.as_str()),
                std::format!(
                    "one of {:?} or a table {{smc = {{...}}}} / {{asmc_rbf = {{...}}}}",
                    ControllerSpec::PRESETS
                ),
            )
        })?;
        fields.insert(
            String::from("controller"),
            serde_json::to_value(preset).unwrap_or(Value::Null),
        );
    }
    merged(scenario, patch)
}

/// `base` with `patch` merged by the override rules (a table of its fields), not validated:
/// the same rules for a whole scenario and for a part of one (e.g. robot parameters).
pub fn patch<T: Serialize + DeserializeOwned>(
    base: &T,
    patch: &Input,
) -> Result<T, ParameterError> {
    let value = to_value(patch, "")?;
    if !value.is_object() {
        return Err(ParameterError::new("", patch.clone(), "a table of fields"));
    }
    merged(base, value)
}

fn merged<T: Serialize + DeserializeOwned>(base: &T, patch: Value) -> Result<T, ParameterError> {
    let mut value = serde_json::to_value(base).unwrap_or(Value::Null);
    merge(&mut value, patch);
    let out =
        serde_path_to_error::deserialize::<_, T>(&value).map_err(|e| from_serde(&e, &value))?;
    let read = serde_json::to_value(&out).unwrap_or(Value::Null);
    tables_are_tables(&value, &read, "")?;
    Ok(out)
}

/// serde reads a struct from a list too (positionally): `params = [1, 2]` would be a mass of 1
/// and a body inertia of 2. A table is given as a table, so a list read as one is refused.
fn tables_are_tables(given: &Value, read: &Value, path: &str) -> Result<(), ParameterError> {
    match (given, read) {
        (Value::Array(_), Value::Object(_)) => Err(ParameterError::new(
            path,
            Input::from(given),
            "a table (a dict of named fields), not a list",
        )),
        (Value::Object(g), Value::Object(r)) => g.iter().try_for_each(|(k, v)| match r.get(k) {
            Some(x) => tables_are_tables(v, x, &join(path, k)),
            None => Ok(()),
        }),
        (Value::Array(g), Value::Array(r)) => g
            .iter()
            .zip(r)
            .enumerate()
            .try_for_each(|(i, (v, x))| tables_are_tables(v, x, &std::format!("{path}[{i}]"))),
        _ => Ok(()),
    }
}

/// A serde error as a [`ParameterError`] at its path, with the value found there.
fn from_serde(e: &serde_path_to_error::Error<serde_json::Error>, root: &Value) -> ParameterError {
    use serde_path_to_error::Segment;
    let mut path = String::new();
    let mut at = Some(root);
    for segment in e.path().iter() {
        match segment {
            Segment::Seq { index } => {
                path.push_str(&std::format!("[{index}]"));
                at = at.and_then(|v| v.get(*index));
            }
            Segment::Map { key } | Segment::Enum { variant: key } => {
                path = join(&path, key);
                at = at.and_then(|v| v.get(key));
            }
            Segment::Unknown => path.push_str(".?"),
        }
    }
    let message = e.inner().to_string();
    let quoted = |m: &str| m.split('`').nth(1).map(String::from).unwrap_or_default();
    if let Some(rest) = message.strip_prefix("missing field ") {
        let name = quoted(rest);
        return ParameterError {
            field: join(&path, &name),
            value: None,
            expected: String::from("a value: the field has no default"),
        };
    }
    if message.starts_with("unknown field") || message.starts_with("unknown variant") {
        let known = message
            .split_once(", expected ")
            .map(|(_, k)| k.to_string())
            .unwrap_or_else(|| String::from("no fields here"));
        let what = if message.starts_with("unknown field") {
            "a known field"
        } else {
            "a known kind"
        };
        let expected = std::format!("{what}, {known}");
        // serde stops at the unknown key itself for fields, at the enum for variants: a
        // variant named by a string is that value, one named by a key is a field.
        let name = quoted(&message);
        if let Some(Value::String(s)) = at.filter(|_| message.starts_with("unknown variant")) {
            return ParameterError::new(path, Input::Str(s.clone()), expected);
        }
        let field = if message.starts_with("unknown variant") {
            join(&path, &name)
        } else {
            path
        };
        return ParameterError {
            field,
            value: None,
            expected,
        };
    }
    let expected = message
        .rsplit_once(", expected ")
        .map(|(_, x)| x)
        .unwrap_or(&message);
    let expected = match expected {
        "f64" => "a number",
        "u64" => "a whole number >= 0",
        "u32" => "a whole number in [0, 2**32)",
        other => other,
    };
    ParameterError {
        field: path,
        value: at.map(Input::from),
        expected: expected.to_string(),
    }
}

/// What `value` changes in `base`: the keys whose values differ, recursively for tables that
/// share their kind (`None` where nothing differs).
pub(super) fn changes(value: &Value, base: &Value) -> Option<Value> {
    match (value, base) {
        (Value::Object(v), Value::Object(b)) if v.keys().all(|k| b.contains_key(k)) => {
            let m: Map<String, Value> = v
                .iter()
                .filter_map(|(k, x)| Some((k.clone(), changes(x, b.get(k)?)?)))
                .collect();
            (!m.is_empty()).then_some(Value::Object(m))
        }
        _ => (value != base).then(|| value.clone()),
    }
}

/// A compact one-line rendering: keys unquoted, numbers to 6 significant digits.
pub(super) fn compact(v: &Value) -> String {
    match v {
        Value::Object(m) => {
            let items: Vec<String> = m
                .iter()
                .map(|(k, x)| std::format!("{k}: {}", compact(x)))
                .collect();
            std::format!("{{{}}}", items.join(", "))
        }
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(compact).collect();
            std::format!("[{}]", items.join(", "))
        }
        Value::Number(n) => match n.as_f64() {
            Some(x) if !n.is_i64() && !n.is_u64() => std::format!("{}", Sig6(x)),
            _ => n.to_string(),
        },
        Value::Null => String::from("None"),
        other => other.to_string(),
    }
}

/// `{:.6}` in significant digits, trailing zeros dropped.
struct Sig6(f64);

impl fmt::Display for Sig6 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = std::format!("{:.5e}", self.0);
        let (mantissa, exp) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        let exp: i32 = exp.parse().unwrap_or(0);
        if (-4..6).contains(&exp) {
            let plain = std::format!("{:.*}", (5 - exp).max(0) as usize, self.0);
            let plain = if plain.contains('.') {
                plain
                    .trim_end_matches('0')
                    .trim_end_matches('.')
                    .to_string()
            } else {
                plain
            };
            f.write_str(&plain)
        } else {
            write!(f, "{mantissa}e{exp}")
        }
    }
}

#[cfg(feature = "toml")]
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
#[cfg(feature = "toml")]
pub(super) fn parse_toml(text: &str) -> Result<Input, ParameterError> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| ParameterError {
        field: String::new(),
        value: None,
        expected: std::format!("valid TOML ({})", e.to_string().trim_end()),
    })?;
    Ok(from_toml_value(toml::Value::Table(table)))
}

/// A scenario's value without its `Null`s (TOML has none: a missing key is `None`).
#[cfg(feature = "toml")]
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

#[cfg(feature = "toml")]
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
