"""A scenario's controller for firmware: C initialisers for the C API's settings structs
(:func:`export_c`) and Rust ``const``\\ s for a ``no_std`` crate (:func:`export_rust`).

What is written: the controller (SMC or ASMC-RBF with every setting resolved: ``input_scale =
"auto"`` becomes the operating ranges the scenario's run divides by), the sliding surface, the
robot model (the controller's ``params``), the control period and the actuator limits, the
reference when the target can express it (C: a circle; Rust: a circle, a line or a
figure-eight), and, apart, the simulated robot and run (the true ``plant_params``, ``dt``,
``t_end``, the start, the software-in-the-loop fields), for a software-in-the-loop check such as
``examples/c/firmware_sil.c``. A comment names the source scenario and the package version.

Every value is exact: written as the shortest decimal that reads back as the same double
(Python's ``repr(float)``), so the exported controller in ``double`` (``f64``) is the
scenario's own, bit for bit. A scenario whose controller the target cannot express is refused
with :class:`omnismc.ParameterError` naming what.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import IO, Any, Dict, List, Optional, Sequence, Union, cast

from . import _args
from ._api import ROBOT_FIELDS, Scenario
from ._core import ASMC_RBF_FIELDS, __version__
from .errors import ParameterError

#: The settings of each controller the C API's structs hold (``OmnismcAsmcRbfSettings``; SMC:
#: the compensation argument of ``omnismc_smc_init``).
C_SETTINGS = {
    "smc": ("model",),
    "asmc_rbf": tuple(ASMC_RBF_FIELDS),
}
#: The references each target can build.
C_REFERENCES = ("circle",)
RUST_REFERENCES = ("circle", "line", "figure_eight")
#: The simulation fields a software-in-the-loop example reproduces; the others make its run
#: differ from the scenario's (listed in the export).
NOT_REPRODUCED = ("drift", "disturbance", "noise", "sensor_dropout")


def num(v: Any) -> str:
    """``v`` as the shortest decimal that reads back as the same double, valid C and Rust
    (``25.0``, ``1e-05``, ``-0.6283185307179586``)."""
    f = float(v)
    if not math.isfinite(f):
        raise ParameterError(f"cannot export {f!r}: not a finite number", field="", value=f, expected="a finite number")
    text = repr(f)
    return text if any(c in text for c in ".en") else text + ".0"


def _refuse(field: str, value: Any, why: str, expected: str) -> ParameterError:
    return ParameterError(f"cannot export {field}: {why}", field=field, value=value, expected=expected)


class _Spec:
    """A scenario's controller, surface, model, reference and run, resolved and checked for a
    target."""

    def __init__(self, scenario: Scenario, target: str, include_reference: bool) -> None:
        if not isinstance(scenario, Scenario):
            raise _args.refuse("scenario", scenario, "an omnismc.Scenario")
        d = cast(Dict[str, Any], scenario.to_dict())
        self.scenario = scenario
        self.name = str(d["name"])
        controller = d["controller"]
        if not isinstance(controller, dict) or len(controller) != 1:
            raise _refuse("controller", controller, "not a controller table", "one of " + str(list(C_SETTINGS)))
        ((kind, settings),) = controller.items()
        if kind not in C_SETTINGS:
            raise _refuse(
                f"controller.{kind}", kind, f"the C API has no {kind} controller", f"one of {list(C_SETTINGS)}"
            )
        extra = sorted(set(settings) - set(C_SETTINGS[kind]))
        if extra:
            raise _refuse(
                f"controller.{kind}.{extra[0]}",
                settings[extra[0]],
                f"the C API's {kind} settings have no {extra[0]}",
                f"settings of {list(C_SETTINGS[kind])}",
            )
        self.kind = kind
        self.settings = dict(settings)
        if kind == "asmc_rbf" and settings["input_scale"] == "auto":
            # What the scenario's run divides by: its operating ranges.
            self.settings["input_scale"] = scenario.input_ranges()
        if kind == "smc" and settings["model"] not in ("nominal", "none"):
            raise _refuse(
                "controller.smc.model",
                settings["model"],
                "the C API compensates the nominal model or none",
                "'nominal' or 'none'",
            )
        surface = d["surface"]
        sw = surface["switching"]
        if sw == "sign":
            self.switching, self.width = "sign", 0.0
        elif isinstance(sw, dict) and len(sw) == 1 and next(iter(sw)) in ("saturation", "tanh"):
            ((self.switching, self.width),) = sw.items()
        else:
            raise _refuse(
                "surface.switching",
                sw,
                "the C API switches by sign, saturation or tanh",
                "'sign', {'saturation': width} or {'tanh': width}",
            )
        self.surface = surface
        self.model: Dict[str, Any] = d["params"]
        self.plant: Dict[str, Any] = d["plant_params"]
        self.input_limit = d["input_limit"]
        self.rate_limit = d["rate_limit"]
        self.dt = float(d["dt"])
        self.every = max(1, round(float(d["control_period"]) / self.dt))
        # The period the scenario's controller is sampled with (dt times its steps).
        self.period = self.dt * float(self.every)
        self.control_period = float(d["control_period"])
        self.d = d
        ((rkind, rvalue),) = d["reference"].items()
        allowed = C_REFERENCES if target == "c" else RUST_REFERENCES
        self.reference: Optional[Dict[str, Any]] = None
        self.reference_kind = rkind
        if include_reference:
            if rkind not in allowed:
                what = (
                    "the C API samples circles only (OmnismcCircle)"
                    if target == "c"
                    else "a no_std crate has no allocator for sampled references"
                )
                raise _refuse(
                    f"reference.{rkind}",
                    rkind,
                    f"{what}; export the controller alone with "
                    "reference=False (omnismc export ... --no-reference) and sample the reference in "
                    "the firmware",
                    f"a reference of {list(allowed)}, or reference=False",
                )
            self.reference = dict(rvalue)
        self.start = [float(v) for v in scenario.start_state]
        self.not_reproduced = [k for k in NOT_REPRODUCED if d.get(k) is not None]


def _source_line(spec: _Spec, source: Optional[str]) -> str:
    origin = f" from {source}" if source else ""
    line = f"Generated by omnismc {__version__} (`omnismc export`){origin}, scenario {spec.name!r}: do not edit."
    # A file or scenario name is the user's text inside a comment: no line break and no `*/`
    # may end the comment early (a name "a*/b.toml" broke the header; a crafted one injected code),
    # and no `/*` may open one in it (gcc -Wall -Werror refuses "/*" within a comment). Control
    # characters (NUL, line breaks, C1, the Unicode line separators) become "?".
    text = "".join(c if c.isprintable() else "?" for c in line)
    while "*/" in text or "/*" in text:
        text = text.replace("*/", "* /").replace("/*", "/ *")
    return text


# ----- C ----------------------------------------------------------------------------------------


def _c_array(values: Sequence[Any]) -> str:
    return "{" + ", ".join(num(v) for v in values) + "}"


def _c_rows(rows: Sequence[Sequence[Any]], indent: str) -> str:
    return "{\n" + ",\n".join(indent + "    " + _c_array(r) for r in rows) + "\n" + indent + "}"


def export_c(
    scenario: Scenario, path: Optional[Union[str, Path]] = None, *, source: Optional[str] = None, reference: bool = True
) -> str:
    """The C header of ``scenario``'s controller for the C API (``#include "omnismc.h"``):
    ``static inline`` functions returning the initialised settings structs —
    ``omnismc_settings_model()`` (``OmnismcRobotParams``), ``omnismc_settings_surface()``
    (``OmnismcSurface``), ``omnismc_settings_asmc_rbf()`` (``OmnismcAsmcRbfSettings``) or, for SMC,
    ``OMNISMC_SETTINGS_COMPENSATION``, ``omnismc_settings_circle()`` (``OmnismcCircle``) — and
    macros for the controller (``OMNISMC_SETTINGS_ASMC_RBF`` or ``OMNISMC_SETTINGS_SMC``), its
    period and limits; then the simulated robot and run under ``OMNISMC_SIM_*`` and
    ``omnismc_sim_plant()``, ``omnismc_sim_initial_state()``. Written to ``path`` when given (whole
    or not at all); returned. ``source`` names the scenario file in the comment. ``reference=False``
    leaves the reference out (the C API samples circles only; another reference is otherwise
    refused)."""
    checked = None if path is None else _args.path("path", path)
    reference = _args.flag("reference", reference)
    if source is not None and not isinstance(source, str):
        raise _args.refuse("source", source, "a str (the scenario file named in the comment) or None")
    spec = _Spec(scenario, "c", reference)
    s, g = spec.settings, spec
    lines: List[str] = [
        "/* " + _source_line(spec, source),
        " * Every value is exact: the shortest decimal that reads back as the scenario's double, so the",
        " * controller built from these settings in double is the scenario's, bit for bit.",
        " * Firmware: the settings structs and the OMNISMC_SETTINGS_* macros. Simulation only (the",
        " * scenario's robot and run, for a software-in-the-loop check): OMNISMC_SIM_* and omnismc_sim_*. */",
        "#ifndef OMNISMC_SETTINGS_H",
        "#define OMNISMC_SETTINGS_H",
        "",
        '#include "omnismc.h"',
        "",
    ]
    if g.kind == "asmc_rbf":
        lines += [
            "/* The controller: the ASMC-RBF (omnismc_asmc_rbf_init with omnismc_settings_asmc_rbf()). */",
            "#define OMNISMC_SETTINGS_ASMC_RBF 1",
        ]
    else:
        comp = "OMNISMC_COMPENSATION_NOMINAL" if s["model"] == "nominal" else "OMNISMC_COMPENSATION_NONE"
        lines += [
            "/* The controller: classical SMC (omnismc_smc_init with OMNISMC_SETTINGS_COMPENSATION and",
            " * OMNISMC_SETTINGS_INPUT_LIMIT). */",
            "#define OMNISMC_SETTINGS_SMC 1",
            f"#define OMNISMC_SETTINGS_COMPENSATION {comp}",
        ]
    lines += [
        "/* The sample period the controller is given, s (the scenario's dt times its steps per sample). */",
        f"#define OMNISMC_SETTINGS_CONTROL_PERIOD {num(g.period)}",
        "/* Wheel input limit, input units (0: none): the controller clips to it and the actuators saturate at it. */",
        f"#define OMNISMC_SETTINGS_INPUT_LIMIT {num(g.input_limit or 0.0)}",
        "/* Wheel input rate limit, input units per second (0: none): the firmware loop applies it. */",
        f"#define OMNISMC_SETTINGS_RATE_LIMIT {num(g.rate_limit or 0.0)}",
        "",
        "/* The robot the controller believes in (the scenario's params). */",
        "static inline OmnismcRobotParams omnismc_settings_model(void) {",
        "    OmnismcRobotParams p = {" + ", ".join(f".{k} = {num(g.model[k])}" for k in ROBOT_FIELDS) + "};",
        "    return p;",
        "}",
        "",
        "/* The sliding surface and reaching law. */",
        "static inline OmnismcSurface omnismc_settings_surface(void) {",
        "    OmnismcSurface s = {.lambda = "
        + _c_array(g.surface["lambda"])
        + ", .eta = "
        + _c_array(g.surface["eta"])
        + f", .switching = OMNISMC_SWITCHING_{g.switching.upper()}, .width = {num(g.width)}"
        + "};",
        "    return s;",
        "}",
        "",
    ]
    if g.kind == "asmc_rbf":
        centers = [list(col) for col in zip(*s["centers"])]  # [neuron][input]

        def opt(v: Any) -> str:
            """An optional setting: 0 for none, as the C API reads it."""
            return num(v if v is not None else 0.0)

        lines += [
            "/* The ASMC-RBF's nets and adaptation (arrays [net][...] for W, V, Z; centres [neuron][input]). */",
            "static inline OmnismcAsmcRbfSettings omnismc_settings_asmc_rbf(void) {",
            "    OmnismcAsmcRbfSettings a = {",
            f"        .learning_rate = {_c_array(s['learning_rate'])},",
            f"        .momentum = {num(s['momentum'])},",
            f"        .centers = {_c_rows(centers, '        ')},",
            f"        .widths = {_c_array(s['widths'])},",
            f"        .initial_weights = {_c_rows(s['initial_weights'], '        ')},",
            f"        .input_scale = {_c_rows(s['input_scale'], '        ')},",
            f"        .leakage = {num(s['leakage'])},",
            f"        .weight_bound = {opt(s['weight_bound'])},",
            f"        .adaptation_band = {opt(s['adaptation_band'])},",
            f"        .e_modification = {num(s['e_modification'])},",
            f"        .estimate_range = {opt(s['estimate_range'])},",
            f"        .input_limit = {opt(g.input_limit)},",
            "    };",
            "    return a;",
            "}",
            "",
        ]
    if g.reference is not None:
        r = g.reference
        lines += [
            "/* The reference: a circle of radius m, laps per second, heading rate rad/s (omnismc_circle_sample). */",
            "#define OMNISMC_SETTINGS_CIRCLE 1",
            "static inline OmnismcCircle omnismc_settings_circle(void) {",
            f"    OmnismcCircle c = {{.radius = {num(r['radius'])}, .frequency = {num(r['frequency'])}, "
            f".yaw_rate = {num(r['yaw_rate'])}}};",
            "    return c;",
            "}",
            "",
        ]
    d = g.d
    lines += [
        "/* ---- Simulation only: the scenario's robot and run, to check the firmware in the loop. ---- */",
        f"#define OMNISMC_SIM_DT {num(g.dt)}",
        f"#define OMNISMC_SIM_T_END {num(d['t_end'])}",
        "/* The encoder observer's period, s (the scenario's control_period as given). */",
        f"#define OMNISMC_SIM_OBSERVER_PERIOD {num(g.control_period)}",
        f"#define OMNISMC_SIM_STEADY_STATE_FROM {num(d['metrics']['steady_state_from'])}",
        "/* Computation delay, s: each output takes effect this long after its sample. */",
        f"#define OMNISMC_SIM_COMPUTE_DELAY {num(d['compute_delay'] or 0.0)}",
        "/* Encoders, counts per revolution (0: exact velocities), and the observer's bandwidth, rad/s. */",
        f"#define OMNISMC_SIM_ENCODER_RESOLUTION {int(d['encoder_resolution'] or 0)}u",
        f"#define OMNISMC_SIM_ENCODER_BANDWIDTH {num(d['encoder_bandwidth'] or 1000.0)}",
        "/* The measured yaw wrapped to (-pi, pi] (1) or not (0). */",
        f"#define OMNISMC_SIM_HEADING_WRAP {1 if d['heading_wrap'] else 0}",
        "/* PWM steps per polarity over +-OMNISMC_SETTINGS_INPUT_LIMIT (0: continuous). */",
        f"#define OMNISMC_SIM_PWM_RESOLUTION {int(d['pwm_resolution'] or 0)}",
        "/* 1 when a loop of the C API reproduces the scenario's run; 0 when the scenario uses "
        + (
            "what it does not model: " + ", ".join(g.not_reproduced)
            if g.not_reproduced
            else "noise, a disturbance, drift or lost samples"
        )
        + ". */",
        f"#define OMNISMC_SIM_REPRODUCIBLE {0 if g.not_reproduced or g.reference is None else 1}",
        "/* The simulated robot (the scenario's plant_params). */",
        "static inline OmnismcRobotParams omnismc_sim_plant(void) {",
        "    OmnismcRobotParams p = {" + ", ".join(f".{k} = {num(g.plant[k])}" for k in ROBOT_FIELDS) + "};",
        "    return p;",
        "}",
        "",
        "/* The start [x, y, phi, xdot, ydot, phidot] into out (6 doubles). */",
        "static inline void omnismc_sim_initial_state(double out[6]) {",
        "    const double x[6] = " + _c_array(g.start) + ";",
        "    for (int i = 0; i < 6; ++i) {",
        "        out[i] = x[i];",
        "    }",
        "}",
        "",
        "#endif /* OMNISMC_SETTINGS_H */",
        "",
    ]
    text = "\n".join(lines)
    _write(checked, text)
    return text


# ----- Rust -------------------------------------------------------------------------------------


def _r_array(values: Sequence[Any]) -> str:
    return "[" + ", ".join(num(v) for v in values) + "]"


def _r_whole(value: Any) -> str:
    """A whole number as Rust's ``Some(n)``, ``None`` as ``None``."""
    return "None" if value is None else f"Some({int(value)})"


def _r_rows(rows: Sequence[Sequence[Any]], indent: str = "") -> str:
    return "[\n" + "".join(f"{indent}    {_r_array(r)},\n" for r in rows) + indent + "]"


def _r_use(names: Sequence[str]) -> str:
    """A `use` list as rustfmt orders it (lower case first)."""
    ordered = sorted(names, key=lambda n: (not n[:1].islower(), n))
    return ordered[0] if len(ordered) == 1 else "{" + ", ".join(ordered) + "}"


def _r_option(v: Any) -> str:
    return "None" if v is None else f"Some({num(v)})"


def export_rust(
    scenario: Scenario, path: Optional[Union[str, Path]] = None, *, source: Optional[str] = None, reference: bool = True
) -> str:
    """The Rust module of ``scenario``'s controller for a ``no_std`` firmware crate that depends
    on ``omnismc`` (``default-features = false, features = ["libm"]``): ``const``\\ s of every
    value (``MODEL``, ``LAMBDA``, ``ETA``, ``SWITCHING``, the ASMC-RBF's nets, ``CONTROL_PERIOD``,
    ``INPUT_LIMIT``, ``RATE_LIMIT``, the reference's), and functions generic over the scalar that
    build them: ``model::<f32>()``, ``surface()``, ``settings()`` (ASMC-RBF), ``controller()``,
    ``reference()`` (each value rounded to ``T`` as ``omnismc::lit`` rounds). The module ``sim``
    holds the simulated robot and run (``PLANT``, ``DT``, ``T_END``, ``INITIAL_STATE``, the
    software-in-the-loop fields). Written to ``path`` when given (whole or not at all); returned.
    ``reference=False`` leaves the reference out (waypoints and sampled references need ``std``
    and are refused otherwise)."""
    checked = None if path is None else _args.path("path", path)
    reference = _args.flag("reference", reference)
    if source is not None and not isinstance(source, str):
        raise _args.refuse("source", source, "a str (the scenario file named in the comment) or None")
    spec = _Spec(scenario, "rust", reference)
    s, g = spec.settings, spec
    uses = ["lit", "Error", "RobotParams", "Scalar", "SlidingSurface", "Switching"]
    if g.kind == "asmc_rbf":
        uses += ["AsmcRbf", "AsmcRbfSettings"]
    else:
        uses += ["ModelCompensation", "Smc"]
    ref_type = {"circle": "Circle", "line": "Line", "figure_eight": "FigureEight"}.get(g.reference_kind, "")
    if g.reference is not None:
        uses.append(ref_type)
    na = ["Vector3"] + (["SMatrix", "SVector"] if g.kind == "asmc_rbf" else [])
    sw = {
        "sign": "Switching::Sign",
        "saturation": f"Switching::Saturation({num(g.width)})",
        "tanh": f"Switching::Tanh({num(g.width)})",
    }[g.switching]
    out: List[str] = [
        "// " + _source_line(spec, source),
        "// Every value is exact: the shortest decimal that reads back as the scenario's f64, so the",
        "// controller built in f64 is the scenario's, bit for bit; in f32 each value is rounded to",
        "// nearest (as the C API's float controllers and `RobotParams::cast` round).",
        "// Include it as `#[rustfmt::skip] mod settings;` (it is laid out as generated).",
        "#![allow(dead_code, clippy::approx_constant)]",
        "",
        f"use omnismc::nalgebra::{_r_use(na)};",
        f"use omnismc::{_r_use(uses)};",
        "",
        "/// The sample period the controller is given, s.",
        f"pub const CONTROL_PERIOD: f64 = {num(g.period)};",
        "/// Wheel input limit, input units (the controller clips to it; the actuators saturate at it).",
        f"pub const INPUT_LIMIT: Option<f64> = {_r_option(g.input_limit)};",
        "/// Wheel input rate limit, input units per second (applied by the firmware loop).",
        f"pub const RATE_LIMIT: Option<f64> = {_r_option(g.rate_limit)};",
        "/// The robot the controller believes in: M, I_v, L, k, c, I_w, r (`RobotParams::new`'s order).",
        f"pub const MODEL: [f64; 7] = {_r_array([g.model[k] for k in ROBOT_FIELDS])};",
        "/// Λ, 1/s.",
        f"pub const LAMBDA: [f64; 3] = {_r_array(g.surface['lambda'])};",
        "/// η, m/s², m/s², rad/s².",
        f"pub const ETA: [f64; 3] = {_r_array(g.surface['eta'])};",
        "/// The switching function.",
        f"pub const SWITCHING: Switching<f64> = {sw};",
        "",
        "fn robot<T: Scalar>(p: &[f64; 7]) -> Result<RobotParams<T>, Error> {",
        "    let [m, iv, l, k, c, iw, r] = *p;",
        "    RobotParams::new(lit(m), lit(iv), lit(l), lit(k), lit(c), lit(iw), lit(r))",
        "}",
        "",
        "/// The controller's model in `T`.",
        "pub fn model<T: Scalar>() -> Result<RobotParams<T>, Error> {",
        "    robot(&MODEL)",
        "}",
        "",
        "/// The sliding surface in `T`.",
        "pub fn surface<T: Scalar>() -> SlidingSurface<T> {",
        "    let v = |a: [f64; 3]| Vector3::new(lit(a[0]), lit(a[1]), lit(a[2]));",
        "    let switching = match SWITCHING {",
        "        Switching::Sign => Switching::Sign,",
        "        Switching::Saturation(w) => Switching::Saturation(lit(w)),",
        "        Switching::Tanh(w) => Switching::Tanh(lit(w)),",
        "    };",
        "    SlidingSurface {",
        "        lambda: v(LAMBDA),",
        "        eta: v(ETA),",
        "        switching,",
        "    }",
        "}",
        "",
    ]
    if g.kind == "asmc_rbf":
        out += [
            "/// Learning rates μ of the nets W, V, Z.",
            f"pub const LEARNING_RATE: [f64; 3] = {_r_array(s['learning_rate'])};",
            "/// Momentum α.",
            f"pub const MOMENTUM: f64 = {num(s['momentum'])};",
            "/// Neuron centres: row `i` for input `i`, column `j` for neuron `j`.",
            f"pub const CENTERS: [[f64; 5]; 5] = {_r_rows(s['centers'])};",
            "/// Neuron widths.",
            f"pub const WIDTHS: [f64; 5] = {_r_array(s['widths'])};",
            "/// Initial weights: row `i` for net `i` (W, V, Z).",
            f"pub const INITIAL_WEIGHTS: [[f64; 5]; 3] = {_r_rows(s['initial_weights'])};",
            "/// Input scales: row `i` divides net `i`'s inputs [e, ė, β_d, β̇_d, β̈_d].",
            f"pub const INPUT_SCALE: [[f64; 5]; 3] = {_r_rows(s['input_scale'])};",
            "/// σ-modification, 1/s.",
            f"pub const LEAKAGE: f64 = {num(s['leakage'])};",
            "/// Weight projection bound.",
            f"pub const WEIGHT_BOUND: Option<f64> = {_r_option(s['weight_bound'])};",
            "/// Adaptation band, m/s.",
            f"pub const ADAPTATION_BAND: Option<f64> = {_r_option(s['adaptation_band'])};",
            "/// e-modification, 1/m.",
            f"pub const E_MODIFICATION: f64 = {num(s['e_modification'])};",
            "/// Physical range of the estimates κ.",
            f"pub const ESTIMATE_RANGE: Option<f64> = {_r_option(s['estimate_range'])};",
            "",
            "/// The ASMC-RBF's settings in `T`.",
            "pub fn settings<T: Scalar>() -> AsmcRbfSettings<T> {",
            "    let o = |v: Option<f64>| v.map(lit::<T>);",
            "    AsmcRbfSettings {",
            "        learning_rate: Vector3::new(lit(LEARNING_RATE[0]), lit(LEARNING_RATE[1]), lit(LEARNING_RATE[2])),",
            "        momentum: lit(MOMENTUM),",
            "        centers: SMatrix::from_fn(|i, j| lit(CENTERS[i][j])),",
            "        widths: SVector::from_fn(|j, _| lit(WIDTHS[j])),",
            "        initial_weights: SMatrix::from_fn(|j, net| lit(INITIAL_WEIGHTS[net][j])),",
            "        input_scale: SMatrix::from_fn(|i, net| lit(INPUT_SCALE[net][i])),",
            "        leakage: lit(LEAKAGE),",
            "        weight_bound: o(WEIGHT_BOUND),",
            "        adaptation_band: o(ADAPTATION_BAND),",
            "        e_modification: lit(E_MODIFICATION),",
            "        estimate_range: o(ESTIMATE_RANGE),",
            "        input_limit: o(INPUT_LIMIT),",
            "    }",
            "}",
            "",
            "/// The controller in `T`, in its initial state.",
            "pub fn controller<T: Scalar>() -> Result<AsmcRbf<T>, Error> {",
            "    AsmcRbf::new(model()?, surface(), settings())",
            "}",
            "",
        ]
    else:
        comp = "ModelCompensation::Nominal" if s["model"] == "nominal" else "ModelCompensation::None"
        out += [
            "/// The SMC's model compensation.",
            f"pub const COMPENSATION: ModelCompensation = {comp};",
            "",
            "/// The controller in `T`, in its initial state.",
            "pub fn controller<T: Scalar>() -> Result<Smc<T>, Error> {",
            "    let smc = Smc::new(model()?, surface(), COMPENSATION)?;",
            "    match INPUT_LIMIT {",
            "        Some(limit) => smc.with_input_limit(lit(limit)),",
            "        None => Ok(smc),",
            "    }",
            "}",
            "",
        ]
    if g.reference is not None:
        r = g.reference
        if g.reference_kind == "circle":
            out += [
                "/// The reference: radius m, laps per second, heading rate rad/s.",
                f"pub const CIRCLE: [f64; 3] = {_r_array([r['radius'], r['frequency'], r['yaw_rate']])};",
                "",
                "/// The reference in `T`.",
                "pub fn reference<T: Scalar>() -> Result<Circle<T>, Error> {",
                "    Circle::new(lit(CIRCLE[0]), lit(CIRCLE[1]), lit(CIRCLE[2]))",
                "}",
                "",
            ]
        elif g.reference_kind == "line":
            out += [
                "/// The reference: a line from START (m, m, rad) at VELOCITY.",
                f"pub const LINE_START: [f64; 3] = {_r_array(r['start'])};",
                f"pub const LINE_VELOCITY: [f64; 3] = {_r_array(r['velocity'])};",
                "",
                "/// The reference in `T`.",
                "pub fn reference<T: Scalar>() -> Result<Line<T>, Error> {",
                "    let v = |a: [f64; 3]| Vector3::new(lit(a[0]), lit(a[1]), lit(a[2]));",
                "    Line::new(v(LINE_START), v(LINE_VELOCITY))",
                "}",
                "",
            ]
        else:
            out += [
                "/// The reference: a figure-eight of width m, height m, laps per second, heading rate rad/s.",
                f"pub const FIGURE_EIGHT: [f64; 4] = "
                f"{_r_array([r['width'], r['height'], r['frequency'], r['yaw_rate']])};",
                "",
                "/// The reference in `T`.",
                "pub fn reference<T: Scalar>() -> Result<FigureEight<T>, Error> {",
                "    let [w, h, f, y] = FIGURE_EIGHT;",
                "    FigureEight::new(lit(w), lit(h), lit(f), lit(y))",
                "}",
                "",
            ]
    d = g.d
    out += [
        "/// Simulation only: the scenario's robot and run, to check the firmware in the loop.",
        "pub mod sim {",
        "    /// The simulated robot (the scenario's `plant_params`), in `RobotParams::new`'s order.",
        f"    pub const PLANT: [f64; 7] = {_r_array([g.plant[k] for k in ROBOT_FIELDS])};",
        "    /// Integration step and duration, s.",
        f"    pub const DT: f64 = {num(g.dt)};",
        f"    pub const T_END: f64 = {num(d['t_end'])};",
        "    /// Integration steps per control sample.",
        f"    pub const CONTROL_EVERY: u64 = {g.every};",
        "    /// The start `[x, y, φ, ẋ, ẏ, φ̇]`.",
        f"    pub const INITIAL_STATE: [f64; 6] = {_r_array(g.start)};",
        "    /// Steady state from this time, s (the metrics' window).",
        f"    pub const STEADY_STATE_FROM: f64 = {num(d['metrics']['steady_state_from'])};",
        "    /// Software in the loop: delay s, encoders counts/rev, observer rad/s, wrapped yaw, PWM steps.",
        f"    pub const COMPUTE_DELAY: f64 = {num(d['compute_delay'] or 0.0)};",
        f"    pub const ENCODER_RESOLUTION: Option<u32> = {_r_whole(d['encoder_resolution'])};",
        f"    pub const ENCODER_BANDWIDTH: f64 = {num(d['encoder_bandwidth'] or 1000.0)};",
        f"    pub const HEADING_WRAP: bool = {'true' if d['heading_wrap'] else 'false'};",
        f"    pub const PWM_RESOLUTION: Option<u32> = {_r_whole(d['pwm_resolution'])};",
        "    /// Whether a loop without noise, disturbance, drift and lost samples reproduces the run"
        + (f" (not here: {', '.join(g.not_reproduced)})." if g.not_reproduced else "."),
        f"    pub const REPRODUCIBLE: bool = {'false' if g.not_reproduced else 'true'};",
        "}",
        "",
    ]
    text = "\n".join(out)
    _write(checked, text)
    return text


def _write(path: Optional[Path], text: str) -> None:
    if path is None:
        return
    from .files import OutputFile

    def fill(h: IO[str]) -> None:
        h.write(text)

    with OutputFile(path, "path") as f:
        f.write(fill)


__all__ = ["export_c", "export_rust", "num"]
