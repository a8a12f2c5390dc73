"""A gymnasium environment (the ``gym`` extra): ``import omnismc.envs`` registers
``"omnismc/OmniTrack-v0"``.

>>> import gymnasium, omnismc.envs   # doctest: +SKIP
>>> env = gymnasium.make("omnismc/OmniTrack-v0", residual=True)
>>> obs, info = env.reset(seed=0)

Each step holds the action for one control period of the scenario (default: the paper's circle
with a 1 ms control period, 5 s episodes, the Table 1 robot) on the Rust plant with the
scenario's disturbance, noise and actuator limits.

- **Observation** (9, float64, unbounded, always finite): from the *measured* state,
  ``[e_x, e_y, e_φ]`` (m, m, rad: pose minus reference), their rates ``[ė_x, ė_y, ė_φ]`` (m/s,
  m/s, rad/s) and the velocity ``[ẋ, ẏ, φ̇]`` (m/s, m/s, rad/s). While tracking, the errors
  stay within centimetres. A lost sample (the scenario's ``sensor_dropout``) holds the last
  observation (zeros if it is the episode's first) and ``info["lost"]`` is True.
- **Action** (3, float32): the wheels' drive inputs in ``[−max_input, max_input]`` (default the
  scenario's ``input_limit``, else 300); with ``residual=True`` a correction in
  ``[−residual_limit, residual_limit]`` (default 20) added to the scenario's own controller
  (its command, e.g. SMC's, is computed from the same measurement). An action outside the
  action space is **clipped** to it (the scenario's actuator limits then apply to the input,
  as in a run; ±inf is clipped too); one that is not 3 numbers, or holds a NaN, raises
  :class:`omnismc.ParameterError` naming ``action``.
- **Reward**: ``−(‖e_xy‖ / 1 cm)² − (e_φ / 0.1 rad)² − 1e-5 ‖u‖²`` per step, from the *true*
  errors (0 is perfect tracking at no effort).
- **Termination**: the true position error exceeds ``lost`` (default 0.5 m; ``inf``: never),
  or the loop diverges (reward −1e6, ``info["diverged"]``, the last observation held);
  **truncation** at the scenario's ``t_end``. A step after either, without ``reset``, raises
  ``gymnasium.error.ResetNeeded``.
- ``reset(seed=...)`` re-seeds the measurement noise (and gymnasium's ``np_random``): the same
  seed gives the same episode.
- ``render_mode="rgb_array"``: ``render()`` returns the frame now, a ``numpy.uint8`` array
  (480, 480, 3) of the robot (body, heading, its three wheels and their inputs in force as
  arrows), the reference path and its point now, and the trail since ``reset``: the drawing of
  ``SimResult.animate()`` (:mod:`omnismc.drawing`; needs matplotlib). ``None`` (the default):
  no frames. Other modes are refused.
- The environment copies (``copy.deepcopy``) and pickles mid-episode: the copy continues bit for
  bit as the original.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _args, _core
from ._api import Scenario, paper_scenario
from ._args import flag
from ._extras import require
from .errors import DivergenceError, ParameterError

# Without gymnasium, an ImportError that names the extra to install.
require("gym", "gymnasium", "omnismc.envs")

import gymnasium  # noqa: E402
from gymnasium import spaces  # noqa: E402

#: ``render_mode`` values the environment accepts (besides None).
RENDER_MODES = ["rgb_array"]
#: The most trail points a frame keeps (the latest ones).
TRAIL_POINTS = 20_000


def default_scenario() -> Scenario:
    """The paper's circle with the SMC (used by ``residual=True``), a 1 ms control period and
    5 s episodes."""
    return paper_scenario("smc", control_period=1e-3, t_end=5.0)


#: Action dtypes stepped without a copy (the others are checked and converted first).
_FAST_ACTIONS = (np.dtype(np.float32), np.dtype(np.float64))


class OmniTrackEnv(gymnasium.Env):  # type: ignore[type-arg, unused-ignore]
    """Reference tracking with the omnidirectional robot (see the module documentation)."""

    metadata: Dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 30}

    def __init__(
        self,
        scenario: Optional[Scenario] = None,
        *,
        residual: bool = False,
        max_input: Optional[float] = None,
        residual_limit: float = 20.0,
        lost: float = 0.5,
        render_mode: Optional[str] = None,
    ) -> None:
        if scenario is not None and not isinstance(scenario, Scenario):
            raise _args.refuse("scenario", scenario, "an omnismc.Scenario")
        residual = flag("residual", residual)
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise _args.refuse("render_mode", render_mode, f"None or one of {RENDER_MODES}")
        self.scenario = scenario if scenario is not None else default_scenario()
        self.residual = bool(residual)
        self.lost = _args.positive_or_never("lost", lost)
        residual_limit = _args.positive_f32("residual_limit", residual_limit)
        if max_input is not None:
            limit = _args.positive_f32("max_input", max_input)
        elif self.scenario.input_limit is not None and self.scenario.input_limit > _args.F32_MAX:
            raise ParameterError(
                f"the scenario's input_limit = {self.scenario.input_limit:g} is beyond the float32 "
                "action space: give max_input",
                field="max_input",
                value=None,
                expected=f"a number in (0, {_args.F32_MAX:g}]",
            )
        else:
            limit = float(self.scenario.input_limit or 300.0)
        bound = residual_limit if self.residual else limit
        self.render_mode = render_mode
        self.action_space = spaces.Box(-bound, bound, shape=(3,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(9,), dtype=np.float64)
        # The action space's bound as float64 (an action is clipped to it in float64).
        self._bound = float(self.action_space.high[0])
        self._stepper = _core.Stepper(self.scenario)
        # gymnasium's contract: reset() first (its PassiveEnvChecker says so only through make).
        self._needs_reset = True
        self._started = False
        self._trail: List[Tuple[float, float]] = []
        self._renderer: Any = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        noise_seed = None if seed is None else int(self.np_random.integers(0, 2**63))
        self._stepper.reset(noise_seed)
        self._needs_reset = False
        self._started = True
        if self.render_mode is not None:
            x = self._stepper.state
            self._trail = [(float(x[0]), float(x[1]))]
        return self._stepper.observe(), {"t": self._stepper.time, "lost": self._stepper.lost}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        if self._needs_reset:
            raise gymnasium.error.ResetNeeded(
                "the episode has ended (terminated or truncated): call reset() before step()"
                if self._started
                else "call reset() before the first step()"
            )
        stepper = self._stepper
        if not (type(action) is np.ndarray and action.dtype in _FAST_ACTIONS):
            action = self._numbers(action)
        try:
            # Clipped to the action space, plus the built-in command in residual mode (in Rust).
            stepper.act(action, self._bound, self.residual)
        except DivergenceError as diverged:
            self._needs_reset = True
            return stepper.observe(), -1e6, True, False, {"t": diverged.time, "diverged": True, "lost": stepper.lost}
        e = stepper.error()
        applied = stepper.input
        reward = -((e[0] ** 2 + e[1] ** 2) / 1e-4 + e[2] ** 2 / 1e-2 + 1e-5 * float(applied @ applied))
        terminated = bool(math.hypot(e[0], e[1]) > self.lost)
        truncated = bool(stepper.done) and not terminated
        self._needs_reset = terminated or truncated
        if self.render_mode is not None:
            x = stepper.state
            self._trail.append((float(x[0]), float(x[1])))
            if len(self._trail) > TRAIL_POINTS:
                del self._trail[: len(self._trail) - TRAIL_POINTS]
        return (
            stepper.observe(),
            float(reward),
            terminated,
            truncated,
            {"t": stepper.time, "u": applied, "lost": stepper.lost},
        )

    def _numbers(self, action: Any) -> np.ndarray:
        """An action given as anything but a float array: 3 real numbers (ints or floats, not
        bools, strings or complex), as float64; not a masked array."""
        _args.unmasked("action", action)
        try:
            u = np.asarray(action)
        except Exception:  # a sequence numpy cannot read
            u = np.asarray(None)
        if u.dtype.kind not in "fiu" or u.shape != (3,):
            what = f"an array of {u.dtype} of shape {u.shape}" if u.dtype.kind != "O" else repr(action)
            raise _args.refuse("action", action, f"3 real numbers (the action space {self.action_space})", shown=what)
        # Beyond float64 (a longdouble 1e4000) is ±inf, clipped as documented: no numpy warning.
        with np.errstate(over="ignore"):
            return u.astype(np.float64)

    def render(self) -> Optional[np.ndarray]:
        """The frame now (``render_mode="rgb_array"``): a (480, 480, 3) ``uint8`` image of the
        robot, the reference path and the trail; None without a render mode."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            from .drawing import FrameRenderer

            steps = max(2, min(2001, round(self.scenario.t_end / self.scenario.control_period) + 1))
            path = self._stepper.reference_path(np.linspace(0.0, self.scenario.t_end, steps))
            plant = self.scenario.plant_params or self.scenario.params
            # Arrows of the inputs: the reference's peak feed-forward input drawn 1.5 body radii long.
            peak = _core.feasibility(self.scenario).get("peak_input") or 100.0
            self._renderer = FrameRenderer(path, plant["wheel_distance"], plant["wheel_radius"], input_scale=peak / 1.5)
        x = self._stepper.state
        now = self._stepper.time
        frame: np.ndarray = self._renderer(
            (x[0], x[1], x[2]),
            np.array(self._trail),
            label=f"t = {now:.3f} s",
            inputs=self._stepper.input,
            reference=self._stepper.reference_path([now])[0, :2],
        )
        return frame

    def close(self) -> None:
        self._renderer = None

    def __getstate__(self) -> Dict[str, Any]:
        # The renderer (a matplotlib figure) is made again when needed; the rest is the state.
        state = dict(self.__dict__)
        state["_renderer"] = None
        return state


ENV_ID = "omnismc/OmniTrack-v0"
if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="omnismc.envs:OmniTrackEnv")

__all__ = ["OmniTrackEnv", "ENV_ID", "RENDER_MODES", "default_scenario"]
