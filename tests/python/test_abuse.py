"""Trust under abuse: each defect a hostile user found, as a test (issue "Trust under abuse").

Signals and memory limits run in subprocesses, so that a failure cannot take pytest with it."""

import subprocess
import sys
import textwrap
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import omnismc


def run_python(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)


SIGNAL = textwrap.dedent("""
    import os, signal, sys, threading, time
    import omnismc

    sent = []

    def send_when_busy(sig, cpu=0.3):
        # Once this process has worked `cpu` s of CPU more than now: the call under test is then
        # running in Rust on any host, loaded or idle (a timer could fire before it starts).
        start = time.process_time()

        def wait():
            while time.process_time() - start < cpu:
                time.sleep(0.002)
            sent.append(time.process_time())
            os.kill(os.getpid(), sig)

        threading.Thread(target=wait, daemon=True).start()

    def timed(what, call):
        # The CPU time the process spends from the signal to the exception: the work done after
        # the request to stop, which the code bounds; the wall time also counts the host's load.
        t0 = time.perf_counter()
        try:
            call()
        except BaseException as e:
            cpu = time.process_time() - sent[0] if sent else float("nan")
            print(what, type(e).__name__, round(cpu, 3), round(time.perf_counter() - t0, 3), flush=True)
        else:
            print(what, "finished", flush=True)
""")

#: The most CPU time a call may spend after Ctrl-C, s: the watcher looks every 20 ms and a run
#: checks its stop flag every 4096 steps, so a stopped call does a few tens of ms of work at
#: most (on two threads); a call that did not stop works on, far past this.
STOP_CPU = 0.5


@pytest.mark.parametrize(
    "what, call",
    [
        ("simulate_metrics", "omnismc.simulate_metrics(omnismc.paper_scenario('smc', t_end=1e6))"),
        ("simulate", "omnismc.simulate(omnismc.paper_scenario('smc', t_end=1e5, record_every=100000))"),
        ("simulate_full_trace", "omnismc.simulate(omnismc.paper_scenario('smc', t_end=900.0, record_every=1))"),
        ("simulate_batch", "omnismc.simulate_batch([omnismc.paper_scenario('smc', t_end=1e6)] * 4, trace=False)"),
        ("monte_carlo", "omnismc.monte_carlo(omnismc.paper_scenario('smc', t_end=20.0), 400, progress=False)"),
        ("integrate", "omnismc.Plant().integrate([0] * 6, [1, 1, 1], 1e-6, 20_000_000)"),
    ],
)
def test_ctrl_c_stops_every_long_call_within_half_a_second(what: str, call: str) -> None:
    # The first run in the process: the numpy API is loaded at import, no PanicException.
    out = run_python(SIGNAL + f"send_when_busy(signal.SIGINT)\ntimed({what!r}, lambda: {call})\n")
    assert "Panic" not in out.stderr, out.stderr
    assert out.stdout, out.stderr
    name, kind, cpu, wall = out.stdout.split()
    assert kind == "KeyboardInterrupt", out.stdout + out.stderr
    assert float(cpu) < STOP_CPU, out.stdout


def test_an_interrupted_long_trace_has_not_mapped_it_all() -> None:
    # 1.8 GB of trace: the helper that touches its pages stays at most 16 chunks (4 MB) ahead of
    # the writer, so a run that stops early has made little more resident than it wrote. The
    # run stops at a point fixed by the scenario (a constant push beyond the reaching margin
    # takes x past state_bound at t = 23.9 s, step 238 892), not
    # by the host's speed, and the bound is on the memory beyond the rows written.
    # (src/scenario/buffers.rs tests the lead itself, chunk by chunk.)
    code = textwrap.dedent("""
    import resource
    import numpy as np
    import omnismc
    sc = omnismc.paper_scenario("smc", t_end=900.0, record_every=1, state_bound=5.0,
                                reference={"circle": {"yaw_rate": 0.0}},
                                disturbance={"sinusoid": {"offset": [25, 0, 0]}})
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    try:
        omnismc.simulate(sc)
    except omnismc.DivergenceError as e:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        r = e.result
        fields = ("t", "state", "reference", "measured", "error", "control", "sliding", "estimate", "weights")
        row = sum(np.asarray(getattr(r, k)[0]).size for k in fields) * 8
        print(len(r.t), row, (peak - before) * 1024)
    """)
    out = run_python(code)
    rows, row_bytes, grown = map(int, out.stdout.split())
    written = rows * row_bytes
    assert rows == 238_892 and written > 32 << 20, out.stdout + out.stderr
    # Beyond the rows written: the helper's lead (4 MB) and a chunk, and the run's own few MB.
    assert grown - written < 32 << 20, f"resident grew by {grown >> 20} MB for {written >> 20} MB of rows"


def test_a_signal_handlers_own_exception_comes_through() -> None:
    code = SIGNAL + textwrap.dedent("""
    def limit(*_):
        raise TimeoutError("time limit")
    signal.signal(signal.SIGALRM, limit)
    send_when_busy(signal.SIGALRM)  # an alarm while the run works (a timer could beat its start)
    timed("alarm", lambda: omnismc.simulate_metrics(omnismc.paper_scenario("asmc_rbf", t_end=1e6)))
    # And a later run in the same process still stops.
    sent.clear()
    send_when_busy(signal.SIGINT)
    timed("second", lambda: omnismc.simulate_metrics(omnismc.paper_scenario("asmc_rbf", t_end=1e6)))
    """)
    out = run_python(code)
    lines = out.stdout.split("\n")
    assert lines[0].startswith("alarm TimeoutError") and lines[1].startswith("second KeyboardInterrupt"), out


def test_running_out_of_memory_is_a_memory_error_not_an_abort() -> None:
    code = textwrap.dedent("""
    import resource
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
    import omnismc
    for call in (lambda: omnismc.simulate(omnismc.paper_scenario("asmc_rbf", t_end=999.0, record_every=1)),
                 lambda: omnismc.simulate_batch([omnismc.paper_scenario("asmc_rbf", t_end=400.0, record_every=1)] * 2)):
        try:
            call()
        except MemoryError as e:
            print("MemoryError", e)
    print("alive")
    """)
    out = run_python(code)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().split("\n")
    assert lines[-1] == "alive" and len(lines) == 3, out.stdout
    assert "GB" in lines[0] and "record_every" in lines[0]


def test_a_batch_whose_traces_together_do_not_fit_is_refused() -> None:
    sc = omnismc.paper_scenario("smc", t_end=100.0, record_every=1)  # 1e6 rows each
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate_batch([sc] * 11)
    assert e.value.field == "record_every"


def test_an_empty_metric_window_is_nan_and_no_claim_passes_unchecked() -> None:
    lost = omnismc.paper_scenario("smc", t_end=1.0, params=omnismc.RobotParams(drive_gain=0.2))
    m = omnismc.simulate_metrics(lost)
    assert np.isnan(m.steady_state_error) and np.isnan(m.steady_state_rmse).all() and np.isnan(m.sliding_max).all()
    assert np.isfinite(m.rmse).all()
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.validate_paper(t_end=1.0)
    assert e.value.field == "t_end"
    out = subprocess.run([sys.executable, "-m", "omnismc", "paper", "--t-end", "0.5"], capture_output=True, text=True)
    assert out.returncode == 2 and out.stderr.startswith("error:") and "claims hold" not in out.stdout


def test_feasibility_sees_the_true_peaks_and_the_true_plant() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario("smc", t_end=1000.0, rate_limit=250.0)  # the circle needs ~301/s
    assert e.value.field == "rate_limit"
    heavy = omnismc.paper_scenario(
        "smc", t_end=0.2, input_limit=60.0, plant_params=omnismc.RobotParams(mass=20.0, wheel_friction=0.5)
    )
    need = omnismc.feasibility(heavy)
    assert need["margin"] > 1.25 and need["plant_margin"] < 1.0
    with pytest.warns(omnismc.FeasibilityWarning, match="true plant"):
        omnismc.simulate_metrics(heavy)


@pytest.mark.parametrize(
    "overrides, field",
    [
        ({"params": {"wheel_radius": 1e-319}}, "params.wheel_radius"),
        ({"noise": {"power": 1.0, "sample_time": 5e-324}}, "noise.sample_time"),
        ({"controller": {"asmc_rbf": {"leakage": 1e300}}}, "controller.asmc_rbf.leakage"),
        (
            {"reference": {"waypoints": {"times": [0, 1e-300], "points": [[0, 0, 0], [1, 0, 0]]}}},
            "reference.waypoints.times",
        ),
        ({"dt": 1e-300, "control_period": 1e-300}, "dt"),
    ],
)
def test_values_that_would_break_the_controller_are_refused(overrides: dict, field: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.paper().replace(**overrides)
    assert e.value.field == field, str(e.value)


@pytest.mark.parametrize("bad", [True, b"abcdef", [1j, 0, 0, 0, 0, 0], "xxxxxx"])
def test_one_rule_for_numbers(bad) -> None:  # type: ignore[no-untyped-def]
    state = bad if not isinstance(bad, bool) else [bad] * 6
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Plant().derivative(state, [0, 0, 0])
    assert e.value.field.startswith("state")
    with pytest.raises(omnismc.ParameterError):
        omnismc.paper_scenario(t_end=True)
    # numpy scalars are numbers, everywhere.
    sc = omnismc.paper_scenario("smc", t_end=np.float32(0.1), seed=np.int64(3))
    mc = omnismc.monte_carlo(sc, np.int64(2), perturb={"mass": np.float32(0.1)}, seed=np.uint8(1), progress=False)
    assert mc.completed.all()


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"scenario": "x"}, "scenario"),
        ({"executor": object()}, "executor"),
        ({"n": True}, "n"),
        ({"perturb": 0.3}, "perturb"),
        ({"perturb": {"mass": 1j}}, "perturb.mass"),
    ],
)
def test_monte_carlo_arguments(kwargs: dict, field: str) -> None:
    args = {"scenario": omnismc.paper_scenario(t_end=0.01), "n": 2, "progress": False, **kwargs}
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.monte_carlo(**args)
    assert e.value.field == field


class FailingExecutor:
    """Runs tasks at once; the third fails. Records what was cancelled."""

    def __init__(self) -> None:
        self.calls = 0
        self.futures: list = []

    def submit(self, fn, *args):  # type: ignore[no-untyped-def]
        self.calls += 1
        f: Future = Future()
        if self.calls == 3:
            f.set_exception(RuntimeError("worker lost"))
        else:
            f.set_result(fn(*args))
        self.futures.append(f)
        return f


def test_a_failed_task_keeps_the_finished_work() -> None:
    base = omnismc.paper_scenario("smc", t_end=0.05)
    ex = FailingExecutor()
    with pytest.raises(omnismc.SweepError) as e:
        omnismc.monte_carlo(base, 10, perturb={"mass": 0.2}, executor=ex, chunk_size=2, progress=False)
    partial = e.value.partial
    assert isinstance(e.value.__cause__, RuntimeError) and "worker lost" in str(e.value)
    assert partial.completed[:4].all() and not partial.completed[4:].any()
    assert np.isfinite(partial.metrics["rmse"][:4]).all() and np.isnan(partial.metrics["rmse"][4:]).all()
    # The same runs as a clean sweep gives.
    clean = omnismc.monte_carlo(base, 10, perturb={"mass": 0.2}, chunk_size=2, progress=False)
    np.testing.assert_array_equal(partial.metrics["rmse"][:4], clean.metrics["rmse"][:4])


def test_pending_chunks_are_cancelled_when_one_fails() -> None:
    base = omnismc.paper_scenario("smc", t_end=0.05)
    with ThreadPoolExecutor(1) as pool:
        real_submit = pool.submit
        futures = []

        def submit(fn, *args):  # type: ignore[no-untyped-def]
            f = real_submit((lambda *a: (_ for _ in ()).throw(OSError("disk"))) if not futures else fn, *args)
            futures.append(f)
            return f

        pool.submit = submit  # type: ignore[method-assign]
        with pytest.raises(omnismc.SweepError):
            omnismc.monte_carlo(base, 200, executor=pool, chunk_size=1, progress=False)
    assert sum(f.cancelled() for f in futures) > 0


def test_a_map_that_drops_results_is_an_error() -> None:
    base = omnismc.paper_scenario("smc", t_end=0.02)
    with pytest.raises(omnismc.SweepError, match="map gave 1 results for 3 chunks") as e:
        omnismc.monte_carlo(base, 6, chunk_size=2, progress=False, map=lambda f, xs: [f(next(iter(xs)))])
    assert e.value.partial.completed.sum() == 2


def test_a_huge_sweep_is_refused_up_front() -> None:
    with pytest.raises(omnismc.ParameterError, match="GB") as e:
        omnismc.monte_carlo(omnismc.paper_scenario(t_end=0.01), 10**12, progress=False)
    assert e.value.field == "n"


def test_batch_divergence_names_the_scenario_and_keeps_the_others() -> None:
    ok = omnismc.paper_scenario("smc", t_end=0.3)
    bad = ok.replace(params=omnismc.RobotParams(drive_gain=1e-3), t_end=1.0)
    with pytest.raises(omnismc.DivergenceError) as e:
        omnismc.simulate_batch([ok, bad, ok])
    assert e.value.index == 1 and "scenario 1" in str(e.value)
    assert [r.failure is None for r in e.value.results] == [True, False, True]
    assert e.value.results[2].t[-1] == pytest.approx(0.3)


@pytest.mark.parametrize(
    "args",
    [
        ["paper", "--t-end", "-1"],
        ["paper", "--t-end", "0"],
        ["paper", "--out", "/proc/no/such/dir"],
        ["run", "BAD"],
        ["run", "EXAMPLE", "--csv", "/proc/no/such/dir/x.csv"],
        ["sweep", "SW:n = 'many'"],
        ["sweep", "SW:n = 5.7"],
        ["sweep", "SW:perturb = 0.3"],
        ["sweep", "SW:nn = 3"],
        ["sweep", "EXAMPLE_SWEEP", "--n", "1000000000000"],
        ["firmware", "--t-end", "1"],
    ],
)
def test_every_cli_mistake_is_one_error_line(tmp_path: Path, args: list) -> None:
    examples = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe t_end = 1")
    resolved = []
    for a in args:
        if a == "BAD":
            a = str(bad)
        elif a == "EXAMPLE":
            a = str(examples / "paper_nominal.toml")
        elif a == "EXAMPLE_SWEEP":
            a = str(examples / "robustness_sweep.toml")
        elif a.startswith("SW:"):
            p = tmp_path / "sweep.toml"
            p.write_text(f"controller = 'smc'\nt_end = 0.05\n[sweep]\n{a[3:]}\n")
            a = str(p)
        resolved.append(a)
    out = subprocess.run([sys.executable, "-m", "omnismc", *resolved], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2, out.stdout + out.stderr
    lines = out.stderr.strip().split("\n")
    assert len(lines) == 1 and lines[0].startswith("error:"), out.stderr


def test_reprs_are_short_and_results_compare_by_identity() -> None:
    sc = omnismc.paper_scenario("smc", "disturbance", t_end=0.5, seed=4, plant_params=omnismc.RobotParams(mass=12.0))
    text = repr(sc)
    assert len(text) < 400
    for part in ("smc", "t_end=0.5", "seed=4", "mass: 12", "disturbance=", "sinusoid"):
        assert part in text, text
    r = omnismc.simulate(sc)
    assert len(repr(r)) < 600 and "steady_state_error" in repr(r)
    assert r == r and r != omnismc.simulate(sc)


def test_long_runs_can_show_progress(capsys: pytest.CaptureFixture) -> None:
    pytest.importorskip("tqdm")
    sc = omnismc.paper_scenario("smc", t_end=1000.0, record_every=1_000_000)  # ~2.5 s estimated
    omnismc.simulate_metrics(sc, progress=True)
    assert "step" in capsys.readouterr().err
