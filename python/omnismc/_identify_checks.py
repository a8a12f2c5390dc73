"""The checks [`omnismc.identify.identify`][omnismc.identify.identify] makes of its data and its fit: the log's
excitation, and the validation of the fitted model on held-out segments."""

from __future__ import annotations

import math
import warnings
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ._api import RobotParams
from ._core import Plant
from ._identify_fit import (
    GAP,
    Array,
    Index,
    _fit_starts,
    _gaps,
    _nrmse,
    _Problem,
    _runs,
    _savgol,
    _segment_starts,
    _wrap,
)
from .errors import FitWarning, ParameterError, user_stacklevel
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


def _gap_text(t: Array, gaps: Tuple[Index, Array], most: int = 3) -> str:
    """The log's gaps as a message gives them: ``a 40 s gap at t = 15 s`` (the longest few)."""
    order = np.argsort(-gaps[1])[:most]
    text = ", ".join(f"a {gaps[1][j]:.4g} s gap at t = {t[gaps[0][j]]:.6g} s" for j in order)
    return text + (f" and {len(gaps[0]) - most} more" if len(gaps[0]) > most else "")


def _layout(
    t: Array, n_est: int, length: int, substeps: Optional[int], max_step: float
) -> Tuple[Tuple[Index, Array], Index, int]:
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
    gaps: Index,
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


# ----- the fit's own check: are its residuals the sensor's noise? -------------------------------

#: An axis whose residual RMS exceeds the pose noise the log shows (its fourth differences) this
#: many times: the model misses part of the motion.
MAX_RATIO = 1.25
#: Every axis's residual RMS under this share of that noise: the "noise" is the motion's own
#: fourth differences, the log holds no sensor noise (a simulated log, or one smoothed).
NOISE_FREE_RATIO = 0.5
#: The residuals' autocorrelation at lags 1…WHITE_LAGS (within segments) is compared per axis with
#: the band ``WHITE_Z/√N`` of white noise (N residuals per axis; one-sided: a model that misses
#: part of the motion leaves smooth, positively correlated residuals; 15 comparisons at 4σ: a
#: false alarm on a correct log about once in 10⁴ fits).
WHITE_LAGS = 5
WHITE_Z = 4.0
#: Freeing a known parameter lowers the fit's cost (χ², in units of the noise) by more than this:
#: the known value disagrees with the log (by chance: χ² of one degree of freedom, above 25 with
#: probability 6·10⁻⁷).
MAX_FREED_DROP = 25.0
#: A run of at least this many samples with a wheel input at its extreme value: saturated commands.
SATURATED_RUN = 5
#: The clip levels tried on a failed fit (percentiles of the logged inputs' magnitude).
CLIP_PERCENTILES = (99.0, 95.0, 90.0, 80.0, 70.0)


def _whiteness(resid: Array, lags: int) -> Array:
    """Per axis, the residuals' autocorrelation at lags 1…``lags`` pooled over the segments (each
    segment's mean removed): shape (3, lags)."""
    r = resid - resid.mean(axis=1, keepdims=True)
    var = np.sum(r * r, axis=(0, 1))
    out = np.full((3, lags), np.nan)
    for lag in range(1, min(lags, r.shape[1] - 1) + 1):
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, lag - 1] = np.sum(r[:, lag:] * r[:, :-lag], axis=(0, 1)) / var
    return out


def _saturation(u: Array) -> Optional[str]:
    """The wheel inputs that sit at their extreme value for runs of samples (what a clipped
    command logs), said as a cause; None if none does."""
    found = []
    for j in range(u.shape[1]):
        for limit in (float(np.max(u[:, j])), float(np.min(u[:, j]))):
            if limit == 0.0:
                continue
            at = np.concatenate([[0], (u[:, j] == limit).astype(np.int8), [0]])
            edges = np.flatnonzero(np.diff(at))
            runs = edges[1::2] - edges[::2]
            long = runs[runs >= SATURATED_RUN]
            if len(long) and long.sum() >= max(SATURATED_RUN, 0.01 * len(u)):
                found.append(f"wheel {j + 1}'s input sits at {limit:.4g} for {int(long.sum())} samples")
    if not found:
        return None
    return "saturated commands (" + "; ".join(found) + "): the drive clipped them, and the model holds no limit"


def _clipped(problem: _Problem, x: Array, noise: Array, max_nfev: int) -> Optional[str]:
    """Commands the drive clipped, logged unclipped: the fit refitted with the logged inputs
    clipped at a few levels (percentiles of their magnitude); said as a cause when one of them
    explains the log (passes the residual test, or leaves under a quarter of the χ²)."""
    from ._identify_fit import _solve

    cost = float(np.sum(problem.residuals(x) ** 2))
    best: Optional[Tuple[float, float, bool]] = None
    for pct in CLIP_PERCENTILES:
        level = float(np.percentile(np.abs(problem.u), pct))
        if not level > 0:
            continue
        clip = _Problem(
            problem.t, problem.y, np.clip(problem.u, -level, level), problem.known, problem.names,
            problem.length, problem.sigma, problem.substeps, problem.first,
        )  # fmt: skip
        res = _solve(clip, x, max_nfev)
        problem.evaluations += clip.evaluations
        d = clip.simulate(res.x[: clip.p], res.x[clip.p :]) - clip.y_seg
        d[..., 2] = _wrap(d[..., 2])
        passed = bool(_residual_test(d, noise)["passed"])
        c = float(np.sum(res.fun**2))
        if best is None or c < best[0]:
            best = (c, level, passed)
        if passed:
            break
    if best is None or not (best[2] or best[0] < 0.25 * cost):
        return None
    return (
        f"saturated commands: with the logged inputs clipped at ±{best[1]:.4g} the model "
        f"{'explains the log' if best[2] else 'fits it much better'} (χ² {best[0]:.4g} against "
        f"{cost:.4g}): the drive clips its commands at about that level, and the log holds them unclipped"
    )


def _residual_test(resid: Array, noise: Array) -> Dict[str, Any]:
    """The residual test's numbers: ``residual_ratio`` (RMS over the log's noise, per axis),
    ``whiteness`` (3, WHITE_LAGS), ``band``, ``noise_free``, ``white`` and ``sized`` (per axis
    passed), ``passed``."""
    rms = np.sqrt(np.mean(resid**2, axis=(0, 1)))
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(noise > 0, rms / np.where(noise > 0, noise, 1.0), np.inf)
    white = _whiteness(resid, WHITE_LAGS)
    band = WHITE_Z / math.sqrt(resid.shape[0] * resid.shape[1])
    noise_free = bool(np.all(ratio < NOISE_FREE_RATIO))
    white_ok = ~np.any(white > band, axis=1)
    sized = ratio <= MAX_RATIO
    return {
        "residual_ratio": tuple(float(v) for v in ratio),
        "whiteness": white,
        "band": band,
        "noise_free": noise_free,
        "white": tuple(bool(v) for v in white_ok),
        "sized": tuple(bool(v) for v in sized),
        "passed": bool(not noise_free and np.all(white_ok) and np.all(sized)),
    }


def _summary(test: Dict[str, Any]) -> str:
    ratio = ", ".join(f"{a} {v:.3g}" for a, v in zip(AXES, test["residual_ratio"]))
    rho = ", ".join(f"{a} {np.nanmax(w):.2g}" for a, w in zip(AXES, test["whiteness"]))
    return (
        f"residual RMS over the log's noise {ratio} (at most {MAX_RATIO:g}); largest residual "
        f"autocorrelation at lags 1…{WHITE_LAGS} {rho} (white noise: under {test['band']:.2g})"
    )


def _free(problem: _Problem, x: Array, key: str, max_nfev: int) -> Tuple[float, float, Array]:
    """``problem`` refitted from ``x`` with the known ``key`` estimated too: the fall of the cost
    (χ²), the value the log gives ``key``, and the freed fit's residuals (S, n, 3)."""
    from ._identify_fit import _solve

    known = {k: v for k, v in problem.known.items() if k != key}
    freed = _Problem(
        problem.t, problem.y, problem.u, known, [*problem.names, key], problem.length,
        problem.sigma, problem.substeps, problem.first,
    )  # fmt: skip
    x0 = np.concatenate([x[: problem.p], [math.log(problem.known[key])], x[problem.p :]])
    res = _solve(freed, x0, max_nfev)
    cost = float(np.sum(problem.residuals(x) ** 2))
    sim = freed.simulate(res.x[: freed.p], res.x[freed.p :])
    d = sim - freed.y_seg
    d[..., 2] = _wrap(d[..., 2])
    problem.evaluations += freed.evaluations
    return cost - float(np.sum(res.fun**2)), math.exp(float(res.x[problem.p])), d


def _check_fit(
    problem: _Problem,
    x: Array,
    resid: Array,
    noise: Array,
    u: Array,
    free: List[str],
    max_nfev: int,
    diagnose: bool = True,
) -> Dict[str, Any]:
    """The fit's residual test, and the likely causes of a failed one: a noise-free log,
    a known value that disagrees with the log (each of ``free`` refitted estimated: those
    given among the estimable, and, when the fit fails, the wheel distance), saturated
    commands. Returns the test's numbers with ``causes`` (``(field, text)`` pairs) and
    ``freed`` (each refitted key's fall of χ² and the value the log gives it). Without
    ``diagnose``, only a noise-free log is told."""
    test = _residual_test(resid, noise)
    causes: List[Tuple[str, str]] = []
    freed: Dict[str, Tuple[float, float]] = {}
    if test["noise_free"]:
        causes.append(
            (
                "log",
                "the log looks noise-free (its residuals are "
                + ", ".join(f"{v:.2g}" for v in test["residual_ratio"])
                + " times the noise its fourth differences show, which is then the motion's own): the "
                "intervals would measure the integrator's error, not the parameters' uncertainty "
                "(add the sensor's noise to a simulated log)",
            )
        )
        test.update(causes=tuple(causes), freed=freed)
        return test
    for key in (free if test["passed"] else [*free, "wheel_distance"]) if diagnose else []:
        if key not in problem.known or key in freed:
            continue
        drop, value, d = _free(problem, x, key, max_nfev)
        freed[key] = (drop, value)
        fixes = _residual_test(d, noise)["passed"]
        if drop > MAX_FREED_DROP and (test["passed"] or fixes):
            causes.append(
                (
                    f"known.{key}",
                    f"the known {key} = {problem.known[key]:.6g} disagrees with the log: estimated, it "
                    f"comes out {value:.6g} and the fit's χ² falls by {drop:.3g} (by chance: under "
                    f"{MAX_FREED_DROP:g})",
                )
            )
    if diagnose and not test["passed"] and not causes:
        saturated = _saturation(u) or _clipped(problem, x, noise, max_nfev)
        if saturated is not None:
            causes.append(("log.inputs", saturated))
    test.update(causes=tuple(causes), freed=freed)
    return test


def _verdict(test: Dict[str, Any], strict: bool) -> None:
    """Warns ([`omnismc.FitWarning`][omnismc.errors.FitWarning]) of a fit that failed its residual test or whose known
    values disagree with the log, naming the likely causes; refuses it with ``strict``."""
    causes = test["causes"]
    if test["passed"] and not causes:
        return
    if test["passed"] or test["noise_free"]:
        head = "; ".join(text for _, text in causes)
    else:
        head = "the identified model does not explain the log: " + _summary(test)
        if causes:
            head += "; likely cause: " + "; ".join(text for _, text in causes)
        else:
            head += (
                "; the cause is not one identify can tell (saturated commands, a wrong known value, "
                "wheel slip, a delay between the inputs and the pose)"
            )
    message = head + (
        ". The intervals assume the model is right and the residual is white noise: they may exclude the truth"
    )
    field = causes[0][0] if causes else "log"
    if strict:
        raise ParameterError(
            message + " (strict=True refuses such a fit)",
            field=field,
            value=test["residual_ratio"],
            expected="a log the model explains: residuals at the log's noise and white",
        )
    warnings.warn(message + " (strict=True refuses it)", FitWarning, stacklevel=user_stacklevel())
