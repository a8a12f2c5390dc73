"""A scenario's controller as Rust ``const`` items for a ``no_std`` crate; see
[`omnismc.export`][omnismc.export]."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Union, cast

from . import _args, _export_family
from ._api import ROBOT_FIELDS, Scenario
from ._export_spec import _source_line, _Spec, _write, num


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
    """The Rust module of ``scenario``'s controller for a ``no_std`` firmware crate that depends on
    ``omnismc`` (``default-features = false, features = ["libm"]``).

    ``const`` items of every value (``MODEL``, ``LAMBDA``, ``ETA``, ``SWITCHING``, the ASMC-RBF's
    nets, ``CONTROL_PERIOD``, ``INPUT_LIMIT``, ``RATE_LIMIT``, the reference's), and functions
    generic over the scalar that build them: ``model::<f32>()``, ``surface()``, ``settings()``
    (ASMC-RBF), ``controller()``, ``reference()`` (each value rounded to ``T`` as ``omnismc::lit``
    rounds). The module ``sim`` holds the simulated robot and run (``PLANT``, ``DT``, ``T_END``,
    ``INITIAL_STATE``, the software-in-the-loop fields). A composition of the sliding-mode family
    is its parts as ``SURFACE``, ``REACHING`` and ``ESTIMATOR`` (the core's ``Surface``,
    ``Reaching`` and ``Estimator`` in ``f64``), ``settings()`` (``SlidingModeSettings``) and
    ``controller()`` (``SlidingMode``), in place of the scenario's surface (which is not the
    family's).

    Parameters
    ----------
    scenario : Scenario
        The scenario whose controller is exported.
    path : str or os.PathLike, optional
        Writes the text there too (whole or not at all).
    source : str, optional
        The scenario file the comment names.
    reference : bool, default True
        False leaves the reference out (waypoints and sampled references need ``std`` and are
        refused otherwise).

    Returns
    -------
    str
        The module's text.

    Raises
    ------
    ParameterError
        A controller or reference the target cannot express, an argument of the wrong type, or a
        path that cannot be written, naming it.

    Examples
    --------
    >>> import omnismc
    >>> module = omnismc.export_rust(omnismc.paper_scenario("smc"))
    >>> "pub const LAMBDA" in module
    True
    """
    checked = None if path is None else _args.path("path", path)
    reference = _args.flag("reference", reference)
    if source is not None and not isinstance(source, str):
        raise _args.refuse("source", source, "a str (the scenario file named in the comment) or None")
    spec = _Spec(scenario, "rust", reference)
    s, g = spec.settings, spec
    uses = ["lit", "Error", "RobotParams", "Scalar"]
    if g.kind == "sliding_mode":
        uses += ["Estimator", "Reaching", "SlidingMode", "SlidingModeSettings", "Surface"]
        uses += ["Switching"] if _export_family.uses_switching(g.family) else []
    else:
        uses += ["SlidingSurface", "Switching"]
        uses += ["AsmcRbf", "AsmcRbfSettings"] if g.kind == "asmc_rbf" else ["ModelCompensation", "Smc"]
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
    ]
    family = g.kind == "sliding_mode"
    out += [] if family else _surface_consts(g, sw)
    out += [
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
    ]
    out += _family(g) if family else _SURFACE_FN
    if g.kind == "asmc_rbf":
        out += _asmc_rbf(g, s)
    elif g.kind == "smc":
        out += _smc(s)
    if g.reference is not None:
        out += _reference(g)
    out += _sim(g)
    text = "\n".join(out)
    _write(checked, text)
    return text


def _surface_consts(g: _Spec, sw: str) -> List[str]:
    """The scenario's sliding surface (SMC, ASMC-RBF): ``LAMBDA``, ``ETA``, ``SWITCHING``."""
    return [
        "/// Λ, 1/s.",
        f"pub const LAMBDA: [f64; 3] = {_r_array(g.surface['lambda'])};",
        "/// η, m/s², m/s², rad/s².",
        f"pub const ETA: [f64; 3] = {_r_array(g.surface['eta'])};",
        "/// The switching function.",
        f"pub const SWITCHING: Switching<f64> = {sw};",
    ]


#: ``surface()`` of the scenario's sliding surface (SMC, ASMC-RBF).
_SURFACE_FN = [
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


def _family(g: _Spec) -> List[str]:
    """The sliding-mode family's parts as ``const``\\ s, ``settings()`` and ``controller()``."""
    return [
        *_export_family.rust_consts(g.family, num),
        "",
        "/// The composition's settings in `T` (each value rounded to `T` as `omnismc::lit` rounds).",
        "pub fn settings<T: Scalar>() -> SlidingModeSettings<T> {",
        "    SlidingModeSettings {",
        "        surface: SURFACE,",
        "        reaching: REACHING,",
        "        estimator: ESTIMATOR,",
        "        input_limit: INPUT_LIMIT,",
        "    }",
        "    .cast()",
        "}",
        "",
        "/// The controller in `T`, in its initial state.",
        "pub fn controller<T: Scalar>() -> Result<SlidingMode<T>, Error> {",
        "    SlidingMode::new(model()?, settings())",
        "}",
        "",
    ]


def _asmc_rbf(g: _Spec, s: Dict[str, Any]) -> List[str]:
    """The ASMC-RBF's nets and adaptation, ``settings()`` and ``controller()``."""
    return [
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


def _smc(s: Dict[str, Any]) -> List[str]:
    """The SMC's model compensation and ``controller()``."""
    comp = "ModelCompensation::Nominal" if s["model"] == "nominal" else "ModelCompensation::None"
    return [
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


def _reference(g: _Spec) -> List[str]:
    """The reference's ``const`` and ``reference()``."""
    r = cast(Dict[str, Any], g.reference)
    if g.reference_kind == "circle":
        return [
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
        return [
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
        return [
            "/// The reference: a figure-eight of width m, height m, laps per second, heading rate rad/s.",
            f"pub const FIGURE_EIGHT: [f64; 4] = {_r_array([r['width'], r['height'], r['frequency'], r['yaw_rate']])};",
            "",
            "/// The reference in `T`.",
            "pub fn reference<T: Scalar>() -> Result<FigureEight<T>, Error> {",
            "    let [w, h, f, y] = FIGURE_EIGHT;",
            "    FigureEight::new(lit(w), lit(h), lit(f), lit(y))",
            "}",
            "",
        ]


def _sim(g: _Spec) -> List[str]:
    """The module ``sim``: the scenario's robot and run."""
    d = g.d
    return [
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
