"""The one argument checker of the Python layer: each rule refuses with a ``ParameterError`` naming
the argument, what it held and what it takes, before any work. The Rust core checks the
scenario's own fields; these rules are for the keywords of the Python functions (paths, counts,
rates, sizes)."""

from __future__ import annotations

import math
import numbers
import os
import re
from pathlib import Path
from typing import Any, Collection, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .errors import ParameterError


def refuse(
    name: str,
    v: Any,
    expected: str,
    *,
    shown: Optional[str] = None,
    why: Optional[str] = None,
    option: Optional[str] = None,
) -> ParameterError:
    """The error every rule raises, its message built from its parts as the core's
    ``ParameterError`` builds it: ``invalid NAME = VALUE: expected EXPECTED``.

    ``shown``: the value as the message writes it (default ``repr(v)``: ``int`` for a wrong
    type, ``0.01 s`` with its unit; ``""``: not shown, ``invalid NAME: ...``). ``why``: what is
    wrong with the value, said in place of ``expected EXPECTED`` (which the error still
    carries). ``option``: the argument's name in the message when it is not the field (the
    command line's ``--t-end`` for ``t_end``)."""
    said = option if option is not None else name
    value = repr(v) if shown is None else shown
    head = f"invalid {said} = {value}" if value else f"invalid {said}"
    tail = why if why is not None else f"expected {expected}"
    return ParameterError(f"{head}: {tail}", field=name, value=v, expected=expected)


def unknown(name: str, v: Any, what: str, keys: Collection[str]) -> ParameterError:
    """A key that is none of ``keys``: ``unknown WHAT: expected one of KEYS``, the field naming
    the key (``perturb.weight``); ``what`` says which key where (``perturb key 'weight'``)."""
    expected = f"one of {list(keys)}"
    return ParameterError(f"unknown {what}: expected {expected}", field=name, value=v, expected=expected)


def cannot(name: str, path: Any, doing: str, why: Any, expected: str) -> ParameterError:
    """A file or folder that cannot be used: ``cannot DOING 'PATH': WHY`` (``doing``: ``write
    the bag``, ``read scenario file``), ``why`` an ``OSError`` (said by its ``strerror``) or
    words; the error's value is the path as text."""
    shown = str(path)
    reason = (why.strerror or why) if isinstance(why, OSError) else why
    return ParameterError(f"cannot {doing} {shown!r}: {reason}", field=name, value=shown, expected=expected)


def one_of(name: str, v: Any, choices: Collection[Any], *, also: str = "") -> Any:
    """One of ``choices`` (``also``: what else is taken besides, checked by the caller, said
    after them: ``or a callable``)."""
    try:
        if v in choices:
            return v
    except (TypeError, ValueError):  # an unhashable key, an array's ambiguous truth
        pass
    raise refuse(name, v, f"one of {list(choices)}" + (f" {also}" if also else ""))


def bound_text(x: int) -> str:
    """A range's bound as the messages write it: a large power of two as ``2**k``."""
    return f"2**{x.bit_length() - 1}" if x >= 2**16 and x & (x - 1) == 0 else str(x)


def whole(name: str, v: Any, lo: int, hi: Optional[int] = None) -> int:
    """A whole number in ``[lo, hi)`` (``hi`` None: no upper bound): Python or numpy integers,
    not bool, and not a float even when it is integral (``2.0``)."""
    if isinstance(v, numbers.Integral) and not isinstance(v, (bool, np.bool_)):
        n = int(v)
        if n >= lo and (hi is None or n < hi):
            return n
    span = f"in [{bound_text(lo)}, {bound_text(hi)})" if hi is not None else f">= {bound_text(lo)}"
    raise refuse(name, v, f"a whole number {span}")


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def real(name: str, v: Any, lo: float = -math.inf, hi: float = math.inf, *, open_lo: bool = False) -> float:
    """A finite real number in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``): Python or numpy
    reals, not bool, bytes, str or complex."""
    if _is_real(v):
        x = float(v)
        if math.isfinite(x) and (x > lo if open_lo else x >= lo) and x <= hi:
            return x
    low = "" if lo == -math.inf else (f"> {lo:g}" if open_lo else f">= {lo:g}")
    high = "" if hi == math.inf else f"<= {hi:g}"
    span = " and ".join(s for s in (low, high) if s)
    raise refuse(name, v, "a finite number" + (f" {span}" if span else ""))


def nonnegative(name: str, v: Any) -> float:
    """A finite real number >= 0."""
    return real(name, v, 0.0)


def positive(name: str, v: Any, hi: float = math.inf) -> float:
    """A finite real number > 0 (and <= ``hi``)."""
    return real(name, v, 0.0, hi, open_lo=True)


def fraction(name: str, v: Any) -> float:
    """A finite real number in the open interval (0, 1): a relative spread, a share."""
    if _is_real(v) and 0.0 < float(v) < 1.0:
        return float(v)
    raise refuse(name, v, "a number in (0, 1)")


def positive_or_never(name: str, v: Any) -> float:
    """A real number > 0, or ``inf``: a bound that is never reached."""
    if _is_real(v) and float(v) == math.inf:
        return math.inf
    try:
        return positive(name, v)
    except ParameterError:
        raise refuse(name, v, "a number > 0 (inf: never)") from None


#: The largest number a float32 holds.
F32_MAX = float(np.finfo(np.float32).max)


def positive_f32(name: str, v: Any) -> float:
    """A finite real number > 0 that a float32 holds, not as 0 (a bound of a float32 space)."""
    x = positive(name, v)
    # Compared before the cast: a number beyond float32 is refused, not cast (numpy would warn).
    if x > F32_MAX or not 0.0 < float(np.float32(x)) <= F32_MAX:
        raise refuse(name, v, f"a number in (0, {F32_MAX:g}] that float32 holds (the action space's type)")
    return x


def flag(name: str, v: Any) -> bool:
    """A yes/no switch: ``True`` or ``False`` (Python or numpy bools). A string, a number or None
    is refused: ``reference="no"`` would otherwise read as true."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    raise refuse(name, v, "True or False")


def path(name: str, v: Any) -> Path:
    """A file system path: a ``str`` or an ``os.PathLike`` giving one, not empty. An int, bytes
    or None is refused (``open(3)`` would take a file descriptor, ``Path(b"x")`` fails late)."""
    if isinstance(v, (str, os.PathLike)):
        s = os.fspath(v)
        if isinstance(s, str) and s.strip() and "\0" not in s:
            return Path(s)
    raise refuse(name, v, "a file path (str or os.PathLike), not empty")


def distinct_names(name: str, v: Any, count: int, what: str) -> Tuple[str, ...]:
    """``count`` distinct, non-empty names (``what``: of what, e.g. ``"joint"``): a list or tuple
    of ``str``. A lone ``str`` is refused, not read as its characters."""
    if isinstance(v, (list, tuple)) and len(v) == count and all(isinstance(s, str) and s for s in v):
        if len(set(v)) == count:
            return tuple(v)
    one = " (a str is one name)" if isinstance(v, str) else ""
    raise refuse(name, v, f"a list of {count} distinct {what} names{one}")


#: A fully qualified ROS 2 topic name: ``/``-separated tokens of letters, digits and
#: underscores, none empty (no ``//``, no trailing ``/``) and none starting with a digit.
_ROS_TOPIC = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")


def ros_topic(name: str, v: Any) -> str:
    """A fully qualified ROS 2 topic name (``/odom``, ``/robot_1/wheel_commands``), as a bag
    stores them: ROS 2's rules for names, absolute (no relative names, ``~`` or ``{}``
    substitutions: a bag holds the names resolved)."""
    if isinstance(v, str) and _ROS_TOPIC.fullmatch(v):
        return v
    raise refuse(
        name,
        v,
        "a fully qualified ROS 2 topic name such as '/odom': '/'-separated tokens of letters, digits and "
        "underscores, none empty (no '//', no trailing '/') and none starting with a digit",
    )


def name_map(name: str, v: Any, keys: Collection[str], what: str = "a name (str)") -> Dict[str, str]:
    """A mapping of some of ``keys`` to non-empty strings (``what`` says what they are), as a
    dict; None is an empty one. A list, a key not among ``keys`` or a value that is not a
    string is refused, the field naming the key (``columns.x``)."""
    if v is None:
        return {}
    if not isinstance(v, Mapping):
        raise refuse(name, v, f"a mapping of {', '.join(keys)} to {what}, e.g. {{{next(iter(keys))!r}: ...}}")
    found: Dict[str, str] = {}
    for key, value in v.items():
        if not (isinstance(key, str) and key in keys):
            raise refuse(f"{name}.{key}", value, f"a key among {list(keys)}")
        if not (isinstance(value, str) and value.strip()):
            raise refuse(f"{name}.{key}", value, what + ", not empty")
        found[key] = value
    return found


def character(name: str, v: Any, refused: str) -> str:
    """A single character, not one of ``refused``."""
    if isinstance(v, str) and len(v) == 1 and v not in refused:
        return v
    raise refuse(name, v, f"a single character, not one of {refused!r}")


def unmasked(name: str, v: Any) -> Any:
    """Anything but a numpy masked array (``numpy.ma.MaskedArray``), which ``numpy.asarray``
    would read with its mask dropped and the values under it used as data. Every masked array is
    refused, one with no entry masked too, as the core refuses them (``src/py/convert.rs``)."""
    if isinstance(v, np.ma.MaskedArray):
        mask = np.ma.getmaskarray(v)
        masked = int(np.count_nonzero(mask))
        first = ""
        if masked:
            at = tuple(int(i) for i in np.argwhere(mask)[0])
            first = f", the first at index {at[0] if len(at) == 1 else at}"
        shown = f"a numpy masked array ({masked} of its {v.size} entries masked{first})"
        expected = (
            "a plain array or list of numbers, not a masked array (its mask would be dropped and the values "
            "under it read): pass a.filled(value), or numpy.asarray(a) if no entry is masked"
        )
        raise ParameterError(f"invalid {name} = {shown}: expected {expected}", field=name, value=v, expected=expected)
    return v


def real_array(name: str, v: Any, shape: Tuple[Optional[int], ...]) -> Any:
    """``v`` as a float64 array of ``shape`` (None: any size there, written ``N``), real numbers
    (int or float, not bool, complex or text), not masked; the message gives the shape expected
    and the one given."""
    wanted = "(" + ", ".join("N" if d is None else str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"
    expected = f"an array of shape {wanted} of real numbers"
    try:
        a = np.asarray(unmasked(name, v))
    except ParameterError:
        raise
    except Exception as e:  # numpy's own refusal of a ragged or odd object
        raise refuse(name, repr(v)[:80], f"{expected} ({e})") from None
    if a.dtype.kind not in "fiu":
        raise ParameterError(
            f"invalid {name}: an array of dtype {a.dtype}: expected {expected}",
            field=name,
            value=f"an array of dtype {a.dtype}",
            expected=expected,
        )
    if a.ndim != len(shape) or any(d is not None and d != g for d, g in zip(shape, a.shape)):
        raise ParameterError(
            f"invalid {name}: shape {a.shape}: expected {wanted}",
            field=name,
            value=f"shape {a.shape}",
            expected=expected,
        )
    return a.astype(np.float64, copy=False)


def output_file(name: str, v: Any, suffixes: Tuple[str, ...] = ()) -> Path:
    """A file to write: a `path` that is not a directory, in a folder that exists and can
    be written, ending in one of ``suffixes`` (any case; empty: any name). Checked before the
    work that fills it (an animation drawn for seconds, then not saved)."""
    p = path(name, v)
    shown = str(p)  # the path as text, not as PosixPath(...)
    if suffixes and p.suffix.lower() not in suffixes:
        raise refuse(name, shown, f"a file name ending in {' or '.join(suffixes)}")
    if p.is_dir():
        raise refuse(name, shown, "a file to write, not a directory (cannot write a file over it)")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise refuse(name, shown, f"a file in a folder that exists (cannot write into {str(folder)!r}: no such folder)")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise refuse(name, shown, f"a file in a folder that can be written (cannot write into {str(folder)!r})")
    return p


def directory(name: str, v: Any) -> Path:
    """A folder to write into: a `path` that is a directory or does not exist yet (it is
    made), not an existing file."""
    p = path(name, v)
    if p.exists() and not p.is_dir():
        raise refuse(name, str(p), "a directory (or a path to make one at), not an existing file")
    return p


def axes(name: str, v: Any) -> Any:
    """A matplotlib ``Axes`` with x and y axes (from ``plt.subplots()`` or ``fig.add_subplot()``):
    not a polar, 3-D or map projection, whose coordinates are not the metres and seconds drawn.
    Needs matplotlib (imported here: call it once the ``plot`` extra is known there)."""
    from matplotlib.axes import Axes

    if isinstance(v, Axes) and getattr(v, "name", "") == "rectilinear":
        return v
    what = (
        f"a matplotlib Axes of x and y, not a {v.name!r} projection"
        if isinstance(v, Axes)
        else "a matplotlib Axes (e.g. from plt.subplots()), or None"
    )
    raise refuse(name, v, what)


def axes_array(name: str, v: Any, panels: Sequence[str]) -> List[Any]:
    """Several matplotlib Axes, one per panel, as ``plt.subplots`` returns them.

    Parameters
    ----------
    name : str
        The argument's name (``"ax"``).
    v : numpy.ndarray or sequence of Axes
        Of any shape (flattened in row order); each an x-y ``axes``.
    panels : sequence of str
        What each Axes will hold, in order: their count is the count taken.

    Returns
    -------
    list of matplotlib.axes.Axes
        The Axes, flattened.

    Raises
    ------
    omnismc.ParameterError
        Naming ``name``: not Axes, not one per panel, or one Axes given for two panels.
    """
    try:
        grid = np.asarray(v, dtype=object)
    except ValueError:  # rows of different lengths
        raise refuse(name, v, "a matplotlib Axes, or an array of them (e.g. from plt.subplots())") from None
    flat = list(grid.ravel())
    for item in flat:
        axes(name, item)
    if len(flat) != len(panels):
        shape = f" ({' × '.join(str(n) for n in grid.shape)})" if grid.ndim > 1 else ""
        expected = f"{len(panels)} Axes, one per panel ({', '.join(panels)})"
        raise refuse(
            name,
            v,
            expected,
            shown=f"{len(flat)} Axes{shape}",
            why=f"expected {expected}; or one Axes, whose place they share",
        )
    first = {id(a): i for i, a in reversed(list(enumerate(flat)))}
    again = next((i for i, a in enumerate(flat) if first[id(a)] != i), None)
    if again is not None:
        i = first[id(flat[again])]
        twice = f"panels {i + 1} and {again + 1} ({panels[i]}, {panels[again]})"
        why = f"the same Axes for {twice}: expected one Axes a panel"
        raise refuse(name, v, "distinct Axes, one per panel", why=why)
    return flat


def figure(name: str, v: Any) -> Any:
    """A matplotlib ``Figure`` or ``SubFigure`` to fill. Needs matplotlib."""
    from matplotlib.figure import FigureBase

    if isinstance(v, FigureBase):
        return v
    raise refuse(name, v, "a matplotlib Figure or SubFigure (e.g. plt.figure()), or None")


#: How far from the drawn view a pose may be, in view sizes: past it the robot is drawn nowhere
#: near what the figure shows (a position in millimetres where metres are meant, typically).
POSE_VIEWS = 10.0


def pose(name: str, v: Any, view: Optional[Tuple[float, float, float, float]] = None) -> Tuple[float, float, float]:
    """A pose ``[x, y, φ]`` (m, m, rad): three finite numbers (more entries, e.g. a whole state,
    are ignored). With ``view`` (``(xmin, xmax, ymin, ymax)``, m), its position within
    `POSE_VIEWS` times the view's size of the view's centre."""
    try:
        head = list(v[:3])
        x, y, phi = (float(c) for c in head)
        ok = all(_is_real(c) for c in head) and all(math.isfinite(c) for c in (x, y, phi))
    except (TypeError, ValueError, IndexError, KeyError):
        ok = False
    if not ok:
        raise refuse(name, v, "a pose [x, y, phi] of three finite numbers (m, m, rad)")
    if view is not None:
        xmin, xmax, ymin, ymax = view
        half = max(xmax - xmin, ymax - ymin) / 2
        cx, cy = (xmin + xmax) / 2, (ymin + ymax) / 2
        if max(abs(x - cx), abs(y - cy)) > POSE_VIEWS * max(half, 1e-9):
            raise refuse(
                name,
                v,
                f"a pose [x, y, phi] in metres and radians near the drawn view (x in [{xmin:.3g}, "
                f"{xmax:.3g}] m, y in [{ymin:.3g}, {ymax:.3g}] m); it lies {math.hypot(x - cx, y - cy):.3g} m "
                "from the view's centre: is it in millimetres? (0.3 m, not 300)",
            )
    return x, y, phi


__all__ = [
    "refuse",
    "unknown",
    "cannot",
    "one_of",
    "bound_text",
    "whole",
    "real",
    "nonnegative",
    "positive",
    "fraction",
    "positive_or_never",
    "positive_f32",
    "flag",
    "path",
    "distinct_names",
    "ros_topic",
    "name_map",
    "character",
    "unmasked",
    "real_array",
    "output_file",
    "directory",
    "axes",
    "figure",
    "pose",
]
