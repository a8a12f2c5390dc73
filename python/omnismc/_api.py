"""Scenarios, runs and metrics: the Python face of the Rust core. Scenario fields are defined
once, in Rust (``src/scenario/``); nothing here lists them."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, fields
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union, cast

import numpy as np
import numpy.typing as npt

from . import _animation, _core, _overview
from ._args import flag, refuse
from ._extras import optional, require
from .errors import DivergenceError, ParameterError, ShortRunWarning, user_stacklevel

Scenario = _core.Scenario
RobotParams = _core.RobotParams


#: The robot's parameters in the core's order (``RobotParams.to_dict()``'s): the one list of
#: their names for the exports, identification and tests.
ROBOT_FIELDS: Tuple[str, ...] = tuple(RobotParams().to_dict())


def paper_scenario(
    controller: Union[str, Dict[str, Any]] = "asmc_rbf", scenario: str = "nominal", **overrides: Any
) -> Scenario:
    """One of the paper's scenarios, with fields overridden.

    ``controller``: a preset of :func:`controller_names` (``"asmc_rbf"``, ``"smc"`` with the
    nominal model, ``"smc_no_model"``, ``"asmc_rbf_normalized"``) or a controller table such as
    ``{"asmc_rbf": {"learning_rate": [1, 1, 1]}}`` (merged into the paper's ASMC-RBF).
    ``scenario``: one of :func:`scenario_names`. ``overrides``: any scenario field (see
    ``Scenario.to_dict()``), e.g. ``t_end``, ``plant_params``, ``surface={"eta": [30, 30, 30]}``,
    ``reference={"line": {...}}``, applied by the override rules of ``Scenario.replace``.
    Invalid values raise :class:`omnismc.ParameterError` naming the field.
    """
    if isinstance(controller, str):
        return _core.Scenario.paper(scenario, controller).replace(**overrides)
    return _core.Scenario.paper(scenario).replace(controller=controller, **overrides)


def controller_names() -> List[str]:
    """The controller presets :func:`paper_scenario` accepts."""
    return list(_core.controller_names())


def scenario_names() -> List[str]:
    """The paper's scenario names."""
    return list(_core.scenario_names())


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
    """A hashable stand-in for a value under :func:`_same` (every NaN alike)."""
    if isinstance(v, tuple):
        return tuple(_key(x) for x in v)
    return "nan" if isinstance(v, float) and v != v else v


#: The unit of each figure of :class:`Metrics` (per-axis figures: one unit per axis, ``(x, y,
#: φ)``); ``u`` is the wheels' drive input (see :attr:`SimResult.units`).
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
    "control_energy": "u²·s",
    "max_control": "u",
    "chattering": "u/s",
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

    Attributes:

    - ``settling_time``: First time after which ``max(|e_x|, |e_y|)`` stays inside ``settling_band``
      (default 6 mm, 2 % of the radius), s; 0 if it never leaves, ``inf`` if outside at the end.
    - ``steady_state_error``: ``max(|e_x|, |e_y|)`` over ``t ≥ steady_state_from`` (default 2 s), m:
      the paper's "steady-state error".
    - ``steady_state_yaw_error``: ``max |e_φ|`` over ``t ≥ steady_state_from``, rad.
    - ``overshoot_percent``: Peak of ``max(|e_x|, |e_y|)`` over the run relative to the reference
      amplitude ``max(|x_d|, |y_d|)``, in %. The paper does not define overshoot for tracking.
    - ``iae``: ``∫ |eᵢ| dt`` per axis.
    - ``ise``: ``∫ eᵢ² dt`` per axis.
    - ``itae``: ``∫ t |eᵢ| dt`` per axis.
    - ``rmse``: Root-mean-square error over the run, per axis.
    - ``steady_state_rmse``: Root-mean-square error over ``t ≥ steady_state_from``, per axis.
    - ``sliding_max``: ``max |Sᵢ|`` over ``t ≥ steady_state_from``, per axis (m/s, m/s, rad/s).
    - ``sliding_rms``: RMS of ``Sᵢ`` over ``t ≥ steady_state_from``, per axis.
    - ``control_energy``: ``∫ uᵀu dt`` (input units² · s).
    - ``max_control``: ``max |uᵢ|`` over the run.
    - ``chattering``: Total variation of the input per second, ``Σₖ ‖u_k − u_{k−1}‖₁ / t_end`` over
      control samples (input units / s): large for sign switching, small for a boundary layer.
    - ``duration``: Time covered, s.
    - ``samples``: Integration steps seen, including the initial state.

    Two ``Metrics`` are equal when every figure is, a NaN figure equal to a NaN one (so two
    identical runs, or a ``Metrics`` and its pickled copy, compare equal).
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
        """The unit of each figure (:data:`METRIC_UNITS`)."""
        return dict(METRIC_UNITS)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Metrics):
            return NotImplemented
        return all(_same(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    def __hash__(self) -> int:
        return hash(tuple(_key(getattr(self, f.name)) for f in fields(self)))

    def to_dict(self) -> Dict[str, Any]:
        """Every figure by name (per-axis ones as tuples ``(x, y, φ)``)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def _from_dict(cls, d: Dict[str, Any]) -> Metrics:
        values: Dict[str, Any] = {
            f.name: tuple(d[f.name]) if isinstance(d[f.name], list) else d[f.name] for f in fields(cls)
        }
        return cls(**values)


@dataclass(frozen=True, eq=False, repr=False)
class SimResult:
    """A closed-loop run: arrays of N recorded instants (every ``record_every``-th step and the
    last) and the metrics over every step. Compared by identity (its arrays have no single
    truth value).

    Attributes:

    - ``t``: Time, s, (N,).
    - ``state``: True state ``[x, y, φ, ẋ, ẏ, φ̇]``, (N, 6).
    - ``reference``: Reference ``β_d = [x_d, y_d, φ_d]``, (N, 3).
    - ``measured``: The pose ``[x, y, φ]`` the controller measured at its latest sample, (N, 3): the
      true pose plus the scenario's noise.
    - ``error``: True tracking error ``β − β_d``, (N, 3).
    - ``control``: Wheel inputs in force, (N, 3).
    - ``sliding``: Sliding variable ``S = ė + Λe`` at the latest control sample, (N, 3).
    - ``estimate``: Model estimate ``[f1, f2, f3]`` (≈ a1, a2, a3), (N, 3).
    - ``weights``: The controller's adaptation state after each sample: for ASMC-RBF the output
      weights ``[W, V, Z]``, (N, 3, 5); (N, 0) for SMC, which does not adapt.
    - ``failure``: Why the run stopped early (only with ``simulate_batch(..., raise_on_divergence=False)``).
    - ``lanes_isa``: The instruction set of the SIMD lanes it ran in (``"avx512"``, ``"avx2"`` or
      ``"baseline"``; see :func:`omnismc.lanes_info`), None when it ran alone.
    - ``precision``: The floating-point type its plant, controller and integration ran in, as the
      Rust core reports it: ``"f64"`` (:func:`simulate`, and batches with ``precision="exact"``,
      ``"fast"`` or ``"one_by_one"``) or ``"f32"`` (every run of a ``precision="f32"`` batch).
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

    #: The signal groups of :attr:`columns`, in order: names and the array whose columns they are.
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
            for i, net in enumerate("WVZ"):
                cols.update({f"{net}{j}": self.weights[:, i, j] for j in range(self.weights.shape[2])})
        return cols

    @property
    def columns(self) -> Tuple[str, ...]:
        """The names of the recorded signals, as ``to_pandas()`` and ``omnismc run --csv`` name
        their columns: the state (world frame: ``vx``, ``vy`` are ẋ, ẏ), the reference
        (``x_ref`` …), the measured pose (``x_meas`` …), the errors (``e_x`` …), the inputs
        (``u1`` …), the sliding variables (``s_x`` …), the model estimate ``f1, f2, f3`` and, for
        an adaptive controller, its weights ``W0 … Z4``. Each one's array, (N,), is ``result[name]``
        (``result["t"]`` too); :attr:`units` gives their units."""
        return tuple(self._signals())

    def __getitem__(self, name: str) -> npt.NDArray[np.float64]:
        """The signal ``name`` (one of :attr:`columns`, or ``"t"``) over the N recorded instants."""
        if name == "t":
            return self.t
        try:
            return self._signals()[name]
        except (KeyError, TypeError):
            raise KeyError(f"no signal {name!r} in this result: expected 't' or one of {list(self.columns)}") from None

    @property
    def units(self) -> Dict[str, str]:
        """The unit of each column of :attr:`columns` and of ``t``. ``u`` is the wheels' drive
        input: the drive applies a torque ``k·u`` (N·m, ``k`` the robot's ``drive_gain``); a
        motor command is ``u`` scaled by the motor's torque constant and driver gain."""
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
            "u1": "drive input",
            "u2": "drive input",
            "u3": "drive input",
            "s_x": "m/s",
            "s_y": "m/s",
            "s_phi": "rad/s",
            "f1": "1/s",
            "f2": "1",
            "f3": "1/s",
        }
        for name in self.columns:
            units.setdefault(name, {"W": "1/s", "V": "1", "Z": "1/s"}.get(name[0], ""))
        return units

    def to_pandas(self) -> Any:
        """The trace as a ``pandas.DataFrame`` indexed by ``t`` (s), one column per signal of
        :attr:`columns`; ``df.attrs["units"]`` holds :attr:`units`. Needs pandas
        (``pip install 'omnismc[pandas]'``)."""
        pd = require("pandas", "pandas", "SimResult.to_pandas()")
        df = pd.DataFrame(self._signals(), index=pd.Index(self.t, name="t"))
        df.attrs["units"] = self.units
        return df

    def plot(self, signals: Sequence[str] = ("path", "error", "input", "sliding"), **kwargs: Any) -> Any:
        """A matplotlib ``Figure`` of the run, made through pyplot (``plt.show()`` shows it):
        by default the path against the reference, the tracking errors on a log scale, the wheel
        inputs and the sliding variables. ``signals``: what to draw (``"path"``, groups such as
        ``"pose"`` or ``"estimate"``, or names of :attr:`columns`); ``ax=``/``fig=`` draw into
        yours; see :func:`omnismc.plotting.plot_result`. Needs matplotlib."""
        return _overview.plot_result(self, signals, **kwargs)

    def animate(self, path: Optional[str] = None, speed: float = 1.0, **kwargs: Any) -> Any:
        """The run as a ``matplotlib.animation.FuncAnimation`` of the robot (body, wheels, their
        inputs as arrows), the reference and the trail; ``path``: also saved there as ``.gif``
        (or ``.mp4`` with ffmpeg); ``speed``: simulated seconds per second. See
        :func:`omnismc.plotting.animate` (``fps=``, ``ax=``, ``dpi=``). Needs matplotlib."""
        return _animation.animate(self, path, speed, **kwargs)

    def __repr__(self) -> str:
        span = f"{self.t[0]:g}–{self.t[-1]:g} s" if len(self.t) else "no trace"
        m = self.metrics
        end = "" if self.failure is None else f", failed at t = {self.failure.time:g} s"
        return (
            f"SimResult({self.scenario!r}, {len(self.t)} rows over {span}, "
            f"steady_state_error={m.steady_state_error:.3g} m, settling_time={m.settling_time:.3g} s{end})"
        )


def feasibility(scenario: Scenario) -> Dict[str, Optional[float]]:
    """What the reference needs of the actuators against the scenario's limits:
    ``peak_input`` and ``peak_rate`` of the feed-forward ``u_ff = B(φ_d)⁻¹(β̈_d − A β̇_d)`` on the
    controller's model, ``input_limit``, ``rate_limit`` and ``margin`` (the smallest
    limit / need ratio; None without limits). A scenario whose limits are below the need is
    refused with :class:`omnismc.ParameterError` when it is built; a margin under 1.25 warns
    with :class:`omnismc.FeasibilityWarning` when it runs."""
    return dict(_core.feasibility(scenario))


def _result(scenario: Scenario, raw: Dict[str, Any]) -> SimResult:
    failure = raw["failure"]
    arrays = {
        k: raw[k] for k in ("t", "state", "reference", "measured", "error", "control", "sliding", "estimate", "weights")
    }
    metrics = Metrics._from_dict(raw["metrics"])
    result = SimResult(
        scenario=scenario,
        metrics=metrics,
        failure=failure,
        lanes_isa=raw.get("lanes_isa"),
        precision=raw["precision"],
        **arrays,
    )
    if failure is not None:
        failure.result = result
    return result


#: The cost of one closed-loop step of the paper's ASMC-RBF in the Rust core, s: an estimate,
#: from the step's time on docs/benchmarks.md ("One closed loop"), to size chunks and to decide
#: on progress bars.
STEP_COST = 250e-9
#: A run estimated longer than this shows a progress bar when ``progress=True``, s.
PROGRESS_AFTER = 2.0


def _bar(scenario: Scenario, progress: bool) -> Any:
    """A tqdm bar for a long run (None for a short one, or without tqdm)."""
    steps = round(scenario.t_end / scenario.dt)
    if not progress or steps * STEP_COST < PROGRESS_AFTER:
        return None
    tqdm = optional("progress", "tqdm.auto", "the progress bar")
    if tqdm is None:
        return None
    return tqdm.tqdm(total=steps, unit="step", unit_scale=True, desc=scenario.name)


def _run(scenario: Scenario, trace: bool, progress: bool, controller: Any = None, reference: Any = None) -> SimResult:
    if not isinstance(scenario, Scenario):
        _core.simulate(scenario)  # raises the ParameterError naming the argument
    user = controller is not None or reference is not None
    bar = None if user else _bar(scenario, progress)
    try:
        update = None if bar is None else (lambda done, total: bar.update(done - bar.n))
        raw = _core.simulate(scenario, trace, update, controller, reference)
    except BaseException as e:
        # The user's own exception, unchanged, with the run up to it attached.
        partial = getattr(e, "omnismc_partial", None)
        if partial is not None:
            delattr(e, "omnismc_partial")
            e.result = _result(scenario, partial)  # type: ignore[attr-defined]
        raise
    finally:
        if bar is not None:
            bar.close()
    result = _result(scenario, raw)
    if result.failure is not None:
        raise result.failure
    return result


def _short_runs(scenarios: Sequence[Any]) -> List[int]:
    """The indices of the scenarios that end before their steady-state window."""
    return [i for i, s in enumerate(scenarios) if isinstance(s, Scenario) and s.t_end < s.metrics["steady_state_from"]]


def _warn_short(scenarios: Sequence[Any]) -> None:
    """A :class:`omnismc.ShortRunWarning` at the user's line when a scenario's ``t_end`` does not
    reach its steady-state window (its ``steady_state_*`` and ``sliding_*`` metrics will be NaN)."""
    short = _short_runs(scenarios)
    if not short:
        return
    s = scenarios[short[0]]
    which = (
        "" if len(scenarios) == 1 else f"{len(short)} of {len(scenarios)} scenarios (the first: scenario {short[0]}): "
    )
    warnings.warn(
        f"{which}t_end = {s.t_end:g} s ends before the steady-state window (metrics.steady_state_from = "
        f"{s.metrics['steady_state_from']:g} s): the steady_state_* and sliding_* metrics will be NaN; "
        "lengthen t_end or move metrics.steady_state_from",
        ShortRunWarning,
        stacklevel=user_stacklevel(),
    )


def simulate(
    scenario: Scenario,
    *,
    controller: Any = None,
    reference: Any = None,
    record_every: Optional[int] = None,
    progress: bool = False,
) -> SimResult:
    """Runs ``scenario`` in the Rust core with the GIL released; Ctrl-C stops it within about
    20 ms (``KeyboardInterrupt``).

    ``controller``: your own, in place of the scenario's: ``fn(t, state, reference) -> u`` (3
    wheel inputs), or an object with ``update(t, state, reference, period) -> u`` and
    ``reset()`` (called before the run). ``state`` is the measured ``[x, y, φ, ẋ, ẏ, φ̇]``
    (numpy), ``reference`` has ``.position``, ``.velocity``, ``.acceleration`` (numpy, 3 each),
    ``period`` is the control period, s. It is sampled every ``control_period`` and held, like
    the built-in controllers, against the Rust plant with the scenario's disturbance, noise,
    actuator limits and metrics (the sliding variable from the scenario's ``surface``).

    ``reference``: your own, in place of the scenario's: ``fn(t) -> (position, velocity,
    acceleration)``, 3 numbers each; the actuator limits are checked against it.

    Either runs with the GIL held (each call is Python); an exception it raises propagates
    unchanged, with the run up to it as its ``result``.

    ``record_every`` overrides the scenario's trace decimation. ``progress=True`` shows a tqdm
    bar for a run estimated over 2 s. A diverging run raises :class:`omnismc.DivergenceError`
    carrying ``time``, ``state``, ``component`` and the partial ``result``; a trace that does
    not fit in memory raises ``MemoryError`` naming its size. A scenario whose ``t_end`` ends
    before its steady-state window (``metrics.steady_state_from``, whose ``steady_state_*`` and
    ``sliding_*`` metrics are then NaN) warns with :class:`omnismc.ShortRunWarning`.
    """
    progress = flag("progress", progress)
    if record_every is not None:
        scenario = scenario.replace(record_every=record_every)
    _warn_short([scenario])
    return _run(scenario, True, progress, controller, reference)


def simulate_metrics(
    scenario: Scenario, *, controller: Any = None, reference: Any = None, progress: bool = False
) -> Metrics:
    """The metrics of a run without its trace (about 300 bytes a run in Rust); ``controller``
    and ``reference`` as for :func:`simulate`."""
    progress = flag("progress", progress)
    _warn_short([scenario])
    return _run(scenario, False, progress, controller, reference).metrics


def simulate_batch(
    scenarios: Sequence[Scenario],
    threads: Optional[int] = None,
    *,
    trace: bool = True,
    raise_on_divergence: bool = True,
    controller: Any = None,
    reference: Any = None,
    precision: str = "exact",
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """Runs ``scenarios`` in parallel in Rust (rayon, GIL released), results in input order,
    bit-identical to running each with :func:`simulate` whatever ``threads`` is (None: one
    thread per core). ``trace=False`` keeps only the metrics (the arrays are then empty).

    Scenarios that differ only in the true plant, the start, the seed, the disturbance or the
    recording step together in SIMD lanes, 8 at a time. ``precision``: ``"exact"`` (the single
    run's arithmetic in every lane: every result bit-identical to :func:`simulate`), ``"fast"``
    (the same as ``"exact"`` since single runs share the lanes' vector ``sin``/``cos``; kept so
    that code asking for it keeps working), ``"f32"`` (single-precision lanes; see below) or
    ``"one_by_one"`` (one run after another, for comparison); their speeds are on docs/benchmarks.md ("SIMD lanes").
    ``lanes_isa``: the lanes' instruction set, ``"avx512"``, ``"avx2"`` or ``"baseline"`` (it
    must run on this CPU); None or ``"auto"``: the environment variable ``OMNISMC_LANES_ISA``'s,
    else the fastest on this CPU, measured once a process (:func:`omnismc.lanes_info`). It moves
    speed only: every instruction set gives the same bits. Each result's ``lanes_isa`` says
    which ran.

    What ``"f32"`` gives: every scenario runs in the f32 lanes (a group of one fills one lane, so
    that an f32 run is the same alone or grouped), and each result's ``precision`` says
    ``"f32"``. A scenario the f32 lanes cannot run (a drifting plant, a software-in-the-loop
    sensor: ``encoder_resolution``, ``heading_wrap``, ``sensor_dropout``), and a Python
    ``controller`` or ``reference``, are refused with :class:`omnismc.ParameterError` at
    ``precision`` before any run. Its tracking figures differ from f64's by float rounding, which
    no percentage bounds where a controller tracks to a few f32 ulps of the position (one ulp is
    3e-8 m on the paper's 0.3 m circle): with a boundary layer (``tanh``, ``saturation``) the
    steady-state error moved by at most 7 ulps, which is +23 % of the nominal SMC's 2.5e-7 m;
    under sign switching (the paper's) the chattering amplifies it, to 16 ulps plus up to 41 % of
    a single run's error. The measured table and the bounds the tests hold: docs/benchmarks.md
    ("f32 accuracy"). Use it for sweeps whose errors are far above 1e-6 m, not to compare single
    runs.
    The first diverging scenario raises its :class:`omnismc.DivergenceError`: its message and
    ``index`` name the scenario, its ``results`` hold every run of the batch (the others
    complete). With ``raise_on_divergence=False`` a diverged run comes back with ``failure``
    set. The traces together may have at most 10 million rows. With a Python ``controller`` or
    ``reference`` (see :func:`simulate`) the runs go one by one in this thread.

    Like :func:`simulate`, warns (:class:`omnismc.ShortRunWarning`) when a scenario ends before
    its steady-state window."""
    trace, raise_on_divergence = flag("trace", trace), flag("raise_on_divergence", raise_on_divergence)
    if not isinstance(precision, str):  # None ran as the default
        raise refuse("precision", precision, f"one of {_core.PRECISIONS}")
    if not isinstance(scenarios, (str, bytes, Scenario)):
        try:
            scenarios = list(scenarios)
        except TypeError:
            pass  # the core refuses it, naming the argument
        else:
            _warn_short(scenarios)
    return _batch(scenarios, threads, trace, raise_on_divergence, controller, reference, precision, lanes_isa)


def lanes_info() -> Dict[str, Any]:
    """Which instruction set the SIMD lanes of :func:`simulate_batch` and
    :func:`omnismc.monte_carlo` run with here, and why: ``"available"`` (what this CPU runs,
    widest first), ``"env"`` (``OMNISMC_LANES_ISA``, None when unset) and, for each lane
    precision (``"exact"``, ``"fast"``, ``"f32"``), a dict of ``"isa"`` (the one a batch takes),
    ``"source"`` (``"env"`` or ``"measured"``), ``"measured_fastest"`` and
    ``"ns_per_lane_step"`` (the calibration's best time of one run's step on each instruction
    set, ns). The calibration runs once a process, at the first batch (a few milliseconds a
    precision): a wider instruction set is not always faster (docs/benchmarks.md, "SIMD
    lanes"). Raises :class:`omnismc.ParameterError` for an ``OMNISMC_LANES_ISA`` that is not
    one of ``"avx512"``, ``"avx2"``, ``"baseline"``, ``"auto"`` or that this CPU does not run."""
    return _core.lanes_info()


def _refuse_f32_in_python(precision: Any, controller: Any, reference: Any) -> None:
    """A Python ``controller`` or ``reference`` runs one by one in f64: refused with ``"f32"``
    (at ``precision``) rather than run in f64 under an f32 batch's name."""
    if precision == "f32" and (controller is not None or reference is not None):
        which = "controller" if controller is not None else "reference"
        raise refuse(
            "precision",
            precision,
            f'"exact" or "one_by_one" with a Python {which}: it runs one by one in f64, not in the f32 lanes',
        )


def _batch(
    scenarios: Any,
    threads: Optional[int],
    trace: bool,
    raise_on_divergence: bool,
    controller: Any,
    reference: Any,
    precision: str,
    lanes_isa: Optional[str] = None,
) -> List[SimResult]:
    """:func:`simulate_batch` without its warning (for the package's own batches)."""
    _refuse_f32_in_python(precision, controller, reference)
    if controller is not None or reference is not None:
        if isinstance(scenarios, (str, bytes, Scenario)):
            _core.simulate_batch(cast(Any, scenarios))  # raises the ParameterError naming the argument
        # The runs go one by one here, but threads, precision and lanes_isa are refused as the
        # core refuses them without a Python controller (a batch of no scenario checks them).
        _core.simulate_batch([], threads, trace, precision, lanes_isa)
        results = [
            _run(s, trace, False, controller, reference)
            if raise_on_divergence
            else _result(s, _core.simulate(s, trace, None, controller, reference))
            for s in scenarios
        ]
    else:
        raws = _core.simulate_batch(scenarios, threads, trace, precision, lanes_isa)
        results = [_result(s, raw) for s, raw in zip(scenarios, raws)]
    if raise_on_divergence:
        for i, r in enumerate(results):
            if r.failure is not None:
                r.failure.args = (f"scenario {i}: {r.failure.args[0]}",)
                r.failure.index = i
                r.failure.results = results
                raise r.failure
    return results


__all__ = [
    "Scenario",
    "RobotParams",
    "paper_scenario",
    "controller_names",
    "scenario_names",
    "Metrics",
    "METRIC_UNITS",
    "SimResult",
    "STEP_COST",
    "feasibility",
    "simulate",
    "simulate_metrics",
    "simulate_batch",
    "lanes_info",
    "ParameterError",
]
