"""The user's own controller and reference, in Python, in the Rust loop."""

import subprocess
import sys

import numpy as np
import pytest

import omnismc


def python_smc(scenario: omnismc.Scenario, width: float):  # type: ignore[no-untyped-def]
    """The built-in nominal SMC written out in numpy: u = B⁻¹(β̈_d − Λė − Âβ̇ − η tanh(S/ε))."""
    model = omnismc.RobotParams(**scenario.params)
    c, plant = model.coefficients(), omnismc.Plant(model)
    lam, eta = np.array(scenario.surface["lambda"]), np.array(scenario.surface["eta"])

    def control(t, x, r):  # type: ignore[no-untyped-def]
        e, de = x[:3] - r.position, x[3:] - r.velocity
        s = de + lam * e
        vx, vy, w = x[3:]
        a_hat = np.array([c["a1"] * vx - c["a2"] * w * vy, c["a2"] * w * vx + c["a1"] * vy, c["a3"] * w])
        return np.linalg.solve(plant.matrices(x)[1], r.acceleration - lam * de - a_hat - eta * np.tanh(s / width))

    return control


def test_a_python_smc_reproduces_the_built_in_one() -> None:
    # With the scenario's disturbance, noise, actuator limits and a held control period.
    sc = omnismc.paper_scenario(
        "smc",
        "disturbance",
        t_end=1.5,
        control_period=5e-4,
        record_every=1,
        metrics={"steady_state_from": 1.0},
        surface={"switching": {"tanh": 0.02}},
        noise={"power": 1e-8},
        input_limit=200.0,
    )
    built_in = omnismc.simulate(sc)
    mine = omnismc.simulate(sc, controller=python_smc(sc, 0.02))
    assert np.abs(mine.state[:, :3] - built_in.state[:, :3]).max() <= 1e-9
    np.testing.assert_allclose(mine.sliding, built_in.sliding, atol=1e-7)
    assert mine.metrics.steady_state_error == pytest.approx(built_in.metrics.steady_state_error, abs=1e-9)
    assert mine.weights.shape == (len(mine.t), 0)


def test_an_object_controller_gets_the_period_and_a_reset() -> None:
    class Hold:
        def __init__(self) -> None:
            self.resets, self.periods = 0, set()

        def reset(self) -> None:
            self.resets += 1

        def update(self, t, state, reference, period):  # type: ignore[no-untyped-def]
            self.periods.add(period)
            assert state.shape == (6,) and reference.position.shape == (3,)
            return [1.0, -1.0, 0.5]

    h = Hold()
    r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.05, control_period=1e-3), controller=h)
    assert h.resets == 1 and len(h.periods) == 1 and h.periods.pop() == pytest.approx(1e-3)
    np.testing.assert_array_equal(r.control[-1], [1.0, -1.0, 0.5])


def test_an_exception_propagates_unchanged_with_the_partial_result() -> None:
    class Mine(Exception):
        pass

    def fails(t, state, reference):  # type: ignore[no-untyped-def]
        if t >= 0.25:
            raise Mine("from the user's code")
        return (0.0, 0.0, 0.0)

    sc = omnismc.paper_scenario("smc", t_end=1.0, record_every=1)
    with pytest.raises(Mine) as e:
        omnismc.simulate(sc, controller=fails)
    partial = e.value.result  # type: ignore[attr-defined]
    assert 0.25 <= partial.t[-1] <= 0.25 + 2 * sc.dt


def test_a_python_reference_is_tracked_like_the_built_in_one() -> None:
    sc = omnismc.paper_scenario("asmc_rbf_normalized", t_end=1.0, record_every=1)
    w, radius, yaw = 2 * np.pi, 0.3, -0.2 * np.pi

    def circle(t):  # type: ignore[no-untyped-def]
        c, s = np.cos(w * t), np.sin(w * t)
        return (
            [radius * c, radius * s, yaw * t],
            [-radius * w * s, radius * w * c, yaw],
            [-radius * w * w * c, -radius * w * w * s, 0.0],
        )

    mine, built_in = omnismc.simulate(sc, reference=circle), omnismc.simulate(sc)
    # The same trajectory (numpy's sin/cos against Rust's: rounding).
    assert np.abs(mine.state - built_in.state).max() < 1e-9
    assert mine.weights.shape == built_in.weights.shape == (len(mine.t), 3, 5)


def test_a_python_reference_is_checked() -> None:
    fast = lambda t: (  # noqa: E731
        [np.cos(10 * t), np.sin(10 * t), 0.0],
        [-10 * np.sin(10 * t), 10 * np.cos(10 * t), 0.0],
        [-100 * np.cos(10 * t), -100 * np.sin(10 * t), 0.0],
    )
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.1, input_limit=100.0), reference=fast)
    assert e.value.field == "input_limit"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.1), reference=lambda t: (1, 2))
    assert e.value.field == "reference"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.1), controller=lambda t, x, r: "left")
    assert e.value.field == "controller output"


def test_batches_take_a_python_controller() -> None:
    scs = [omnismc.paper_scenario("smc", t_end=0.2, seed=i) for i in range(3)]
    out = omnismc.simulate_batch(scs, controller=lambda t, x, r: (0.0, 0.0, 0.0))
    assert len(out) == 3 and all(np.all(r.control == 0) for r in out)


def test_ctrl_c_stops_a_python_controller_run() -> None:
    # The signal once the run is working (0.3 s of CPU), whatever the host's load; the bound is
    # on the CPU time spent after it (the work done past the request), not on the wall time.
    code = """
import os, signal, threading, time
import omnismc
sent = []
start = time.process_time()
def wait():
    while time.process_time() - start < 0.3:
        time.sleep(0.002)
    sent.append(time.process_time())
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=wait, daemon=True).start()
try:
    omnismc.simulate_metrics(omnismc.paper_scenario("smc", t_end=1e6), controller=lambda t, x, r: (0, 0, 0))
except KeyboardInterrupt:
    print("stopped", time.process_time() - sent[0])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.startswith("stopped"), out.stdout + out.stderr
    assert float(out.stdout.split()[1]) < 0.5
