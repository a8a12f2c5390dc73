"""What both exports write, read from a scenario and checked (`_Spec`), and how they
write numbers and files; see [`omnismc.export`][omnismc.export]."""

from __future__ import annotations

import math
from pathlib import Path, PureWindowsPath
from typing import IO, Any, Dict, Optional, cast

from . import _args, _export_family
from ._api import Scenario
from ._core import ASMC_RBF_FIELDS, __version__
from .errors import ParameterError

#: The settings of each controller the C API's structs hold (``OmnismcAsmcRbfSettings``; SMC:
#: the compensation argument of ``omnismc_smc_init``; the sliding-mode family:
#: ``OmnismcSlidingModeSettings``' three parts, checked by `_export_family`).
C_SETTINGS = {
    "smc": ("model",),
    "asmc_rbf": tuple(ASMC_RBF_FIELDS),
    "sliding_mode": _export_family.PARTS,
}
#: The references each target can build.
C_REFERENCES = ("circle",)
RUST_REFERENCES = ("circle", "line", "figure_eight")
#: The simulation fields a software-in-the-loop example reproduces; the others make its run
#: differ from the scenario's (listed in the export).
NOT_REPRODUCED = ("drift", "disturbance", "noise", "sensor_dropout")


def num(v: Any) -> str:
    """``v`` as the shortest decimal that reads back as the same double, valid C and Rust.

    Parameters
    ----------
    v : float
        A finite number.

    Returns
    -------
    str
        Python's ``repr(float(v))``, with ``.0`` added to a whole number.

    Raises
    ------
    ParameterError
        ``v`` is not finite.

    Examples
    --------
    >>> from omnismc.export import num
    >>> num(25), num(1e-5), num(-0.6283185307179586)
    ('25.0', '1e-05', '-0.6283185307179586')
    """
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
            raise _args.refuse("scenario", repr(scenario)[:80], "an omnismc.Scenario", shown=repr(scenario))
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
        #: The family's parts ``{part: (kind, fields)}`` (sliding_mode only).
        self.family = _export_family.parts(settings) if kind == "sliding_mode" else {}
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
    # The file's name only, not the folder it was given in (split at / and at \, as on Windows):
    # the same file exported on two machines, or from two folders, gives the same bytes.
    name = PureWindowsPath(source).name if source else ""
    origin = f" from {name}" if name else ""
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


def _write(path: Optional[Path], text: str) -> None:
    if path is None:
        return
    from .files import OutputFile

    def fill(h: IO[str]) -> None:
        h.write(text)

    with OutputFile(path, "path") as f:
        f.write(fill)
