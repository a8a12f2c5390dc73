"""Scenarios through the Python API: paper bounds, determinism, the GIL, errors, the CLI."""

import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import omnismc


@pytest.mark.parametrize("controller", ["asmc_rbf", "smc", "smc_no_model"])
def test_paper_bounds(controller: str) -> None:
    r = omnismc.simulate(omnismc.paper_scenario(controller))
    m = r.metrics
    assert m.settling_time <= 0.3
    assert m.steady_state_error <= 6.25e-5
    assert max(m.sliding_max) <= 1e-2
    n = len(r.t)
    assert r.state.shape == (n, 6) and r.error.shape == (n, 3)
    # The adaptation state is the controller's own: RBF weights, nothing for SMC.
    assert r.weights.shape == ((n, 3, 5) if controller == "asmc_rbf" else (n, 0))
    np.testing.assert_allclose(r.error, r.state[:, :3] - r.reference, atol=1e-15)
    late = r.t >= 2.0
    assert np.abs(r.error[late, :2]).max() <= m.steady_state_error + 1e-15
    assert r.t[-1] == pytest.approx(5.0)


def test_asmc_weights_move_and_smc_has_none() -> None:
    a = omnismc.simulate(omnismc.paper_scenario("asmc_rbf", t_end=1.0))
    assert np.abs(a.weights[-1] - 0.5).max() > 0
    s = omnismc.simulate(omnismc.paper_scenario("smc", t_end=1.0))
    assert not s.weights.any()


def test_noise_is_seeded_and_reproducible() -> None:
    sc = omnismc.paper_scenario("asmc_rbf", "noise", t_end=1.0, seed=7)
    a, b = omnismc.simulate(sc), omnismc.simulate(sc)
    for k in ("state", "control", "sliding", "weights"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    c = omnismc.simulate(sc.replace(seed=8))
    assert not np.array_equal(a.state, c.state)


def test_gil_is_released_during_simulate() -> None:
    # A handshake, no clock: while a run that cannot end by itself works in Rust, this thread
    # runs Python (which needs the GIL), then stops the run through its progress callback. With
    # the GIL held, this thread could run only after the run, which only the guard ends.
    from omnismc import _core

    sc = omnismc.paper_scenario("asmc_rbf", t_end=1e6)
    started, stop = threading.Event(), threading.Event()
    polls: list = []

    class Stop(Exception):
        pass

    def progress(done: int, total: int) -> None:
        polls.append(done)
        started.set()
        if stop.is_set() or len(polls) > 6000:  # the guard: two minutes of the watcher's 20 ms
            raise Stop

    ended: list = []

    def run() -> None:
        try:
            _core.simulate(sc, False, progress)
        except Stop:
            ended.append("stopped")

    t = threading.Thread(target=run)
    t.start()
    try:
        assert started.wait(120)
        work = sum(i * i for i in range(100_000))  # Python, in this thread, during the run
        during = t.is_alive() and len(polls) <= 6000
    finally:
        stop.set()
        t.join()
    assert work > 0 and during and ended == ["stopped"]
    assert polls[-1] > 0  # the run was stepping


def test_decimation_and_summary_only() -> None:
    sc = omnismc.paper_scenario("smc", t_end=1.0, metrics={"steady_state_from": 0.5})
    full = omnismc.simulate(sc, record_every=1)
    thin = omnismc.simulate(sc, record_every=100)
    assert len(full.t) == 10_001 and len(thin.t) == 101
    np.testing.assert_array_equal(full.state[::100], thin.state)
    assert full.metrics == thin.metrics == omnismc.simulate_metrics(sc)


def test_overrides_and_round_trip() -> None:
    sc = omnismc.paper_scenario(
        "asmc_rbf",
        t_end=2.0,
        dt=5e-4,
        control_period=1e-3,
        initial_state=[0.25, 0.05, 0.1, 0, 0, 0],
        plant_params=omnismc.RobotParams().scaled(1.1, 1.2, 1.0),
        disturbance={"sinusoid": {"amplitude": [1, 1, 0], "frequency": [1, 1, 0]}},
        surface={"switching": {"saturation": 0.05}},
    )
    assert list(sc.controller) == ["asmc_rbf"] and sc.t_end == 2.0 and sc.control_period == 1e-3
    again = omnismc.Scenario.paper().replace(**sc.to_dict())
    assert again == sc
    # Every field as an attribute is to_dict()'s (t_end, dt and metrics are read directly).
    fields = sc.replace(metrics={"steady_state_from": 0.5, "settling_band": 1e-3}).to_dict()
    also = sc.replace(metrics={"steady_state_from": 0.5, "settling_band": 1e-3})
    for name, value in fields.items():
        assert getattr(also, name) == value, name
    assert (also.t_end, also.dt, also.metrics["steady_state_from"]) == (2.0, 5e-4, 0.5)
    r = omnismc.simulate(sc)
    assert r.metrics.steady_state_error < 2e-3


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"dt": 0.0}, "dt"),
        ({"control_period": 1.5e-4}, "control_period"),
        ({"t_end": float("nan")}, "t_end"),
        ({"initial_state": [0.0] * 5}, "initial_state"),
        ({"noise": {"power": -1.0}}, "noise.power"),
        ({"seed": -1}, "seed"),
        ({"surface": {"eta": [1.0, -1.0, 1.0]}}, "surface.eta[1]"),
        ({"no_such_field": 1}, "no_such_field"),
        ({"params": 3}, "params"),
        ({"params": {"mass": "heavy"}}, "params.mass"),
        ({"controller": {"smc": {"model": "full"}}}, "controller.smc.model"),
        ({"drift": {"start": 1.0, "duration": 1.0, "traget": {}}}, "drift.traget"),
        ({"disturbance": {"sinusoid": {"ofset": [1, 1, 1]}}}, "disturbance.sinusoid.ofset"),
    ],
)
def test_bad_overrides_raise_parameter_error(overrides: dict, field: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario("smc").replace(**overrides)
    assert e.value.field == field, str(e.value)
    assert e.value.expected and field in str(e.value)


def test_unknown_names_list_the_valid_ones() -> None:
    for call, field, valid in [
        (lambda: omnismc.Scenario.paper().replace(controller="pid"), "controller", "asmc_rbf"),
        (lambda: omnismc.paper_scenario("pid"), "controller", "asmc_rbf"),
        (lambda: omnismc.paper_scenario("smc", "circle"), "scenario", "nominal"),
    ]:
        with pytest.raises(omnismc.ParameterError) as e:
            call()
        assert e.value.field == field and valid in e.value.expected


def test_divergence_carries_time_state_and_partial_result() -> None:
    # A controller whose model believes the drive 450 times weaker than it is: its inputs
    # are 450 times too large and the loop blows up.
    sc = omnismc.Scenario.paper("nominal", "smc")
    weak = sc.replace(
        surface={"eta": [1e-3, 1e-3, 1e-3], "lambda": [1e-3, 1e-3, 1e-3]},
        t_end=1.0,
        params=omnismc.RobotParams(drive_gain=1e-3),
    )
    with pytest.raises(omnismc.DivergenceError) as info:
        omnismc.simulate(weak.replace(record_every=1))
    e = info.value
    assert isinstance(e, omnismc.SimulationError) and isinstance(e, RuntimeError)
    assert e.time > 0 and len(e.state) == 6
    assert e.component in ("x", "y", "phi", "xdot", "ydot", "phidot") and e.bound == 1e6
    assert e.component in str(e)
    assert e.result is not None and e.result.t[-1] < e.time


FIELDS = ("t", "state", "reference", "measured", "error", "control", "sliding", "estimate", "weights")


@pytest.mark.parametrize("t_end, disturbance", [(0.2, None), (2.0, None), (3.0, 5e7)])
def test_a_trace_written_into_numpy_is_the_run_bit_for_bit(t_end: float, disturbance) -> None:
    # simulate writes the trace straight into numpy arrays (a long one with its pages touched
    # ahead on a helper thread); the one-by-one batch builds it in Rust and hands it over. One
    # run diverges mid-way: its arrays are cut to the rows written.
    sc = omnismc.paper_scenario("asmc_rbf", t_end=t_end, record_every=1, input_limit=500.0)
    if disturbance is not None:
        sc = sc.replace(disturbance={"sinusoid": {"offset": [0.0, disturbance, 0.0]}})
    try:
        ours = omnismc.simulate(sc)
    except omnismc.DivergenceError as e:
        assert disturbance is not None
        ours = e.result
    (other,) = omnismc.simulate_batch([sc], precision="one_by_one", raise_on_divergence=False)
    assert (ours.failure is None) == (disturbance is None) == (other.failure is None)
    n = len(other.t)
    assert n == (round(t_end / 1e-4) + 1 if disturbance is None else len(ours.t)) and n > 100
    for k in FIELDS:
        a, b = getattr(ours, k), getattr(other, k)
        assert a.dtype == np.float64 and a.shape == b.shape and a.shape[0] == n, k
        assert a.flags.c_contiguous and a.flags.writeable, k
        np.testing.assert_array_equal(a, b, err_msg=k)
    assert repr(ours.metrics) == repr(other.metrics)  # NaN where a window is empty


def test_validate_paper_holds() -> None:
    report = omnismc.validate_paper()
    assert report.passed, report.table()
    assert "steady_state_error" in str(report)


def test_cli_paper(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", "paper", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Table 4" in out.stdout
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert "pip install" in out.stdout
    else:
        assert len(list(tmp_path.glob("fig*.png"))) == 6


def test_the_package_type_checks_strictly(tmp_path: Path) -> None:
    pytest.importorskip("mypy")
    # From an empty folder: mypy checks the installed package (PEP 561), as a user's project would.
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "-p", "omnismc"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr


def test_stubs_match_the_extension() -> None:
    pytest.importorskip("mypy")
    # The allowlist names what stubtest cannot see: __getattr__ lives in a type slot.
    allow = Path(omnismc.__file__).with_name("stubtest-allowlist.txt")
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "omnismc._core", "--allowlist", str(allow)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stdout + out.stderr
