//! `Scenario`: a validated scenario; every field through serde, none listed here.

use std::string::{String, ToString};
use std::sync::Arc;
use std::vec::Vec;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::convert::{headroom, input, input_to_py, kwargs, to_py};
use super::errors;
use crate::scenario::{self, ControllerSpec, Input, ValidScenario, PAPER_SCENARIOS};

/// A closed-loop scenario: all settings of one run, validated (see
/// `paper_scenario`). Each field is also an attribute. Every field, its
/// unit and default: `ScenarioDict`; the rules of `replace`:
/// docs/guide.md.
///
/// Parameters
/// ----------
/// **fields
///     The fields of `ScenarioDict`; missing ones take the paper's
///     nominal values.
///
/// Raises
/// ------
/// ParameterError
///     A field that is unknown or invalid, naming its path (e.g. `surface.eta[1]`).
///
/// Examples
/// --------
/// >>> import omnismc
/// >>> s = omnismc.Scenario(t_end=2.0)
/// >>> s.t_end, s.name
/// (2.0, 'nominal')
/// >>> omnismc.Scenario.from_toml(s.to_toml()) == s
/// True
#[pyclass(module = "omnismc._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    pub inner: Arc<ValidScenario>,
}

/// The numbers an input holds (the size of its data, for [`headroom`]).
fn numbers(input: &Input) -> usize {
    match input {
        Input::Int(_) | Input::Float(_) | Input::Bool(_) => 1,
        Input::List(items) => items.iter().map(numbers).sum(),
        Input::Map(entries) => entries.iter().map(|(_, v)| numbers(v)).sum(),
        _ => 0,
    }
}

/// [`headroom`] for a scenario of the input's numbers.
fn room_for(fields: &Input) -> PyResult<()> {
    let n = numbers(fields);
    headroom(
        n.saturating_mul(128),
        &std::format!("a scenario of {n} values"),
    )
}

/// [`headroom`] for a scenario read from TOML text.
fn room_for_toml(text: &str) -> PyResult<()> {
    headroom(
        text.len().saturating_mul(64),
        &std::format!("a scenario from {} MB of TOML", text.len() >> 20),
    )
}

impl Scenario {
    fn wrap(py: Python<'_>, r: Result<ValidScenario, scenario::ParameterError>) -> PyResult<Self> {
        r.map(|v| Self { inner: Arc::new(v) })
            .map_err(|e| errors::parameter(py, &e))
    }

    /// A `Scenario` argument, or a `ParameterError` naming `field`.
    pub fn arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Arc<ValidScenario>> {
        obj.extract::<Scenario>().map(|s| s.inner).map_err(|_| {
            errors::parameter(
                obj.py(),
                &scenario::ParameterError::new(
                    field,
                    Input::Unsupported(super::convert::repr(obj)),
                    "an omnismc.Scenario",
                ),
            )
        })
    }
}

#[pymethods]
impl Scenario {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let fields = kwargs(fields)?;
        room_for(&fields)?;
        Self::wrap(py, py.detach(|| scenario::Scenario::from_input(&fields)))
    }

    /// One of the paper's scenarios with a controller preset.
    ///
    /// Parameters
    /// ----------
    /// name : str, optional
    ///     One of `scenario_names`; None: `"nominal"`.
    /// controller : str, optional
    ///     One of `controller_names`; None: `"asmc_rbf"`.
    ///
    /// Returns
    /// -------
    /// Scenario
    ///     The paper's scenario.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     An unknown name or preset, naming the argument.
    ///
    /// Examples
    /// --------
    /// >>> import omnismc
    /// >>> omnismc.Scenario.paper("noise", "smc").name
    /// 'noise'
    #[staticmethod]
    #[pyo3(signature = (name=None, controller=None))]
    fn paper(
        py: Python<'_>,
        name: Option<&Bound<'_, PyAny>>,
        controller: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let text = |v: Option<&Bound<'_, PyAny>>, field: &str, default: &str| -> PyResult<String> {
            match v.map(input).transpose()? {
                None | Some(Input::Null) => Ok(String::from(default)),
                Some(Input::Str(s)) => Ok(s),
                Some(other) => Err(errors::parameter(
                    py,
                    &scenario::ParameterError::new(field, other, "a string"),
                )),
            }
        };
        let name = text(name, "scenario", "nominal")?;
        let controller = text(controller, "controller", "asmc_rbf")?;
        Self::wrap(py, scenario::Scenario::paper(&name, &controller))
    }

    /// A scenario from a dict of fields.
    ///
    /// Parameters
    /// ----------
    /// fields : dict
    ///     Fields of `ScenarioDict`; missing ones take their defaults.
    ///
    /// Returns
    /// -------
    /// Scenario
    ///     The validated scenario: `Scenario.from_dict(s.to_dict()) == s`.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     A field that is unknown or invalid, naming its path.
    #[staticmethod]
    fn from_dict(py: Python<'_>, fields: &Bound<'_, PyAny>) -> PyResult<Self> {
        let fields = input(fields)?;
        room_for(&fields)?;
        Self::wrap(py, py.detach(|| scenario::Scenario::from_input(&fields)))
    }

    /// A copy with the given fields overridden, validated as a whole.
    ///
    /// The override rules: a dict merges into the current value, a new kind replaces it, None
    /// unsets.
    ///
    /// Parameters
    /// ----------
    /// **overrides
    ///     Fields of `ScenarioDict` to override.
    ///
    /// Returns
    /// -------
    /// Scenario
    ///     The new scenario (this one is unchanged).
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     A field that is unknown or invalid, naming its path.
    ///
    /// Examples
    /// --------
    /// >>> import omnismc
    /// >>> s = omnismc.Scenario().replace(surface={"eta": [30, 30, 30]})
    /// >>> s.surface["eta"], s.surface["lambda"] == omnismc.Scenario().surface["lambda"]
    /// ([30.0, 30.0, 30.0], True)
    #[pyo3(signature = (**overrides))]
    fn replace(&self, py: Python<'_>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let overrides = kwargs(overrides)?;
        room_for(&overrides)?;
        let base = &self.inner;
        Self::wrap(py, py.detach(|| base.with(&overrides)))
    }

    /// Every field as plain data (None for unset optional fields): `Scenario(**s.to_dict()) == s`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.scenario().to_value())
    }

    /// The scenario as TOML text; `Scenario.from_toml` reads it back equal.
    fn to_toml(&self) -> String {
        self.inner.scenario().to_toml()
    }

    /// A scenario from TOML text (the fields at the top level).
    ///
    /// Parameters
    /// ----------
    /// text : str or bytes
    ///     The TOML text. A file with a `[sweep]` or `[tune]` table is read by
    ///     `load_scenario`.
    ///
    /// Returns
    /// -------
    /// Scenario
    ///     The validated scenario.
    ///
    /// Raises
    /// ------
    /// ParameterError
    ///     Text that is not TOML, or a field that is unknown or invalid, naming it.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &Bound<'_, PyAny>) -> PyResult<Self> {
        // TOML text as a str, or as UTF-8 bytes.
        let text: String = if let Ok(b) = text.cast::<pyo3::types::PyBytes>() {
            String::from_utf8(b.as_bytes().to_vec()).map_err(|e| {
                errors::parameter(
                    py,
                    &scenario::ParameterError::new(
                        "text",
                        Input::Unsupported(std::format!("bytes that are not UTF-8 ({e})")),
                        "TOML text: a str, or bytes in UTF-8",
                    ),
                )
            })?
        } else if let Ok(t) = text.extract::<String>() {
            t
        } else {
            return Err(errors::parameter(
                py,
                &scenario::ParameterError::new(
                    "text",
                    Input::Unsupported(super::convert::repr(text)),
                    "TOML text: a str, or bytes in UTF-8",
                ),
            ));
        };
        room_for_toml(&text)?;
        scenario::Scenario::from_toml(&text)
            .map(|v| Self { inner: Arc::new(v) })
            .map_err(|e| toml_error(py, e))
    }

    /// The initial state `[x, y, φ, ẋ, ẏ, φ̇]` the run starts from.
    #[getter]
    fn start_state(&self) -> Vec<f64> {
        self.inner.start_state().to_vec()
    }

    /// The operating ranges `input_scale = "auto"` divides the ASMC-RBF's net inputs by: row
    /// `i` for net `i` (W, V, Z), columns `[e, ė, β_d, β̇_d, β̈_d]` (the layout of
    /// `controller.asmc_rbf.input_scale`), from the reference over `[0, t_end]`.
    fn input_ranges(&self) -> Vec<Vec<f64>> {
        let r = self.inner.input_ranges().transpose();
        r.row_iter()
            .map(|row| row.iter().copied().collect())
            .collect()
    }

    /// The names of the rows of a result's `weights` (the controller's adaptation state):
    /// `["W", "V", "Z"]` for ASMC-RBF, the sliding-mode family's state vectors (`integral`,
    /// `twist_v`, `eso_z1`, `eso_z2`, `eta`: three values each, one per axis) for it, none for
    /// SMC.
    #[getter]
    fn adaptation_names(&self) -> Vec<&'static str> {
        self.inner.scenario().controller.adaptation_names()
    }

    /// The names of the values of a result's `weights` row, in order: `W0` … `Z4` (net,
    /// neuron) for ASMC-RBF, `integral[0]` … `eta[2]` (vector, axis x, y, φ) for the
    /// sliding-mode family, none for SMC (a result's columns of the adaptation state).
    #[getter]
    fn adaptation_columns(&self) -> Vec<String> {
        self.inner.adaptation_columns()
    }

    /// The paths of the controller's per-axis gains (`surface.lambda`, `surface.eta`, …; for the
    /// sliding-mode family its parts', e.g. `controller.sliding_mode.surface.integral.k_i`):
    /// the fields `omnismc.tuning.gain_space` spans.
    #[getter]
    fn gain_paths(&self) -> Vec<String> {
        self.inner.scenario().controller.gain_paths()
    }

    // t_end, dt and metrics are read directly: `__getattr__` converts the whole scenario
    // (~7 µs), and every batch reads t_end and metrics of each of its scenarios.

    /// `t_end`, s, as `to_dict()` gives it (read directly, without converting the scenario).
    #[getter]
    fn t_end(&self) -> f64 {
        self.inner.scenario().t_end
    }

    /// `dt`, s, as `to_dict()` gives it (read directly).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.scenario().dt
    }

    /// The metrics' settings, as `to_dict()` gives them (read directly).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        // Through serde_json, as `to_dict`, so that every value reads the same.
        let metrics = serde_json::to_value(self.inner.scenario().metrics);
        to_py(py, &metrics.unwrap_or(serde_json::Value::Null))
    }

    /// A field of the scenario, as `to_dict()` gives it.
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        super::convert::field(py, self.inner.scenario(), "Scenario", name)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<Scenario>()
            .is_ok_and(|o| o.inner.scenario() == self.inner.scenario())
    }

    /// Pickles (every protocol) and copies as `Scenario.from_dict(fields)`.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let make = slf.get_type().getattr("from_dict")?;
        Ok((make, PyTuple::new(py, [slf.borrow().to_dict(py)?])?))
    }

    fn __repr__(&self) -> String {
        self.inner.scenario().summary()
    }
}

/// The tables a scenario file may hold beside the scenario's fields, and who reads them.
const FILE_TABLES: [(&str, &str); 2] = [("sweep", "omnismc sweep"), ("tune", "omnismc tune")];

/// A line of an error message is cut to this many characters (a file's line echoed whole could
/// be megabytes).
const MAX_LINE: usize = 200;

/// The `ParameterError` of `Scenario.from_toml`: a `[sweep]` or `[tune]` table points to the
/// reader of scenario files; what the message quotes from the file (a long key or value, the
/// parser's echoed lines) is cut, its own words (the valid keys, a hint) never.
fn toml_error(py: Python<'_>, mut e: scenario::ParameterError) -> PyErr {
    if let Some((table, reader)) = FILE_TABLES.iter().find(|(t, _)| e.field == *t) {
        e.expected = std::format!(
            "a scenario field: the [{table}] table is for `{reader}`; Scenario.from_toml reads the scenario's fields only, and omnismc.files.load_scenario(path) reads a whole scenario file (taking out its [sweep] and [tune] tables)"
        );
    }
    let err = errors::parameter(py, &e);
    let text = e.to_string();
    let cut = |s: &str| -> String {
        let n = s.chars().count();
        if n <= MAX_LINE {
            return String::from(s);
        }
        let head: String = s.chars().take(MAX_LINE).collect();
        std::format!("{head}… ({} more characters)", n - MAX_LINE)
    };
    // `invalid KEY = VALUE: expected ...` (as ParameterError writes it): KEY and VALUE cut.
    let name = if e.field.is_empty() {
        "scenario"
    } else {
        e.field.as_str()
    };
    let tail = std::format!(": expected {}", e.expected);
    let body = text
        .strip_prefix("invalid ")
        .and_then(|t| t.strip_prefix(name))
        .and_then(|t| t.strip_suffix(tail.as_str()));
    let quoted = match body {
        Some(body) => {
            let body = match body.strip_prefix(" = ") {
                Some(value) => std::format!(" = {}", cut(value)),
                None => String::from(body),
            };
            std::format!("invalid {}{body}{tail}", cut(name))
        }
        None => text.clone(),
    };
    let short = shorten_lines(&quoted, MAX_LINE);
    if short != text {
        // The attributes (field, value, expected) are kept; only the message is cut.
        let _ = err.value(py).setattr("args", (short,));
    }
    err
}

/// `text` with every line echoed from a file (`N | text`, as TOML parse errors show one) longer
/// than `limit` characters cut to a window of about `limit` characters marked by "…"; with a
/// caret line under it (`  |    ^`), the same window of both, around the caret. The message's
/// own lines are never cut.
fn shorten_lines(text: &str, limit: usize) -> String {
    let lines: Vec<Vec<char>> = text.split('\n').map(|l| l.chars().collect()).collect();
    // Characters `a..b` of `v` (as many as there are).
    let take = |v: &[char], a: usize, b: usize| -> String {
        v.iter().skip(a).take(b.saturating_sub(a)).collect()
    };
    // Where the text of an echoed line starts (after its `N | ` gutter), else 0.
    let echo_gutter = |line: &[char]| -> usize {
        match line.windows(2).take(11).position(|w| w == ['|', ' ']) {
            Some(bar) if bar > 0 && line.get(bar - 1) == Some(&' ') => {
                let number = take(line, 0, bar);
                let number = number.trim();
                if !number.is_empty() && number.chars().all(|c| c.is_ascii_digit()) {
                    bar + 2
                } else {
                    0
                }
            }
            _ => 0,
        }
    };
    let mut out: Vec<String> = Vec::with_capacity(lines.len());
    let mut rest = lines.iter().peekable();
    while let Some(line) = rest.next() {
        let gutter = echo_gutter(line);
        if line.len() <= limit || gutter == 0 {
            out.push(line.iter().collect());
            continue;
        }
        let width = limit.saturating_sub(gutter).max(1);
        let caret = rest.peek().map_or(&[][..], |c| c.as_slice());
        let at = caret.iter().position(|&c| c == '^');
        let under_line = |at: usize| {
            caret.len() >= gutter
                && take(caret, 0, gutter).trim() == "|"
                && caret.iter().skip(at).all(|&c| c == '^' || c == ' ')
        };
        match at {
            Some(at) if at >= gutter && under_line(at) => {
                let start = (at.saturating_sub(width / 2))
                    .min(line.len().max(at + 1) - width)
                    .max(gutter);
                let head = if start > gutter { "…" } else { "" };
                let tail = if start + width < line.len() {
                    "…"
                } else {
                    ""
                };
                out.push(std::format!(
                    "{}{head}{}{tail}",
                    take(line, 0, gutter),
                    take(line, start, start + width)
                ));
                out.push(std::format!(
                    "{}{}{}",
                    take(caret, 0, gutter),
                    if head.is_empty() { "" } else { " " },
                    take(caret, start, start + width).trim_end()
                ));
                rest.next();
            }
            _ => out.push(std::format!(
                "{}… ({} more characters)",
                take(line, 0, gutter + width),
                line.len() - gutter - width
            )),
        }
    }
    out.join("\n")
}

/// The paper's scenario names.
#[pyfunction]
pub fn scenario_names() -> Vec<&'static str> {
    PAPER_SCENARIOS.to_vec()
}

/// The controller presets `paper_scenario` and `controller=` accept.
#[pyfunction]
pub fn controller_names() -> Vec<&'static str> {
    ControllerSpec::PRESETS.to_vec()
}

/// Reads TOML text with the top-level tables named in `extra` taken out: `(scenario, dict)`.
#[pyfunction]
#[pyo3(signature = (text, extra=Vec::new()))]
pub fn read_toml<'py>(
    py: Python<'py>,
    text: &str,
    extra: Vec<String>,
) -> PyResult<(Scenario, Bound<'py, PyDict>)> {
    room_for_toml(text)?;
    let names: Vec<&str> = extra.iter().map(String::as_str).collect();
    let (valid, taken) =
        scenario::Scenario::from_toml_with(text, &names).map_err(|e| errors::parameter(py, &e))?;
    let d = PyDict::new(py);
    for (k, v) in taken {
        d.set_item(k, input_to_py(py, &v)?)?;
    }
    Ok((
        Scenario {
            inner: Arc::new(valid),
        },
        d,
    ))
}

/// The scenario as TOML followed by the `extra` top-level tables.
#[pyfunction]
pub fn write_toml(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    extra: &Bound<'_, PyDict>,
) -> PyResult<String> {
    let s = Scenario::arg(scenario, "scenario")?;
    let mut tables = Vec::new();
    for (k, v) in extra.iter() {
        tables.push((k.extract::<String>()?, input(&v)?));
    }
    s.scenario()
        .to_toml_with(&tables)
        .map_err(|e| errors::parameter(py, &e))
}
