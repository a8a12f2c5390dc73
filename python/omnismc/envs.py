"""A gymnasium environment (the ``gym`` extra): ``import omnismc.envs`` registers
``"omnismc/OmniTrack-v0"``.

>>> import gymnasium, omnismc.envs   # doctest: +SKIP
>>> env = gymnasium.make("omnismc/OmniTrack-v0", residual=True)
>>> obs, info = env.reset(seed=0)

Each step holds the action for one control period of the scenario (default: the paper's circle
with a 1 ms control period, 5 s episodes, the Table 1 robot) on the Rust plant with the
scenario's disturbance, noise and actuator limits.

- **Observation** (9, float64, unbounded): from the *measured* state, ``[e_x, e_y, e_φ]`` (m, m,
  rad: pose minus reference), their rates ``[ė_x, ė_y, ė_φ]`` (m/s, m/s, rad/s) and the velocity
  ``[ẋ, ẏ, φ̇]`` (m/s, m/s, rad/s). While tracking, the errors stay within centimetres.
- **Action** (3, float32): the wheels' drive inputs in ``[−max_input, max_input]`` (default the
  scenario's ``input_limit``, else 300); with ``residual=True`` a correction in
  ``[−residual_limit, residual_limit]`` (default 20) added to the scenario's own controller
  (its command, e.g. SMC's, is computed from the same measurement).
- **Reward**: ``−(‖e_xy‖ / 1 cm)² − (e_φ / 0.1 rad)² − 1e-5 ‖u‖²`` per step, from the *true*
  errors (0 is perfect tracking at no effort).
- **Termination**: the true position error exceeds ``lost`` (default 0.5 m), or the loop
  diverges; **truncation** at the scenario's ``t_end``.
- ``reset(seed=...)`` re-seeds the measurement noise (and gymnasium's ``np_random``): the same
  seed gives the same episode.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _core
from ._api import Scenario, paper_scenario
from .errors import DivergenceError


def default_scenario() -> Scenario:
    """The paper's circle with the SMC (used by ``residual=True``), a 1 ms control period and
    5 s episodes."""
    return paper_scenario("smc", control_period=1e-3, t_end=5.0)


class OmniTrackEnv(gymnasium.Env):  # type: ignore[type-arg, unused-ignore]
    """Reference tracking with the omnidirectional robot (see the module documentation)."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, scenario: Optional[Scenario] = None, *, residual: bool = False,
                 max_input: Optional[float] = None, residual_limit: float = 20.0, lost: float = 0.5) -> None:
        self.scenario = scenario if scenario is not None else default_scenario()
        self.residual = bool(residual)
        self.lost = float(lost)
        limit = max_input if max_input is not None else (self.scenario.input_limit or 300.0)
        bound = residual_limit if self.residual else limit
        self.action_space = spaces.Box(-bound, bound, shape=(3,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(9,), dtype=np.float64)
        self._stepper = _core.Stepper(self.scenario)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
              ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        noise_seed = None if seed is None else int(self.np_random.integers(0, 2**63))
        self._stepper.reset(noise_seed)
        return self._stepper.observe(), {"t": self._stepper.time}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        u = np.asarray(action, dtype=np.float64)
        if self.residual:
            u = self._stepper.builtin() + u
        try:
            self._stepper.step(u)
        except DivergenceError as diverged:
            return self._stepper.observe(), -1e6, True, False, {"t": diverged.time, "diverged": True}
        e = self._stepper.error()
        applied = self._stepper.input
        reward = -((e[0] ** 2 + e[1] ** 2) / 1e-4 + e[2] ** 2 / 1e-2 + 1e-5 * float(applied @ applied))
        terminated = bool(np.hypot(e[0], e[1]) > self.lost)
        truncated = bool(self._stepper.done) and not terminated
        return self._stepper.observe(), float(reward), terminated, truncated, {"t": self._stepper.time, "u": applied}


ENV_ID = "omnismc/OmniTrack-v0"
if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="omnismc.envs:OmniTrackEnv")

__all__ = ["OmniTrackEnv", "ENV_ID", "default_scenario"]
