"""Scenario files: every field round-trips through TOML; run and sweep from the command line."""

import re
import subprocess
import sys
import typing
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.files import load_scenario, scenario_to_toml

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


@pytest.mark.parametrize("name", ["nominal", "disturbance", "varying", "noise"])
def test_example_files_are_the_paper_scenarios(name: str) -> None:
    sc, sweep = load_scenario(EXAMPLES / f"paper_{name}.toml")
    assert sc == omnismc.paper_scenario("asmc_rbf", name)
    assert sweep is None


def test_every_field_round_trips(tmp_path: Path) -> None:
    t = np.linspace(0, 2, 21)
    sc = omnismc.paper_scenario(
        "asmc_rbf_normalized",
        "varying",
        t_end=2.0,
        dt=2e-4,
        control_period=4e-4,
        seed=42,
        initial_state=[0.1, 0.0, 0.2, 0.0, 0.0, 0.0],
        noise={"power": 1e-4},
        input_limit=300.0,
        rate_limit=1e5,
        disturbance={
            "sinusoid": {"offset": [0.1, 0, 0], "amplitude": [1, 2, 3], "frequency": [0.5, 1, 2], "phase": [0, 1, 2]}
        },
        reference={"samples": {"times": t, "values": np.stack([np.sin(t), t, 0 * t], 1)}},
        surface={"switching": {"tanh": 0.02}},
        record_every=7,
        params=omnismc.RobotParams(mass=10.0),
        metrics={"steady_state_from": 1.0, "settling_band": 0.01},
    ).replace(controller={"asmc_rbf": {"weight_bound": 50.0, "leakage": 0.1}})
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(sc, sweep={"n": 5, "seed": 3, "perturb": {"mass": 0.1}}))
    back, sweep = load_scenario(path)
    assert back == sc and back.to_dict() == sc.to_dict()
    assert omnismc.Scenario.from_toml(sc.to_toml()) == sc
    assert omnismc.simulate_metrics(back) == omnismc.simulate_metrics(sc)
    assert sweep == {"n": 5, "seed": 3, "perturb": {"mass": 0.1}}


def test_bad_files_raise_parameter_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    for text, field in [
        ("dt = [", ""),
        ("[params]\ngravity = 9.8", "params.gravity"),
        ("t_end = -1.0", "t_end"),
        ("controller = 'pid'", "controller"),
        ("[reference.circle]\nradus = 1", "reference.circle.radus"),
        ("t_end = nan", "t_end"),
    ]:
        bad.write_text(text)
        with pytest.raises(omnismc.ParameterError) as e:
            load_scenario(bad)
        assert e.value.field == field, str(e.value)
    with pytest.raises(omnismc.ParameterError, match="cannot read"):
        load_scenario(tmp_path / "missing.toml")
    bad.write_bytes(b"\xff\xfe t_end")
    with pytest.raises(omnismc.ParameterError, match="cannot read"):
        load_scenario(bad)


def test_cli_run_and_sweep(tmp_path: Path) -> None:
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "omnismc",
            "run",
            str(EXAMPLES / "paper_nominal.toml"),
            "--csv",
            str(tmp_path / "trace.csv"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert "steady_state_error" in run.stdout
    # The units line first (a comment), then the names.
    trace = np.genfromtxt(tmp_path / "trace.csv", delimiter=",", names=True, skip_header=1)
    assert trace.dtype.names[:4] == ("t", "x", "y", "phi") and trace["t"][-1] == pytest.approx(5.0)
    assert len(trace.dtype.names) == 1 + len(omnismc.simulate(omnismc.paper_scenario(t_end=0.01)).columns)
    sweep = subprocess.run(
        [sys.executable, "-m", "omnismc", "sweep", str(EXAMPLES / "robustness_sweep.toml"), "--n", "6", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert sweep.returncode == 0, sweep.stderr
    assert "6 runs, 0 diverged" in sweep.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text("controller = 'pid'\n")
    out = subprocess.run([sys.executable, "-m", "omnismc", "run", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2 and "pid" in out.stderr


def known(call) -> list:  # type: ignore[no-untyped-def]
    """The valid keys the core lists when given an unknown one."""
    with pytest.raises(omnismc.ParameterError) as e:
        call()
    expected = e.value.expected
    # A tagged field lists its forms, {"kind": {...}}; a table its fields, quoted.
    forms = re.findall(r'"(\w+)": \{\.\.\.\}', expected)
    return forms or re.findall(r'"(\w+)"', expected)


def test_typed_dicts_match_the_rust_schema() -> None:
    from omnismc import types

    def keys(td) -> set:  # type: ignore[no-untyped-def]
        return set(td.__annotations__)

    sc = omnismc.Scenario()
    d = sc.to_dict()
    assert keys(types.ScenarioDict) == set(d)
    assert keys(types.RobotParamsDict) == set(d["params"])
    assert keys(types.SurfaceDict) == set(d["surface"])
    assert keys(types.MetricsSettingsDict) == set(d["metrics"])
    # Every variant the core knows, with its fields as the core writes them.
    variants = {
        "reference": (
            types.ReferenceDict,
            {
                "circle": {},
                "line": {"start": [0, 0, 0], "velocity": [0.1, 0, 0]},
                "figure_eight": {"width": 0.3, "height": 0.2, "frequency": 0.5, "yaw_rate": 0.0},
                "waypoints": {"times": [0, 1], "points": [[0, 0, 0], [0.1, 0, 0]]},
                "samples": {"times": [0, 1], "values": [[0, 0, 0], [0.1, 0, 0]]},
            },
        ),
        "controller": (types.ControllerDict, {"smc": {}, "asmc_rbf": {}, "sliding_mode": {}}),
        "disturbance": (types.DisturbanceDict, {"sinusoid": {}}),
    }
    for field, (td, examples) in variants.items():
        assert set(known(lambda field=field: sc.replace(**{field: {"?": {}}}))) == keys(td) == set(examples)
        for kind, example in examples.items():
            written = sc.replace(**{field: {kind: example}}).to_dict()[field][kind]
            assert set(written) == keys(typing.get_type_hints(td)[kind]), (field, kind)
    drift = sc.replace(drift={"target": {}, "start": 1.0, "duration": 1.0}, noise={"power": 0.1}).to_dict()
    assert set(drift["drift"]) == keys(types.DriftDict) and set(drift["noise"]) == keys(types.NoiseDict)


def test_round_trips_are_exact_for_random_scenarios() -> None:
    """Property test: random valid scenarios survive dict, pickle and TOML round trips
    exactly, with identical metrics."""
    import pickle

    from hypothesis import given, settings
    from hypothesis import strategies as st

    num = st.floats(1e-3, 10.0)

    @settings(max_examples=40, deadline=None)
    @given(
        t_end=st.floats(0.01, 0.05),
        radius=num,
        eta=st.lists(num, min_size=3, max_size=3),
        limit=st.one_of(st.none(), st.floats(200, 1e4)),
        noise=st.one_of(st.none(), st.floats(0, 1e-3)),
        controller=st.sampled_from(omnismc.controller_names()),
        seed=st.integers(0, 2**63 - 1),
        bound=st.one_of(st.none(), st.floats(1.0, 1e3)),
        switching=st.sampled_from(["sign", {"saturation": 0.05}, {"tanh": 0.01}]),
    )
    def check(t_end, radius, eta, limit, noise, controller, seed, bound, switching):  # type: ignore[no-untyped-def]
        # The sliding-mode family's surface is its own: the scenario's is left at Table 2's.
        family = "sliding_mode" in omnismc.paper_scenario(controller).to_dict()["controller"]
        surface = {} if family else {"surface": {"eta": eta, "switching": switching}}
        try:
            sc = omnismc.paper_scenario(
                controller,
                t_end=t_end,
                reference={"circle": {"radius": radius}},
                input_limit=limit,
                seed=seed,
                noise=None if noise is None else {"power": noise},
                metrics={"steady_state_from": 0.005},
                **surface,
            )
            if bound is not None and controller.startswith("asmc"):
                sc = sc.replace(controller={"asmc_rbf": {"weight_bound": bound}})
        except omnismc.ParameterError as e:
            assert e.field == "input_limit"  # an infeasible limit: refused, not guessed
            return
        m = omnismc.simulate_metrics(sc)
        for back in (
            omnismc.Scenario(**sc.to_dict()),
            pickle.loads(pickle.dumps(sc)),
            omnismc.Scenario.from_toml(sc.to_toml()),
        ):
            assert back == sc and back.to_dict() == sc.to_dict()
            assert omnismc.simulate_metrics(back) == m

    check()
