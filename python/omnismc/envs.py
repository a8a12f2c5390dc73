"""A gymnasium environment (the ``gym`` extra), registered as ``"omnismc/OmniTrack-v0"``.

>>> import gymnasium
>>> env = gymnasium.make("omnismc.envs:omnismc/OmniTrack-v0", residual=True)
>>> obs, info = env.reset(seed=0)
>>> env.spec.max_episode_steps
5000

``import omnismc.envs`` registers the id; ``gymnasium.make("omnismc.envs:omnismc/OmniTrack-v0")``
imports the module itself, so it works in a fresh interpreter with no prior import. (gymnasium
1.0 removed the plugin entry points that older versions read at import, so with gymnasium ≥ 1.0
no package can make its id alone resolve before it is imported.)

Each step holds the action for one control period of the scenario (default: the paper's circle
with a 1 ms control period, 5 s episodes, the Table 1 robot) on the Rust plant with the
scenario's disturbance, noise and actuator limits. The spec's ``max_episode_steps`` is 5000, the
default scenario's 5 s at 1 ms; the environment truncates at its own scenario's ``t_end`` anyway
(pass ``max_episode_steps=`` to ``gymnasium.make`` for a scenario longer than 5000 periods).

- **Observation** (9, float32, bounded by `OBSERVATION_HIGH`): from the *measured* state,
  ``[e_x, e_y, e_φ]`` (m, m, rad: pose minus reference, the heading's modulo 2π in (−π, π]),
  their rates ``[ė_x, ė_y, ė_φ]`` (m/s, m/s, rad/s) and the velocity ``[ẋ, ẏ, φ̇]`` (m/s, m/s,
  rad/s), each clipped to ±1 m, ±π rad, ±30 m/s, ±120 rad/s. While tracking, the errors stay
  within centimetres; the default robot's top speed at its input limit is 23 m/s and 98 rad/s
  (measured), inside the bounds. Beyond them (a robot more than 1 m off with ``lost`` over
  1 m, or a faster robot) the observation saturates. A lost sample (the scenario's
  ``sensor_dropout``) holds the last observation (zeros if it is the episode's first) and
  ``info["lost"]`` is True.
- **Action** (3, float32, in [−1, 1]): the wheels' input torques as fractions of ``max_input``
  (default the scenario's ``input_limit``, else 300): ``u = action · max_input``; with
  ``residual=True`` a correction of ``action · residual_limit`` (default 20) added to the
  scenario's own controller (its command, e.g. SMC's, is computed from the same measurement).
  An action outside [−1, 1] is **clipped** to it (the scenario's actuator limits then apply
  to the input, as in a run; ±inf is clipped too); one that is not 3 numbers, or holds a NaN,
  raises `omnismc.ParameterError` naming ``action``.
- **Reward**: ``−(dt / t_end) · (‖e_xy‖ / 1 cm + |e_φ| / 0.1 rad + ‖u‖² / (3 max_input²))``
  per step (``dt`` the control period), from the *true* errors and the input in force: the
  return is minus the episode's mean tracking error in centimetres (plus tenths of a radian,
  plus the mean effort, 1 when every wheel is at ``max_input``). The paper's SMC tracks the
  default scenario for a return of about −0.14 (``residual=True``, zero actions); a robot that
  is lost at once returns about −49 (measured). Losing the robot costs the rest of the episode at the
  ``lost`` distance, ``−(t_end − t) / t_end · lost / 1 cm``, so that being lost early never
  pays; a divergence costs `DIVERGED_REWARD`.
- **Termination**: the true position error exceeds ``lost`` (default 0.5 m; ``inf``: never),
  or the loop diverges (``info["diverged"]``, the last observation held); **truncation** at the
  scenario's ``t_end``. A step after either, without ``reset``, raises
  ``gymnasium.error.ResetNeeded``.
- ``legacy=True``: the spaces and reward of omnismc 0.1.0 (an action of input torques in
  ``[−max_input, max_input]``, or ``[−residual_limit, residual_limit]`` with ``residual=True``;
  an unbounded float64 observation; the reward ``−(‖e_xy‖ / 1 cm)² − (e_φ / 0.1 rad)² −
  1e-5 ‖u‖²`` per step and −1e6 on divergence). ``gymnasium.utils.env_checker.check_env``
  warns about those spaces.
- ``reset(seed=...)`` re-seeds the measurement noise (and gymnasium's ``np_random``): the same
  seed gives the same episode.
- ``render_mode="rgb_array"``: ``render()`` returns the frame now, a ``numpy.uint8`` array
  (480, 480, 3) of the robot (body, heading, its three wheels and their inputs in force as
  arrows), the reference path and its point now, and the trail since ``reset``: the drawing of
  ``SimResult.animate()`` (`omnismc.drawing`; needs matplotlib). The view frames the
  reference path and pans, keeping its size, whenever the robot would leave it, so the body
  and its wheels are always in the picture. ``None`` (the default): no frames. Other modes
  are refused.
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
#: The observation's bounds, ``[e_x, e_y, e_φ, ė_x, ė_y, ė_φ, ẋ, ẏ, φ̇]`` (m, m, rad, m/s, m/s,
#: rad/s, m/s, m/s, rad/s), as float32 holds them; the observation is clipped to ±these.
OBSERVATION_HIGH = np.array([1.0, 1.0, math.pi, 30.0, 30.0, 120.0, 30.0, 30.0, 120.0], dtype=np.float32)
#: The reward's scales: a position error of 1 cm and a heading error of 0.1 rad each cost 1.
POSITION_SCALE, HEADING_SCALE = 0.01, 0.1
#: The reward of a step on which the loop diverges (the return of a robot 1 m off all episode).
DIVERGED_REWARD = -100.0
#: The number of steps of the default scenario (5 s at 1 ms): the spec's ``max_episode_steps``.
MAX_EPISODE_STEPS = 5000
# The bounds the observation is clipped to before its cast, as float64 (so the cast is exact at them).
_OBSERVATION_HIGH_64 = OBSERVATION_HIGH.astype(np.float64)
_OBSERVATION_LOW_64 = -_OBSERVATION_HIGH_64


def default_scenario() -> Scenario:
    """The environment's scenario when none is given.

    Returns
    -------
    Scenario
        The paper's circle with the SMC (the controller ``residual=True`` corrects), a 1 ms
        control period and 5 s episodes.
    """
    return paper_scenario("smc", control_period=1e-3, t_end=5.0)


#: Action dtypes stepped without a copy (the others are checked and converted first).
_FAST_ACTIONS = (np.dtype(np.float32), np.dtype(np.float64))


def follow(
    limits: Tuple[float, float, float, float], x: float, y: float, margin: float
) -> Tuple[float, float, float, float]:
    """A view that keeps the point ``(x, y)`` (m) at least ``margin`` (m) inside its edges.

    Parameters
    ----------
    limits : tuple of float
        The view now, ``(xmin, xmax, ymin, ymax)`` (m).
    x, y : float
        The robot's position (m).
    margin : float
        The clearance from the edges (m); at most half the view's size on each axis.

    Returns
    -------
    tuple of float
        ``limits`` panned by the least that keeps the point inside, its size unchanged.

    Examples
    --------
    >>> from omnismc.envs import follow
    >>> follow((0.0, 1.0, 0.0, 1.0), 1.2, 0.5, 0.1)
    (0.30000000000000004, 1.3, 0.0, 1.0)
    """
    out = []
    for lo, hi, p in ((limits[0], limits[1], x), (limits[2], limits[3], y)):
        m = min(margin, (hi - lo) / 2)
        shift = p - m - lo if p - m < lo else p + m - hi if p + m > hi else 0.0
        out += [lo + shift, hi + shift]
    return out[0], out[1], out[2], out[3]


class OmniTrackEnv(gymnasium.Env):  # type: ignore[type-arg, unused-ignore]
    """Reference tracking with the omnidirectional robot (the module documentation has the
    observation, action, reward and termination).

    Parameters
    ----------
    scenario : Scenario, optional
        The run each episode plays (default `default_scenario`): its plant, reference,
        control period (one step), ``t_end`` (the truncation), disturbance, noise and limits.
    residual : bool, default False
        Whether the action corrects the scenario's own controller instead of driving alone.
    max_input : float, optional
        The input torque (N·m) an action of 1 commands (default the scenario's ``input_limit``, else
        300); a number a float32 holds.
    residual_limit : float, default 20.0
        The correction an action of 1 adds with ``residual=True`` (N·m).
    lost : float, default 0.5
        The true position error (m) that terminates the episode; ``inf``: never.
    render_mode : {None, "rgb_array"}, optional
        ``"rgb_array"``: `render` returns frames.
    legacy : bool, default False
        The spaces and reward of omnismc 0.1.0 (unnormalised float64 observation, actions in
        N·m, the squared-error reward).

    Raises
    ------
    omnismc.ParameterError
        An argument out of its range, naming it (``max_input`` when the scenario's
        ``input_limit`` is beyond float32 and none is given).

    Examples
    --------
    >>> from omnismc.envs import OmniTrackEnv
    >>> env = OmniTrackEnv(residual=True)
    >>> obs, info = env.reset(seed=0)
    >>> obs.dtype, env.action_space.high.tolist()
    (dtype('float32'), [1.0, 1.0, 1.0])
    """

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
        legacy: bool = False,
    ) -> None:
        if scenario is not None and not isinstance(scenario, Scenario):
            raise _args.refuse("scenario", scenario, "an omnismc.Scenario")
        residual = flag("residual", residual)
        self.legacy = bool(flag("legacy", legacy))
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
        #: The input torque (N·m) an action of 1 commands (the input limit of the reward's effort).
        self.max_input = limit
        bound = residual_limit if self.residual else limit
        self.render_mode = render_mode
        if self.legacy:
            self.action_space = spaces.Box(-bound, bound, shape=(3,), dtype=np.float32)
            self.observation_space = spaces.Box(-np.inf, np.inf, shape=(9,), dtype=np.float64)
            # The action space's bound as float64 (an action is clipped to it in float64).
            self._bound = float(self.action_space.high[0])
        else:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
            self.observation_space = spaces.Box(-OBSERVATION_HIGH, OBSERVATION_HIGH, dtype=np.float32)
            self._bound = float(bound)
        self._stepper = _core.Stepper(self.scenario)
        # The reward's weight of a step, control_period / t_end (read once: the Scenario's are not free).
        self._t_end = float(self.scenario.t_end)
        self._step_fraction = float(self.scenario.control_period) / self._t_end
        # gymnasium's contract: reset() first (its PassiveEnvChecker says so only through make).
        self._needs_reset = True
        self._started = False
        self._trail: List[Tuple[float, float]] = []
        self._renderer: Any = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode at the scenario's initial state.

        Parameters
        ----------
        seed : int, optional
            Re-seeds gymnasium's ``np_random`` and, from it, the measurement noise: the same seed
            gives the same episode.
        options : dict, optional
            Unused (gymnasium's signature).

        Returns
        -------
        observation : numpy.ndarray
            The first observation (9, float32; zeros when its sample is lost).
        info : dict
            ``"t"`` the time (s) and ``"lost"`` whether the sample was lost.
        """
        super().reset(seed=seed)
        noise_seed = None if seed is None else int(self.np_random.integers(0, 2**63))
        self._stepper.reset(noise_seed)
        self._needs_reset = False
        self._started = True
        if self.render_mode is not None:
            x = self._stepper.state
            self._trail = [(float(x[0]), float(x[1]))]
        return self._observe(), {"t": self._stepper.time, "lost": self._stepper.lost}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Holds ``action`` for one control period.

        Parameters
        ----------
        action : array_like
            3 numbers in [−1, 1] (fractions of ``max_input``, or of ``residual_limit`` with
            ``residual=True``; N·m with ``legacy=True``), clipped to the action
            space.

        Returns
        -------
        observation : numpy.ndarray
            The observation after the period (9, float32).
        reward : float
            The step's reward (the module documentation has its scale).
        terminated : bool
            The robot is lost (its position error beyond ``lost``) or the loop diverged.
        truncated : bool
            The scenario's ``t_end`` is reached.
        info : dict
            ``"t"`` the time (s), ``"u"`` the input in force (N·m), ``"lost"``
            whether the sample was lost; ``"diverged"`` True on a divergence.

        Raises
        ------
        omnismc.ParameterError
            ``action`` is not 3 real numbers, or holds a NaN.
        gymnasium.error.ResetNeeded
            A step before ``reset``, or after the episode's end.
        """
        if self._needs_reset:
            raise gymnasium.error.ResetNeeded(
                "the episode has ended (terminated or truncated): call reset() before step()"
                if self._started
                else "call reset() before the first step()"
            )
        stepper = self._stepper
        if not (type(action) is np.ndarray and action.dtype in _FAST_ACTIONS and action.shape == (3,)):
            action = self._numbers(action)
        given = action
        if not self.legacy:
            # As Python floats (float64: a float32 product would overflow; a tuple is the core's
            # fastest argument); clipped to ±bound in Rust, as the action to ±1.
            a0, a1, a2 = action.tolist()
            b = self._bound
            action = (a0 * b, a1 * b, a2 * b)
        try:
            # Clipped to the action space, plus the built-in command in residual mode (in Rust).
            stepper.act(action, self._bound, self.residual)
        except ParameterError as refused:
            if self.legacy:
                raise
            # The core's words, with the action as given (not scaled).
            raise _args.refuse("action", given, refused.expected) from None
        except DivergenceError as diverged:
            self._needs_reset = True
            reward = -1e6 if self.legacy else DIVERGED_REWARD
            return self._observe(), reward, True, False, {"t": diverged.time, "diverged": True, "lost": stepper.lost}
        e = stepper.error()
        applied = stepper.input
        terminated = bool(math.hypot(e[0], e[1]) > self.lost)
        truncated = bool(stepper.done) and not terminated
        self._needs_reset = terminated or truncated
        if self.render_mode is not None:
            x = stepper.state
            self._trail.append((float(x[0]), float(x[1])))
            if len(self._trail) > TRAIL_POINTS:
                del self._trail[: len(self._trail) - TRAIL_POINTS]
        return (
            self._observe(),
            self._reward(e, applied, terminated),
            terminated,
            truncated,
            {"t": stepper.time, "u": applied, "lost": stepper.lost},
        )

    def _observe(self) -> np.ndarray:
        """The observation now: float32 clipped to `OBSERVATION_HIGH` (float64 unclipped
        when legacy)."""
        obs = self._stepper.observe()
        if self.legacy:
            return obs
        # Two ufuncs in place (np.clip's wrapper costs more than the rest of a step).
        np.minimum(obs, _OBSERVATION_HIGH_64, out=obs)
        np.maximum(obs, _OBSERVATION_LOW_64, out=obs)
        return obs.astype(np.float32)

    def _reward(self, e: np.ndarray, applied: np.ndarray, terminated: bool) -> float:
        """The step's reward from the true errors ``e`` (m, m, rad) and the input in force."""
        if self.legacy:
            return float(-((e[0] ** 2 + e[1] ** 2) / 1e-4 + e[2] ** 2 / 1e-2 + 1e-5 * float(applied @ applied)))
        (ex, ey, ephi), (u1, u2, u3) = e.tolist(), applied.tolist()  # Python floats: faster than numpy's
        effort = (u1 * u1 + u2 * u2 + u3 * u3) / (3.0 * self.max_input**2)
        cost = math.hypot(ex, ey) / POSITION_SCALE + abs(ephi) / HEADING_SCALE + effort
        reward = -cost * self._step_fraction
        if terminated:
            # Lost: the rest of the episode at the lost distance.
            t_end = self._t_end
            reward -= max(0.0, t_end - self._stepper.time) / t_end * self.lost / POSITION_SCALE
        return float(reward)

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
        """The frame now.

        Returns
        -------
        numpy.ndarray or None
            With ``render_mode="rgb_array"``, a (480, 480, 3) ``uint8`` image of the robot, the
            reference path and the trail, the view panned to keep the robot in it; None without
            a render mode.
        """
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
        renderer = self._renderer
        x = self._stepper.state
        now = self._stepper.time
        # The body and its wheels (one body radius) with room for their arrows (MAX_ARROW radii).
        from .drawing import MAX_ARROW

        view = follow(renderer.drawing.limits, x[0], x[1], (1.0 + MAX_ARROW) * renderer.drawing.wheel_distance)
        if view != renderer.drawing.limits:
            renderer.drawing.limits = view
            renderer.ax.set_xlim(view[0], view[1])
            renderer.ax.set_ylim(view[2], view[3])
        frame: np.ndarray = renderer(
            (x[0], x[1], x[2]),
            np.array(self._trail),
            label=f"t = {now:.3f} s",
            inputs=self._stepper.input,
            reference=self._stepper.reference_path([now])[0, :2],
        )
        return frame

    def close(self) -> None:
        """Drops the renderer (made again by the next ``render``)."""
        self._renderer = None

    def __getstate__(self) -> Dict[str, Any]:
        # The renderer (a matplotlib figure) is made again when needed; the rest is the state.
        state = dict(self.__dict__)
        state["_renderer"] = None
        return state


ENV_ID = "omnismc/OmniTrack-v0"


def register() -> None:
    """Registers `ENV_ID` with gymnasium (once; ``import omnismc.envs`` calls it).

    Its spec makes `OmniTrackEnv` with ``max_episode_steps`` = `MAX_EPISODE_STEPS`.

    Examples
    --------
    >>> import gymnasium
    >>> from omnismc.envs import ENV_ID, register
    >>> register()
    >>> gymnasium.spec(ENV_ID).max_episode_steps
    5000
    """
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="omnismc.envs:OmniTrackEnv", max_episode_steps=MAX_EPISODE_STEPS)


register()

__all__ = [
    "OmniTrackEnv",
    "ENV_ID",
    "RENDER_MODES",
    "OBSERVATION_HIGH",
    "DIVERGED_REWARD",
    "MAX_EPISODE_STEPS",
    "default_scenario",
    "follow",
    "register",
]
