"""Identification experiments on simulated robots:
[`simulate_experiment`][omnismc.identify.simulate_experiment] runs one (a
figure-eight with yaw tracked by computed torque, a multisine on the wheel inputs) and logs it
like a real robot's, with pose noise."""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Tuple

import numpy as np

from ._api import RobotParams, Scenario
from ._args import positive
from ._core import Plant
from .logs import Log


class _Exciter:
    """The experiment's controller: computed torque on a model (PD on the pose error, the
    reference's feed-forward) plus a multisine on each wheel input."""

    def __init__(
        self, model: RobotParams, amplitude: float, seed: int, band: Tuple[float, float], tones: int, bandwidth: float
    ) -> None:
        self.plant = Plant(model)
        rng = np.random.default_rng(seed)
        self.freqs = np.geomspace(band[0], band[1], tones)
        self.phases = rng.uniform(0, 2 * math.pi, (3, tones))
        # Each wheel's multisine has RMS `amplitude`.
        self.amp = amplitude * math.sqrt(2.0 / tones)
        self.kp, self.kd = bandwidth**2, 2.0 * bandwidth

    def reset(self) -> None:
        pass

    def update(self, t: float, state: Any, reference: Any, period: float) -> Any:
        A, B = self.plant.matrices(state)
        e = state[:3] - reference.position
        e[2] = (e[2] + math.pi) % (2 * math.pi) - math.pi
        de = state[3:] - reference.velocity
        acc = reference.acceleration - self.kp * e - self.kd * de
        u = np.linalg.solve(B, acc - A @ state[3:])
        u += self.amp * np.sin(2 * math.pi * self.freqs[None, :] * t + self.phases).sum(axis=1)
        return u


def simulate_experiment(
    plant: RobotParams,
    duration: float = 30.0,
    rate: float = 200.0,
    noise: float = 5e-4,
    heading_noise: Optional[float] = None,
    seed: int = 0,
    *,
    model: Optional[RobotParams] = None,
    excitation: float = 0.5,
    reference: Optional[Dict[str, Any]] = None,
) -> Log:
    """A simulated identification experiment on the robot ``plant``, logged like a real robot's.

    A figure-eight with yaw (1 m × 1 m, one lap in 15 s, heading at 0.6 rad/s) tracked by a
    computed-torque controller on ``model`` at ``rate`` Hz, with a multisine (20 tones, 0.1–5 Hz,
    random phases from ``seed``) added on each wheel input; logged at ``rate`` Hz with Gaussian
    pose noise. The inputs are logged as held (each until the next sample).

    Parameters
    ----------
    plant : RobotParams
        The true robot.
    duration : float, default 30.0
        The experiment's length, s (> 0).
    rate : float, default 200.0
        The control and logging rate, Hz (> 0).
    noise : float, default 5e-4
        The pose noise's standard deviation on x and y, m.
    heading_noise : float, optional
        The heading noise's standard deviation, rad (default ``noise / 0.2``: two markers 0.2 m
        apart).
    seed : int, default 0
        Seeds the multisine's phases and the noise.
    model : RobotParams, optional
        The controller's model (default: ``plant``).
    excitation : float, default 0.5
        The multisine's RMS on each wheel input, as a fraction of the feed-forward's.
    reference : dict, optional
        Another scenario reference (e.g. ``{"line": {...}}``, an under-exciting experiment).

    Returns
    -------
    omnismc.logs.Log
        The logged pose, inputs and times.

    Raises
    ------
    ParameterError
        A duration or rate that is not positive, naming it.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.identify import simulate_experiment
    >>> log = simulate_experiment(omnismc.RobotParams(), duration=2.0, rate=50.0)
    >>> log.pose.shape, log.inputs.shape
    ((101, 3), (101, 3))
    """
    from ._api import simulate

    duration, rate = positive("duration", duration), positive("rate", rate)
    period = 1.0 / rate
    every = max(1, int(math.ceil(period / 1e-3 - 1e-9)))
    dt = period / every
    ref = reference or {"figure_eight": {"width": 1.0, "height": 1.0, "frequency": 1.0 / 15.0, "yaw_rate": 0.6}}
    model = plant if model is None else model
    sc = Scenario(
        name="identification_experiment",
        dt=dt,
        control_period=period,
        t_end=duration,
        record_every=every,
        params=model.to_dict(),
        plant_params=plant.to_dict(),
        reference=ref,
        controller="smc",
    )
    # The multisine's size: the feed-forward's RMS on the model over the run.
    probe = simulate(sc.replace(t_end=min(duration, 15.0)), controller=_Exciter(model, 0.0, seed, (0.1, 5.0), 20, 4.0))
    amplitude = excitation * float(np.sqrt(np.mean(probe.control**2)))
    result = simulate(sc, controller=_Exciter(model, amplitude, seed, (0.1, 5.0), 20, 4.0))
    return Log.from_result(result, noise=noise, heading_noise=heading_noise, seed=seed + 1)
