"""What a run gives: [`SimResult`][omnismc.SimResult] (the trace, its units and figures) and its
[`Metrics`][omnismc.Metrics], with their units. Made by the runs of ``omnismc._api``."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _animation, _core, _overview
from ._extras import require
from .errors import DivergenceError

Scenario = _core.Scenario


#: A per-axis figure: ``(x, y, φ)``.
Axes = Tuple[float, float, float]


def _same(a: Any, b: Any) -> bool:
    """Equal values, NaN equal to NaN (a figure with no samples is the same figure twice)."""
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (
            isinstance(a, tuple)
            and isinstance(b, tuple)
            and len(a) == len(b)
            and all(_same(x, y) for x, y in zip(a, b))
        )
    return bool(a == b) or (isinstance(a, float) and isinstance(b, float) and a != a and b != b)


def _key(v: Any) -> Any:
    """A hashable stand-in for a value under ``_same`` (every NaN alike)."""
    if isinstance(v, tuple):
        return tuple(_key(x) for x in v)
    return "nan" if isinstance(v, float) and v != v else v


#: The unit of each figure of ``Metrics`` (per-axis figures: one unit per axis, ``(x, y, φ)``);
#: the wheels' input ``u`` is the paper's driving input torque, N·m (see ``SimResult.units``).
METRIC_UNITS: Dict[str, Union[str, Tuple[str, str, str]]] = {
    "settling_time": "s",
    "steady_state_error": "m",
    "steady_state_yaw_error": "rad",
    "overshoot_percent": "%",
    "iae": ("m·s", "m·s", "rad·s"),
    "ise": ("m²·s", "m²·s", "rad²·s"),
    "itae": ("m·s²", "m·s²", "rad·s²"),
    "rmse": ("m", "m", "rad"),
    "steady_state_rmse": ("m", "m", "rad"),
    "sliding_max": ("m/s", "m/s", "rad/s"),
    "sliding_rms": ("m/s", "m/s", "rad/s"),
    "control_energy": "N²·m²·s",
    "max_control": "N·m",
    "chattering": "N·m/s",
    "duration": "s",
    "samples": "",
}


@dataclass(frozen=True, eq=False)
class Metrics:
    """Performance of one run. Errors are the true ``e = β − β_d`` (not the measured one), in
    m, m, rad; per-axis tuples are ``(x, y, φ)``; integrals are rectangle sums over every
    integration step ``dt`` (the trace's decimation does not matter). A figure over a window
    with no samples (the ``steady_state_*`` and ``sliding_*`` ones when the run ends before
    ``steady_state_from``) is NaN, never 0.

    Attributes
    ----------
    settling_time : float
        First time after which ``max(|e_x|, |e_y|)`` stays inside ``settling_band`` (default
        6 mm, 2 % of the radius), s; 0 if it never leaves, ``inf`` if outside at the end.
    steady_state_error : float
        ``max(|e_x|, |e_y|)`` over ``t ≥ steady_state_from`` (default 2 s), m: the paper's
        "steady-state error".
    steady_state_yaw_error : float
        ``max |e_φ|`` over ``t ≥ steady_state_from``, rad.
    overshoot_percent : float
        Peak of ``max(|e_x|, |e_y|)`` over the run relative to the reference amplitude
        ``max(|x_d|, |y_d|)``, %. The paper does not define overshoot for tracking.
    iae : tuple of float
        ``∫ |eᵢ| dt`` per axis, m·s, m·s, rad·s.
    ise : tuple of float
        ``∫ eᵢ² dt`` per axis, m²·s, m²·s, rad²·s.
    itae : tuple of float
        ``∫ t |eᵢ| dt`` per axis, m·s², m·s², rad·s².
    rmse : tuple of float
        Root-mean-square error over the run, per axis, m, m, rad.
    steady_state_rmse : tuple of float
        Root-mean-square error over ``t ≥ steady_state_from``, per axis, m, m, rad.
    sliding_max : tuple of float
        ``max |Sᵢ|`` over ``t ≥ steady_state_from``, per axis, m/s, m/s, rad/s.
    sliding_rms : tuple of float
        RMS of ``Sᵢ`` over ``t ≥ steady_state_from``, per axis, m/s, m/s, rad/s.
    control_energy : float
        ``∫ uᵀu dt``, N²·m²·s.
    max_control : float
        ``max |uᵢ|`` over the run, N·m.
    chattering : float
        Total variation of the input per second, ``Σₖ ‖u_k − u_{k−1}‖₁ / t_end`` over control
        samples, N·m/s: large for sign switching, small for a boundary layer.
    duration : float
        Time covered, s.
    samples : int
        Integration steps seen, including the initial state.

    Two ``Metrics`` are equal when every figure is, a NaN figure equal to a NaN one (so two
    identical runs, or a ``Metrics`` and its pickled copy, compare equal).

    Examples
    --------
    >>> import omnismc
    >>> m = omnismc.simulate_metrics(omnismc.paper_scenario("smc", t_end=2.5))
    >>> m.steady_state_error < 1e-4, m.units["steady_state_error"], len(m.iae)
    (True, 'm', 3)
    """

    settling_time: float
    steady_state_error: float
    steady_state_yaw_error: float
    overshoot_percent: float
    iae: Axes
    ise: Axes
    itae: Axes
    rmse: Axes
    steady_state_rmse: Axes
    sliding_max: Axes
    sliding_rms: Axes
    control_energy: float
    max_control: float
    chattering: float
    duration: float
    samples: int

    @property
    def units(self) -> Dict[str, Union[str, Tuple[str, str, str]]]:
        """The unit of each figure by name (per-axis ones as ``(x, y, φ)``)."""
        return dict(METRIC_UNITS)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Metrics):
            return NotImplemented
        return all(_same(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    def __hash__(self) -> int:
        return hash(tuple(_key(getattr(self, f.name)) for f in fields(self)))

    def to_dict(self) -> Dict[str, Any]:
        """Every figure by name.

        Returns
        -------
        dict of str to float or tuple of float
            The fields, per-axis ones as tuples ``(x, y, φ)``, in the units of
            [`units`][omnismc.Metrics.units].
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def _from_dict(cls, d: Dict[str, Any]) -> Metrics:
        values: Dict[str, Any] = {
            f.name: tuple(d[f.name]) if isinstance(d[f.name], list) else d[f.name] for f in fields(cls)
        }
        return cls(**values)


#: The units of the sliding-mode family's state vectors: (x and y, φ).
_FAMILY_UNITS = {
    "integral": ("m·s", "rad·s"),
    "twist_v": ("m/s²", "rad/s²"),
    "eso_z1": ("m/s", "rad/s"),
    "eso_z2": ("m/s²", "rad/s²"),
    "eta": ("m/s²", "rad/s²"),
}


@dataclass(frozen=True, eq=False, repr=False)
class SimResult:
    """A closed-loop run: arrays of N recorded instants (every ``record_every``-th step and the
    last) and the metrics over every step. Compared by identity (its arrays have no single
    truth value).

    Attributes
    ----------
    scenario : Scenario
        The scenario run.
    t : numpy.ndarray, shape (N,)
        Time, s.
    state : numpy.ndarray, shape (N, 6)
        True state ``[x, y, φ, ẋ, ẏ, φ̇]``, m, m, rad, m/s, m/s, rad/s.
    reference : numpy.ndarray, shape (N, 3)
        Reference ``β_d = [x_d, y_d, φ_d]``, m, m, rad.
    measured : numpy.ndarray, shape (N, 3)
        The pose ``[x, y, φ]`` the controller measured at its latest sample: the true pose plus
        the scenario's noise.
    error : numpy.ndarray, shape (N, 3)
        True tracking error ``β − β_d``, m, m, rad.
    control : numpy.ndarray, shape (N, 3)
        Wheel inputs in force, N·m.
    sliding : numpy.ndarray, shape (N, 3)
        Sliding variable ``S = ė + Λe`` at the latest control sample, m/s, m/s, rad/s.
    estimate : numpy.ndarray, shape (N, 3)
        Model estimate ``[f1, f2, f3]`` (≈ a1, a2, a3).
    weights : numpy.ndarray
        The controller's adaptation state after each sample: for ASMC-RBF the output weights
        ``[W, V, Z]``, (N, 3, 5); for the sliding-mode family its internal state, (N, k, 3): the
        ``k`` vectors of ``scenario.adaptation_names`` (``integral``, ``twist_v``, ``eso_z1``,
        ``eso_z2`` or ``eta``) by axis x, y, φ; (N, 0) for SMC, which does not adapt, and for a
        composition without state.
    metrics : Metrics
        The run's figures over every integration step.
    failure : DivergenceError or None
        Why the run stopped early (only with ``simulate_batch(..., raise_on_divergence=False)``).
    lanes_isa : str or None
        The instruction set of the SIMD lanes it ran in (``"avx512"``, ``"avx2"`` or
        ``"baseline"``; see [`lanes_info`][omnismc.lanes_info]), None when it ran alone.
    precision : str
        The floating-point type its plant, controller and integration ran in, as the Rust core
        reports it: ``"f64"`` ([`simulate`][omnismc.simulate], and batches with
        ``precision="exact"``, ``"fast"`` or ``"one_by_one"``) or ``"f32"`` (every run of a
        ``precision="f32"`` batch).

    Examples
    --------
    >>> import omnismc
    >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
    >>> r.state.shape[1], r["e_x"].shape == r.t.shape, r.units["u1"]
    (6, True, 'N·m')
    """

    scenario: Scenario
    t: npt.NDArray[np.float64]
    state: npt.NDArray[np.float64]
    reference: npt.NDArray[np.float64]
    measured: npt.NDArray[np.float64]
    error: npt.NDArray[np.float64]
    control: npt.NDArray[np.float64]
    sliding: npt.NDArray[np.float64]
    estimate: npt.NDArray[np.float64]
    weights: npt.NDArray[np.float64]
    metrics: Metrics
    failure: Optional[DivergenceError] = None
    lanes_isa: Optional[str] = None
    precision: str = "f64"

    #: Names of the state components, in the order of ``state``'s columns.
    state_labels = ("x", "y", "phi", "vx", "vy", "omega")
    #: Names of the wheel inputs, in the order of ``control``'s columns.
    input_labels = ("u1", "u2", "u3")

    #: The signal groups of ``columns``, in order: names and the array whose columns they are.
    _GROUPS = (
        ("state_labels", "state"),
        (("x_ref", "y_ref", "phi_ref"), "reference"),
        (("x_meas", "y_meas", "phi_meas"), "measured"),
        (("e_x", "e_y", "e_phi"), "error"),
        ("input_labels", "control"),
        (("s_x", "s_y", "s_phi"), "sliding"),
        (("f1", "f2", "f3"), "estimate"),
    )

    def _signals(self) -> Dict[str, npt.NDArray[np.float64]]:
        """Every recorded signal by name, as (N,) views of the arrays."""
        cols: Dict[str, npt.NDArray[np.float64]] = {}
        for names, attr in self._GROUPS:
            data = getattr(self, attr)
            labels = getattr(self, names) if isinstance(names, str) else names
            cols.update({n: data[:, i] for i, n in enumerate(labels)})
        if self.weights.ndim == 3 and self.weights.shape[2] > 0:
            # The core's names: the nets' weights W0 … Z4, the family's vectors by axis integral[0] … eta[2].
            n, rows, per_row = self.weights.shape
            flat = self.weights.reshape(n, rows * per_row)
            cols.update({name: flat[:, k] for k, name in enumerate(self.scenario.adaptation_columns)})
        return cols

    @property
    def columns(self) -> Tuple[str, ...]:
        """The names of the recorded signals, as ``to_pandas()`` and ``omnismc run --csv`` name
        their columns: the state (world frame: ``vx``, ``vy`` are ẋ, ẏ), the reference
        (``x_ref`` …), the measured pose (``x_meas`` …), the errors (``e_x`` …), the inputs
        (``u1`` …), the sliding variables (``s_x`` …), the model estimate ``f1, f2, f3`` and, for
        an adaptive controller, its weights ``W0 … Z4`` (for the sliding-mode family, its internal
        state by axis: ``integral[0]`` … , ``twist_v[i]``, ``eso_z1[i]``, ``eso_z2[i]``,
        ``eta[i]``). Each one's array, (N,), is ``result[name]``
        (``result["t"]`` too); [`units`][omnismc.SimResult.units] gives their units."""
        return tuple(self._signals())

    def __getitem__(self, name: str) -> npt.NDArray[np.float64]:
        """The signal ``name`` (one of [`columns`][omnismc.SimResult.columns], or ``"t"``) over
        the N recorded instants (a ``KeyError`` listing them for another name)."""
        if name == "t":
            return self.t
        try:
            return self._signals()[name]
        except (KeyError, TypeError):
            raise KeyError(f"no signal {name!r} in this result: expected 't' or one of {list(self.columns)}") from None

    @property
    def units(self) -> Dict[str, str]:
        """The unit of each column of [`columns`][omnismc.SimResult.columns] and of ``t``. ``u`` is each wheel's
        driving input torque, N·m, as the paper's drive model (its eq. 12, ``I_w ẇ + c w = k u −
        r D``) defines it: the wheel receives ``k·u`` (``k`` the robot's ``drive_gain``, a
        factor, 0.448 in Table 1). A motor command is ``u`` divided by the motor's torque
        constant and driver gain."""
        units = {
            "t": "s",
            "x": "m",
            "y": "m",
            "phi": "rad",
            "vx": "m/s",
            "vy": "m/s",
            "omega": "rad/s",
            "x_ref": "m",
            "y_ref": "m",
            "phi_ref": "rad",
            "x_meas": "m",
            "y_meas": "m",
            "phi_meas": "rad",
            "e_x": "m",
            "e_y": "m",
            "e_phi": "rad",
            "u1": "N·m",
            "u2": "N·m",
            "u3": "N·m",
            "s_x": "m/s",
            "s_y": "m/s",
            "s_phi": "rad/s",
            "f1": "1/s",
            "f2": "1",
            "f3": "1/s",
        }
        for name in self.columns:
            if "[" in name:
                vector, axis = name.rstrip("]").split("[")
                units[name] = _FAMILY_UNITS.get(vector, ("", ""))[axis == "2"]
            units.setdefault(name, {"W": "1/s", "V": "1", "Z": "1/s"}.get(name[0], ""))
        return units

    def to_pandas(self) -> Any:
        """The trace as a ``pandas.DataFrame``. Needs pandas (``pip install pandas``).

        Returns
        -------
        pandas.DataFrame
            Indexed by ``t`` (s), one column per signal of
            [`columns`][omnismc.SimResult.columns]; ``df.attrs["units"]`` holds
            [`units`][omnismc.SimResult.units].

        Raises
        ------
        MissingExtraError
            pandas is not installed.

        Examples
        --------
        >>> import omnismc
        >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
        >>> df = r.to_pandas()
        >>> len(df) == len(r.t), df.attrs["units"]["e_x"]
        (True, 'm')
        """
        pd = require("pandas", "pandas", "SimResult.to_pandas()")
        df = pd.DataFrame(self._signals(), index=pd.Index(self.t, name="t"))
        df.attrs["units"] = self.units
        return df

    def plot(self, signals: Sequence[str] = ("path", "error", "input", "sliding"), **kwargs: Any) -> Any:
        """A matplotlib ``Figure`` of the run, made through pyplot (``plt.show()`` shows it).

        Parameters
        ----------
        signals : sequence of str
            What to draw: ``"path"``, groups such as ``"pose"`` or ``"estimate"``, or names of
            [`columns`][omnismc.SimResult.columns]. Default: the path against the reference, the tracking errors on a
            log scale, the wheel inputs and the sliding variables.
        **kwargs
            ``ax=`` (an Axes whose place the panels share, or the array ``plt.subplots``
            returns: one panel in each, the path first), ``fig=``, ``title=``; see
            [`plot_result`][omnismc.plotting.plot_result].

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn in.

        Raises
        ------
        ParameterError
            Naming ``ax`` when an array of Axes does not hold one per panel; naming
            ``signals`` for an unknown signal.

        Examples
        --------
        >>> import matplotlib.pyplot as plt
        >>> import omnismc
        >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
        >>> fig, axs = plt.subplots(2, 3, figsize=(14, 7))
        >>> r.plot(ax=axs) is fig
        True
        """
        return _overview.plot_result(self, signals, **kwargs)

    def animate(self, path: Optional[str] = None, speed: float = 1.0, **kwargs: Any) -> Any:
        """The run as a ``matplotlib.animation.FuncAnimation`` of the robot (body, wheels, their
        inputs as arrows), the reference and the trail.

        Parameters
        ----------
        path : str or path, optional
            Also save it there: ``.gif`` (blitted, a few seconds for the paper's 5 s run) or
            ``.mp4`` (needs ffmpeg).
        speed : float
            Simulated seconds per second of animation (> 0); a GIF plays at it exactly, its
            frames lasting until the next one's simulated time.
        **kwargs
            ``fps=`` (frames per second), ``ax=``, ``dpi=``, ``progress=`` (a bar on long
            files); see [`animate`][omnismc.plotting.animate].

        Returns
        -------
        matplotlib.animation.FuncAnimation
            With ``frame_times`` (s) and ``drawing`` (its
            [`RobotDrawing`][omnismc.drawing.RobotDrawing]).

        Raises
        ------
        ParameterError
            Naming the argument (``path``, ``speed``, ``fps``, ``dpi``, ``ax``), before
            anything is drawn.

        Examples
        --------
        >>> import omnismc
        >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
        >>> len(r.animate(fps=10).frame_times)
        4
        """
        return _animation.animate(self, path, speed, **kwargs)

    def __repr__(self) -> str:
        span = f"{self.t[0]:g}–{self.t[-1]:g} s" if len(self.t) else "no trace"
        m = self.metrics
        end = "" if self.failure is None else f", failed at t = {self.failure.time:g} s"
        return (
            f"SimResult({self.scenario!r}, {len(self.t)} rows over {span}, "
            f"steady_state_error={m.steady_state_error:.3g} m, settling_time={m.settling_time:.3g} s{end})"
        )
