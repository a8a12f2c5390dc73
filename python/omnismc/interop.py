"""The plant for python-control (the ``control`` extra): linearise it, compute margins, design
an LQR baseline against the sliding-mode controllers.

>>> import numpy as np
>>> import omnismc.interop
>>> sys = omnismc.interop.control_system()
>>> lin = sys.linearize([0, 0, 0, 0, 0, 0], [0, 0, 0])
>>> np.round(np.sort(np.linalg.eigvals(lin.A).real), 3)  # the velocities' poles: a1, a3 (1/s)
array([-7.604, -7.604, -2.051,  0.   ,  0.   ,  0.   ])
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ._api import RobotParams
from ._args import flag, refuse
from ._core import Plant
from ._extras import require

STATES = ("x", "y", "phi", "vx", "vy", "omega")
"""The state ``[x, y, φ, ẋ, ẏ, φ̇]`` (m, m, rad, m/s, m/s, rad/s), world frame."""
INPUTS = ("u1", "u2", "u3")
"""The wheels' inputs ``u`` (N·m): the paper's driving input torque (eq. 12, ``I_w ẇ + c w = k u − r D``)."""


def control_system(params: Optional[RobotParams] = None, *, name: str = "omni", disturbance: bool = False) -> Any:
    """The world-frame plant ``β̈ = A(φ̇)β̇ + B(φ)u (+ d)`` as a ``control.NonlinearIOSystem``.

    Six states, three inputs (plus ``d_x, d_y, d_phi`` with ``disturbance=True``), every state an
    output, signals named as in [`STATES`][omnismc.interop.STATES] and
    [`INPUTS`][omnismc.interop.INPUTS]. The right-hand side is the Rust plant's
    ``Plant.derivative``. Needs python-control (``pip install control``).

    Parameters
    ----------
    params : RobotParams, optional
        The robot; None: Table 1's.
    name : str, default "omni"
        The system's name in python-control.
    disturbance : bool, default False
        Adds the disturbance ``d`` (m/s², m/s², rad/s²) as three more inputs.

    Returns
    -------
    control.NonlinearIOSystem
        The plant: states m, m, rad, m/s, m/s, rad/s; inputs the wheels' drive inputs.

    Raises
    ------
    ParameterError
        A name that is not a str, or a ``disturbance`` that is not a bool, naming it.
    MissingExtraError
        python-control is not installed.

    Examples
    --------
    >>> import omnismc.interop
    >>> sys = omnismc.interop.control_system(disturbance=True)
    >>> sys.nstates, sys.ninputs, sys.noutputs
    (6, 6, 6)
    """
    disturbance = flag("disturbance", disturbance)
    if not isinstance(name, str):
        raise refuse("name", name, "a str (the system's name in python-control)")
    control = require("control", "control", "omnismc.interop.control_system()")
    plant = Plant(params)
    inputs = list(INPUTS) + (["d_x", "d_y", "d_phi"] if disturbance else [])

    def update(t: float, x: np.ndarray, u: np.ndarray, p: Any) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        return plant.derivative(x, u[:3], u[3:] if disturbance else None)

    return control.nlsys(update, None, states=list(STATES), inputs=inputs, outputs=list(STATES), name=name)


__all__ = ["control_system", "STATES", "INPUTS"]
