"""A scenario's controller as C initialisers for the C API's settings structs; see
[`omnismc.export`][omnismc.export]."""

from __future__ import annotations

from pathlib import Path
from typing import Any, List, Optional, Sequence, Union

from . import _args, _export_family
from ._api import ROBOT_FIELDS, Scenario
from ._export_spec import _source_line, _Spec, _write, num


def _c_array(values: Sequence[Any]) -> str:
    return "{" + ", ".join(num(v) for v in values) + "}"


def _c_rows(rows: Sequence[Sequence[Any]], indent: str) -> str:
    return "{\n" + ",\n".join(indent + "    " + _c_array(r) for r in rows) + "\n" + indent + "}"


def _surface(g: _Spec) -> List[str]:
    """``omnismc_settings_surface()``: the scenario's sliding surface and reaching law (SMC,
    ASMC-RBF)."""
    return [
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


def export_c(
    scenario: Scenario, path: Optional[Union[str, Path]] = None, *, source: Optional[str] = None, reference: bool = True
) -> str:
    """The C header of ``scenario``'s controller for the C API (``#include "omnismc.h"``).

    ``static inline`` functions returning the initialised settings structs —
    ``omnismc_settings_model()`` (``OmnismcRobotParams``), ``omnismc_settings_surface()``
    (``OmnismcSurface``), ``omnismc_settings_asmc_rbf()`` (``OmnismcAsmcRbfSettings``) or, for
    SMC, ``OMNISMC_SETTINGS_COMPENSATION``; for the sliding-mode family
    ``omnismc_settings_sliding_mode()`` (``OmnismcSlidingModeSettings``) in place of the surface;
    ``omnismc_settings_circle()`` (``OmnismcCircle``) — and macros for the controller
    (``OMNISMC_SETTINGS_ASMC_RBF``, ``OMNISMC_SETTINGS_SLIDING_MODE`` or ``OMNISMC_SETTINGS_SMC``),
    its period (s) and limits; then the simulated robot and run under ``OMNISMC_SIM_*`` and
    ``omnismc_sim_plant()``, ``omnismc_sim_initial_state()``.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose controller is exported.
    path : str or os.PathLike, optional
        Writes the text there too (whole or not at all).
    source : str, optional
        The scenario file the comment names.
    reference : bool, default True
        False leaves the reference out (the C API samples circles only; another reference is
        otherwise refused).

    Returns
    -------
    str
        The header's text.

    Raises
    ------
    ParameterError
        A controller or reference the C API cannot express, an argument of the wrong type, or a
        path that cannot be written, naming it.

    Examples
    --------
    >>> import omnismc
    >>> header = omnismc.export_c(omnismc.paper_scenario("asmc_rbf"))
    >>> "#define OMNISMC_SETTINGS_ASMC_RBF 1" in header
    True
    """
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
    elif g.kind == "sliding_mode":
        lines += [
            "/* The controller: the sliding-mode family (omnismc_sliding_mode_init with",
            " * omnismc_settings_sliding_mode()). */",
            "#define OMNISMC_SETTINGS_SLIDING_MODE 1",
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
    ]
    if g.kind == "sliding_mode":
        lines += [
            "/* The composition: each part's kind and the fields it reads (the other kinds' zero). */",
            "static inline OmnismcSlidingModeSettings omnismc_settings_sliding_mode(void) {",
            "    OmnismcSlidingModeSettings s = "
            + "\n".join(_export_family.c_initialiser(g.family, g.input_limit, num))
            + ";",
            "    return s;",
            "}",
            "",
        ]
    else:
        lines += _surface(g)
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
