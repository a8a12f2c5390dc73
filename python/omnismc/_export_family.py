"""The sliding-mode family's part of both exports: a scenario's ``controller.sliding_mode`` table
(surface, reaching law, estimator) checked against what the C API's composite settings hold
(``OmnismcSlidingModeSettings``, include/omnismc.h), and written as Rust ``const``\\ s of the
core's types or as a C initialiser; see `omnismc.export`."""

from __future__ import annotations

from typing import Any, Dict, List, Tuple

from .errors import ParameterError

#: The parts of a composition, in ``SlidingModeSettings``' order.
PARTS = ("surface", "reaching", "estimator")
#: Each part's kinds and the fields each kind sets (the C structs'
#: ``OmnismcSlidingModeSurface``, ``…Reaching``, ``…Estimator``: a ``kind`` and every kind's
#: fields; the reaching law's ``switching`` is the C ``switching`` tag and its ``width``).
FAMILY_FIELDS: Dict[str, Dict[str, Tuple[str, ...]]] = {
    "surface": {
        "linear": ("lambda",),
        "integral": ("lambda", "k_i", "integral_bound"),
        "terminal": ("beta", "power", "region"),
        "nonsingular_terminal": ("beta", "power"),
        "fast_terminal": ("alpha", "beta", "power", "region"),
    },
    "reaching": {
        "constant": ("eta", "switching"),
        "exponential": ("eta", "k", "switching"),
        "power_rate": ("k", "alpha"),
        "super_twisting": ("k1", "k2", "integrator_bound"),
    },
    "estimator": {
        "none": (),
        "nominal": (),
        "eso": ("bandwidth",),
        "adaptive_gain": ("gamma", "decay", "band", "eta_min", "eta_max"),
    },
}
_WHERE = "controller.sliding_mode"


def _refuse(field: str, value: Any, why: str, expected: str) -> ParameterError:
    return ParameterError(f"cannot export {field}: {why}", field=field, value=value, expected=expected)


def parts(settings: Dict[str, Any]) -> Dict[str, Tuple[str, Dict[str, Any]]]:
    """``{part: (kind, fields)}`` of a scenario's ``sliding_mode`` table, each part's kind and
    fields checked against the C API's (refused naming ``controller.sliding_mode.<part>...``)."""
    extra = sorted(set(settings) - set(PARTS))
    if extra:
        raise _refuse(
            f"{_WHERE}.{extra[0]}", settings[extra[0]], f"a composition has no {extra[0]}", f"parts of {list(PARTS)}"
        )
    out: Dict[str, Tuple[str, Dict[str, Any]]] = {}
    for part in PARTS:
        value = settings[part]
        kinds = FAMILY_FIELDS[part]
        fields: Dict[str, Any]
        if isinstance(value, str):
            kind, fields = value, {}
        elif isinstance(value, dict) and len(value) == 1:
            ((kind, fields),) = value.items()
        else:
            raise _refuse(f"{_WHERE}.{part}", value, f"not a {part} table", f"one of {list(kinds)}")
        if kind not in kinds:
            raise _refuse(f"{_WHERE}.{part}.{kind}", kind, f"the C API has no {kind} {part}", f"one of {list(kinds)}")
        unknown = sorted(set(fields) - set(kinds[kind]))
        if unknown:
            raise _refuse(
                f"{_WHERE}.{part}.{kind}.{unknown[0]}",
                fields[unknown[0]],
                f"the C API's {kind} {part} has no {unknown[0]}",
                f"fields of {list(kinds[kind])}",
            )
        out[part] = (kind, dict(fields))
    return out


def _switching(value: Any) -> Tuple[str, float]:
    """``("sign", 0.0)``, ``("saturation", width)`` or ``("tanh", width)`` of a switching value."""
    if value == "sign":
        return "sign", 0.0
    ((name, width),) = value.items()
    return name, float(width)


def _camel(snake: str) -> str:
    return "".join(w.capitalize() for w in snake.split("_"))


def rust_consts(family: Dict[str, Tuple[str, Dict[str, Any]]], num: Any) -> List[str]:
    """``SURFACE``, ``REACHING`` and ``ESTIMATOR`` as Rust ``const``\\ s of the core's part
    types in ``f64`` (``Vector3::new`` per axis, each value exact as ``num`` writes it)."""

    def value(field: str, v: Any) -> str:
        if field == "switching":
            name, width = _switching(v)
            return "Switching::Sign" if name == "sign" else f"Switching::{_camel(name)}({num(width)})"
        if isinstance(v, (list, tuple)):
            return "Vector3::new(" + ", ".join(num(x) for x in v) + ")"
        return str(num(v))

    docs = {
        "surface": "The sliding surface (its fields' units: `omnismc::Surface`).",
        "reaching": "The reaching law (`omnismc::Reaching`).",
        "estimator": "The model and disturbance compensation, or adaptive gain (`omnismc::Estimator`).",
    }
    out: List[str] = []
    for part in PARTS:
        kind, fields = family[part]
        ty = _camel(part)
        head = f"pub const {part.upper()}: {ty}<f64> = {ty}::{_camel(kind)}"
        out.append(f"/// {docs[part]}")
        if not fields:
            out.append(head + ";")
            continue
        out.append(head + " {")
        out += [f"    {k}: {value(k, v)}," for k, v in fields.items()]
        out.append("};")
    return out


def uses_switching(family: Dict[str, Tuple[str, Dict[str, Any]]]) -> bool:
    """Whether the Rust consts name ``Switching`` (a constant or exponential reaching law)."""
    return "switching" in family["reaching"][1]


def c_initialiser(family: Dict[str, Tuple[str, Dict[str, Any]]], input_limit: Any, num: Any) -> List[str]:
    """The lines of an ``OmnismcSlidingModeSettings`` designated initialiser (``{`` to ``}``):
    each part's ``kind`` tag and the fields its kind reads (the other kinds' zero)."""

    def c(v: Any) -> str:
        if isinstance(v, (list, tuple)):
            return "{" + ", ".join(num(x) for x in v) + "}"
        return str(num(v))

    out = ["{"]
    for part in PARTS:
        kind, fields = family[part]
        items = [f".kind = OMNISMC_{part.upper()}_{kind.upper()}"]
        for k, v in fields.items():
            if k == "switching":
                name, width = _switching(v)
                items += [f".switching = OMNISMC_SWITCHING_{name.upper()}", f".width = {num(width)}"]
            else:
                items.append(f".{k} = {c(v)}")
        out.append(f"        .{part} = {{" + ", ".join(items) + "},")
    out.append(f"        .input_limit = {num(input_limit or 0.0)},")
    out.append("    }")
    return out
