"""The checks :func:`omnismc.identify.identify` makes of its data and its fit: the log's
excitation, and the validation of the fitted model on held-out segments."""

from __future__ import annotations

import math
import warnings
from typing import Dict, List, Optional, Tuple

import numpy as np

from ._api import RobotParams
from ._core import Plant
from ._identify_fit import (
    GAP,
    Array,
    _fit_starts,
    _gaps,
    _nrmse,
    _Problem,
    _runs,
    _savgol,
    _segment_starts,
    _wrap,
)
from .errors import ParameterError
from .logs import Log

AXES = ("x", "y", "phi")
#: A log's motion (its span from the start, its heading's span) must exceed its pose noise this
#: many times: below, noise dominates the motion.
SNR = 20.0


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
    xy_noise = float(max(noise[0], noise[1]))
    if span < 0.01:
        missing.append(
            f"the robot never moves (it stays within {span:.3g} m of its start): mass, wheel friction "
            "and wheel inertia are not identifiable"
        )
    elif span < SNR * xy_noise:
        missing.append(
            f"noise dominates the motion (SNR {span / xy_noise:.3g}: the robot's {span:.3g} m from its "
            f"start against a pose noise of {xy_noise:.3g} m; expected at least {SNR:g}): mass, wheel "
            "friction and wheel inertia are not identifiable"
        )
    if heading_span < 0.02:
        missing.append(
            f"the heading never changes (it spans {heading_span:.3g} rad): body inertia is not "
            "identifiable, nor, without turning while moving, the wheel inertia and the mass"
        )
    elif heading_span < SNR * float(noise[2]):
        missing.append(
            f"noise dominates the heading (SNR {heading_span / float(noise[2]):.3g}: a span of "
            f"{heading_span:.3g} rad against a heading noise of {float(noise[2]):.3g} rad; expected at "
            f"least {SNR:g}): body inertia is not identifiable"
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


#: The most RK4 steps per sample interval.
MAX_SUBSTEPS = 10_000


def _gap_text(t: Array, gaps: Tuple[Array, Array], most: int = 3) -> str:
    """The log's gaps as a message gives them: ``a 40 s gap at t = 15 s`` (the longest few)."""
    order = np.argsort(-gaps[1])[:most]
    text = ", ".join(f"a {gaps[1][j]:.4g} s gap at t = {t[gaps[0][j]]:.6g} s" for j in order)
    return text + (f" and {len(gaps[0]) - most} more" if len(gaps[0]) > most else "")


def _layout(
    t: Array, n_est: int, length: int, substeps: Optional[int], max_step: float
) -> Tuple[Tuple[Array, Array], Array, int]:
    """The log's gaps (indices, lengths in s), the estimation segments' first samples (segments
    of ``length`` samples in the gap-free runs of the first ``n_est`` samples), and the RK4 steps
    per sample interval: ``substeps``, or by default steps of at most ``max_step`` s over the
    longest interval that is not a gap (a gap is never integrated across, so it costs nothing).
    Refuses a log whose gaps leave fewer than three segments, naming them."""
    gaps = _gaps(t)
    first = _segment_starts(_runs(n_est, gaps[0]), length)
    if len(first) < 3:
        kept = gaps[0] < n_est - 1
        inside = (gaps[0][kept], gaps[1][kept])
        raise ParameterError(
            f"the log's estimation part holds {len(first)} segment(s) of {length} samples between its "
            f"gaps ({_gap_text(t, inside)}: no segment spans a gap); expected at least 3 (a log "
            "with fewer or shorter gaps, or a smaller segment)",
            field="log",
            value=len(t),
            expected=f"at least 3 gap-free runs of {length} samples",
        )
    if substeps is None:
        d = np.diff(t)
        longest = float(np.max(d[d <= GAP * float(np.median(d))]))
        substeps = max(1, int(math.ceil(longest / max_step - 1e-9)))
        if substeps > MAX_SUBSTEPS:
            raise ParameterError(
                f"the log's sample interval reaches {longest:.4g} s: RK4 steps of at most "
                f"{max_step * 1e3:g} ms need {substeps} a sample interval, more than {MAX_SUBSTEPS} "
                "(a log sampled faster, or substeps=…)",
                field="log.t",
                value=longest,
                expected=f"sample intervals up to {MAX_SUBSTEPS * max_step:g} s",
            )
    return gaps, first, substeps


def _validate(
    log: Log,
    y_all: Array,
    values: Dict[str, float],
    est: _Problem,
    n_est: int,
    horizon: float,
    substeps: int,
    gaps: Array,
) -> Dict[str, float]:
    """NRMSE per axis of the identified plant on the held-out rows, in windows of ``horizon`` s
    (none spanning one of the log's ``gaps``) from a start state fitted on each window's first
    segment (the parameters fixed)."""
    t, u = log.t[n_est:], log.inputs[n_est:]
    y = y_all[n_est:]
    h = float(np.median(np.diff(log.t)))
    runs = _runs(len(t), gaps - n_est)
    window = max(est.length + 2, int(round(horizon / h)) + 1)
    window = min(window, max(b - a for a, b in runs))
    if window <= est.length:
        warnings.warn("the held-out part (between its gaps) is shorter than one segment: no fit reported", stacklevel=3)
        return {}
    first = _segment_starts(runs, window)
    # The windows' start states, fitted on their first segment.
    fit_problem = _Problem(
        t, y, u, {**est.known, **{k: values[k] for k in est.names}}, [], est.length, est.sigma, substeps
    )
    fit_problem.first = first
    fit_problem.S = len(first)
    fit_problem.lengths = np.full(len(first), est.length, dtype=np.int64)
    fit_problem.y_seg = y[first[:, None] + np.arange(est.length)[None, :]]
    _, vel, _ = _savgol(y, t, 0.1, runs)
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
