//! The scenario layer's error: which field, what it held, what was expected.

use core::fmt;
use std::string::{String, ToString};

use super::Input;
use crate::error::Error;

/// A scenario input that failed to read or validate. `field` is the path the API spells, e.g.
/// `"reference.circle.radius"`, `"surface.eta[1]"` or `"controller.asmc_rbf.widths"`; it is
/// empty when the whole input is wrong (not a table, not TOML).
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    /// Path of the offending field.
    pub field: String,
    /// The value found there, when there was one.
    pub value: Option<Input>,
    /// What was expected instead (for a key nobody knows: the valid keys).
    pub expected: String,
}

impl ParameterError {
    /// An error at `field` holding `value`.
    pub fn new(field: impl Into<String>, value: Input, expected: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: Some(value),
            expected: expected.into(),
        }
    }

    /// A core validation error, its field placed under `prefix` (`""`: at the top level).
    pub fn at(prefix: &str, e: Error) -> Self {
        match e {
            // A setting refused for what goes with it, not for a number it holds (an adaptive
            // gain's table without a reaching law it can adapt): no value to show.
            Error::InvalidParameter {
                field,
                value,
                expected: expected @ crate::error::Expected::Needs(_),
            } if value.is_nan() => Self {
                field: join(prefix, field),
                value: None,
                expected: expected.to_string(),
            },
            Error::InvalidParameter {
                field,
                value,
                expected,
            } => Self::new(
                join(prefix, field),
                Input::Float(value),
                expected.to_string(),
            ),
            // Not reachable from validation; kept whole rather than lost.
            _ => Self {
                field: String::from(prefix),
                value: None,
                expected: e.to_string(),
            },
        }
    }
}

/// `prefix.field`, or either alone when the other is empty.
pub(crate) fn join(prefix: &str, field: &str) -> String {
    match (prefix.is_empty(), field.is_empty()) {
        (true, _) => String::from(field),
        (_, true) => String::from(prefix),
        _ => std::format!("{prefix}.{field}"),
    }
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let field = if self.field.is_empty() {
            "scenario"
        } else {
            &self.field
        };
        match &self.value {
            // A float where a whole number is expected: shown as the float it is (`2.0`, not
            // `2`, which would read as a valid value), and said to be one.
            Some(Input::Float(x)) if self.expected.starts_with("a whole number") => {
                let shown = std::format!("{}", crate::Num(*x));
                let point = if shown.bytes().all(|c| c.is_ascii_digit() || c == b'-') {
                    ".0"
                } else {
                    ""
                };
                write!(
                    f,
                    "invalid {field} = {shown}{point}: expected {}, an integer, not a float",
                    self.expected
                )
            }
            Some(v) => write!(f, "invalid {field} = {v}: expected {}", self.expected),
            None => write!(f, "invalid {field}: expected {}", self.expected),
        }
    }
}

impl std::error::Error for ParameterError {}
