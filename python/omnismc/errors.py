"""The exceptions omnismc raises. Every one is an :class:`OmnismcError`; the extension creates
them (``src/py/errors.rs``), Python code only re-raises them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional, Sequence

if TYPE_CHECKING:  # the results live in _api, which imports this module
    from ._api import SimResult


class OmnismcError(Exception):
    """Base class of every omnismc error."""


class ParameterError(OmnismcError, ValueError):
    """A setting or an input failed validation.

    Attributes: ``field`` (the API's path of the field, e.g. ``"surface.eta[1]"`` or
    ``"reference.circle.radius"``; empty for the input as a whole), ``value`` (what it held,
    None when there was nothing, e.g. a missing field or an unknown key) and ``expected``
    (what it should have been; for an unknown key, the valid ones).
    """

    def __init__(self, message: str, *, field: str = "", value: Any = None, expected: str = "") -> None:
        super().__init__(message)
        self.field = field
        self.value = value
        self.expected = expected


class SimulationError(OmnismcError, RuntimeError):
    """A run could not complete."""


class DivergenceError(SimulationError):
    """The closed loop left the finite region or the state bound.

    Attributes: ``time`` (s) and ``step`` of the bad state, ``state`` (the state that failed),
    ``component`` (the name of the first component that tripped: ``x``, ``y``, ``phi``,
    ``xdot``, ``ydot`` or ``phidot``), ``bound`` (the scenario's ``state_bound``) and
    ``result`` (the :class:`omnismc.SimResult` up to the last good step).
    """

    def __init__(
        self,
        message: str,
        *,
        time: float = float("nan"),
        step: int = -1,
        state: Optional[Sequence[float]] = None,
        component: str = "",
        bound: float = float("nan"),
        result: Optional[SimResult] = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.step = step
        self.state = list(state) if state is not None else []
        self.component = component
        self.bound = bound
        self.result = result
        self.index: Optional[int] = None
        self.results: Optional[List[SimResult]] = None


class SweepError(OmnismcError):
    """A Monte Carlo sweep stopped on a failed task. ``partial`` is the
    :class:`omnismc.MonteCarloResult` of every run that finished (the others NaN, marked in its
    ``completed``); the cause is chained (``__cause__``)."""

    def __init__(self, message: str, *, partial: Any = None) -> None:
        super().__init__(message)
        self.partial = partial


class FeasibilityWarning(UserWarning):
    """The reference needs more than 80 % of an actuator limit: little is left for feedback."""


class BoundWarning(UserWarning):
    """A tuned value sits on a bound of its search range (:func:`omnismc.tune`): the best value
    may lie beyond it."""


class ShortRunWarning(UserWarning):
    """A run ends before its steady-state window (``t_end`` < ``metrics.steady_state_from``): the
    ``steady_state_*`` and ``sliding_*`` metrics have no samples and are NaN."""


class DroppedMessagesWarning(UserWarning):
    """Messages of a ROS 2 bag's topic were left out of the log read from it
    (:func:`omnismc.logs.read_rosbag`): the warning counts them and says why (inputs outside the
    span of the poses or of the wheel speeds, wheel speeds that some messages lack)."""


class FitWarning(UserWarning):
    """The identified model does not explain its log (:func:`omnismc.identify`): the residuals are
    larger than the log's noise or not white, the log holds no noise, or a known value disagrees
    with the log. The intervals then may exclude the truth; ``strict=True`` refuses such a fit."""


def user_stacklevel() -> int:
    """The ``stacklevel`` that makes a ``warnings.warn`` called by this function's caller name
    the innermost frame outside the ``omnismc`` package: the user's line, however deep in the
    package the warning is raised."""
    import sys

    frame = sys._getframe(1)  # the caller, which calls warnings.warn (stacklevel 1)
    level = 1
    while frame is not None:
        name = frame.f_globals.get("__name__", "")
        if not (name == "omnismc" or name.startswith("omnismc.")):
            return level
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return level


__all__ = [
    "OmnismcError",
    "ParameterError",
    "SimulationError",
    "DivergenceError",
    "SweepError",
    "FeasibilityWarning",
    "BoundWarning",
    "ShortRunWarning",
    "DroppedMessagesWarning",
    "FitWarning",
    "user_stacklevel",
]
