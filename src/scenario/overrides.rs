//! The override rules (the module documentation's): a patch merged into a scenario, or into a
//! part of one, as generic values, read back by serde, its errors in the user's words.

use std::string::String;
use std::vec::Vec;

use serde::{de::DeserializeOwned, Serialize};
use serde_json::{Map, Number, Value};

use super::error::join;
use super::input::{unsupported, Input, UNSUPPORTED};
use super::words::{from_serde, integer_range};
use super::{columns, controller::ControllerSpec, ParameterError, Scenario};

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
    // The data columns go beside the generic values, and back once the rules are applied.
    let lifted = columns::lift(input)?;
    let paths: Vec<String> = lifted
        .iter()
        .map(|((kind, field), _)| std::format!("reference.{kind}.{field}"))
        .collect();
    let mut base = scenario.clone();
    let kept = columns::take(&mut base);
    let mut patch = to_value_without(input, "", &paths)?;
    let Value::Object(fields) = &mut patch else {
        return Err(ParameterError::new(
            "",
            input.clone(),
            "a table of scenario fields",
        ));
    };
    // A preset name stands for the preset's whole value.
    if let Some(Value::String(name)) = fields
        .get("controller")
        .filter(|v| v.as_str().and_then(unsupported).is_none())
    {
        let preset = ControllerSpec::preset(name).ok_or_else(|| {
            ParameterError::new(
                "controller",
                Input::from(name.as_str()),
                std::format!(
                    "one of {:?} or a table {{smc = {{...}}}} / {{asmc_rbf = {{...}}}} / {{sliding_mode = {{...}}}}",
                    ControllerSpec::PRESETS
                ),
            )
        })?;
        fields.insert(
            String::from("controller"),
            serde_json::to_value(preset).unwrap_or(Value::Null),
        );
    }
    let mut out = merged(&base, patch)?;
    // The scenario's own columns where the patch left them (a reference of the same kind whose
    // field it does not name), then the patch's.
    for (place, column) in kept {
        if !columns::names(input, place) {
            columns::put(&mut out, place, column);
        }
    }
    for (place, column) in lifted {
        columns::put(&mut out, place, column);
    }
    Ok(out)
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
    let base = serde_json::to_value(base).unwrap_or(Value::Null);
    let mut value = base.clone();
    merge(&mut value, patch);
    // A list where the base has a table is refused as such before serde reads it (serde takes
    // a list for a struct, field by field, and would speak of its first field instead).
    tables_are_tables(&value, &base, At::Root)?;
    let out =
        serde_path_to_error::deserialize::<_, T>(&value).map_err(|e| from_serde(&e, &value))?;
    let read = serde_json::to_value(&out).unwrap_or(Value::Null);
    tables_are_tables(&value, &read, At::Root)?;
    no_unsupported(&read, At::Root)?;
    Ok(out)
}

/// serde reads a struct from a list too (positionally): `params = [1, 2]` would be a mass of 1
/// and a body inertia of 2. A table is given as a table, so a list read as one is refused.
fn tables_are_tables(given: &Value, read: &Value, at: At<'_>) -> Result<(), ParameterError> {
    match (given, read) {
        (Value::Array(_), Value::Object(_)) => Err(ParameterError::new(
            at.path(),
            Input::from(given),
            "a table (a dict of named fields), not a list",
        )),
        (Value::Object(g), Value::Object(r)) => g.iter().try_for_each(|(k, v)| match r.get(k) {
            Some(x) => tables_are_tables(v, x, At::Key(&at, k)),
            None => Ok(()),
        }),
        (Value::Array(g), Value::Array(r)) => g
            .iter()
            .zip(r)
            .enumerate()
            .try_for_each(|(i, (v, x))| tables_are_tables(v, x, At::Index(&at, i))),
        _ => Ok(()),
    }
}

/// Where a walk over a generic value is, rendered as a field path (`a.b[2]`) only when an
/// error names it: the walks visit every element of a scenario (a sampled reference's columns
/// among them), and formatting each path made them most of an override's cost.
#[derive(Clone, Copy)]
enum At<'a> {
    Root,
    Key(&'a At<'a>, &'a str),
    Index(&'a At<'a>, usize),
}

impl At<'_> {
    fn path(&self) -> String {
        match self {
            At::Root => String::new(),
            At::Key(parent, k) => join(&parent.path(), k),
            At::Index(parent, i) => std::format!("{}[{i}]", parent.path()),
        }
    }
}

/// The generic value of an input; every number must be finite and every integer must fit
/// 64 bits (a scenario holds nothing else).
pub(super) fn to_value(input: &Input, path: &str) -> Result<Value, ParameterError> {
    to_value_without(input, path, &[])
}

/// As [`to_value`], with an empty list at each path of `lifted` (a column taken out before).
pub(super) fn to_value_without(
    input: &Input,
    path: &str,
    lifted: &[String],
) -> Result<Value, ParameterError> {
    if !lifted.is_empty() && lifted.iter().any(|p| p == path) {
        return Ok(Value::Array(Vec::new()));
    }
    let to_value = |input: &Input, path: &str| to_value_without(input, path, lifted);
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
                return Err(bad(
                    integer_range(path).unwrap_or("a whole number that fits in 64 bits")
                ));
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
        // Carried to the field, so that its error says what the field takes.
        Input::Unsupported(desc) => Value::String(std::format!("{UNSUPPORTED}{desc}")),
    })
}

/// A value no field can hold that a string field took: refused, as a string was expected.
fn no_unsupported(read: &Value, at: At<'_>) -> Result<(), ParameterError> {
    match read {
        Value::String(s) => match unsupported(s) {
            Some(desc) => Err(ParameterError::new(
                at.path(),
                Input::Unsupported(String::from(desc)),
                "a string",
            )),
            None => Ok(()),
        },
        Value::Object(m) => m
            .iter()
            .try_for_each(|(k, v)| no_unsupported(v, At::Key(&at, k))),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| no_unsupported(v, At::Index(&at, i))),
        _ => Ok(()),
    }
}
