"""An LQR baseline against the sliding-mode controllers, with python-control.

    pip install control && python examples/python/lqr_vs_smc.py

The plant is linearised at rest (φ = 0) with ``omnismc.interop.control_system``; an LQR gain
K = lqr(A, B, Q, R) then drives the robot from 5 cm and 0.2 rad off to rest at the origin, as
a Python controller in the Rust loop (held every control period, like the built-in ones), next
to the paper's SMC and the normalised ASMC-RBF doing the same. B depends on the heading, so the
LQR's model is only right near φ = 0; the SMCs use B(φ) exactly.
"""

import control
import numpy as np

import omnismc
from omnismc.interop import control_system


def main() -> None:
    lin = control_system().linearize(np.zeros(6), np.zeros(3))
    gain, _, _ = control.lqr(lin.A, lin.B, np.diag([1e4, 1e4, 1e3, 10, 10, 1]), np.eye(3) * 1e-2)
    hold = {"line": {"start": [0.0, 0.0, 0.0], "velocity": [0.0, 0.0, 0.0]}}
    sc = omnismc.paper_scenario(
        "smc",
        t_end=2.0,
        reference=hold,
        initial_state=[0.05, -0.05, 0.2, 0, 0, 0],
        metrics={"steady_state_from": 1.0},
        surface={"switching": {"saturation": 0.02}},
    )
    lqr = omnismc.simulate(sc, controller=lambda t, x, r: -gain @ (x - np.r_[r.position, r.velocity]))
    smc = omnismc.simulate(sc)
    asmc = omnismc.simulate(sc.replace(controller="asmc_rbf_normalized"))
    print(f"{'controller':<24} {'settling s':>10} {'ss error m':>11} {'max |u|':>8} {'energy':>9}")
    for name, r in (("LQR (linearised at rest)", lqr), ("SMC (nominal model)", smc), ("ASMC-RBF (normalised)", asmc)):
        m = r.metrics
        print(
            f"{name:<24} {m.settling_time:>10.3f} {m.steady_state_error:>11.2e} {m.max_control:>8.1f} "
            f"{m.control_energy:>9.1f}"
        )
    print(f"\nLQR poles: {np.round(np.linalg.eigvals(lin.A - lin.B @ gain), 1)}")


if __name__ == "__main__":
    main()
