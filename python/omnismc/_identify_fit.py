"""The output-error fit behind ``omnismc.identify``: the problem (simulated responses to the
logged wheel inputs against the logged poses), its starts, covariance and residual statistics."""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from ._api import RobotParams
from ._core import Plant
from .errors import ParameterError

Array = npt.NDArray[np.float64]
Index = npt.NDArray[np.int64]


#: The trust-region steps' inner solver (scipy's LSMR) to this tolerance: its default (1e-6)
#: leaves the steps inexact and the fit takes ten times the iterations.
LSMR = {"atol": 1e-10, "btol": 1e-10}


#: A sample interval longer than this many of the log's typical (median) intervals is a gap: the
#: fit's segments and the held-out windows end before it and start again after it (an open-loop
#: model integrated across a gap, with the last input held, would answer for inputs nobody logged).
GAP = 5.0

Runs = List[Tuple[int, int]]


def _gaps(t: Array) -> Tuple[Index, Array]:
    """The gaps of the times ``t`` (s): the indices ``i`` whose interval ``t[i+1] − t[i]`` exceeds
    `GAP` median intervals, and the intervals, s."""
    d = np.diff(t)
    i = np.flatnonzero(d > GAP * float(np.median(d))).astype(np.int64)
    return i, np.asarray(d[i], dtype=np.float64)


def _runs(n: int, gaps: Index, start: int = 0, stop: Optional[int] = None) -> Runs:
    """The gap-free runs ``[a, b)`` of the samples ``start … stop − 1``, split after each index
    in ``gaps``."""
    stop = n if stop is None else stop
    cuts = [int(g) + 1 for g in gaps if start < int(g) + 1 < stop]
    edges = [start, *cuts, stop]
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def _segment_starts(runs: Runs, length: int) -> Index:
    """The first sample of each segment of ``length`` samples laid end to end in each run (a run's
    tail shorter than a segment is left out)."""
    first = [np.arange(a, b - length + 1, length) for a, b in runs if b - a >= length]
    return np.concatenate(first).astype(np.int64) if first else np.zeros(0, dtype=np.int64)


def _wrap(a: Array) -> Array:
    return np.asarray(np.remainder(a + math.pi, 2.0 * math.pi) - math.pi, dtype=np.float64)


def _from_log(v: float) -> float:
    """``e^v``, ∞ where it overflows (a fit that wanders there is refused, not crashed)."""
    return math.exp(v) if v < 709.0 else math.inf


class _Problem:
    """The output-error problem on a log's estimation rows: residuals of the pose over segments,
    each from its own start state, for the logarithms of the estimated parameters."""

    def __init__(
        self,
        t: Array,
        y: Array,
        u: Array,
        known: Dict[str, float],
        names: Sequence[str],
        length: int,
        sigma: Array,
        substeps: int,
        first: Optional[Index] = None,
    ) -> None:
        n = len(t)
        self.t, self.y, self.u = t, y, u
        self.known, self.names = known, list(names)
        self.p = len(self.names)
        self.length = length
        self.first = np.arange(0, n - length + 1, length, dtype=np.int64) if first is None else first
        self.S = len(self.first)
        self.lengths = np.full(self.S, length, dtype=np.int64)
        idx = self.first[:, None] + np.arange(length)[None, :]
        self.y_seg = y[idx]  # (S, n, 3)
        self.sigma = sigma
        self.substeps = substeps
        self.evaluations = 0

    def params(self, theta: Array) -> Dict[str, float]:
        values = dict(self.known)
        values.update({n: _from_log(float(v)) for n, v in zip(self.names, theta)})
        return values

    def simulate(self, theta: Array, starts: Array) -> Array:
        """The simulated poses (S, n, 3)."""
        self.evaluations += 1
        try:
            plant = Plant(RobotParams(**self.params(theta)))
        except ParameterError:
            return np.full((self.S, self.length, 3), np.nan)
        x = plant.simulate_segments(starts.reshape(self.S, 6), self.u, self.t, self.first, self.lengths, self.substeps)
        return np.asarray(x.reshape(self.S, self.length, 6)[:, :, :3])

    def residuals(self, x: Array) -> Array:
        sim = self.simulate(x[: self.p], x[self.p :])
        d = sim - self.y_seg
        d[..., 2] = _wrap(d[..., 2])
        r = (d / self.sigma).ravel()
        # A parameter set that blows the plant up (or is refused) is a large, finite residual.
        return np.where(np.isfinite(r), r, 1e6)

    def sparsity(self) -> Any:
        from scipy.sparse import coo_matrix  # type: ignore[import-untyped, unused-ignore]

        rows_per = 3 * self.length
        m = self.S * rows_per
        r = np.arange(m)
        seg = r // rows_per
        rows = [np.repeat(r, self.p), np.repeat(r, 6)]
        cols = [np.tile(np.arange(self.p), m), (self.p + 6 * seg[:, None] + np.arange(6)[None, :]).ravel()]
        rr, cc = np.concatenate(rows), np.concatenate(cols)
        return coo_matrix((np.ones(len(rr)), (rr, cc)), shape=(m, self.p + 6 * self.S)).tocsr()

    def reduced_information(self, jac: Any) -> Array:
        """``JᵀJ`` of the parameters with the segment starts eliminated (Schur complement)."""
        rows_per = 3 * self.length
        J = jac.tocoo()
        theta = np.zeros((self.S, rows_per, self.p))
        starts = np.zeros((self.S, rows_per, 6))
        seg, local = np.divmod(J.row, rows_per)
        in_theta = J.col < self.p
        theta[seg[in_theta], local[in_theta], J.col[in_theta]] = J.data[in_theta]
        c = J.col[~in_theta] - self.p - 6 * seg[~in_theta]
        ok = (c >= 0) & (c < 6)
        starts[seg[~in_theta][ok], local[~in_theta][ok], c[ok]] = J.data[~in_theta][ok]
        h_tt = np.einsum("sri,srj->ij", theta, theta)
        h_ts = np.einsum("sri,srj->sij", theta, starts)
        h_ss = np.einsum("sri,srj->sij", starts, starts)
        inv = np.linalg.pinv(h_ss)
        return np.asarray(h_tt - np.einsum("sij,sjk,slk->il", h_ts, inv, h_ts), dtype=np.float64)


def _savgol(y: Array, t: Array, window: float, runs: Optional[Runs] = None) -> Tuple[Array, Array, Array]:
    """Smoothed pose, velocity and acceleration by Savitzky–Golay (cubic, ``window`` s), each of
    ``runs`` (gap-free ``[a, b)``, default: all the samples) on its own; a run shorter than 7
    samples keeps its pose, with no velocity or acceleration."""
    if runs is not None:
        pos, vel, acc = y.copy(), np.zeros_like(y), np.zeros_like(y)
        for a, b in runs:
            if b - a >= 7:
                pos[a:b], vel[a:b], acc[a:b] = _savgol(y[a:b], t[a:b], window)
        return pos, vel, acc
    from scipy.signal import savgol_filter  # type: ignore[import-untyped, unused-ignore]

    h = float(np.median(np.diff(t)))
    w = max(7, int(round(window / h)) | 1)
    w = min(w, (len(t) - 1) | 1 if len(t) % 2 == 0 else len(t))
    if w < 5:
        w = 5
    order = min(3, w - 2)
    pos = savgol_filter(y, w, order, axis=0, mode="interp")
    vel = savgol_filter(y, w, order, deriv=1, delta=h, axis=0, mode="interp")
    acc = savgol_filter(y, w, order, deriv=2, delta=h, axis=0, mode="interp")
    return pos, vel, acc


def _nrmse(y: Array, yhat: Array) -> float:
    den = float(np.linalg.norm(y - y.mean()))
    return 100.0 * (1.0 - float(np.linalg.norm(y - yhat)) / den) if den > 0 else float("nan")


def _fit_starts(problem: _Problem, theta: Array, starts: Array) -> Array:
    """The segment starts that fit best with the parameters fixed."""
    from scipy.optimize import least_squares  # type: ignore[import-untyped, unused-ignore]

    p = problem.p
    sparsity = problem.sparsity()[:, p:]
    res = least_squares(
        lambda s: problem.residuals(np.concatenate([theta, s])),
        starts,
        jac_sparsity=sparsity,
        method="trf",
        x_scale="jac",
        xtol=1e-10,
        ftol=1e-10,
        tr_options=LSMR,
        max_nfev=50,
    )
    return np.asarray(res.x)


def _solve(problem: _Problem, x0: Array, max_nfev: int) -> Any:
    """One trust-region least-squares fit of ``problem`` from ``x0`` (scipy's result)."""
    from scipy.optimize import least_squares  # type: ignore[import-untyped, unused-ignore]

    return least_squares(
        problem.residuals,
        x0,
        jac_sparsity=problem.sparsity(),
        method="trf",
        x_scale="jac",
        xtol=1e-10,
        ftol=1e-10,
        gtol=1e-10,
        tr_options=LSMR,
        max_nfev=max_nfev,
    )


def _output_error(problem: _Problem, x0: Array, max_nfev: int) -> Tuple[Array, Array]:
    """The output-error fit (the parameters and the segment starts) and the parameters'
    covariance: fitted, reweighted by each channel's residual RMS (the fit's own noise
    estimate, left in ``problem.sigma``), and fitted again."""
    res = None
    for _ in range(2):
        res = _solve(problem, x0, max_nfev)
        d = res.fun.reshape(problem.S, problem.length, 3) * problem.sigma
        problem.sigma = np.maximum(np.sqrt(np.mean(d**2, axis=(0, 1))), 1e-12)
        x0 = res.x
    assert res is not None
    return np.asarray(res.x), _covariance(problem, res)


def _covariance(problem: _Problem, res: Any) -> Array:
    m, k = len(res.fun), len(res.x)
    dof = max(1, m - k)
    s2 = float(np.sum(res.fun**2)) / dof
    info = problem.reduced_information(res.jac)
    return np.asarray(s2 * np.linalg.pinv(info), dtype=np.float64)


def _covariance_at(problem: _Problem, x: Array) -> Array:
    """The covariance at ``x`` from a finite-difference Jacobian with the problem's structure."""
    from scipy.optimize._numdiff import approx_derivative  # type: ignore[import-untyped, unused-ignore]

    r = problem.residuals(x)
    jac = approx_derivative(problem.residuals, x, f0=r, sparsity=problem.sparsity(), method="2-point")

    class _R:
        fun = r

    _R.x = x  # type: ignore[attr-defined]
    _R.jac = jac  # type: ignore[attr-defined]
    return _covariance(problem, _R)


def _autocorrelation(resid: Array, lags: int) -> Array:
    """The residuals' autocorrelation at lags 1…``lags`` within segments, averaged over the
    segments and the axes."""
    r = resid - resid.mean(axis=1, keepdims=True)
    var = np.sum(r * r, axis=1)
    out = []
    for lag in range(1, lags + 1):
        if lag >= r.shape[1]:
            out.append(np.nan)
            continue
        c = np.sum(r[:, lag:] * r[:, :-lag], axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            out.append(float(np.nanmean(c / var)))
    return np.asarray(out, dtype=np.float64)
