"""The exceptions omnismc raises. Every one is an :class:`OmnismcError`."""

from __future__ import annotations

from typing import Any, Optional, Sequence


class OmnismcError(Exception):
    """Base class of every omnismc error."""


class ParameterError(OmnismcError, ValueError):
    """A setting or an input failed validation; the message names the field, the value and
    what was expected."""


class SimulationError(OmnismcError, RuntimeError):
    """A run could not complete."""


class DivergenceError(SimulationError):
    """The closed loop left the finite region or the state bound.

    Attributes: ``time`` (s) and ``step`` of the bad state, ``state`` (the state that failed),
    ``result`` (the :class:`omnismc.SimResult` up to the last good step, when available).
    """

    def __init__(
        self,
        message: str,
        *,
        time: float = float("nan"),
        step: int = -1,
        state: Optional[Sequence[float]] = None,
        result: Any = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.step = step
        self.state = list(state) if state is not None else []
        self.result = result


class FeasibilityWarning(UserWarning):
    """The reference needs more than 80 % of an actuator limit: little is left for feedback."""


__all__ = ["OmnismcError", "ParameterError", "SimulationError", "DivergenceError", "FeasibilityWarning"]
