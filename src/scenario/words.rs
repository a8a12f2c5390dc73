//! serde's errors turned into [`ParameterError`]s in the user's words: the field's path as
//! the API spells it, the value found there, and what it takes (the accepted forms of a tagged
//! field with an example, one range per integer field), never serde's vocabulary.

use std::string::{String, ToString};

use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use super::{controller::ControllerSpec, error::join, Input, ParameterError, Scenario};

/// A serde error as a [`ParameterError`] at its path, with the value found there.
pub(super) fn from_serde(
    e: &serde_path_to_error::Error<serde_json::Error>,
    root: &Value,
) -> ParameterError {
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
            .map(|(_, k)| k.replace('`', "\""))
            .unwrap_or_else(|| String::from("no fields here"));
        let variant = message.starts_with("unknown variant");
        let expected = match tagged_forms(&path, variant) {
            Some(forms) => forms,
            None if variant => std::format!("a known kind, {known}"),
            None => std::format!("a known field, {known}"),
        };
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
    if let Some(e) = checked_on_read(&path, &message, at) {
        return e;
    }
    let expected = message
        .rsplit_once(", expected ")
        .map(|(_, x)| x)
        .unwrap_or(&message);
    ParameterError {
        expected: in_users_words(&path, expected),
        field: path,
        value: at.map(Input::from),
    }
}

/// The error of a type checked as it is read (e.g. [`RobotParams`](crate::RobotParams), by
/// its constructor), which serde carries as its message: the core [`Error`](crate::Error)'s own
/// words, `invalid {field} = {value}: expected {expected}`. The same [`ParameterError`] as
/// [`ParameterError::at`] makes of that error under `path`, the value taken from the input
/// (the message rounds it) where it is there.
fn checked_on_read(path: &str, message: &str, at: Option<&Value>) -> Option<ParameterError> {
    let rest = message.strip_prefix("invalid ")?;
    let (field, rest) = match rest.strip_prefix("value ") {
        Some(rest) => ("", rest),
        None => rest.split_once(" = ")?,
    };
    let named = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '[' | ']');
    if !field.chars().all(named) {
        return None;
    }
    let (shown, expected) = rest.split_once(": expected ")?;
    let shown: f64 = shown.parse().ok()?;
    let value = at
        .filter(|_| !field.is_empty())
        .and_then(|v| element(v, field))
        .and_then(Value::as_f64)
        .unwrap_or(shown);
    Some(ParameterError::new(
        join(path, field),
        Input::Float(value),
        expected,
    ))
}

/// The value of the field `name` in `table`, an element of a list where it is indexed
/// (`learning_rate[2]`, `initial_weights[1][4]`).
fn element<'v>(table: &'v Value, name: &str) -> Option<&'v Value> {
    let mut parts = name.split('[');
    let mut at = table.get(parts.next()?)?;
    for index in parts {
        at = at.get(index.strip_suffix(']')?.parse::<usize>().ok()?)?;
    }
    Some(at)
}

/// What serde expected (its words: `f64`, `struct RobotParams`, `newtype variant`, …) in the
/// user's words, for the field at `path`.
fn in_users_words(path: &str, expected: &str) -> String {
    let tagged = matches!(
        expected,
        "newtype variant" | "unit variant" | "unit" | "string or map" | "map with a single key"
    ) || expected.starts_with("enum ")
        || expected.starts_with("struct variant");
    if tagged {
        if let Some(forms) = tagged_forms(path, true) {
            return forms;
        }
    }
    if let Some(range) = integer_range(path) {
        if matches!(expected, "u64" | "u32" | "i64" | "u8" | "u16") {
            return String::from(range);
        }
    }
    if let Some(name) = expected.strip_prefix("struct ") {
        return match fields_of(name) {
            Some(fields) => std::format!("a table (a dict of named fields) of {fields}"),
            None => String::from("a table (a dict of named fields)"),
        };
    }
    let length = expected.strip_prefix("an array of length ");
    if length.is_some() || matches!(expected, "a matrix array" | "fewer elements in array") {
        return match (fixed_list(path), length) {
            (Some(what), _) => what.to_string(),
            (None, Some(n)) => std::format!("a list of {n} items"),
            (None, None) => String::from("a list of the field's length"),
        };
    }
    String::from(match expected {
        "f64" | "f32" => "a number",
        "u64" => "a whole number >= 0",
        "u32" => "a whole number in [0, 2**32)",
        "a boolean" => "a boolean (True or False)",
        "a sequence" => "a list",
        "a string" => "a string",
        other => other,
    })
}

/// The accepted forms of a tagged field (an enum), with an example, when `path` is one (or,
/// with `variant`, one of its variants).
fn tagged_forms(path: &str, variant: bool) -> Option<String> {
    let parent = path.rsplit_once('.').map(|(p, _)| p);
    let is = |name: &str| {
        let last = |p: &str| p.rsplit('.').next().unwrap_or(p).to_string();
        path == name
            || last(path) == name
            || (variant && parent.is_some_and(|p| p == name || last(p) == name))
    };
    Some(if is("switching") {
        String::from(
            "\"sign\", {\"saturation\": width} or {\"tanh\": width}, the boundary layer's width in m/s > 0 (e.g. {\"saturation\": 0.05})",
        )
    } else if path == "controller" || (variant && parent == Some("controller")) {
        std::format!(
            "a preset name, one of {:?}, or a table naming the algorithm, {{\"smc\": {{...}}}}, {{\"asmc_rbf\": {{...}}}} or {{\"sliding_mode\": {{...}}}} (e.g. {{\"asmc_rbf\": {{\"learning_rate\": [1, 1, 1]}}}})",
            ControllerSpec::PRESETS
        )
    } else if let Some(forms) = family_forms(path, variant) {
        forms
    } else if is("model") && path.starts_with("controller.smc") {
        String::from("\"nominal\" (the model's A) or \"none\" (A = 0)")
    } else if path == "reference" || (variant && parent == Some("reference")) {
        String::from(
            "a table naming one kind: {\"circle\": {...}}, {\"line\": {...}}, {\"figure_eight\": {...}}, {\"waypoints\": {...}} or {\"samples\": {...}} (e.g. {\"line\": {\"start\": [0, 0, 0], \"velocity\": [0.5, 0, 0]}})",
        )
    } else if path == "disturbance" || (variant && parent == Some("disturbance")) {
        String::from(
            "None or {\"sinusoid\": {...}} with offset, amplitude, frequency and phase per axis (e.g. {\"sinusoid\": {\"offset\": [0.5, 0, 0]}})",
        )
    } else {
        return None;
    })
}

/// The accepted forms of a part of `controller.sliding_mode` (an enum), with an example.
fn family_forms(path: &str, variant: bool) -> Option<String> {
    let part = path.strip_prefix("controller.sliding_mode.")?;
    let part = match part.split_once('.') {
        Some((p, _)) if variant => p,
        Some(_) => return None,
        None => part,
    };
    Some(String::from(match part {
        "surface" => "a table naming one surface: {\"linear\": {...}}, {\"integral\": {...}}, {\"terminal\": {...}}, {\"nonsingular_terminal\": {...}} or {\"fast_terminal\": {...}} (e.g. {\"linear\": {\"lambda\": [25, 25, 58]}})",
        "reaching" => "a table naming one reaching law: {\"constant\": {...}}, {\"exponential\": {...}}, {\"power_rate\": {...}} or {\"super_twisting\": {...}} (e.g. {\"power_rate\": {\"k\": [60, 60, 60], \"alpha\": 0.5}})",
        "estimator" => "\"none\", \"nominal\", {\"eso\": {...}} or {\"adaptive_gain\": {...}} (e.g. {\"eso\": {\"bandwidth\": [200, 200, 200]}})",
        _ => return None,
    }))
}

/// The one range of each integer field, stated the same way wherever it is checked.
pub(crate) fn integer_range(path: &str) -> Option<&'static str> {
    Some(match path {
        "seed" => "a whole number in [0, 2**63)",
        "record_every" => "a whole number in [1, 2**63)",
        "encoder_resolution" | "pwm_resolution" => "a whole number in [1, 2**32)",
        _ => return None,
    })
}

/// What a fixed-length list field holds.
fn fixed_list(path: &str) -> Option<&'static str> {
    let last = path.rsplit('.').next().unwrap_or(path);
    let last = last.split('[').next().unwrap_or(last);
    let indexed = path.ends_with(']');
    Some(match (last, indexed) {
        ("initial_state", _) => "a list of 6 numbers [x, y, phi, xdot, ydot, phidot]",
        ("centers", false) => "5 rows (one per net input) of 5 numbers (one per neuron)",
        ("centers", true) => "a list of 5 numbers (one per neuron)",
        ("initial_weights", false) | ("input_scale", false) => {
            "3 rows (one per net: W, V, Z) of 5 numbers"
        }
        ("initial_weights", true) | ("input_scale", true) => "a list of 5 numbers",
        ("widths", _) => "a list of 5 numbers (one per neuron)",
        ("points", true) | ("values", true) => "a pose [x, y, phi]: 3 numbers",
        ("start", _) | ("velocity", _) => "a list of 3 numbers [x, y, phi]",
        (
            "lambda" | "eta" | "learning_rate" | "offset" | "amplitude" | "frequency" | "phase",
            _,
        ) => "a list of 3 numbers, one per axis [x, y, phi]",
        _ => return None,
    })
}

/// The field names of a scenario table type, as a list to show.
fn fields_of(type_name: &str) -> Option<String> {
    use super::{parts, reference};
    /// The fields `T` knows, from the error serde gives for a key it does not.
    fn probe<T: DeserializeOwned>() -> Option<String> {
        let mut m = Map::new();
        m.insert(String::from("\u{1}"), Value::Null);
        let e = serde_json::from_value::<T>(Value::Object(m))
            .err()?
            .to_string();
        let (_, known) = e.split_once("expected ")?;
        let known = known.strip_prefix("one of ").unwrap_or(known);
        let known = known.split(" at line").next().unwrap_or(known);
        Some(known.replace('`', ""))
    }
    match type_name {
        "RobotParams" => probe::<crate::RobotParams<f64>>(),
        "DriftSpec" => probe::<parts::DriftSpec>(),
        "SinusoidSpec" => probe::<parts::SinusoidSpec>(),
        "NoiseSpec" => probe::<parts::NoiseSpec>(),
        "SmcSpec" => probe::<super::SmcSpec>(),
        "AsmcRbfSpec" => probe::<super::AsmcRbfSpec>(),
        "SlidingModeSpec" => probe::<super::SlidingModeSpec>(),
        "CircleSpec" => probe::<reference::CircleSpec>(),
        "LineSpec" => probe::<reference::LineSpec>(),
        "FigureEightSpec" => probe::<reference::FigureEightSpec>(),
        "WaypointsSpec" => probe::<reference::WaypointsSpec>(),
        "SamplesSpec" => probe::<reference::SamplesSpec>(),
        "MetricsSettings" => probe::<crate::MetricsSettings>(),
        "SlidingSurface" => probe::<crate::SlidingSurface<f64>>(),
        "Scenario" => probe::<Scenario>(),
        _ => None,
    }
}
