"""The exception tree, limits that protect memory, and a long run that keeps memory flat."""

import resource

import numpy as np
import pytest

import omnismc


def test_exception_tree() -> None:
    assert issubclass(omnismc.ParameterError, omnismc.OmnismcError)
    assert issubclass(omnismc.ParameterError, ValueError)
    assert issubclass(omnismc.SimulationError, omnismc.OmnismcError)
    assert issubclass(omnismc.SimulationError, RuntimeError)
    assert issubclass(omnismc.DivergenceError, omnismc.SimulationError)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: omnismc.RobotParams(mass="heavy"), "mass"),
        (lambda: omnismc.RobotParams(drive_gain=-1.0), "drive_gain = -1"),
        (lambda: omnismc.RobotParams(wheel_distance=1e300), "coefficient a3"),
        (lambda: omnismc.RobotParams(mas=1.0), "mas"),
        (lambda: omnismc.Plant("not params"), "params"),
        (lambda: omnismc.Plant().derivative([0, 0, 0, float("inf"), 0, 0], [0, 0, 0]), r"state\[3\] = inf"),
        (lambda: omnismc.Plant().integrate([0] * 6, [0] * 3, 1e-3, 10**9), "steps"),
        (lambda: omnismc.Plant().integrate([0] * 6, [0] * 3, 1e-3, True), "steps"),
        (lambda: omnismc.Scenario.paper(3), "scenario"),
        (lambda: omnismc.simulate("nominal"), "Scenario"),
        (lambda: omnismc.simulate_batch([omnismc.Scenario.paper(), 1]), r"scenarios\[1\]"),
        (lambda: omnismc.simulate_batch(omnismc.Scenario.paper()), "sequence"),
        (lambda: omnismc.paper_scenario(initial_state=[2e6, 0, 0, 0, 0, 0]), "state_bound"),
        (lambda: omnismc.paper_scenario(t_end=float("inf")), "t_end"),
        (lambda: omnismc.paper_scenario(seed=2**64), "seed"),
        (lambda: omnismc.paper_scenario(record_every=0), "record_every"),
        (lambda: omnismc.paper_scenario(control_period=1.5e-4), "multiple"),
    ],
)
def test_bad_input_names_the_field(call, match) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(omnismc.ParameterError, match=match):
        call()


def test_a_trace_that_would_not_fit_is_refused_before_running() -> None:
    sc = omnismc.paper_scenario(t_end=1e4, record_every=1)  # 1e8 steps kept: ~30 GB
    with pytest.raises(omnismc.ParameterError, match="record_every"):
        omnismc.simulate(sc)


def test_ten_million_steps_keep_memory_flat() -> None:
    sc = omnismc.paper_scenario("asmc_rbf", t_end=1000.0, record_every=100_000)  # 1e7 steps
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    r = omnismc.simulate(sc)
    grown_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert r.metrics.samples == 10_000_001
    assert len(r.t) == 101
    assert grown_kib < 20 * 1024, f"peak memory grew by {grown_kib} KiB"
    assert np.isfinite(r.state).all()
    # Still tracking after 1000 laps.
    assert r.metrics.steady_state_error < 1e-4


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"params": [1.0, 2.0]}, "params"),  # a list is never read as a table
        ({"controller": {"smc": {}, "asmc_rbf": {}}}, "controller"),
        ({"surface": {"switching": {"saturation": 0.1, "tanh": 0.1}}}, "surface.switching"),
        ({"reference": None}, "reference"),
        ({"initial_state": np.zeros((2, 3))}, "initial_state[0]"),
        ({"controller": 3}, "controller"),
        ({"drift": {"target": {"mass": -3.0}, "start": 0.0, "duration": 1.0}}, "drift.target.mass"),
    ],
)
def test_hostile_overrides_name_the_field(overrides: dict, field: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario().replace(**overrides)
    assert e.value.field == field, str(e.value)


def test_numpy_scalars_are_numbers() -> None:
    sc = omnismc.Scenario().replace(seed=np.int64(5), t_end=np.float32(1.5))
    assert sc.seed == 5 and sc.t_end == 1.5
