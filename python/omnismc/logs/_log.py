"""The [`Log`][omnismc.logs.Log] type (see [`omnismc.logs`][omnismc.logs]): a robot's recorded
run, validated when made, with its columns' roles and units, written as CSV by
[`Log.to_csv`][omnismc.logs.Log.to_csv]; and the wheel speeds of simulated states. The readers,
[`read_csv`][omnismc.logs.read_csv] and [`read_rosbag`][omnismc.logs.read_rosbag], make one.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from pathlib import Path
from typing import Any, Dict, Iterator, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from .._args import name_map as _names
from .._args import positive, real_array, unmasked, whole
from ..errors import ParameterError

Array = npt.NDArray[np.float64]

#: The roles of a log's columns, in the order of [`Log.columns`][omnismc.logs.Log.columns].
POSE = ("x", "y", "phi")
INPUTS = ("u1", "u2", "u3")
WHEELS = ("w1", "w2", "w3")
COUNTS = ("c1", "c2", "c3")
#: The SI unit of each column role.
UNITS: Dict[str, str] = {
    "t": "s",
    "x": "m",
    "y": "m",
    "phi": "rad",
    "u1": "N·m",
    "u2": "N·m",
    "u3": "N·m",
    "w1": "rad/s",
    "w2": "rad/s",
    "w3": "rad/s",
    "c1": "counts",
    "c2": "counts",
    "c3": "counts",
}
#: Units the readers convert, as factors to the SI unit.
CONVERSIONS: Dict[str, Dict[str, float]] = {
    "s": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9},
    "m": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "rad": {"rad": 1.0, "deg": math.pi / 180.0, "°": math.pi / 180.0},
    "rad/s": {"rad/s": 1.0, "deg/s": math.pi / 180.0, "rpm": 2.0 * math.pi / 60.0},
    # The wheels' input torque (the paper's u); "drive input": its name in files written before.
    "N·m": {"N·m": 1.0, "Nm": 1.0, "N m": 1.0, "drive input": 1.0, "": 1.0},
    "counts": {"counts": 1.0, "": 1.0},
}

#: The comment line that names each column's unit, as ``omnismc run --csv`` and
#: [`Log.to_csv`][omnismc.logs.Log.to_csv] write it before the header: ``# units: t [s], x [m], …``.
UNITS_COMMENT = "# units:"

#: The bound on a float encoder count's magnitude: below 2**53 every whole number is a float of
#: its own; 2**53 itself is also what 2**53 + 1 rounds to, so it is refused too.
EXACT_COUNT = 2**53


#: Set by a reader around the Log it makes of arrays of its own: the log keeps them (no copy).
_ADOPTING = contextvars.ContextVar("omnismc_log_adopting", default=False)


@contextlib.contextmanager
def adopting() -> Iterator[None]:
    """Within it, a ``Log`` keeps the float64 arrays it is given rather than copy them: for a
    reader's own arrays, which nothing else holds (a large file's log then takes its size once).
    """
    token = _ADOPTING.set(True)
    try:
        yield
    finally:
        _ADOPTING.reset(token)


def _refuse(field: str, value: Any, expected: str, message: str) -> ParameterError:
    return ParameterError(message, field=field, value=value, expected=expected)


class Log:
    """A robot's recorded run, validated on construction.

    Parameters
    ----------
    t : array_like, shape (N,)
        The samples' times, s, strictly increasing (N ≥ 2).
    pose : array_like, shape (N, 3)
        ``[x, y, φ]``, m, m, rad (the heading may be wrapped to ±π:
        [`heading`][omnismc.logs.Log.heading] unwraps it).
    inputs : array_like, shape (N, 3)
        The wheel inputs in the drive's units, ``inputs[i]`` held over ``[t[i], t[i+1])``.
    wheel_speeds : array_like, shape (N, 3), optional
        The wheels' speeds, rad/s.
    encoder_counts : array_like of int, shape (N, 3), optional
        The wheels' encoder counts (integers), with ``counts_per_rev``.
    counts_per_rev : int, optional
        Encoder counts per wheel revolution (≥ 1; required with ``encoder_counts``).
    columns : mapping of str to str, optional
        Each column's name as its source gave it (a CSV file's header, a bag's topic and field),
        by role (``"t"``, ``"x"`` …), so that an error names what the user wrote.
    start_time : float, default 0.0
        The absolute time of ``t = 0``, s (e.g. a bag's first stamp since the epoch).
    source : str, default ""
        Where the log came from.

    Raises
    ------
    ParameterError
        Anything that is not so, naming the column and the row (``field`` is e.g. ``"y[12]"``, a
        NaN at row 12 of the ``y`` column).

    Examples
    --------
    >>> import numpy as np
    >>> from omnismc.logs import Log
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> log = Log(t, np.column_stack([0.1 * t, 0 * t, 0 * t]), np.zeros((101, 3)))
    >>> len(log), round(log.rate, 6), log.duration
    (101, 100.0, 1.0)
    """

    def __init__(
        self,
        t: Any,
        pose: Any,
        inputs: Any,
        *,
        wheel_speeds: Any = None,
        encoder_counts: Any = None,
        counts_per_rev: Optional[int] = None,
        columns: Optional[Mapping[str, str]] = None,
        start_time: float = 0.0,
        source: str = "",
    ) -> None:
        self.columns: Dict[str, str] = {role: role for role in ("t", *POSE, *INPUTS, *WHEELS, *COUNTS)}
        self.columns.update(_names("columns", columns, list(self.columns), "a column name (str)"))
        self.t = self._reals(t, ("t",), "t")[:, 0]
        n = len(self.t)
        if n < 2:
            raise _refuse(self.columns["t"], n, "at least 2 rows", f"invalid log: {n} row(s): expected at least 2")
        steps = np.diff(self.t)
        bad = np.flatnonzero(~(steps > 0))
        if bad.size:
            i = int(bad[0]) + 1
            name = self.columns["t"]
            now, before = float(self.t[i]), float(self.t[i - 1])
            raise _refuse(
                f"{name}[{i}]",
                now,
                f"a time after {before!r} (strictly increasing)",
                f"invalid log: {name} at row {i} is {now!r}, not after row {i - 1}'s {before!r}: time "
                "must increase strictly",
            )
        self.pose = self._reals(pose, POSE, "pose", n)
        self.inputs = self._reals(inputs, INPUTS, "inputs", n)
        self.wheel_speeds = None if wheel_speeds is None else self._reals(wheel_speeds, WHEELS, "wheel_speeds", n)
        self.encoder_counts: Optional[npt.NDArray[np.int64]] = None
        if encoder_counts is not None:
            self.encoder_counts = self._counts(encoder_counts, n)
            if counts_per_rev is None:
                raise _refuse(
                    "counts_per_rev",
                    None,
                    "a whole number >= 1",
                    "invalid log: encoder counts need counts_per_rev (counts per wheel revolution)",
                )
        if counts_per_rev is not None:
            if (
                not isinstance(counts_per_rev, (int, np.integer))
                or isinstance(counts_per_rev, bool)
                or counts_per_rev < 1
            ):
                raise _refuse(
                    "counts_per_rev",
                    counts_per_rev,
                    "a whole number >= 1",
                    f"invalid counts_per_rev = {counts_per_rev!r}: expected a whole number >= 1",
                )
        self.counts_per_rev = None if counts_per_rev is None else int(counts_per_rev)
        if not (isinstance(start_time, (int, float, np.floating, np.integer)) and math.isfinite(float(start_time))):
            raise _refuse(
                "start_time",
                start_time,
                "a finite number, s",
                f"invalid start_time = {start_time!r}: expected a finite number, s",
            )
        self.start_time = float(start_time)
        if not isinstance(source, str):
            expected = "a str (where the log came from)"
            raise _refuse("source", source, expected, f"invalid source = {source!r}: expected {expected}")
        self.source = source

    def _array(self, data: Any, roles: Sequence[str], what: str, n: Optional[int]) -> npt.NDArray[Any]:
        """``data`` as an array of real numbers (int or float) and ``len(roles)`` columns (one
        role: a 1-d array too), not masked; errors name the columns."""
        names = [self.columns[r] for r in roles]
        shape = f"({'N' if n is None else n},)" if len(roles) == 1 else f"({'N' if n is None else n}, {len(roles)})"
        try:
            a = np.asarray(unmasked(what, data))
        except ParameterError:
            raise
        except Exception as e:  # numpy's own refusal of a ragged or odd object
            raise _refuse(what, repr(data)[:80], f"an array of shape {shape}", f"invalid {what}: {e}") from None
        if a.dtype.kind not in "fiu":
            raise _refuse(
                what,
                repr(data)[:80],
                f"real numbers, an array of shape {shape}",
                f"invalid {what}: expected real numbers ({', '.join(names)}), got an array of dtype {a.dtype}",
            )
        if len(roles) == 1 and a.ndim == 1:
            a = a[:, None]
        if a.ndim != 2 or a.shape[1] != len(roles) or (n is not None and a.shape[0] != n):
            got = "x".join(str(d) for d in a.shape) or "a scalar"
            rows = (
                ""
                if n is None or a.ndim < 1 or a.shape[0] == n
                else (f" ({a.shape[0]} rows against the {n} of {self.columns['t']})")
            )
            raise _refuse(
                what,
                f"shape {a.shape}",
                f"an array of shape {shape}",
                f"invalid {what}: shape {got}{rows}: expected {shape}, columns {', '.join(names)}",
            )
        return a

    def _reals(self, data: Any, roles: Sequence[str], what: str, n: Optional[int] = None) -> Array:
        """``data`` as a float64 array of ``len(roles)`` columns (one role: a 1-d array too),
        every value a finite real number; errors name the column and the row."""
        a = self._array(data, roles, what, n).astype(np.float64, copy=not _ADOPTING.get())
        self._refuse_first(~np.isfinite(a), a, roles, "a finite number", what == "t")
        return a

    def _counts(self, data: Any, n: int) -> npt.NDArray[np.int64]:
        """Encoder counts as int64: integers within int64's range, kept exact, or floats that are
        whole and below 2**53 in magnitude (from there a float is not the count the encoder gave:
        2**53 + 1 reads as 2**53)."""
        a = self._array(data, COUNTS, "encoder_counts", n)
        if a.dtype.kind == "u":
            top = np.iinfo(np.int64).max
            self._refuse_first(a > top, a, COUNTS, f"a count within int64's range (<= {top})")
            return a.astype(np.int64)
        if a.dtype.kind == "i":
            return a.astype(np.int64)
        counts = self._reals(a, COUNTS, "encoder_counts", n)
        self._refuse_first(counts != np.round(counts), counts, COUNTS, "a whole number of counts")
        self._refuse_first(
            np.abs(counts) >= EXACT_COUNT,
            counts,
            COUNTS,
            "a count below 2**53 in magnitude (exact as a float: give integers)",
        )
        return counts.astype(np.int64)

    def _refuse_first(self, bad: Any, a: Any, roles: Sequence[str], expected: str, is_time: bool = False) -> None:
        """Refuses the first (row-major) ``bad`` value of ``a``, naming its column and row."""
        if not bad.any():
            return
        i, j = (int(v) for v in np.argwhere(bad)[0])
        name = self.columns[roles[j]]
        value = a[i, j].item()
        when = "" if is_time else f" (t = {self.t[i]:g} s)"
        raise _refuse(
            f"{name}[{i}]", value, expected, f"invalid log: {name} at row {i}{when} is {value!r}: expected {expected}"
        )

    @property
    def units(self) -> Dict[str, str]:
        """The unit of each column the log has (SI: the readers convert), by role."""
        roles = ["t", *POSE, *INPUTS]
        roles += list(WHEELS) if self.wheel_speeds is not None else []
        roles += list(COUNTS) if self.encoder_counts is not None else []
        return {r: UNITS[r] for r in roles}

    @property
    def heading(self) -> Array:
        """The heading, unwrapped (continuous), rad, (N,)."""
        return np.unwrap(self.pose[:, 2])

    @property
    def rate(self) -> float:
        """The median sample rate, Hz."""
        return float(1.0 / np.median(np.diff(self.t)))

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]``, s."""
        return float(self.t[-1] - self.t[0])

    def __len__(self) -> int:
        return len(self.t)

    def slice(self, start: int, stop: int) -> Log:
        """Rows ``start`` to ``stop - 1`` as a log of its own (its time kept).

        Parameters
        ----------
        start : int
            The first row (``0 <= start``).
        stop : int
            One past the last row (``start + 2 <= stop <= len(log)``: a log has at least 2 rows).

        Returns
        -------
        Log
            The rows, with this log's columns, start time and source.

        Raises
        ------
        ParameterError
            A bound that is not a whole number in range, naming it.
        """
        n = len(self)
        start = whole("start", start, 0, n - 1)
        stop = whole("stop", stop, start + 2, n + 1)
        rows = slice(start, stop)
        return Log(
            self.t[rows],
            self.pose[rows],
            self.inputs[rows],
            wheel_speeds=None if self.wheel_speeds is None else self.wheel_speeds[rows],
            encoder_counts=None if self.encoder_counts is None else self.encoder_counts[rows],
            counts_per_rev=self.counts_per_rev,
            columns=self.columns,
            start_time=self.start_time,
            source=self.source,
        )

    @classmethod
    def from_result(
        cls, result: Any, *, noise: float = 0.0, heading_noise: Optional[float] = None, seed: int = 0
    ) -> Log:
        """A log of a simulated run: its recorded times, the true pose with Gaussian noise and the wheel
        inputs in force (held until the next row: record at the control period for an exact hold).
        The wheel speeds are not included.

        Parameters
        ----------
        result : SimResult
            A run with its trace (``simulate(...)``, or ``simulate_batch(..., trace=True)``).
        noise : float, default 0.0
            The noise's standard deviation on x and y, m.
        heading_noise : float, optional
            The noise's standard deviation on φ, rad (default ``noise / 0.2``: the heading of two
            markers 0.2 m apart).
        seed : int, default 0
            Seeds the noise.

        Returns
        -------
        Log
            The log, its ``source`` naming the scenario.

        Raises
        ------
        ParameterError
            A result without its trace, or a negative noise, naming it.

        Examples
        --------
        >>> import omnismc
        >>> from omnismc.logs import Log
        >>> run = omnismc.simulate(omnismc.paper_scenario(t_end=0.5, record_every=10))
        >>> log = Log.from_result(run, noise=1e-3, seed=1)
        >>> len(log) == len(run.t), log.source
        (True, 'simulated: nominal')
        """
        if not (hasattr(result, "state") and hasattr(result, "t") and hasattr(result, "control")):
            raise _refuse(
                "result",
                result,
                "an omnismc.SimResult with its trace (simulate(...), or simulate_batch(..., trace=True))",
                f"invalid result = {result!r:.80}: expected an omnismc.SimResult with its trace",
            )
        if len(result.t) < 2:
            raise _refuse(
                "result",
                result,
                "a run with its trace (at least 2 recorded rows)",
                "invalid result: a run without its trace (simulate_batch(..., trace=False) or simulate_metrics): "
                "a log needs its recorded rows; simulate with trace=True",
            )
        seed = whole("seed", seed, 0, 2**63)
        for name, v in (("noise", noise), ("heading_noise", heading_noise)):
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise _refuse(name, v, "a finite number >= 0", f"invalid {name} = {v!r}: expected a finite number >= 0")
        sigma_phi = noise / 0.2 if heading_noise is None else heading_noise
        rng = np.random.default_rng(seed)
        pose = np.array(result.state[:, :3], dtype=np.float64)
        pose += rng.standard_normal(pose.shape) * np.array([noise, noise, sigma_phi])
        return cls(np.array(result.t), pose, np.array(result.control), source=f"simulated: {result.scenario.name}")

    def to_csv(self, path: Union[str, Path]) -> None:
        """Writes the log as CSV, whole or not at all (see [`OutputFile`][omnismc.files.OutputFile]).

        The columns are [`read_csv`][omnismc.logs.read_csv]'s defaults (and ``w1..w3``, ``c1..c3``
        when present), after a ``# units:`` line (units in SI; as ``omnismc run --csv`` writes it,
        ``pandas.read_csv(path, comment="#")`` skips it), values in their shortest round-trip text.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.

        Raises
        ------
        ParameterError
            A path that cannot be written, naming ``path``.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> import numpy as np
        >>> from omnismc.logs import Log, read_csv
        >>> t = np.linspace(0.0, 1.0, 11)
        >>> log = Log(t, np.column_stack([t, 2 * t, 0 * t]), np.ones((11, 3)))
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "log.csv"
        >>> log.to_csv(path)
        >>> bool((read_csv(path).pose == log.pose).all())
        True
        """
        from ..files import OutputFile

        names = ["t", *POSE, *INPUTS]
        cols = [self.t, *self.pose.T, *self.inputs.T]
        if self.wheel_speeds is not None:
            names += list(WHEELS)
            cols += list(self.wheel_speeds.T)
        if self.encoder_counts is not None:
            names += list(COUNTS)
            cols += list(self.encoder_counts.T)

        def fill(f: Any) -> None:
            f.write(UNITS_COMMENT + " " + ", ".join(f"{n} [{UNITS[n]}]" for n in names) + "\n")
            f.write(",".join(names) + "\n")
            text = [[repr(float(v)) if c.dtype.kind == "f" else str(int(v)) for v in c.tolist()] for c in cols]
            for row in zip(*text):
                f.write(",".join(row) + "\n")

        with OutputFile(path, "path") as out:
            out.write(fill)

    def __repr__(self) -> str:
        extra = "".join(
            [
                ", wheel speeds" if self.wheel_speeds is not None else "",
                ", encoder counts" if self.encoder_counts is not None else "",
            ]
        )
        src = f" from {self.source}" if self.source else ""
        return f"Log({len(self)} rows over {self.duration:g} s at {self.rate:.4g} Hz{extra}{src})"


def wheel_speeds(params: Any, state: Any) -> Array:
    """The wheel speeds of many states at once: ``r w = J R(φ)ᵀ β̇``, eqs (13)–(15), as
    ``Plant.wheel_speeds`` computes it for one.

    Parameters
    ----------
    params : RobotParams or dict
        The robot (a [`RobotParams`][omnismc.RobotParams] or its dict), with a positive
        ``wheel_distance`` (m) and ``wheel_radius`` (m).
    state : array_like, shape (N, 6)
        States ``[x, y, φ, ẋ, ẏ, φ̇]`` (m, m, rad, m/s, m/s, rad/s); one state: ``state[None]``.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        The wheel speeds, rad/s.

    Raises
    ------
    ParameterError
        Another shape of ``state``, or params without a positive ``wheel_distance`` and
        ``wheel_radius``, naming them.

    Examples
    --------
    >>> import numpy as np
    >>> import omnismc
    >>> from omnismc.logs import wheel_speeds
    >>> state = np.array([[0.0, 0.0, 0.3, 0.1, -0.2, 0.5]])
    >>> bool(np.allclose(wheel_speeds(omnismc.RobotParams(), state)[0], omnismc.Plant().wheel_speeds(state[0])))
    True
    """
    if isinstance(params, Mapping):
        p = dict(params)
    elif callable(getattr(params, "to_dict", None)):
        p = params.to_dict()
    else:
        raise _refuse(
            "params",
            repr(params)[:80],
            "an omnismc.RobotParams or its dict",
            f"invalid params = {params!r:.80}: expected an omnismc.RobotParams or its dict",
        )
    for key in ("wheel_distance", "wheel_radius"):
        if key not in p:
            raise _refuse(
                f"params.{key}", None, "a finite number > 0, m", f"invalid params: no {key!r} (m): expected it"
            )
        positive(f"params.{key}", p[key])
    s = real_array("state", state, (None, 6))
    c, sn = np.cos(s[:, 2]), np.sin(s[:, 2])
    vx, vy, w = c * s[:, 3] + sn * s[:, 4], -sn * s[:, 3] + c * s[:, 4], s[:, 5]
    L, r = p["wheel_distance"], p["wheel_radius"]
    h = math.sqrt(3.0) * 0.5
    out = np.column_stack([-0.5 * vx + h * vy + L * w, -0.5 * vx - h * vy + L * w, vx + L * w]) / r
    return np.asarray(out, dtype=np.float64)
