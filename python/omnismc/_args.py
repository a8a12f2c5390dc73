"""The one argument checker of the Python layer: each rule refuses with a :class:`ParameterError`
naming the argument, what it held and what it takes, before any work. The Rust core checks the
scenario's own fields; these rules are for the keywords of the Python functions (paths, counts,
rates, sizes)."""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path
from typing import Any, Optional

import numpy as np

from .errors import ParameterError


def refuse(name: str, v: Any, expected: str) -> ParameterError:
    """The error every rule raises: ``invalid NAME = VALUE: expected EXPECTED``."""
    return ParameterError(f"invalid {name} = {v!r}: expected {expected}", field=name, value=v, expected=expected)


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


def path(name: str, v: Any) -> Path:
    """A file system path: a ``str`` or an ``os.PathLike`` giving one, not empty. An int, bytes
    or None is refused (``open(3)`` would take a file descriptor, ``Path(b"x")`` fails late)."""
    if isinstance(v, (str, os.PathLike)):
        s = os.fspath(v)
        if isinstance(s, str) and s.strip() and "\0" not in s:
            return Path(s)
    raise refuse(name, v, "a file path (str or os.PathLike), not empty")


__all__ = ["refuse", "bound_text", "whole", "real", "nonnegative", "positive", "path"]
