//! A scenario's one-line summary (its `repr`): the fields that differ from the defaults,
//! numbers to 6 significant digits, long lists and data columns by their length.

use std::string::{String, ToString};
use std::vec::Vec;

use serde_json::{Map, Value};

use super::{columns, ControllerSpec, Scenario};

impl Scenario {
    /// A one-line summary: the name, the controller's kind, the timing, and every other field
    /// that differs from [`Scenario::default`].
    pub fn summary(&self) -> String {
        // A data reference's columns are summarised by their length, not listed.
        let mut light = self.clone();
        let points = columns::take(&mut light).first().map(|(_, c)| c.len());
        let mut v = light.to_value();
        if let serde_json::Value::Object(m) = &mut v {
            // Always shown, first.
            for k in ["name", "controller", "dt", "t_end", "control_period"] {
                m.shift_remove(k);
            }
        }
        let changed = changes(&v, &Self::default().to_value());
        let rest = match changed {
            Some(serde_json::Value::Object(m)) => m
                .iter()
                .map(|(k, x)| match (k.as_str(), points) {
                    ("reference", Some(n)) => {
                        std::format!(", reference={{{}: {n} points}}", light.reference.kind())
                    }
                    _ => std::format!(", {k}={}", compact(x)),
                })
                .collect::<String>(),
            _ => String::new(),
        };
        let ctrl = serde_json::to_value(self.controller).unwrap_or_default();
        let base_ctrl = serde_json::to_value(
            ControllerSpec::preset(self.controller.kind()).unwrap_or_default(),
        )
        .unwrap_or_default();
        let ctrl = match (self.controller.preset_name(), changes(&ctrl, &base_ctrl)) {
            (Some(name), _) if self.controller.kind() == "sliding_mode" => String::from(name),
            (_, Some(c)) => compact(&c),
            (_, None) => String::from(self.controller.kind()),
        };
        std::format!(
            "Scenario(name={:?}, controller={ctrl}, dt={}, t_end={}, control_period={}{rest})",
            self.name,
            self.dt,
            self.t_end,
            self.control_period
        )
    }
}

/// What `value` changes in `base`: the keys whose values differ, recursively for tables that
/// share their kind (`None` where nothing differs).
fn changes(value: &Value, base: &Value) -> Option<Value> {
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
fn compact(v: &Value) -> String {
    match v {
        Value::Object(m) => {
            let items: Vec<String> = m
                .iter()
                .map(|(k, x)| std::format!("{k}: {}", compact(x)))
                .collect();
            std::format!("{{{}}}", items.join(", "))
        }
        // A long list shows its first values and its length, not every value.
        Value::Array(a) if a.len() > 8 => {
            let items: Vec<String> = a.iter().take(3).map(compact).collect();
            let last = a.last().map(compact).unwrap_or_default();
            std::format!("[{}, …, {last}] ({} values)", items.join(", "), a.len())
        }
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(compact).collect();
            std::format!("[{}]", items.join(", "))
        }
        Value::Number(n) => match n.as_f64() {
            Some(x) if !n.is_i64() && !n.is_u64() => std::format!("{}", crate::error::Digits(x, 6)),
            _ => n.to_string(),
        },
        Value::Null => String::from("None"),
        other => other.to_string(),
    }
}
