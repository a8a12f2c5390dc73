"""Robot logs: what a real robot recorded, read from CSV or ROS 2 bags and checked on the way in.

A :class:`Log` is the time, the measured pose ``[x, y, φ]`` (N, 3) and the wheel inputs
``[u1, u2, u3]`` (N, 3) the robot applied, optionally its wheel speeds (rad/s) or raw encoder
counts; SI units inside (the readers convert). The input ``inputs[i]`` is taken as held from
``t[i]`` until ``t[i+1]`` (a zero-order hold, what a motor driver does with its commands): the
identification (:func:`omnismc.identify`) simulates the plant with the inputs held so.

- :func:`read_csv`: a CSV file whose columns default to ``SimResult.to_pandas()``'s names
  (``t, x, y, phi, u1, u2, u3``; ``w1, w2, w3`` for wheel speeds when present), as ``omnismc run
  --csv`` writes them too; units from its ``# units:`` line or the header (``x (m)``), converted.
- :func:`read_rosbag` and :func:`write_rosbag`: ROS 2 bags, sqlite3 or MCAP storage, through the
  ``rosbags`` library (``pip install 'omnismc[ros]'``), no ROS installation needed.

Every column is validated when the log is made: monotonic time, finite values, matching lengths;
an error is a :class:`omnismc.ParameterError` naming the column and the row.
"""

from __future__ import annotations

import csv
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from .errors import ParameterError

Array = npt.NDArray[np.float64]

#: The roles of a log's columns, in the order of :attr:`Log.columns`.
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
    "u1": "drive input",
    "u2": "drive input",
    "u3": "drive input",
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
    "drive input": {"drive input": 1.0, "": 1.0},
    "counts": {"counts": 1.0, "": 1.0},
}


def _refuse(field: str, value: Any, expected: str, message: str) -> ParameterError:
    return ParameterError(message, field=field, value=value, expected=expected)


class Log:
    """A robot's recorded run, validated on construction.

    ``t`` (N,) s, strictly increasing; ``pose`` (N, 3) ``[x, y, φ]`` m, m, rad (the heading may
    be wrapped to ±π: :attr:`heading` unwraps it); ``inputs`` (N, 3) the wheel inputs in the
    drive's units, ``inputs[i]`` held over ``[t[i], t[i+1])``; optionally ``wheel_speeds``
    (N, 3) rad/s and ``encoder_counts`` (N, 3) integers with ``counts_per_rev``. ``columns`` names
    each column as its source did (a CSV file's header, a bag's topic and field), so that an
    error names what the user wrote; ``start_time`` is the absolute time of ``t = 0`` (s, e.g.
    a bag's first stamp since the epoch), ``source`` where the log came from.

    Anything that is not so raises :class:`omnismc.ParameterError` naming the column and the row
    (``field`` is e.g. ``"y[12]"``, a NaN at row 12 of the ``y`` column).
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
        for role, name in (columns or {}).items():
            if role not in self.columns:
                raise _refuse(
                    f"columns.{role}",
                    name,
                    f"one of {list(self.columns)}",
                    f"unknown column role {role!r}: expected one of {list(self.columns)}",
                )
            self.columns[role] = str(name)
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
            counts = self._reals(encoder_counts, COUNTS, "encoder_counts", n)
            whole = counts == np.round(counts)
            if not whole.all():
                i, j = (int(v) for v in np.argwhere(~whole)[0])
                name = self.columns[COUNTS[j]]
                raise _refuse(
                    f"{name}[{i}]",
                    float(counts[i, j]),
                    "a whole number of counts",
                    f"invalid log: {name} at row {i} (t = {self.t[i]:g} s) is {float(counts[i, j])!r}: "
                    "expected a whole number of counts",
                )
            self.encoder_counts = counts.astype(np.int64)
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
        self.source = str(source)

    def _reals(self, data: Any, roles: Sequence[str], what: str, n: Optional[int] = None) -> Array:
        """``data`` as a float64 array of ``len(roles)`` columns (one role: a 1-d array too),
        every value a finite real number; errors name the column and the row."""
        names = [self.columns[r] for r in roles]
        shape = f"({'N' if n is None else n},)" if len(roles) == 1 else f"({'N' if n is None else n}, {len(roles)})"
        try:
            a = np.asarray(data)
        except Exception as e:  # numpy's own refusal of a ragged or odd object
            raise _refuse(what, repr(data)[:80], f"an array of shape {shape}", f"invalid {what}: {e}") from None
        if a.dtype.kind not in "fiu":
            raise _refuse(
                what,
                repr(data)[:80],
                f"real numbers, an array of shape {shape}",
                f"invalid {what}: expected real numbers ({', '.join(names)}), got an array of dtype {a.dtype}",
            )
        a = a.astype(np.float64)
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
        bad = ~np.isfinite(a)
        if bad.any():
            i, j = (int(v) for v in np.argwhere(bad)[0])
            when = "" if what == "t" else f" (t = {self.t[i]:g} s)"
            raise _refuse(
                f"{names[j]}[{i}]",
                float(a[i, j]),
                "a finite number",
                f"invalid log: {names[j]} at row {i}{when} is {float(a[i, j])!r}: expected a finite number",
            )
        return a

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
        """Rows ``start`` to ``stop - 1`` as a log of its own (its time kept)."""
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
        """A log of a simulated run (an :class:`omnismc.SimResult`): its recorded times, the true
        pose with Gaussian noise of ``noise`` m on x and y and ``heading_noise`` rad on φ (default
        ``noise / 0.2``: the heading of two markers 0.2 m apart), the wheel inputs in force (held
        until the next row: record at the control period for an exact hold) and the wheel
        speeds are not included. ``seed`` seeds the noise."""
        for name, v in (("noise", noise), ("heading_noise", heading_noise)):
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise _refuse(name, v, "a finite number >= 0", f"invalid {name} = {v!r}: expected a finite number >= 0")
        sigma_phi = noise / 0.2 if heading_noise is None else heading_noise
        rng = np.random.default_rng(seed)
        pose = np.array(result.state[:, :3], dtype=np.float64)
        pose += rng.standard_normal(pose.shape) * np.array([noise, noise, sigma_phi])
        return cls(np.array(result.t), pose, np.array(result.control), source=f"simulated: {result.scenario.name}")

    def to_csv(self, path: Union[str, Path]) -> None:
        """Writes the log as CSV with :func:`read_csv`'s default columns (and ``w1..w3``,
        ``c1..c3`` when present) after a ``# units:`` line (units in SI; as ``omnismc run --csv``
        writes it, ``pandas.read_csv(path, comment="#")`` skips it), values in their shortest
        round-trip text;
        whole or not at all (see :class:`omnismc.files.OutputFile`)."""
        from .files import OutputFile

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


def _split_unit(header: str) -> Tuple[str, Optional[str]]:
    """``"x (m)"`` or ``"x [m]"`` → ``("x", "m")``; ``"x"`` → ``("x", None)``."""
    h = header.strip()
    for opening, closing in ("()", "[]"):
        if h.endswith(closing) and opening in h:
            name, unit = h[:-1].rsplit(opening, 1)
            return name.strip(), unit.strip()
    return h, None


#: The comment line that names each column's unit, as ``omnismc run --csv`` and
#: :meth:`Log.to_csv` write it before the header: ``# units: t [s], x [m], …``.
UNITS_COMMENT = "# units:"


def _units_comment(line: str, delimiter: str) -> Dict[str, str]:
    """Column name → unit from a ``# units: t [s], x [m], …`` line (a name without a unit
    stands alone and is left out)."""
    text = line.strip()[len(UNITS_COMMENT) :]
    found = {}
    for item in text.split("," if delimiter == "," else delimiter):
        name, unit = _split_unit(item)
        if name and unit is not None:
            found[name] = unit
    return found


def _factor(role: str, unit: Optional[str], column: str) -> float:
    if unit is None:
        return 1.0
    si = UNITS[role]
    known = CONVERSIONS[si]
    if unit not in known:
        raise _refuse(
            f"units.{role}",
            unit,
            f"one of {sorted(k for k in known if k)}",
            f"invalid unit {unit!r} for column {column!r} ({role}): expected one of {sorted(k for k in known if k)}",
        )
    return known[unit]


def read_csv(
    path: Union[str, Path],
    columns: Optional[Mapping[str, str]] = None,
    units: Optional[Mapping[str, str]] = None,
    delimiter: str = ",",
    counts_per_rev: Optional[int] = None,
) -> Log:
    """A :class:`Log` from a CSV file with a header line.

    ``columns`` maps a role (``t, x, y, phi, u1, u2, u3``, optionally ``w1, w2, w3`` wheel
    speeds or ``c1, c2, c3`` encoder counts) to the file's column name; a role not given takes
    its own name, so a file written from ``SimResult.to_pandas()`` (``df.to_csv(path)``), by
    ``omnismc run --csv`` or by :meth:`Log.to_csv` reads as is. Lines starting with ``#`` are
    comments; one before the header that starts ``# units:`` (``# units: t [s], x [m], …``, as
    those two write it) gives the columns' units. A unit there, in the header itself (``x (m)``
    or ``x [m]``), or given in ``units`` (role → unit: ``ms``, ``mm``, ``deg``, ``rpm``, …; this
    one first) is converted to SI. Wheel speeds and counts are read when their three columns
    are there. Errors name the file's column and row (the first data row is row 0) and line."""
    p = Path(path)
    from .files import read_text

    try:
        text = read_text(p)
    except ParameterError as e:
        raise ParameterError(
            str(e).replace("scenario file", "log file"), field="path", value=str(p), expected="a readable CSV file"
        ) from None
    # Each non-empty, non-comment line with its line number (from 1); a units comment before the
    # header gives the columns' units.
    rows: List[List[str]] = []
    lines: List[int] = []
    commented: Dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if line.lstrip().startswith("#"):
            if not rows and line.strip().startswith(UNITS_COMMENT):
                commented.update(_units_comment(line, delimiter))
            continue
        row = next(csv.reader([line], delimiter=delimiter), [])
        if any(cell.strip() for cell in row):
            rows.append(row)
            lines.append(number)
    if not rows:
        raise _refuse("path", str(p), "a CSV file with a header line", f"{p}: the file is empty")
    header = [_split_unit(h) for h in rows[0]]
    header = [(name, unit if unit is not None else commented.get(name)) for name, unit in header]
    index = {name: i for i, (name, _) in enumerate(header)}
    wanted = dict(columns or {})
    for role in wanted:
        if role not in UNITS:
            raise _refuse(
                f"columns.{role}",
                wanted[role],
                f"one of {list(UNITS)}",
                f"unknown column role {role!r}: expected one of {list(UNITS)}",
            )
    for role in units or {}:
        if role not in UNITS:
            raise _refuse(
                f"units.{role}",
                (units or {})[role],
                f"one of {list(UNITS)}",
                f"unknown unit role {role!r}: expected one of {list(UNITS)}",
            )
    names = {role: wanted.get(role, role) for role in UNITS}
    required = ["t", *POSE, *INPUTS]
    missing = [names[r] for r in required if names[r] not in index]
    if missing:
        raise _refuse(
            f"columns.{[r for r in required if names[r] not in index][0]}",
            missing[0],
            f"a column of the file: {[h for h, _ in header]}",
            f"{p}: no column {missing[0]!r} (also missing: {missing[1:]}); the file has "
            f"{[h for h, _ in header]}: name yours with columns={{'x': ..., ...}}",
        )
    optional = [group for group in (WHEELS, COUNTS) if all(names[r] in index for r in group)]
    roles = required + [r for g in optional for r in g]
    data = np.empty((len(rows) - 1, len(roles)))
    for k, row in enumerate(rows[1:]):
        for j, role in enumerate(roles):
            i = index[names[role]]
            cell = row[i].strip() if i < len(row) else ""
            try:
                data[k, j] = float(cell) if cell else math.nan
            except ValueError:
                raise _refuse(
                    f"{names[role]}[{k}]",
                    cell,
                    "a number",
                    f"{p}: {names[role]} at row {k} (line {lines[k + 1]}) is {cell!r}: expected a number",
                ) from None
    for j, role in enumerate(roles):
        unit = (units or {}).get(role, header[index[names[role]]][1])
        data[:, j] *= _factor(role, unit, names[role])
    col = {r: data[:, j] for j, r in enumerate(roles)}
    counts = np.column_stack([col[r] for r in COUNTS]) if COUNTS in optional else None
    if counts is not None and counts_per_rev is None:
        raise _refuse(
            "counts_per_rev",
            None,
            "a whole number >= 1",
            f"{p}: the file has encoder counts ({', '.join(names[r] for r in COUNTS)}): give "
            "counts_per_rev= (counts per wheel revolution)",
        )
    return Log(
        col["t"],
        np.column_stack([col[r] for r in POSE]),
        np.column_stack([col[r] for r in INPUTS]),
        wheel_speeds=np.column_stack([col[r] for r in WHEELS]) if WHEELS in optional else None,
        encoder_counts=counts,
        counts_per_rev=counts_per_rev if counts is not None else None,
        columns=names,
        source=str(p),
    )


# ----- ROS 2 bags -------------------------------------------------------------------------------

#: Message types read as a pose, and as inputs.
POSE_TYPES = ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseStamped")
INPUT_TYPES = ("std_msgs/msg/Float64MultiArray", "sensor_msgs/msg/JointState")
#: The topics :func:`write_rosbag` writes.
TOPICS = {"odometry": "/odom", "reference": "/reference", "inputs": "/wheel_commands", "sliding": "/sliding"}
#: The frames :func:`write_rosbag` names.
FRAMES = ("odom", "base_link")
WHEEL_NAMES = ("wheel_1", "wheel_2", "wheel_3")


def _rosbags() -> Any:
    """The rosbags package with its rosbag2 and typesys modules, or MissingExtraError naming the ros extra."""
    from ._extras import require

    for module in ("rosbags.rosbag2", "rosbags.typesys"):
        require("ros", module, "reading or writing a ROS 2 bag")
    return require("ros", "rosbags", "reading or writing a ROS 2 bag")


def _typestore() -> Any:
    rb = _rosbags()
    return rb.typesys.get_typestore(rb.typesys.Stores.ROS2_HUMBLE)


def yaw_of(x: Any, y: Any, z: Any, w: Any) -> Any:
    """The yaw of the quaternion ``(x, y, z, w)``, rad in (−π, π] (about z, as ROS's REP 103)."""
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _stamp(msg: Any, fallback: int) -> int:
    header = getattr(msg, "header", None)
    if header is None:
        return fallback
    s = header.stamp
    ns = int(s.sec) * 1_000_000_000 + int(s.nanosec)
    return ns if ns > 0 else fallback


def _no_bag(path: Path) -> ParameterError:
    return ParameterError(
        f"cannot read the bag {str(path)!r}: no such bag (a folder with metadata.yaml, or a .mcap or .db3 file)",
        field="path",
        value=str(path),
        expected="a ROS 2 bag",
    )


def _corrupt(path: Path, e: BaseException) -> ParameterError:
    return ParameterError(
        f"cannot read the bag {str(path)!r}: it is truncated or corrupt ({type(e).__name__}: {e})",
        field="path",
        value=str(path),
        expected="a complete ROS 2 bag (sqlite3 or MCAP storage)",
    )


def _messages(
    path: Path, topics: Dict[str, str], allowed: Mapping[str, Sequence[str]]
) -> Tuple[Dict[str, str], Dict[str, List[Tuple[int, Any]]]]:
    """The messages of each named topic (argument → topic), decoded, with their times (ns):
    the header stamp where the message has one, the bag's receive time otherwise. Each topic's
    type is checked against ``allowed`` (argument → types) before any message is decoded, so
    that a type the typestore does not know (a robot's own message) is named as such, not
    taken for a corrupt file."""
    rb = _rosbags()
    store = _typestore()
    try:
        reader = rb.rosbag2.Reader(path)
    except FileNotFoundError:
        raise _no_bag(path) from None
    except Exception as e:  # rosbags' ReaderError: not a bag it knows
        raise _corrupt(path, e) from None
    out: Dict[str, List[Tuple[int, Any]]] = {}
    types: Dict[str, str] = {}
    try:
        with reader:
            available = {c.topic: c.msgtype for c in reader.connections}
            for arg, topic in topics.items():
                if topic not in available:
                    raise ParameterError(
                        f"the bag {str(path)!r} has no topic {topic!r} ({arg}); its topics: "
                        f"{dict(sorted(available.items()))}",
                        field=arg,
                        value=topic,
                        expected=f"one of the bag's topics: {sorted(available)}",
                    )
                types[arg] = available[topic]
                if types[arg] not in allowed[arg]:
                    raise ParameterError(
                        f"the topic {topic!r} ({arg}) holds {types[arg]}: expected {' or '.join(allowed[arg])}",
                        field=arg,
                        value=topic,
                        expected=f"a topic of type {' or '.join(allowed[arg])}",
                    )
            wanted = {topic: arg for arg, topic in topics.items()}
            connections = [c for c in reader.connections if c.topic in wanted]
            for arg in topics:
                out[arg] = []
            for connection, timestamp, raw in reader.messages(connections=connections):
                msg = store.deserialize_cdr(raw, connection.msgtype)
                out[wanted[connection.topic]].append((_stamp(msg, int(timestamp)), msg))
    except ParameterError:
        raise
    except Exception as e:  # a truncated or corrupt storage file, or a message that does not decode
        raise _corrupt(path, e) from None
    return types, out


def _pick(types: Mapping[str, str], kinds: Sequence[str]) -> Optional[str]:
    """The one topic of the first of ``kinds`` (in order of preference) the bag has; None when
    there is none, or several of that kind."""
    for kind in kinds:
        found = [t for t, k in types.items() if k == kind]
        if found:
            return found[0] if len(found) == 1 else None
    return None


def read_rosbag(
    path: Union[str, Path],
    pose_topic: Optional[str] = None,
    input_topic: Optional[str] = None,
    *,
    wheel_topic: Optional[str] = None,
    joints: Optional[Sequence[str]] = None,
) -> Log:
    """A :class:`Log` from a ROS 2 bag (a bag folder, or its ``.mcap`` or ``.db3`` file), read with
    the ``rosbags`` library: no ROS installation.

    ``pose_topic`` holds ``nav_msgs/msg/Odometry`` or ``geometry_msgs/msg/PoseStamped`` (the
    pose's x, y and the yaw of its quaternion, unwrapped); ``input_topic`` holds
    ``std_msgs/msg/Float64MultiArray`` (3 values, the wheel inputs) or
    ``sensor_msgs/msg/JointState`` (its ``effort``, 3 joints, ordered by ``joints`` names when
    given; its ``velocity``, when it has 3, gives the wheel speeds in rad/s). ``wheel_topic``: a
    ``JointState`` topic of its own for the wheel speeds. A topic left None is found by its type
    when the bag has exactly one of that type.

    Times are the messages' header stamps (the bag's receive time for a message without a
    header), relative to the first input's (``Log.start_time`` keeps the absolute one, s).
    Messages at different rates are aligned to the **input's** times: each input is held until
    the next (zero-order hold, as the drive applies it), and the pose (and wheel speeds) are
    interpolated linearly at the input times, the heading unwrapped first; inputs outside the
    pose's time span are dropped. A missing topic, a topic of another type (one of the robot's
    own types too: named before anything is decoded), a message of the wrong size or a
    truncated file raise :class:`omnismc.ParameterError`."""
    p = Path(path)
    rb = _rosbags()
    probe: Dict[str, str] = {}
    if pose_topic is None or input_topic is None:
        try:
            with rb.rosbag2.Reader(p) as r:
                probe = {c.topic: c.msgtype for c in r.connections}
        except FileNotFoundError:
            raise _no_bag(p) from None
        except Exception as e:
            raise _corrupt(p, e) from None
    preference = {
        "pose_topic": POSE_TYPES,
        "input_topic": ("sensor_msgs/msg/JointState", "std_msgs/msg/Float64MultiArray"),
    }
    chosen: Dict[str, str] = {}
    for arg, topic in (("pose_topic", pose_topic), ("input_topic", input_topic)):
        kinds = preference[arg]
        if topic is not None:
            chosen[arg] = topic
            continue
        found = _pick(probe, kinds) if probe else None
        if found is None:
            how = "several" if any(k in kinds for k in probe.values()) else "no"
            raise ParameterError(
                f"the bag {str(p)!r} has {how} topic(s) of type {' or '.join(kinds)}: name it with "
                f"{arg}=; its topics: {dict(sorted(probe.items()))}",
                field=arg,
                value=None,
                expected=f"a topic of type {' or '.join(kinds)}",
            )
        chosen[arg] = found
    pose_topic, input_topic = chosen["pose_topic"], chosen["input_topic"]
    topics = {"pose_topic": pose_topic, "input_topic": input_topic}
    if wheel_topic is not None:
        topics["wheel_topic"] = wheel_topic
    allowed = {"pose_topic": POSE_TYPES, "input_topic": INPUT_TYPES, "wheel_topic": ("sensor_msgs/msg/JointState",)}
    types, msgs = _messages(p, topics, allowed)
    for arg in topics:
        if len(msgs[arg]) < 2:
            raise ParameterError(
                f"the topic {topics[arg]!r} ({arg}) has {len(msgs[arg])} message(s): expected at least 2",
                field=arg,
                value=topics[arg],
                expected="a topic with at least 2 messages",
            )

    def ordered(arg: str, msg: Any, values: Any, k: int) -> Array:
        v = np.asarray(values, dtype=np.float64)
        if joints is not None and getattr(msg, "name", None):
            names = list(msg.name)
            try:
                v = v[[names.index(j) for j in joints]]
            except (ValueError, IndexError):
                raise ParameterError(
                    f"message {k} of {topics[arg]!r} names the joints {names}: expected {list(joints)}",
                    field="joints",
                    value=list(joints),
                    expected=f"joints of {names}",
                ) from None
        if v.shape != (3,):
            raise ParameterError(
                f"message {k} of {topics[arg]!r} ({arg}) has {v.size} values: expected 3 (one per wheel)",
                field=arg,
                value=topics[arg],
                expected="3 values a message",
            )
        return v

    # Pose.
    pose_t, pose = [], []
    for ns, m in msgs["pose_topic"]:
        pp = m.pose.pose if types["pose_topic"] == POSE_TYPES[0] else m.pose
        q = pp.orientation
        pose_t.append(ns)
        pose.append((pp.position.x, pp.position.y, float(yaw_of(q.x, q.y, q.z, q.w))))
    # Inputs (and wheel speeds from the same JointState, when it has them).
    in_t, inputs, speeds = [], [], []
    for k, (ns, m) in enumerate(msgs["input_topic"]):
        in_t.append(ns)
        if types["input_topic"] == INPUT_TYPES[0]:
            inputs.append(ordered("input_topic", m, m.data, k))
        else:
            inputs.append(ordered("input_topic", m, m.effort, k))
            if len(m.velocity) == 3:
                speeds.append(ordered("input_topic", m, m.velocity, k))
    wheel_t: List[int] = []
    if "wheel_topic" in msgs:
        speeds = []
        for k, (ns, m) in enumerate(msgs["wheel_topic"]):
            wheel_t.append(ns)
            speeds.append(ordered("wheel_topic", m, m.velocity, k))
    order = np.argsort(np.asarray(pose_t, dtype=np.int64), kind="stable")
    pt = np.asarray(pose_t, dtype=np.int64)[order]
    pv = np.asarray(pose, dtype=np.float64)[order]
    pv[:, 2] = np.unwrap(pv[:, 2])
    it = np.asarray(in_t, dtype=np.int64)
    iv = np.asarray(inputs, dtype=np.float64)
    inside = (it >= pt[0]) & (it <= pt[-1])
    if inside.sum() < 2:
        raise ParameterError(
            f"the inputs of {input_topic!r} and the poses of {pose_topic!r} overlap in "
            f"{int(inside.sum())} input time(s): expected at least 2",
            field="input_topic",
            value=input_topic,
            expected="inputs recorded while the pose was",
        )
    t0 = int(it[inside][0])

    def rel(ns: Any) -> Array:
        return np.asarray((np.asarray(ns, dtype=np.int64) - t0).astype(np.float64) * 1e-9, dtype=np.float64)

    t = rel(it[inside])
    aligned = np.column_stack([np.interp(t, rel(pt), pv[:, j]) for j in range(3)])
    wheel = None
    if speeds and (wheel_t or len(speeds) == len(in_t)):
        st = rel(wheel_t) if wheel_t else rel(it)
        sv = np.asarray(speeds, dtype=np.float64)
        wheel = sv[inside] if not wheel_t else np.column_stack([np.interp(t, st, sv[:, j]) for j in range(3)])
    names = {
        "t": f"{input_topic} stamp",
        "x": f"{pose_topic} x",
        "y": f"{pose_topic} y",
        "phi": f"{pose_topic} yaw",
        **{f"u{i + 1}": f"{input_topic}[{i}]" for i in range(3)},
        **{f"w{i + 1}": f"{wheel_topic or input_topic} velocity[{i}]" for i in range(3)},
    }
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise ParameterError(
            f"the input messages of {input_topic!r} are not in increasing time: message {i} "
            f"(t = {t[i]!r} s) is not after message {i - 1} (t = {t[i - 1]!r} s)",
            field=f"{names['t']}[{i}]",
            value=float(t[i]),
            expected="strictly increasing stamps",
        )
    return Log(t, aligned, iv[inside], wheel_speeds=wheel, columns=names, start_time=t0 * 1e-9, source=str(p))


def _write_bag(path: Path, storage: str, fill: Any) -> None:
    """Writes a bag at ``path`` whole or not at all: into a temporary folder beside it, renamed
    once complete; ``path`` must not exist (bags are not overwritten)."""
    rb = _rosbags()
    plugins = {"mcap": rb.rosbag2.StoragePlugin.MCAP, "sqlite3": rb.rosbag2.StoragePlugin.SQLITE3}
    if storage not in plugins:
        raise ParameterError(
            f"invalid storage = {storage!r}: expected 'mcap' or 'sqlite3'",
            field="storage",
            value=storage,
            expected="'mcap' or 'sqlite3'",
        )
    if os.path.lexists(path):
        raise ParameterError(
            f"cannot write the bag {str(path)!r}: it exists (a bag is never overwritten)",
            field="path",
            value=str(path),
            expected="a path that does not exist yet",
        )
    folder = path.parent if str(path.parent) else Path(".")
    try:
        tmp = Path(tempfile.mkdtemp(dir=folder, prefix=f".{path.name}.", suffix=".partial"))
    except OSError as e:
        raise ParameterError(
            f"cannot write the bag {str(path)!r}: {e.strerror or e}",
            field="path",
            value=str(path),
            expected="a folder that can be written",
        ) from None
    bag = tmp / path.name
    try:
        try:
            writer = rb.rosbag2.Writer(bag, version=9, storage_plugin=plugins[storage])
        except TypeError:  # rosbags before 0.10: no version argument
            writer = rb.rosbag2.Writer(bag, storage_plugin=plugins[storage])
        with writer:
            fill(writer, _typestore())
        os.replace(bag, path)
    except OSError as e:
        raise ParameterError(
            f"cannot write the bag {str(path)!r}: {e.strerror or e}",
            field="path",
            value=str(path),
            expected="a path that can be written",
        ) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _header(store: Any, ns: int, frame: str) -> Any:
    T = store.types
    return T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame
    )


def _pose(store: Any, x: float, y: float, phi: float) -> Any:
    T = store.types
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(phi / 2.0), w=math.cos(phi / 2.0)),
    )


def _stamps(t: Array, start_time: float) -> npt.NDArray[np.int64]:
    ns = np.round(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64) + int(round(start_time * 1e9))
    if np.any(ns < 0):
        raise ParameterError(
            "cannot write a bag with times before the epoch: give start_time >= -t[0]",
            field="start_time",
            value=start_time,
            expected="times at or after 0 since the epoch",
        )
    return ns


def write_rosbag(
    run: Any,
    path: Union[str, Path],
    *,
    storage: str = "mcap",
    start_time: float = 0.0,
    topics: Optional[Mapping[str, str]] = None,
) -> Path:
    """A run as a ROS 2 bag at ``path`` (a new folder), in MCAP storage (``storage="sqlite3"`` for
    the older one), so that ``ros2 bag play``, RViz and Foxglove show simulation and robot side by
    side; :func:`read_rosbag` reads it back.

    ``run`` is an :class:`omnismc.SimResult` or a :class:`Log`. Topics (rename any with
    ``topics={"odometry": ..., "reference": ..., "inputs": ..., "sliding": ...}``):

    - ``/odom`` ``nav_msgs/msg/Odometry`` in frame ``odom``, child ``base_link``: the pose (the
      heading as a quaternion about z) and, for a run, the twist in the body frame (REP 105);
    - ``/reference`` ``geometry_msgs/msg/PoseStamped`` (a run): the reference pose;
    - ``/wheel_commands`` ``sensor_msgs/msg/JointState``, joints ``wheel_1..3``: ``effort`` the
      wheel inputs, ``velocity`` the wheel speeds (rad/s; a run's from its plant, a log's when it
      has them);
    - ``/sliding`` ``std_msgs/msg/Float64MultiArray`` (a run): the sliding variables.

    Stamps are ``start_time + t`` in ns (``start_time`` s since the epoch, default 0). The bag is
    written whole or not at all, and an existing ``path`` is refused. Returns ``path``."""
    p = Path(path)
    names = dict(TOPICS)
    for key, topic in (topics or {}).items():
        if key not in TOPICS:
            raise ParameterError(
                f"unknown topic key {key!r}: expected one of {list(TOPICS)}",
                field=f"topics.{key}",
                value=topic,
                expected=f"one of {list(TOPICS)}",
            )
        if not (isinstance(topic, str) and topic.startswith("/")):
            raise ParameterError(
                f"invalid topics.{key} = {topic!r}: expected a topic name such as '/odom'",
                field=f"topics.{key}",
                value=topic,
                expected="a topic name starting with '/'",
            )
        names[key] = topic
    if isinstance(run, Log):
        t, pose, inputs, wheel = run.t, run.pose, run.inputs, run.wheel_speeds
        twist = reference = sliding = None
        start = start_time or run.start_time
    elif all(hasattr(run, a) for a in ("t", "state", "control", "reference", "sliding", "scenario")):
        t, pose, inputs = np.asarray(run.t), np.asarray(run.state)[:, :3], np.asarray(run.control)
        state = np.asarray(run.state)
        c, s = np.cos(state[:, 2]), np.sin(state[:, 2])
        twist = np.column_stack([c * state[:, 3] + s * state[:, 4], -s * state[:, 3] + c * state[:, 4], state[:, 5]])
        reference, sliding = np.asarray(run.reference), np.asarray(run.sliding)
        wheel = wheel_speeds(run.scenario.plant_params, state)
        start = start_time
    else:
        raise ParameterError(
            f"invalid run = {type(run).__name__}: expected an omnismc.SimResult or an omnismc.logs.Log",
            field="run",
            value=repr(run)[:80],
            expected="an omnismc.SimResult or Log",
        )
    ns = _stamps(t, start)

    def fill(writer: Any, store: Any) -> None:
        T = store.types
        odom = writer.add_connection(names["odometry"], "nav_msgs/msg/Odometry", typestore=store)
        cmd = writer.add_connection(names["inputs"], "sensor_msgs/msg/JointState", typestore=store)
        ref = (
            None
            if reference is None
            else writer.add_connection(names["reference"], "geometry_msgs/msg/PoseStamped", typestore=store)
        )
        sl = (
            None
            if sliding is None
            else writer.add_connection(names["sliding"], "std_msgs/msg/Float64MultiArray", typestore=store)
        )
        zeros36 = np.zeros(36)
        layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        empty = np.zeros(0)
        for k in range(len(t)):
            stamp = int(ns[k])
            tw = (0.0, 0.0, 0.0) if twist is None else twist[k]
            msg = T["nav_msgs/msg/Odometry"](
                header=_header(store, stamp, FRAMES[0]),
                child_frame_id=FRAMES[1],
                pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=_pose(store, *pose[k]), covariance=zeros36),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                    twist=T["geometry_msgs/msg/Twist"](
                        linear=T["geometry_msgs/msg/Vector3"](x=float(tw[0]), y=float(tw[1]), z=0.0),
                        angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=float(tw[2])),
                    ),
                    covariance=zeros36,
                ),
            )
            writer.write(odom, stamp, store.serialize_cdr(msg, "nav_msgs/msg/Odometry"))
            js = T["sensor_msgs/msg/JointState"](
                header=_header(store, stamp, FRAMES[1]),
                name=list(WHEEL_NAMES),
                position=empty,
                velocity=empty if wheel is None else np.asarray(wheel[k], dtype=np.float64),
                effort=np.asarray(inputs[k], dtype=np.float64),
            )
            writer.write(cmd, stamp, store.serialize_cdr(js, "sensor_msgs/msg/JointState"))
            if ref is not None and reference is not None:
                ps = T["geometry_msgs/msg/PoseStamped"](
                    header=_header(store, stamp, FRAMES[0]), pose=_pose(store, *reference[k])
                )
                writer.write(ref, stamp, store.serialize_cdr(ps, "geometry_msgs/msg/PoseStamped"))
            if sl is not None and sliding is not None:
                arr = T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(sliding[k], dtype=np.float64))
                writer.write(sl, stamp, store.serialize_cdr(arr, "std_msgs/msg/Float64MultiArray"))

    _write_bag(p, storage, fill)
    return p


def wheel_speeds(params: Any, state: Any) -> Array:
    """The wheel speeds (rad/s, (N, 3)) of states ``[x, y, φ, ẋ, ẏ, φ̇]`` (N, 6) for a robot's
    ``params`` (a :class:`omnismc.RobotParams` or its dict): ``r w = J R(φ)ᵀ β̇``, eqs (13)–(15),
    as :meth:`omnismc.Plant.wheel_speeds` computes it, for many states at once."""
    p = params if isinstance(params, dict) else params.to_dict()
    s = np.asarray(state, dtype=np.float64)
    c, sn = np.cos(s[:, 2]), np.sin(s[:, 2])
    vx, vy, w = c * s[:, 3] + sn * s[:, 4], -sn * s[:, 3] + c * s[:, 4], s[:, 5]
    L, r = p["wheel_distance"], p["wheel_radius"]
    h = math.sqrt(3.0) * 0.5
    out = np.column_stack([-0.5 * vx + h * vy + L * w, -0.5 * vx - h * vy + L * w, vx + L * w]) / r
    return np.asarray(out, dtype=np.float64)


__all__ = [
    "Log",
    "read_csv",
    "read_rosbag",
    "write_rosbag",
    "wheel_speeds",
    "yaw_of",
    "TOPICS",
    "POSE_TYPES",
    "INPUT_TYPES",
]
