"""What [`omnismc.identify.identify`][omnismc.identify.identify] returns:
[`Identification`][omnismc.identify.Identification], with the plant
coefficients of a parameter set ([`coefficients_of`][omnismc.identify.coefficients_of]) and the
normal quantiles of its levels."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt

from ._api import ROBOT_FIELDS, RobotParams, Scenario
from ._args import refuse
from ._identify_checks import AXES

Array = npt.NDArray[np.float64]

#: The plant coefficients reported beside the parameters.
COEFFICIENTS = ("a1", "a2", "a3", "b1", "b2")


def _z(level: float) -> float:
    from scipy.stats import norm  # type: ignore[import-untyped, unused-ignore]

    return float(norm.ppf(0.5 + level / 2.0))


def coefficients_of(params: Mapping[str, float]) -> Dict[str, float]:
    """The model's coefficients of a parameter dict, as ``RobotParams.coefficients`` computes them,
    for numbers that need not make a valid ``RobotParams``.

    Parameters
    ----------
    params : mapping of str to float
        Every [`RobotParams`][omnismc.RobotParams] field, in its SI unit.

    Returns
    -------
    dict of str to float
        ``a1`` (1/s), ``a2`` (1), ``a3`` (1/s), ``b1``, ``b2`` (per unit of drive input: m/s²,
        rad/s²).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.identify import coefficients_of
    >>> p = omnismc.RobotParams()
    >>> ours, core = coefficients_of(p.to_dict()), p.coefficients()
    >>> all(abs(ours[k] - core[k]) <= 1e-12 * abs(core[k]) for k in ours)
    True
    """
    M, Iv, L, k, c, Iw, r = (params[n] for n in ROBOT_FIELDS)
    den = 3.0 * Iw + 2.0 * M * r * r
    den_phi = 3.0 * Iw * L * L + Iv * r * r
    return {
        "a1": -3.0 * c / den,
        "a2": 3.0 * Iw / den,
        "a3": -3.0 * c * L * L / den_phi,
        "b1": k * r / den,
        "b2": k * r * L / den_phi,
    }


@dataclass(frozen=True, eq=False)
class Identification:
    """What [`identify`][omnismc.identify] found.

    Attributes
    ----------
    params : RobotParams
        The identified robot (the known values as given).
    names : tuple of str
        The estimated parameters.
    estimate, std : dict of str to float
        Each estimated parameter's value and standard deviation (linearised), SI units.
    interval : dict of str to (float, float)
        Each estimated parameter's confidence interval at ``level``, ``(low, high)`` (from the
        covariance of its logarithm: positive, asymmetric).
    level : float
        The intervals' confidence level.
    coefficients, coefficient_std, coefficient_interval : dict
        The same for ``a1, a2, a3, b1, b2`` (symmetric intervals, by the delta method).
    covariance : numpy.ndarray
        The covariance of the logarithms of ``names``.
    fit : dict of str to float
        The identified plant simulated with the logged inputs on the held-out part of the log,
        NRMSE fit per axis, % (100: perfect, 0: no better than the mean; see
        [`identify`][omnismc.identify]'s ``horizon``); empty when ``validation=0``.
    residual_rms : tuple of float
        The estimation residuals' RMS per axis (m, m, rad).
    noise : tuple of float
        The pose noise estimated from the log itself (its fourth differences), m, m, rad.
    whiteness : numpy.ndarray
        The residuals' autocorrelation at lags 1…10 (mean over the axes and segments; near 0 when
        the model explains the motion and only the sensor's noise is left).
    residuals : numpy.ndarray, shape (N, 3)
        The estimation residuals, m, m, rad.
    known : dict of str to float
        The values held.
    segments, samples : int
        The fit's segments and estimation samples.
    method : str
        ``"output_error"`` or ``"equation_error"``.
    evaluations : int
        Simulations of the log the fit took.
    gaps : tuple of (float, float)
        The log's gaps, ``(time, length)`` in s (a sample interval over five of its median
        intervals): no segment or held-out window spans one, each side is fitted from its own
        start states.
    substeps : int
        The RK4 steps per sample interval the fit took.
    check : dict
        The fit's residual test ([`identify`][omnismc.identify]'s "Checking the fit"):
        ``residual_ratio`` (each axis's residual RMS over ``noise``), ``whiteness`` (3 axes × lags
        1…5, pooled over the segments) against ``band`` (white noise stays under it),
        ``noise_free``, ``passed``, ``causes`` (``(field, text)`` of each likely cause found) and
        ``freed`` (each known value refitted free: the fall of χ² and the value the log gives it).
    """

    params: RobotParams
    names: Tuple[str, ...]
    estimate: Dict[str, float]
    std: Dict[str, float]
    interval: Dict[str, Tuple[float, float]]
    level: float
    coefficients: Dict[str, float]
    coefficient_std: Dict[str, float]
    coefficient_interval: Dict[str, Tuple[float, float]]
    covariance: Array
    fit: Dict[str, float]
    residual_rms: Tuple[float, float, float]
    noise: Tuple[float, float, float]
    whiteness: Array
    residuals: Array = field(repr=False)
    known: Dict[str, float] = field(default_factory=dict)
    segments: int = 0
    samples: int = 0
    method: str = "output_error"
    evaluations: int = 0
    gaps: Tuple[Tuple[float, float], ...] = ()
    substeps: int = 0
    check: Dict[str, Any] = field(default_factory=dict, repr=False)

    def perturb(self, level: Optional[float] = None) -> Dict[str, float]:
        """The relative spread of each estimated parameter, for ``perturb=`` of
        [`monte_carlo`][omnismc.monte_carlo] and [`tune`][omnismc.tune].

        The draws are then uniform over the interval, each parameter on its own (their correlation,
        strong between mass and wheel inertia, is not kept: the spread covers more than the estimate
        allows, which is the safe side for a robust tuning). Use it with a scenario whose
        ``plant_params`` is ``params`` ([`scenario`][omnismc.identify.Identification.scenario]).

        Parameters
        ----------
        level : float, optional
            The confidence level, in (0, 1); None: this identification's.

        Returns
        -------
        dict of str to float
            ``z·std/value`` at ``level``, i.e. the half-width of the symmetric interval, capped at
            0.99 (a spread must stay under 1).

        Raises
        ------
        ParameterError
            A level outside (0, 1), naming ``level``.
        """
        lv = self.level if level is None else _level(level)
        z = _z(lv)
        return {n: min(0.99, z * self.std[n] / self.estimate[n]) for n in self.names}

    def scenario(self, base: Scenario, plant: bool = True) -> Scenario:
        """``base`` with the controller's model set to the identified robot.

        Parameters
        ----------
        base : Scenario
            The scenario to adapt.
        plant : bool, default True
            Sets the true plant (``plant_params``) to it too, so that ``monte_carlo`` and ``tune``
            with [`perturb`][omnismc.identify.Identification.perturb] draw plants around the estimate.

        Returns
        -------
        Scenario
            ``base`` with ``params`` (and ``plant_params``) replaced.

        Raises
        ------
        ParameterError
            ``base`` is not a [`Scenario`][omnismc.Scenario].
        """
        if not isinstance(base, Scenario):
            raise refuse("base", repr(base)[:80], "an omnismc.Scenario", shown=repr(base))
        over: Dict[str, Any] = {"params": self.params.to_dict()}
        if plant:
            over["plant_params"] = self.params.to_dict()
        return base.replace(**over)

    def table(self, truth: Optional[RobotParams] = None) -> str:
        """The estimates with their intervals, as text.

        Parameters
        ----------
        truth : RobotParams, optional
            The true robot (of a simulated log): adds each estimate's error against it, %.

        Returns
        -------
        str
            A row a parameter and a coefficient, then the held-out fit and the residuals' RMS.
        """
        pct = int(round(self.level * 100))
        head = f"{'':<16} {'estimate':>12} {f'{pct} % interval':>27}"
        rows = [head + (f" {'truth':>12} {'error':>8}" if truth is not None else "")]
        tc = coefficients_of({k: float(getattr(truth, k)) for k in truth.to_dict()}) if truth is not None else {}
        for name, value, (lo, hi), ref in [
            (n, self.estimate[n], self.interval[n], getattr(truth, n) if truth is not None else None)
            for n in self.names
        ] + [(c, self.coefficients[c], self.coefficient_interval[c], tc.get(c)) for c in COEFFICIENTS]:
            row = f"{name:<16} {value:>12.6g} [{lo:>11.5g}, {hi:>11.5g}]"
            if ref is not None:
                row += f" {ref:>12.6g} {100 * (value - ref) / ref:>+7.2f}%"
            rows.append(row)
        if self.fit:
            rows.append("held-out fit (NRMSE %): " + ", ".join(f"{a} {v:.2f}" for a, v in self.fit.items()))
        rows.append(
            "residual RMS "
            + ", ".join(f"{a} {v:.3g}" for a, v in zip(AXES, self.residual_rms))
            + " (noise estimated from the log: "
            + ", ".join(f"{v:.3g}" for v in self.noise)
            + ")"
        )
        return "\n".join(rows)

    def __repr__(self) -> str:
        est = ", ".join(f"{n}={self.estimate[n]:.5g}±{self.std[n]:.2g}" for n in self.names)
        fit = ", ".join(f"{v:.1f}" for v in self.fit.values())
        return f"Identification({est}; fit {fit} %, {self.method}, {self.samples} samples)"


def _level(level: Any) -> float:
    if not (isinstance(level, (int, float)) and not isinstance(level, bool) and 0 < level < 1):
        raise refuse("level", level, "a probability in (0, 1), e.g. 0.95")
    return float(level)
