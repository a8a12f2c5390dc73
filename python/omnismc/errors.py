"""The exceptions omnismc raises. Every one is an [`OmnismcError`][omnismc.errors.OmnismcError];
the extension creates them (``src/py/errors.rs``), Python code only re-raises them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Optional, Sequence

if TYPE_CHECKING:  # the results live in _api, which imports this module
    from ._api import SimResult


class OmnismcError(Exception):
    """Base class of every omnismc error."""


class ParameterError(OmnismcError, ValueError):
    """A setting or an input failed validation (also a ``ValueError``).

    Parameters
    ----------
    message : str
        What was wrong, in the user's words.
    field : str, default ""
        The API's path of the field, e.g. ``"surface.eta[1]"`` or ``"reference.circle.radius"``;
        empty for the input as a whole.
    value : object, optional
        What it held (None when there was nothing, e.g. a missing field or an unknown key).
    expected : str, default ""
        What it should have been; for an unknown key, the valid ones.

    Attributes
    ----------
    field, value, expected
        As given.

    Examples
    --------
    >>> import omnismc
    >>> try:
    ...     omnismc.paper_scenario(surface={"eta": [30, -1, 30]})
    ... except omnismc.ParameterError as e:
    ...     print(e.field, e.value)
    surface.eta[1] -1.0
    """

    def __init__(self, message: str, *, field: str = "", value: Any = None, expected: str = "") -> None:
        super().__init__(message)
        self.field = field
        self.value = value
        self.expected = expected


class SimulationError(OmnismcError, RuntimeError):
    """A run could not complete."""


class DivergenceError(SimulationError):
    """The closed loop left the finite region or the state bound (a
    [`SimulationError`][omnismc.errors.SimulationError]).

    Parameters
    ----------
    message : str
        What diverged, when.
    time : float, optional
        The time of the bad state, s.
    step : int, optional
        Its integration step.
    state : sequence of float, optional
        The state that failed, ``[x, y, φ, ẋ, ẏ, φ̇]``.
    component : str, default ""
        The first component that tripped: ``x``, ``y``, ``phi``, ``xdot``, ``ydot`` or ``phidot``.
    bound : float, optional
        The scenario's ``state_bound``.
    result : SimResult, optional
        The run up to the last good step.

    Attributes
    ----------
    time, step, state, component, bound, result
        As given.
    index : int or None
        In a batch ([`simulate_batch`][omnismc.simulate_batch]): the scenario that diverged.
    results : list of SimResult or None
        In a batch: every run of it (the others complete).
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
    """A Monte Carlo sweep stopped on a failed task; the cause is chained (``__cause__``).

    Parameters
    ----------
    message : str
        Which task failed, and why.
    partial : MonteCarloResult, optional
        Every run that finished (the others NaN, marked in its ``completed``).

    Attributes
    ----------
    partial : MonteCarloResult or None
        As given.
    """

    def __init__(self, message: str, *, partial: Any = None) -> None:
        super().__init__(message)
        self.partial = partial


class FeasibilityWarning(UserWarning):
    """The reference needs more than 80 % of an actuator limit: little is left for feedback."""


class BoundWarning(UserWarning):
    """A tuned value sits on a bound of its search range ([`omnismc.tune`][omnismc.tune]): the best value
    may lie beyond it."""


class ShortRunWarning(UserWarning):
    """A run ends before its steady-state window (``t_end`` < ``metrics.steady_state_from``): the
    ``steady_state_*`` and ``sliding_*`` metrics have no samples and are NaN."""


class DroppedMessagesWarning(UserWarning):
    """Messages of a ROS 2 bag's topic were left out of the log read from it
    ([`omnismc.logs.read_rosbag`][omnismc.logs.read_rosbag]): the warning counts them and says why (inputs outside the
    span of the poses or of the wheel speeds, wheel speeds that some messages lack)."""


class FitWarning(UserWarning):
    """The identified model does not explain its log ([`omnismc.identify`][omnismc.identify]): the residuals are
    larger than the log's noise or not white, the log holds no noise, or a known value disagrees
    with the log. The intervals then may exclude the truth; ``strict=True`` refuses such a fit."""


def user_stacklevel() -> int:
    """The ``stacklevel`` that makes a ``warnings.warn`` called by this function's caller name the
    innermost frame outside the ``omnismc`` package: the user's line, however deep in the package
    the warning is raised.

    Returns
    -------
    int
        The ``stacklevel`` to pass.
    """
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
