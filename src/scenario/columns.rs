//! The data columns of a scenario (a sampled or waypoint reference's times and poses) kept out
//! of the generic values the override rules work on: a million samples are copied once, not
//! turned into a million generic values and read back.
//!
//! [`lift`] takes them out of an input at the paths they have; [`take`] and [`put`] out of and
//! into a scenario. The rules do not change: an array is a leaf, and a patch's array replaces
//! the current one ([`super::overrides::apply`]).

use std::vec::Vec;

use super::reference::ReferenceSpec;
use super::{Input, ParameterError, Scenario};

/// A column: times (s) or poses `[x, y, φ]`.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Column {
    /// One number a row.
    Times(Vec<f64>),
    /// Three numbers a row.
    Poses(Vec<[f64; 3]>),
}

impl Column {
    /// Its rows.
    pub(super) fn len(&self) -> usize {
        match self {
            Self::Times(v) => v.len(),
            Self::Poses(v) => v.len(),
        }
    }
}

/// Where a column lives: `reference.<kind>.<field>`.
pub(super) type Place = (&'static str, &'static str);

/// Every column's place, and whether it holds poses.
pub(super) const PLACES: [(Place, bool); 4] = [
    (("samples", "times"), false),
    (("samples", "values"), true),
    (("waypoints", "times"), false),
    (("waypoints", "points"), true),
];

/// The columns of `input` (a table of scenario fields) that have the shape of their place,
/// converted; the others are left for the generic rules (which give their errors).
pub(super) fn lift(input: &Input) -> Result<Vec<(Place, Column)>, ParameterError> {
    let mut out = Vec::new();
    let Some(Input::Map(kinds)) = get(input, "reference") else {
        return Ok(out);
    };
    for (kind, fields) in kinds {
        for ((k, field), poses) in PLACES {
            if k != kind {
                continue;
            }
            let Some(Input::List(items)) = get(fields, field) else {
                continue;
            };
            let path = std::format!("reference.{k}.{field}");
            if let Some(column) = column(items, poses, &path)? {
                out.push(((k, field), column));
            }
        }
    }
    Ok(out)
}

/// `items` as a column (`poses`: rows of 3), `None` when they do not have its shape. A number
/// that is not finite is refused at its index.
fn column(items: &[Input], poses: bool, path: &str) -> Result<Option<Column>, ParameterError> {
    let number = |v: &Input| match v {
        Input::Float(x) => Some(*x),
        Input::Int(i) => Some(*i as f64),
        _ => None,
    };
    let finite = |x: f64, at: &dyn Fn() -> std::string::String| {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(ParameterError::new(
                at(),
                Input::Float(x),
                "a finite number",
            ))
        }
    };
    if !poses {
        let mut times = Vec::with_capacity(items.len());
        for (i, v) in items.iter().enumerate() {
            let Some(x) = number(v) else {
                return Ok(None);
            };
            times.push(finite(x, &|| std::format!("{path}[{i}]"))?);
        }
        return Ok(Some(Column::Times(times)));
    }
    let mut rows = Vec::with_capacity(items.len());
    for (i, v) in items.iter().enumerate() {
        let Input::List(row) = v else {
            return Ok(None);
        };
        let [a, b, c] = row.as_slice() else {
            return Ok(None);
        };
        let (Some(a), Some(b), Some(c)) = (number(a), number(b), number(c)) else {
            return Ok(None);
        };
        let at = |j: usize| move || std::format!("{path}[{i}][{j}]");
        rows.push([finite(a, &at(0))?, finite(b, &at(1))?, finite(c, &at(2))?]);
    }
    Ok(Some(Column::Poses(rows)))
}

fn get<'a>(input: &'a Input, key: &str) -> Option<&'a Input> {
    match input {
        Input::Map(entries) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
        _ => None,
    }
}

/// Whether `input` names `reference.<kind>.<field>` (with any value).
pub(super) fn names(input: &Input, (kind, field): Place) -> bool {
    get(input, "reference")
        .and_then(|r| get(r, kind))
        .and_then(|k| get(k, field))
        .is_some()
}

/// The columns of `s`, taken out (left empty).
pub(super) fn take(s: &mut Scenario) -> Vec<(Place, Column)> {
    match &mut s.reference {
        ReferenceSpec::Samples(r) => std::vec![
            (
                ("samples", "times"),
                Column::Times(core::mem::take(&mut r.times))
            ),
            (
                ("samples", "values"),
                Column::Poses(core::mem::take(&mut r.values))
            ),
        ],
        ReferenceSpec::Waypoints(r) => std::vec![
            (
                ("waypoints", "times"),
                Column::Times(core::mem::take(&mut r.times))
            ),
            (
                ("waypoints", "points"),
                Column::Poses(core::mem::take(&mut r.points))
            ),
        ],
        _ => Vec::new(),
    }
}

/// Puts `column` at its place in `s`; `false` when `s`'s reference is of another kind.
pub(super) fn put(s: &mut Scenario, place: Place, column: Column) -> bool {
    match (&mut s.reference, place, column) {
        (ReferenceSpec::Samples(r), ("samples", "times"), Column::Times(v)) => r.times = v,
        (ReferenceSpec::Samples(r), ("samples", "values"), Column::Poses(v)) => r.values = v,
        (ReferenceSpec::Waypoints(r), ("waypoints", "times"), Column::Times(v)) => r.times = v,
        (ReferenceSpec::Waypoints(r), ("waypoints", "points"), Column::Poses(v)) => r.points = v,
        _ => return false,
    }
    true
}
