"""The arguments of ``omnismc.identify`` that describe the robot: ``known`` (the values held) and
``initial`` (the fit's first guess), checked before any work, naming the key."""

from __future__ import annotations

from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._args import real, refuse, unknown, unmasked
from .errors import ParameterError

#: Each parameter's physical range for a mobile robot (SI units), and its unit: a value outside it
#: is a typing error (a unit, an exponent), refused before the fit runs into it.
PHYSICAL: Dict[str, Tuple[float, float, str]] = {
    "mass": (0.01, 1e4, "kg"),
    "body_inertia": (0.0, 1e5, "kg·m²"),
    "wheel_distance": (1e-3, 10.0, "m"),
    "wheel_radius": (1e-3, 2.0, "m"),
    "drive_gain": (1e-6, 1e6, "N·m per input unit"),
    "wheel_friction": (0.0, 1e3, "N·m·s"),
    "wheel_inertia": (0.0, 1e3, "kg·m²"),
}


def physical(name: str, key: str, v: Any) -> float:
    """``v`` as the parameter ``key`` (a finite number in its `PHYSICAL` range, > 0), the
    refusal naming the argument ``name`` (e.g. ``known.mass``)."""
    lo, hi, unit = PHYSICAL[key]
    try:
        return real(name, v, lo, hi, open_lo=lo == 0.0)
    except ParameterError as e:
        raise refuse(name, v, f"{e.expected} ({unit}: a mobile robot's {key.replace('_', ' ')})") from None


def check_known(known: Any, fields: Sequence[str], required: Sequence[str]) -> Dict[str, float]:
    """The ``known`` dict: its keys among ``fields``, ``required`` all there, each value in its
    physical range."""
    if not isinstance(known, Mapping):
        raise refuse("known", repr(known)[:80], "a dict of known parameters", shown=repr(known))
    for k in known:
        if k not in fields:
            raise unknown(f"known.{k}", known[k], f"parameter {k!r} in known", fields)
    missing = [k for k in required if k not in known]
    if missing:
        raise ParameterError(
            f"known needs {missing}: the geometry and the drive gain must be known (scaling every "
            "inertia, the friction and the gain together leaves the motion unchanged)",
            field=f"known.{missing[0]}",
            value=None,
            expected="a finite number > 0",
        )
    return {k: physical(f"known.{k}", k, v) for k, v in known.items()}


def check_initial(initial: Any, names: Sequence[str], estimable: Sequence[str]) -> Dict[str, float]:
    """The ``initial`` guess: a dict of estimable parameters, or a sequence of one value per
    estimated parameter (in the order of ``names``); each in its physical range."""
    if initial is None:
        return {}
    if isinstance(initial, Mapping):
        for k in initial:
            if k not in estimable:
                raise unknown(f"initial.{k}", initial[k], f"parameter {k!r} in initial", estimable)
        for k in initial:
            if k not in names:
                raise ParameterError(
                    f"initial.{k}: {k} is known (given in known), not estimated: no first guess is used; "
                    f"expected one of the estimated {list(names)}",
                    field=f"initial.{k}",
                    value=initial[k],
                    expected=f"one of the estimated parameters {list(names)}",
                )
        return {k: physical(f"initial.{k}", k, v) for k, v in initial.items()}
    unmasked("initial", initial)
    values: Optional[np.ndarray] = None
    if isinstance(initial, (Sequence, np.ndarray)) and not isinstance(initial, (str, bytes)):
        values = np.asarray(initial, dtype=object).ravel()
    if values is None or len(values) != len(names):
        raise refuse(
            "initial",
            initial,
            f"a dict of first guesses, or {len(names)} numbers, one per estimated parameter {list(names)}",
        )
    return {k: physical(f"initial[{i}] ({k})", k, v) for i, (k, v) in enumerate(zip(names, values))}


def plausible(estimate: Dict[str, float], known: Mapping[str, float]) -> None:
    """Refuses a fit whose estimate leaves a mobile robot's `PHYSICAL` range (a known
    drive gain of 1e-20 gave a mass of 1.8e-19 kg, its residuals white): the model then explains
    the log only through a known value that is wrong, which the refusal names."""
    out = [k for k, v in estimate.items() if k in PHYSICAL and not PHYSICAL[k][0] < v <= PHYSICAL[k][1]]
    if not out:
        return
    k = out[0]
    lo, hi, unit = PHYSICAL[k]
    given = ", ".join(f"{n} = {v:.6g}" for n, v in known.items())
    raise ParameterError(
        f"the identified {k} = {estimate[k]:.3g} {unit} lies outside a mobile robot's range ({lo:g}, {hi:g}] "
        f"{unit}: a known value is likely wrong (known: {given})",
        field="known",
        value=dict(known),
        expected=f"known values that leave every estimate in its physical range ({k}: ({lo:g}, {hi:g}] {unit})",
    )


__all__ = ["PHYSICAL", "physical", "check_known", "check_initial", "plausible"]
