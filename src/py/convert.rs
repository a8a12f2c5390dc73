//! Python values to and from the core's: scenario inputs, numbers, arrays.

use std::format;
use std::string::{String, ToString};
use std::vec::Vec;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use super::errors;
use crate::scenario::{Input, ParameterError};

/// Any Python value as a scenario input: dicts, sequences and numpy arrays, numbers, strings,
/// None; `RobotParams` as its table. Anything else becomes `Input::Unsupported` (refused,
/// with its path, when read). An exception raised by the value's own conversion (its
/// `__float__`, `__index__` or `tolist`) is a `ParameterError` naming the path, the exception
/// chained as its cause; `KeyboardInterrupt`, `MemoryError` and the other `BaseException`s
/// pass through unchanged.
pub fn input(obj: &Bound<'_, PyAny>) -> PyResult<Input> {
    input_at(obj, "", 0)
}

/// How deep a value may nest (a scenario's deepest field is a few levels down): deeper is
/// refused, not recursed into until the stack runs out.
const MAX_DEPTH: usize = 64;

/// Items of a sequence read between two checks for a pending signal (Ctrl-C).
const SIGNAL_EVERY: usize = 1 << 20;

fn input_at(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Input> {
    if depth > MAX_DEPTH {
        return Err(errors::parameter(
            obj.py(),
            &ParameterError::new(
                path,
                Input::Unsupported(String::from("a value nested deeper")),
                format!("a value nested at most {MAX_DEPTH} levels deep"),
            ),
        ));
    }
    let input_at = |obj: &Bound<'_, PyAny>, path: &str| input_at(obj, path, depth + 1);
    // The common cases first, cheapest test first (a float's `hasattr` would cost more than
    // the rest of its conversion).
    if let Ok(x) = obj.cast_exact::<PyFloat>() {
        return Ok(Input::Float(x.value()));
    }
    if obj.is_none() {
        return Ok(Input::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Input::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(match obj.extract::<i128>() {
            Ok(i) => Input::Int(i),
            Err(_) => Input::Unsupported(big_int(obj)),
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Input::Str(s.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut entries = Vec::with_capacity(d.len());
        for (k, v) in d.iter() {
            let Ok(key) = k.extract::<String>() else {
                return Ok(Input::Unsupported(format!(
                    "a table with the key {}",
                    repr(&k)
                )));
            };
            let value = input_at(&v, &crate::scenario::join_path(path, &key))?;
            entries.push((key, value));
        }
        return Ok(Input::Map(entries));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Input::Float(obj.extract()?));
    }
    if let Ok(p) = obj.extract::<super::params::RobotParams>() {
        return Ok(p.as_input());
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = room(obj, path, obj.len()?)?;
        for (i, item) in obj.try_iter()?.enumerate() {
            if i % SIGNAL_EVERY == SIGNAL_EVERY - 1 {
                obj.py().check_signals()?;
            }
            out.push(input_at(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(Input::List(out));
    }
    unmasked(obj, path)?;
    if let Some(list) = float_array(obj, path)? {
        return Ok(list);
    }
    by_protocol(obj, path, depth)
}

/// [`input_at`] of what is none of the common types: another sequence (a `range`, a user's
/// `collections.abc.Sequence`) item by item, a numpy scalar or array through `__index__`,
/// `tolist` or `__float__`; otherwise unsupported, by its repr.
fn by_protocol(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Input> {
    let input_at = |obj: &Bound<'_, PyAny>, path: &str| input_at(obj, path, depth + 1);
    // Any other sequence (a `range`, a user's `collections.abc.Sequence`) item by item, but
    // bytes and the like, which are numbers only by accident.
    if obj.is_instance(&sequence_abc(obj.py())?)?
        && !(obj.is_instance_of::<pyo3::types::PyBytes>()
            || obj.is_instance_of::<pyo3::types::PyByteArray>())
    {
        // Its length first: a lazy sequence of 10¹² items is refused, not read.
        let len = match obj.len() {
            Ok(n) => n,
            Err(e) => return refused_conversion(obj, path, e, "__len__"),
        };
        let mut out = room(obj, path, len)?;
        let items = match obj.try_iter() {
            Ok(items) => items,
            Err(e) => return refused_conversion(obj, path, e, "__iter__"),
        };
        for (i, item) in items.enumerate() {
            if i >= len {
                break;
            }
            if i % SIGNAL_EVERY == SIGNAL_EVERY - 1 {
                obj.py().check_signals()?;
            }
            match item {
                Ok(item) => out.push(input_at(&item, &format!("{path}[{i}]"))?),
                Err(e) => return refused_conversion(obj, path, e, "__getitem__"),
            }
        }
        return Ok(Input::List(out));
    }
    let ty = obj.get_type();
    // numpy scalars and other integers by their `__index__`.
    if ty.hasattr("__index__")? && !obj.hasattr("shape")? {
        return match obj.extract::<i128>() {
            Ok(i) => Ok(Input::Int(i)),
            Err(e) => refused_conversion(obj, path, e, "__index__"),
        };
    }
    // numpy arrays of other types: through their Python equivalents.
    if ty.hasattr("tolist")? {
        let plain = match obj.call_method0("tolist") {
            Ok(p) => p,
            Err(e) => return refused_conversion(obj, path, e, "tolist"),
        };
        if !plain.is(obj) {
            return input_at(&plain, path);
        }
    }
    if ty.hasattr("__float__")? {
        return match obj.extract::<f64>() {
            Ok(x) => Ok(Input::Float(x)),
            Err(e) => refused_conversion(obj, path, e, "__float__"),
        };
    }
    Ok(Input::Unsupported(repr(obj)))
}

/// Refuses, as a `MemoryError`, building a scenario that would not fit in the memory left
/// (Rust aborts the process on a failed allocation: a large sampled reference under a memory
/// limit did). Room for `bytes` is reserved and released first, which under an address-space
/// limit fails where building would; without one it reserves address space and touches no
/// page. The reservations, 128 bytes a number given in Python (arrays included), 64 a byte of
/// TOML text and 512 an item of a long list while it is read (a row of an array, read into
/// values of its own, then built), are above the peaks measured (docs/benchmarks.md, "Memory
/// and identification").
pub(super) fn headroom(bytes: usize, what: &str) -> PyResult<()> {
    if bytes < (64 << 20) {
        return Ok(());
    }
    let mut probe: Vec<u8> = Vec::new();
    probe.try_reserve_exact(bytes).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(std::format!(
            "not enough memory for {what} (about {} MB needed)",
            bytes >> 20
        ))
    })
}

/// Room for a list of `len` values, or `MemoryError` (never an abort); a list longer than any
/// scenario field could hold (10⁹ values) is refused naming `path`.
fn room(obj: &Bound<'_, PyAny>, path: &str, len: usize) -> PyResult<Vec<Input>> {
    const MAX_ITEMS: usize = 1_000_000_000;
    if len > MAX_ITEMS {
        return Err(errors::parameter(
            obj.py(),
            &ParameterError::new(
                path,
                Input::Unsupported(format!("a sequence of {} items", crate::Num(len as f64))),
                "a list of at most 1e+09 items",
            ),
        ));
    }
    // A long list (a sampled reference's) is checked for room to read and build it whole
    // before any of it is read: the conversion itself ran out of memory and aborted.
    if len >= 100_000 {
        headroom(
            len.saturating_mul(512),
            &format!("reading {path} ({len} items)"),
        )?;
    }
    let mut out = Vec::new();
    out.try_reserve_exact(len).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "cannot hold {path} ({len} items) in memory"
        ))
    })?;
    Ok(out)
}

/// A Python integer too large for 128 bits, described by its size (its digits could be
/// thousands).
fn big_int(obj: &Bound<'_, PyAny>) -> String {
    let bits = obj
        .call_method0("bit_length")
        .and_then(|b| b.extract::<u64>())
        .unwrap_or(0);
    let digits = (bits as f64 * core::f64::consts::LOG10_2).floor() as u64 + 1;
    match obj.lt(0i32) {
        Ok(true) => format!(
            "a negative integer of {digits} digits (about -1e+{})",
            digits - 1
        ),
        _ => format!("an integer of {digits} digits (about 1e+{})", digits - 1),
    }
}

/// Refuses a numpy masked array (`numpy.ma.MaskedArray`, `numpy.ma.masked`) as `field`: read as
/// an array, its mask would be dropped and the values under it used as data. Every masked
/// array is refused, one with no entry masked too (the mask is lost either way); other values,
/// plain arrays among them, pass. Only a subclass of `numpy.ndarray` is looked at further.
pub(super) fn unmasked(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<()> {
    use pyo3::sync::PyOnceLock;
    use pyo3::type_object::PyTypeInfo;
    use pyo3::types::PyType;
    static MASKED: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    let py = obj.py();
    if obj.cast::<numpy::PyUntypedArray>().is_err()
        || obj.get_type().is(numpy::PyUntypedArray::type_object(py))
        || !obj.is_instance(MASKED.import(py, "numpy.ma", "MaskedArray")?)?
    {
        return Ok(());
    }
    let masked = py
        .import("numpy.ma")?
        .call_method1("count_masked", (obj,))
        .and_then(|n| n.extract::<u64>())
        .unwrap_or(0);
    let size = obj
        .getattr("size")
        .and_then(|n| n.extract::<u64>())
        .unwrap_or(0);
    Err(errors::parameter(
        py,
        &ParameterError::new(
            field,
            Input::Unsupported(format!(
                "a numpy masked array ({masked} of its {size} entries masked)"
            )),
            "a plain array or list of numbers, not a masked array (its mask would be dropped and the values under it read): pass a.filled(value), or numpy.asarray(a) if no entry is masked",
        ),
    ))
}

/// `collections.abc.Sequence`.
fn sequence_abc(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    py.import("collections.abc")?.getattr("Sequence")
}

/// A numpy array of `float64` (1-d or more) as nested lists of numbers, read in Rust (no Python
/// object per element); `None` for anything else. A large one is checked for room first (160
/// bytes an element: its value here and what building a scenario from it takes, with a margin:
/// docs/benchmarks.md, "Memory and identification"): without the check, a large array under a
/// memory limit aborted the process.
fn float_array(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Option<Input>> {
    use numpy::PyArrayMethods;
    let Ok(a) = obj.cast::<numpy::PyArrayDyn<f64>>() else {
        return Ok(None);
    };
    let Ok(ro) = a.try_readonly() else {
        return Ok(None);
    };
    let view = ro.as_array();
    let elements = view.len();
    headroom(
        elements.saturating_mul(160),
        &format!(
            "reading {} (an array of {elements} numbers)",
            if path.is_empty() { "the input" } else { path }
        ),
    )?;
    fn nest(v: numpy::ndarray::ArrayViewD<'_, f64>) -> Input {
        if v.ndim() == 0 {
            return Input::Float(v.iter().next().copied().unwrap_or(f64::NAN));
        }
        if v.ndim() == 1 {
            return Input::List(v.iter().map(|x| Input::Float(*x)).collect());
        }
        Input::List(v.outer_iter().map(|row| nest(row.into_dyn())).collect())
    }
    Ok(Some(nest(view)))
}

/// The outcome of a value whose own conversion (`how`) raised `e`: a `BaseException` that is not
/// an `Exception` (Ctrl-C, `SystemExit`) or a `MemoryError` unchanged, anything else a
/// `ParameterError` at `path` with `e` as its cause.
fn refused_conversion(obj: &Bound<'_, PyAny>, path: &str, e: PyErr, how: &str) -> PyResult<Input> {
    let py = obj.py();
    if !e.is_instance_of::<pyo3::exceptions::PyException>(py)
        || e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py)
    {
        return Err(e);
    }
    let kind = e
        .get_type(py)
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    let refused = errors::parameter(
        py,
        &ParameterError::new(
            path,
            Input::Unsupported(repr(obj)),
            format!(
                "a value that converts to a number (its {how} raised {kind}: {})",
                e.value(py)
            ),
        ),
    );
    refused.set_cause(py, Some(e));
    Err(refused)
}

/// Keyword arguments as an input table.
pub fn kwargs(kw: Option<&Bound<'_, PyDict>>) -> PyResult<Input> {
    match kw {
        Some(d) => input(d.as_any()),
        None => Ok(Input::Map(Vec::new())),
    }
}

/// An input back as a Python value.
pub fn input_to_py<'py>(py: Python<'py>, v: &Input) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Input::Null => py.None().into_bound(py),
        Input::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Input::Int(i) => i.into_pyobject(py)?.into_any(),
        Input::Float(x) => PyFloat::new(py, *x).into_any(),
        Input::Str(s) | Input::Unsupported(s) => PyString::new(py, s).into_any(),
        Input::List(items) => {
            let out = PyList::empty(py);
            for x in items {
                out.append(input_to_py(py, x)?)?;
            }
            out.into_any()
        }
        Input::Map(entries) => {
            let out = PyDict::new(py);
            for (k, x) in entries {
                out.set_item(k, input_to_py(py, x)?)?;
            }
            out.into_any()
        }
    })
}

/// Any serialisable core value (a scenario, metrics) as plain Python data.
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, v).map_err(|e| errors::simulation(py, e.to_string()))
}

/// Field `name` of a serialised value (`getattr` on `RobotParams` and `Scenario`).
pub fn field<'py, T: serde::Serialize>(
    py: Python<'py>,
    of: &T,
    type_name: &str,
    name: &str,
) -> PyResult<Bound<'py, PyAny>> {
    match serde_json::to_value(of) {
        Ok(serde_json::Value::Object(m)) if m.contains_key(name) => to_py(py, &m.get(name)),
        _ => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "{type_name} has no field {name:?}"
        ))),
    }
}

pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_default()
}

/// `N` finite floats from any sequence (list, tuple, 1-d array), or a `ParameterError` naming
/// `field` (and `field[i]` for a bad entry).
pub fn floats<const N: usize>(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; N]> {
    floats_in::<N>(obj, field, "")
}

/// As [`floats`], with `context` (e.g. " (returned at t = 0.3 s)") after what was expected.
pub fn floats_in<const N: usize>(
    obj: &Bound<'_, PyAny>,
    field: &str,
    context: &str,
) -> PyResult<[f64; N]> {
    let py = obj.py();
    let bad = |value: Input, expected: String| {
        errors::parameter(py, &ParameterError::new(field, value, expected + context))
    };
    let shape = format!("a sequence of {N} numbers");
    // A sized value of another length is refused before it is read (a lazy range of 10¹²).
    if !obj.is_instance_of::<PyString>() {
        let len = match obj.len() {
            Ok(n) => Some(n),
            // A MemoryError or a BaseException (KeyboardInterrupt) from `__len__` passes
            // through; another error means "no length": the value is read below.
            Err(e)
                if !e.is_instance_of::<pyo3::exceptions::PyException>(py)
                    || e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py) =>
            {
                return Err(e)
            }
            Err(_) => None,
        };
        if let Some(n) = len {
            if n != N {
                let got = match obj.getattr("shape") {
                    Ok(s) => Input::Unsupported(format!("an array of shape {}", repr(&s))),
                    Err(_) => {
                        Input::Unsupported(format!("a sequence of {} items", crate::Num(n as f64)))
                    }
                };
                return Err(bad(got, shape));
            }
        }
    }
    let got = || match obj.getattr("shape") {
        Ok(s) => Input::Unsupported(format!("an array of shape {}", repr(&s))),
        Err(_) => Input::Unsupported(repr(obj)),
    };
    let Input::List(items) = input_at(obj, field, 0)? else {
        return Err(bad(got(), shape));
    };
    if items.len() != N {
        return Err(bad(got(), shape));
    }
    let mut out = [0.0; N];
    for (i, (slot, item)) in out.iter_mut().zip(&items).enumerate() {
        // The one rule for numbers: int or float (numpy's too), not bool, str or complex.
        let x = match item {
            Input::Float(x) => *x,
            Input::Int(v) => *v as f64,
            _ => f64::NAN,
        };
        if !x.is_finite() {
            let expected = match item {
                Input::Bool(_) => "a finite number, not a bool",
                _ => "a finite number",
            };
            return Err(errors::parameter(
                py,
                &ParameterError::new(
                    format!("{field}[{i}]"),
                    item.clone(),
                    String::from(expected) + context,
                ),
            ));
        }
        *slot = x;
    }
    Ok(out)
}
