"""The checks :func:`omnismc.identify.identify` makes of its data and its fit: the log's
excitation, and the validation of the fitted model on held-out segments."""

from __future__ import annotations

import warnings
from typing import Dict, List

import numpy as np

from ._api import RobotParams
from ._core import Plant
from ._identify_fit import (
    Array,
    _fit_starts,
    _nrmse,
    _Problem,
    _savgol,
    _wrap,
)
from .errors import ParameterError
from .logs import Log

AXES = ("x", "y", "phi")


def _excitation(t: Array, y: Array, u: Array, noise: Array, L: float) -> None:
    """Refuses a log that cannot identify the plant, saying what is missing."""
    heading_span = float(np.ptp(y[:, 2]))
    span = float(np.max(np.hypot(y[:, 0] - y[0, 0], y[:, 1] - y[0, 1])))
    missing: List[str] = []
    if not np.any(np.abs(u) > 0):
        raise ParameterError(
            "the inputs are zero throughout the log: nothing is identifiable (the plant's response "
            "to its inputs is what identifies it)",
            field="log.inputs",
            value=0.0,
            expected="a log whose wheel inputs move the robot",
        )
    if span < max(0.01, 20 * float(max(noise[0], noise[1]))):
        missing.append(
            f"the robot never moves (it stays within {span:.3g} m of its start): mass, wheel friction "
            "and wheel inertia are not identifiable"
        )
    if heading_span < max(0.02, 20 * float(noise[2])):
        missing.append(
            f"the heading never changes (it spans {heading_span:.3g} rad): body inertia is not "
            "identifiable, nor, without turning while moving, the wheel inertia and the mass"
        )
    elif span >= 0.01:
        # Turning while moving: |v|·|φ̇| from a coarse difference over 0.1 s.
        step = max(1, int(round(0.1 / float(np.median(np.diff(t))))))
        v = np.hypot(*(np.diff(y[::step, :2], axis=0).T)) / np.diff(t[::step])
        w = np.abs(np.diff(y[::step, 2])) / np.diff(t[::step])
        coupling = float(np.max(v * w)) if len(v) else 0.0
        if coupling * L < 1e-3:
            missing.append(
                "the robot never turns while it moves (speed × heading rate stays under "
                f"{coupling:.2g} m/s·rad/s): the wheel inertia and the mass are not identifiable"
            )
    if missing:
        raise ParameterError(
            "the log does not excite the plant enough: " + "; ".join(missing),
            field="log",
            value=None,
            expected="a log that moves, turns, and turns while moving, with "
            "changing speeds (e.g. a figure-eight with yaw and a multisine "
            "on the inputs)",
        )


def _validate(
    log: Log, y_all: Array, values: Dict[str, float], est: _Problem, n_est: int, horizon: float, substeps: int
) -> Dict[str, float]:
    """NRMSE per axis of the identified plant on the held-out rows, in windows of ``horizon`` s
    from a start state fitted on each window's first segment (the parameters fixed)."""
    t, u = log.t[n_est:], log.inputs[n_est:]
    y = y_all[n_est:]
    h = float(np.median(np.diff(log.t)))
    window = max(est.length + 2, int(round(horizon / h)) + 1)
    if len(t) < window:
        window = len(t)
    if window <= est.length:
        warnings.warn("the held-out part is shorter than one segment: no fit reported", stacklevel=3)
        return {}
    first = np.arange(0, len(t) - window + 1, window, dtype=np.int64)
    # The windows' start states, fitted on their first segment.
    fit_problem = _Problem(
        t, y, u, {**est.known, **{k: values[k] for k in est.names}}, [], est.length, est.sigma, substeps
    )
    fit_problem.first = first
    fit_problem.S = len(first)
    fit_problem.lengths = np.full(len(first), est.length, dtype=np.int64)
    fit_problem.y_seg = y[first[:, None] + np.arange(est.length)[None, :]]
    _, vel, _ = _savgol(y, t, 0.1)
    starts = _fit_starts(fit_problem, np.zeros(0), np.column_stack([y[first], vel[first]]).ravel())
    plant = Plant(RobotParams(**{**est.known, **values}))
    sim = plant.simulate_segments(
        starts.reshape(-1, 6), u, t, first, np.full(len(first), window, dtype=np.int64), substeps
    ).reshape(len(first), window, 6)[:, :, :3]
    scored = slice(est.length, window)
    pred = sim[:, scored].reshape(-1, 3)
    meas = y[first[:, None] + np.arange(window)[None, scored]].reshape(-1, 3)
    pred[:, 2] = meas[:, 2] + _wrap(pred[:, 2] - meas[:, 2])
    return {a: _nrmse(meas[:, i], pred[:, i]) for i, a in enumerate(AXES)}
