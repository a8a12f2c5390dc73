"""System identification: the robot's mass, body inertia, wheel friction and wheel inertia from a
recorded log, with their uncertainty, for the model-based controllers and the robust tuner.

>>> import omnismc
>>> from omnismc.identify import simulate_experiment
>>> log = simulate_experiment(omnismc.RobotParams(), duration=4.0, rate=50.0, seed=1)
>>> known = {"wheel_distance": 0.178, "wheel_radius": 0.0245, "drive_gain": 0.448}
>>> ident = omnismc.identify(log, known)
>>> low, high = ident.interval["mass"]  # the 95 % interval, kg
>>> bool(low < 9.4 < high), min(ident.fit.values()) > 90  # the true mass; held-out fit, %
(True, True)
>>> tuned_for_it = ident.scenario(omnismc.paper_scenario(t_end=3.0))  # the model it found

Then ``omnismc.tune(tuned_for_it, space, perturb=ident.perturb())`` tunes over its uncertainty.

The plant is linear in its coefficients ``a1, a2, a3, b1, b2`` (``src/params.rs``); with the wheel
distance ``L``, the wheel radius ``r`` and the drive gain ``k`` known, ``b1 = kr/(3I_w + 2Mr²)``
and ``a2 = 3I_w/(3I_w + 2Mr²)`` give the wheel inertia and the mass, ``b2 = krL/(3I_wL² + I_v r²)``
the body inertia, and ``a1``, ``a3`` each the wheel friction. The four physical parameters are
fitted directly (in logarithms: each stays positive), so the five coefficients are consistent
by construction.

The fit is **multiple-shooting output error**: the estimation part of the log is cut into segments
(0.5 s by default); each segment's start state (pose and velocity) is a free parameter, and the
plant (the Rust core's, [`omnismc.Plant.simulate_segments`][omnismc.Plant.simulate_segments]) is
simulated over the segment with the logged inputs held (zero-order hold); the residuals are the
simulated pose minus the measured one, weighted by each channel's noise. Nothing is differentiated,
so the noise of the pose does not bias the estimate (equation error on smoothed derivatives does:
the smoothing eats the excitation; ``method="equation_error"`` is kept as the yardstick). The
segment starts only affect their own segment: ``scipy.optimize.least_squares`` gets that sparse
structure.

Confidence intervals come from the covariance ``σ² (JᵀJ)⁻¹`` at the optimum (the segment starts
eliminated by their Schur complement), as intervals of the logarithms (so they stay positive);
``fit`` simulates the identified plant on the held-out end of the log.
"""

from __future__ import annotations

import contextlib
import functools
import math
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, TypeVar, Union, cast

import numpy as np

from ._api import RobotParams
from ._args import flag, one_of, positive, refuse, whole
from ._identify_args import check_initial, check_known
from ._identify_args import plausible as _plausible
from ._identify_checks import MAX_SUBSTEPS, _check_fit, _excitation, _layout, _validate, _verdict
from ._identify_experiment import simulate_experiment
from ._identify_fit import (
    Array,
    Runs,
    _autocorrelation,
    _covariance_at,
    _fit_starts,
    _from_log,
    _output_error,
    _Problem,
    _runs,
    _savgol,
    _wrap,
)
from ._identify_result import COEFFICIENTS, Identification, _level, _z, coefficients_of
from .errors import ParameterError
from .logs import Log

#: The parameters the identification estimates (those not ``known``).
ESTIMABLE = ("mass", "body_inertia", "wheel_friction", "wheel_inertia")
#: The parameters that must be known: the geometry and the drive gain (scaling every inertia,
#: the friction and the gain together leaves the motion unchanged, so one of them must be fixed).
REQUIRED = ("wheel_distance", "wheel_radius", "drive_gain")
METHODS = ("output_error", "equation_error")
#: What each parameter needs from the log, for the message of an unidentifiable one.
NEEDS = {
    "mass": "the robot accelerating while it turns (the mass enters only through 1 − a2, the body's share "
    "of the translational inertia)",
    "body_inertia": "the heading rate changing (turning and stopping to turn)",
    "wheel_friction": "the speed changing (the friction is the decay of speed against the inputs)",
    "wheel_inertia": "the robot moving while it turns (the wheels' inertia couples the axes through a2 φ̇)",
}
#: Integration steps within a sample interval are at most this long, s (RK4: the fastest pole
#: of a real robot, ~20 /s, is resolved to 1e-8 a step).
MAX_STEP = 5e-3
#: A parameter whose estimate's relative standard deviation exceeds this is refused as not
#: identifiable from the log.
MAX_RELATIVE_STD = 0.5
#: A noise-free log where an estimate's relative standard deviation is at most this (rounding
#: level: no sensor resolves 1e-12 of a parameter) is refused: its interval would measure the
#: integrator. On the deviation, not the interval, so that a narrow ``level`` changes nothing.
ROUNDING_WIDTH = 1e-12


def params_of_coefficients(coeffs: Mapping[str, float], known: Mapping[str, float]) -> Dict[str, float]:
    """The physical parameters from the model's coefficients and the known geometry.

    ``den = kr/b1``, ``I_w = a2·den/3``, ``M = (1 − a2)·den/(2r²)``, ``den_φ = krL/b2``,
    ``I_v = (den_φ − 3I_wL²)/r²``, and the friction as the mean of ``−a1·den/3`` and
    ``−a3·den_φ/(3L²)`` (over-determined by one).

    Parameters
    ----------
    coeffs : mapping of str to float
        The coefficients ``a1``, ``a2``, ``a3``, ``b1``, ``b2`` (``RobotParams.coefficients()``'s).
    known : mapping of str to float
        ``wheel_distance`` L (m), ``wheel_radius`` r (m) and ``drive_gain`` k.

    Returns
    -------
    dict of str to float
        ``mass`` (kg), ``body_inertia`` (kg·m²), ``wheel_friction`` (kg·m²/s), ``wheel_inertia``
        (kg·m²). Values may come out non-positive for poor coefficients: the caller checks.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.identify import params_of_coefficients
    >>> p = omnismc.RobotParams()
    >>> known = {"wheel_distance": p.wheel_distance, "wheel_radius": p.wheel_radius, "drive_gain": p.drive_gain}
    >>> round(params_of_coefficients(p.coefficients(), known)["mass"], 9)
    9.4
    """
    L, r, k = known["wheel_distance"], known["wheel_radius"], known["drive_gain"]
    den = k * r / coeffs["b1"]
    Iw = coeffs["a2"] * den / 3.0
    M = (1.0 - coeffs["a2"]) * den / (2.0 * r * r)
    den_phi = k * r * L / coeffs["b2"]
    Iv = (den_phi - 3.0 * Iw * L * L) / (r * r)
    c = 0.5 * (-coeffs["a1"] * den / 3.0 - coeffs["a3"] * den_phi / (3.0 * L * L))
    return {"mass": M, "body_inertia": Iv, "wheel_friction": c, "wheel_inertia": Iw}


def noise_of(pose: Array) -> Array:
    """Each column's white-noise standard deviation, estimated from its fourth differences (a smooth
    motion sampled fast has almost none; white noise has variance 70σ² there), robustly (median
    absolute deviation).

    Parameters
    ----------
    pose : numpy.ndarray, shape (N, k)
        Samples of a smooth signal with white noise (N ≥ 5), a column a channel.

    Returns
    -------
    numpy.ndarray, shape (k,)
        Each column's noise standard deviation, in its unit.

    Examples
    --------
    >>> import numpy as np
    >>> from omnismc.identify import noise_of
    >>> t = np.linspace(0.0, 10.0, 20001)[:, None]
    >>> noisy = np.sin(t) + np.random.default_rng(0).normal(0.0, 1e-3, t.shape)
    >>> bool(abs(noise_of(noisy)[0] - 1e-3) < 1e-4)
    True
    """
    d4 = np.diff(pose, n=4, axis=0)
    mad = np.median(np.abs(d4 - np.median(d4, axis=0)), axis=0)
    return np.asarray(mad / 0.6744897501960817 / math.sqrt(70.0), dtype=np.float64)


def _equation_error(
    y: Array, t: Array, u: Array, known: Dict[str, float], runs: Runs, window: float = 0.1
) -> Dict[str, float]:
    """Least squares of ``β̈ = A(φ̇)β̇ + B(φ)u`` on Savitzky–Golay derivatives, in the five
    coefficients (linear), mapped to the physical parameters; each gap-free run of ``runs``
    differentiated on its own, and those too short for it left out."""
    _, v, a = _savgol(y, t, window, runs)
    kept = np.concatenate([np.arange(a0, b0) for a0, b0 in runs if b0 - a0 >= 7] or [np.zeros(0, dtype=np.int64)])
    y, u, v, a = y[kept], u[kept], v[kept], a[kept]
    phi = y[:, 2]
    c, s = np.cos(phi), np.sin(phi)
    fx = -(u[:, 0] + u[:, 1] - 2.0 * u[:, 2])
    fy = math.sqrt(3.0) * (u[:, 0] - u[:, 1])
    # ẍ = a1 ẋ − a2 φ̇ ẏ + b1 (c fx − s fy);  ÿ = a1 ẏ + a2 φ̇ ẋ + b1 (s fx + c fy).
    X = np.vstack(
        [
            np.column_stack([v[:, 0], -v[:, 2] * v[:, 1], c * fx - s * fy]),
            np.column_stack([v[:, 1], v[:, 2] * v[:, 0], s * fx + c * fy]),
        ]
    )
    Y = np.concatenate([a[:, 0], a[:, 1]])
    (a1, a2, b1), *_ = np.linalg.lstsq(X, Y, rcond=None)
    Xp = np.column_stack([v[:, 2], u.sum(axis=1)])
    (a3, b2), *_ = np.linalg.lstsq(Xp, a[:, 2], rcond=None)
    return params_of_coefficients({"a1": a1, "a2": a2, "a3": a3, "b1": b1, "b2": b2}, known)


def _fallback(values: Dict[str, float], known: Dict[str, float]) -> Dict[str, float]:
    """A usable start for the fit: each non-positive or non-finite first guess replaced by a
    value of the right scale for the known geometry (Table 1's ratios)."""
    t1 = RobotParams().to_dict()
    scale = known["wheel_radius"] / t1["wheel_radius"]
    guess = {
        "mass": t1["mass"],
        "body_inertia": t1["mass"] * known["wheel_distance"] ** 2,
        "wheel_friction": t1["wheel_friction"] * scale,
        "wheel_inertia": t1["wheel_inertia"] * scale**2,
    }
    return {n: v if (math.isfinite(v) and v > 0) else guess[n] for n, v in values.items()}


_F = TypeVar("_F", bound=Callable[..., Any])


def _one_blas_thread(f: _F) -> _F:
    """Runs ``f`` with numpy's and scipy's BLAS on one thread (through threadpoolctl, of the tune
    extra): the fit's BLAS work is LSMR's vector norms, a few thousand of a few thousand
    elements, which threads only slow down, the most when another process holds a core (the
    figures: docs/benchmarks.md, "Memory and identification"). scipy is required first, so that
    its BLAS is loaded and limited too."""

    @functools.wraps(f)
    def run(*args: Any, **kwargs: Any) -> Any:
        from ._extras import optional, require

        require("tune", "scipy.optimize", "omnismc.identify")
        pools = optional("tune", "threadpoolctl", "one BLAS thread for omnismc.identify (faster on a busy machine)")
        limits = pools.threadpool_limits(limits=1, user_api="blas") if pools is not None else contextlib.nullcontext()
        with limits:
            return f(*args, **kwargs)

    return cast(_F, run)


@_one_blas_thread
def identify(
    log: Log,
    known: Mapping[str, float],
    *,
    validation: float = 0.3,
    segment: float = 0.5,
    level: float = 0.95,
    method: str = "output_error",
    horizon: float = 2.0,
    substeps: Optional[int] = None,
    initial: Optional[Union[Mapping[str, float], Sequence[float]]] = None,
    max_evaluations: int = 2000,
    strict: bool = False,
) -> Identification:
    """The robot's mass, body inertia, wheel friction and wheel inertia from ``log``, with confidence
    intervals.

    A gap in the log (a sample interval over five of its median intervals) is never integrated
    across: the segments and the held-out windows end before it and start again after it, each
    side from its own start states (``gaps`` lists them). The fit uses the log's pose and inputs;
    its wheel speeds or encoder counts, when it has them, are not used (they would need the
    encoders' own noise model), nor is its first guess refined from them.

    Checking the fit: the intervals assume the model is right and the residual is the sensor's
    white noise; ``identify`` tests that on its residuals (each axis's RMS at most 1.25 times the
    noise the log's fourth differences show, its autocorrelation at lags 1…5 under ``4/√N``) and
    refits each given ``known`` estimable value free (χ² falling by more than 25: that value
    disagrees with the log). The numbers are in ``check``. The check is made of the output-error fit
    only (``method="equation_error"``'s bias is known: its numbers are in ``check``, not warned
    of); a failed one costs a few more fits.

    Needs scipy (``pip install scipy threadpoolctl``: the fit runs with one BLAS thread, faster,
    and the more so on a machine whose other cores are busy).

    Parameters
    ----------
    log : omnismc.logs.Log
        The recorded run (see [`Log`][omnismc.logs.Log],
        [`read_csv`][omnismc.logs.read_csv], [`read_rosbag`][omnismc.logs.read_rosbag]).
    known : mapping of str to float
        ``wheel_distance`` (m), ``wheel_radius`` (m) and ``drive_gain`` (required), and any
        estimable parameter that is known too (then held). The values must lie in a mobile robot's
        physical range (e.g. a mass in [0.01, 10⁴] kg, a wheel friction in (0, 1000] N·m·s).
    validation : float, default 0.3
        The fraction of the log at its end held out (not fitted) to score the identified plant
        (``fit``); 0 for none.
    segment : float, default 0.5
        The multiple-shooting segments' length, s (at least 3 samples). Each segment spends six
        of its samples' worth of information on its start state: 0.5 s segments gave 3 to 5 times
        smaller errors and standard deviations than 0.2 s ones on a 200 Hz log (the README's
        table); shorter ones tolerate more of what the model lacks (wheel slip, a disturbance),
        which a segment integrates for its length.
    level : float, default 0.95
        The confidence intervals' level.
    method : str, default "output_error"
        ``"output_error"`` (see the module) or ``"equation_error"`` (the yardstick: least squares
        on Savitzky–Golay derivatives, biased by the smoothing; its intervals only say how well it
        fits its own biased equation).
    horizon : float, default 2.0
        The held-out part is scored in windows of this many seconds, each simulated open-loop
        from a start state fitted on its first segment (a pose integrates the velocity, so any
        model drifts over a long open-loop run).
    substeps : int, optional
        RK4 steps per sample interval (default: steps of at most 5 ms over the longest interval
        that is not a gap).
    initial : mapping or sequence of float, optional
        A first guess, a dict or one number per estimated parameter in
        [`ESTIMABLE`][omnismc.identify.ESTIMABLE]'s order (default: the equation-error estimate).
    max_evaluations : int, default 2000
        A bound on the simulations of the log.
    strict : bool, default False
        Refuses a fit that fails its check (rather than warning).

    Returns
    -------
    Identification
        The parameters, their intervals and covariance, the held-out fit and the check.

    Raises
    ------
    ParameterError
        A value in ``known`` or ``initial`` outside its physical range, naming the key; a log
        whose gaps leave fewer than three segments, naming them; a log that does not excite the
        plant (a straight line, a robot at rest, a heading that never changes), saying what is
        missing, or whose fit leaves a parameter's relative standard deviation above 50 %; a
        noise-free log whose intervals would have zero width (at rounding level); with ``strict=True``, a fit that
        fails its check, its ``field`` naming the cause (``known.wheel_distance``,
        ``log.inputs``, ``log``).
    MissingExtraError
        scipy is not installed.

    Warns
    -----
    FitWarning
        The fit fails its check, naming the likely cause where it can tell (a ``known`` value
        that disagrees with the log, the wheel distance among them; saturated commands, found by
        refitting with the logged inputs clipped; a noise-free log).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.identify import simulate_experiment
    >>> heavy = omnismc.RobotParams(mass=12.0)
    >>> log = simulate_experiment(heavy, duration=4.0, rate=50.0, seed=1)
    >>> ident = omnismc.identify(log, {"wheel_distance": 0.178, "wheel_radius": 0.0245, "drive_gain": 0.448})
    >>> low, high = ident.interval["mass"]
    >>> bool(low < 12.0 < high)
    True
    """
    from ._extras import require

    require("tune", "scipy.optimize", "omnismc.identify")
    if not isinstance(log, Log):
        expected = "an omnismc.logs.Log (read_csv, read_rosbag or Log(...))"
        raise refuse("log", repr(log)[:80], expected, shown=type(log).__name__)
    one_of("method", method, METHODS)
    fixed = check_known(known, list(RobotParams().to_dict()), REQUIRED)
    names = tuple(n for n in ESTIMABLE if n not in fixed)
    if not names:
        raise ParameterError(
            "known holds every parameter: there is nothing to identify",
            field="known",
            value=None,
            expected=f"at most three of {list(ESTIMABLE)}",
        )
    first_guess = check_initial(initial, names, ESTIMABLE)
    if not (isinstance(validation, (int, float)) and not isinstance(validation, bool) and 0 <= validation < 0.9):
        raise refuse("validation", validation, "a fraction in [0, 0.9)")
    level = _level(level)
    strict = flag("strict", strict)
    segment = positive("segment", segment)
    horizon = positive("horizon", horizon)
    max_evaluations = whole("max_evaluations", max_evaluations, 10)
    h = float(np.median(np.diff(log.t)))
    length = int(round(segment / h)) + 1
    if length < 4:
        raise refuse(
            "segment",
            segment,
            f"at least {3 * h:.3g} s",
            shown=f"{segment!r} s",
            why=f"{length - 1} sample interval(s) at this log's {1 / h:.4g} Hz; expected at least 3",
        )
    if substeps is not None:
        substeps = whole("substeps", substeps, 1, MAX_SUBSTEPS + 1)
    n = len(log)
    n_est = int(math.floor((1.0 - validation) * n))
    if n_est < 3 * length:
        raise ParameterError(
            f"the log's estimation part has {n_est} samples: expected at least 3 segments of "
            f"{length} ({3 * length} samples; a longer log, a smaller validation or segment)",
            field="log",
            value=n,
            expected=f"at least {3 * length} samples to fit",
        )
    # Segments end before each gap of the log and start again after it.
    gaps, first, substeps = _layout(log.t, n_est, length, substeps, MAX_STEP)
    runs = _runs(n_est, gaps[0])
    y_all = np.column_stack([log.pose[:, :2], log.heading])
    t_all, u_all = log.t, log.inputs
    t, y, u = t_all[:n_est], y_all[:n_est], u_all[:n_est]
    noise = noise_of(y)
    L = fixed["wheel_distance"]
    _excitation(t, y, u, noise, L)

    # The first guess: equation error on smoothed derivatives, its failures replaced.
    eq = _equation_error(y, t, u, fixed, runs)
    eq.update(first_guess)
    guess = _fallback({k: v for k, v in eq.items() if k in names}, fixed)
    # Each channel weighted by its noise as the log shows it (refined from the residuals below).
    sigma = np.maximum(noise, 1e-9 * np.maximum(np.ptp(y, axis=0), 1e-3))
    problem = _Problem(t, y, u, fixed, names, length, sigma, substeps, first)
    theta0 = np.log([guess[k] for k in names])
    _, vel, _ = _savgol(y, t, 0.1, runs)
    starts0 = np.column_stack([y[problem.first], vel[problem.first]]).ravel()

    if method == "equation_error":
        values = {**fixed, **{k: v for k, v in _equation_error(y, t, u, fixed, runs).items() if k in names}}
        bad = [k for k in names if not (math.isfinite(values[k]) and values[k] > 0)]
        if bad:
            raise ParameterError(
                f"the equation-error estimate of {bad[0]} is {values[bad[0]]:.3g}, not a positive "
                f"number: not identifiable by this method from this log ({NEEDS[bad[0]]})",
                field=bad[0],
                value=values[bad[0]],
                expected="a log with more excitation",
            )
        theta = np.log([values[k] for k in names])
        starts = _fit_starts(problem, theta, starts0)
        x = np.concatenate([theta, starts])
        cov = _covariance_at(problem, x)
        nfev = problem.evaluations
    else:
        x, cov = _output_error(problem, np.concatenate([theta0, starts0]), max(2, max_evaluations // 11))
        nfev = problem.evaluations
    theta = x[: problem.p]
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    # Residuals, in SI units, and the fit's own check of them.
    sim = problem.simulate(theta, x[problem.p :])
    resid = sim - problem.y_seg
    resid[..., 2] = _wrap(resid[..., 2])
    rms = np.sqrt(np.mean(resid**2, axis=(0, 1)))
    whiteness = _autocorrelation(resid, 10)
    # The yardstick's bias is known: its numbers are reported, not diagnosed nor warned of.
    diagnose = method == "output_error"
    free = [k for k in ESTIMABLE if k in fixed]
    check = _check_fit(problem, x, resid, noise, u, free, max(2, max_evaluations // 11), diagnose)
    z = _z(level)
    narrow = [name for name, s in zip(names, sd) if s <= ROUNDING_WIDTH]
    if check["noise_free"] and narrow:
        # An interval of zero width is no certainty: refused whatever strict says. Zero at
        # rounding level: on the integrator's own steps the fit's deviations come out at 0 or a
        # few 1e-15, as the linear algebra's rounding falls (numpy, scipy and the CPU).
        raise ParameterError(
            check["causes"][0][1] + f"; here the {100 * level:g} % intervals of {', '.join(narrow)} have zero width"
            " (at rounding level)",
            field="log",
            value=check["residual_ratio"],
            expected="a log with the sensor's noise",
        )
    for name, s in zip(names, sd):
        # A deviation of exactly 0 is no certainty: the fit's sensitivities vanished (the log
        # left the parameter where it started, e.g. a heading that jumps mid-log).
        if not (0.0 < s <= MAX_RELATIVE_STD):
            spread = "0 (the fit never moved it)" if s == 0.0 else f"{100 * s:.0f} %"
            given = ", ".join(f"{k} = {v:.6g}" for k, v in fixed.items())
            raise ParameterError(
                f"{name} is not identifiable from this log: its estimate's relative standard "
                f"deviation is {spread} (the log needs {NEEDS[name]}; or a known value is wrong and the fit "
                f"left {name} where it cannot explain the log: known {given})",
                field=name,
                value=_from_log(float(theta[names.index(name)])),
                expected=f"a log that identifies it within {100 * MAX_RELATIVE_STD:.0f} %",
            )
    values = problem.params(theta)
    _plausible({k: values[k] for k in names}, fixed)
    if diagnose:
        _verdict(check, strict)
    estimate = {k: values[k] for k in names}
    std = {k: estimate[k] * float(s) for k, s in zip(names, sd)}
    interval = {k: (_from_log(th - z * s), _from_log(th + z * s)) for k, th, s in zip(names, theta, sd)}
    coeffs = coefficients_of(values)
    # Delta method: the coefficients' sensitivities to the logarithms.
    G = np.zeros((len(COEFFICIENTS), problem.p))
    for j in range(problem.p):
        step = 1e-6
        up, down = theta.copy(), theta.copy()
        up[j] += step
        down[j] -= step
        cu, cd = coefficients_of(problem.params(up)), coefficients_of(problem.params(down))
        G[:, j] = [(cu[c] - cd[c]) / (2 * step) for c in COEFFICIENTS]
    ccov = G @ cov @ G.T
    csd = np.sqrt(np.maximum(np.diag(ccov), 0.0))
    coefficient_std = {c: float(s) for c, s in zip(COEFFICIENTS, csd)}
    coefficient_interval = {
        c: (coeffs[c] - z * coefficient_std[c], coeffs[c] + z * coefficient_std[c]) for c in COEFFICIENTS
    }
    params = RobotParams(**values)
    fit = _validate(log, y_all, values, problem, n_est, horizon, substeps, gaps[0]) if validation > 0 else {}
    return Identification(
        params=params,
        names=names,
        estimate=estimate,
        std=std,
        interval=interval,
        level=level,
        coefficients=coeffs,
        coefficient_std=coefficient_std,
        coefficient_interval=coefficient_interval,
        covariance=cov,
        fit=fit,
        residual_rms=(float(rms[0]), float(rms[1]), float(rms[2])),
        noise=(float(noise[0]), float(noise[1]), float(noise[2])),
        whiteness=whiteness,
        residuals=resid.reshape(-1, 3),
        known=fixed,
        segments=problem.S,
        samples=problem.S * length,
        gaps=tuple((float(log.t[i]), float(d)) for i, d in zip(*gaps)),
        check=check,
        substeps=substeps,
        method=method,
        evaluations=nfev,
    )


__all__ = [
    "identify",
    "Identification",
    "simulate_experiment",
    "coefficients_of",
    "params_of_coefficients",
    "noise_of",
    "ESTIMABLE",
    "REQUIRED",
    "COEFFICIENTS",
]
