"""Scenario files: every field round-trips through TOML; run and sweep from the command line."""

import subprocess
import sys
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
        "asmc_rbf_normalized", "varying", t_end=2.0, dt=2e-4, control_period=4e-4, seed=42,
        initial_state=[0.1, 0.0, 0.2, 0.0, 0.0, 0.0], noise_power=1e-4, input_limit=300.0, rate_limit=1e5,
        disturbance={"offset": [0.1, 0, 0], "amplitude": [1, 2, 3], "frequency": [0.5, 1, 2], "phase": [0, 1, 2]},
        reference={"kind": "samples", "times": t, "values": np.stack([np.sin(t), t, 0 * t], 1)},
        switching="tanh", boundary_layer=0.02, weight_bound=50.0, leakage=0.1, record_every=7,
        params=omnismc.RobotParams(mass=10.0), steady_state_from=1.0, settling_band=0.01,
    )
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(sc, sweep={"n": 5, "seed": 3, "perturb": {"mass": 0.1}}))
    back, sweep = load_scenario(path)
    assert back == sc
    assert sweep == {"n": 5, "seed": 3, "perturb": {"mass": 0.1}}


def test_bad_files_raise_parameter_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    for text, match in [("dt = [", "invalid scenario file"), ("[params]\ngravity = 9.8", "gravity"),
                        ("t_end = -1.0", "t_end"), ("controller = 'pid'", "pid")]:
        bad.write_text(text)
        with pytest.raises(omnismc.ParameterError, match=match):
            load_scenario(bad)
    with pytest.raises(omnismc.ParameterError, match="cannot read"):
        load_scenario(tmp_path / "missing.toml")


def test_cli_run_and_sweep(tmp_path: Path) -> None:
    run = subprocess.run([sys.executable, "-m", "omnismc", "run", str(EXAMPLES / "paper_nominal.toml"),
                          "--csv", str(tmp_path / "trace.csv")], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "steady_state_error" in run.stdout
    trace = np.loadtxt(tmp_path / "trace.csv", delimiter=",", skiprows=1)
    assert trace.shape[1] == 16 and trace[-1, 0] == pytest.approx(5.0)
    sweep = subprocess.run([sys.executable, "-m", "omnismc", "sweep", str(EXAMPLES / "robustness_sweep.toml"),
                            "--n", "6", "--quiet"], capture_output=True, text=True, timeout=300)
    assert sweep.returncode == 0, sweep.stderr
    assert "6 runs, 0 diverged" in sweep.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text("controller = 'pid'\n")
    out = subprocess.run([sys.executable, "-m", "omnismc", "run", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2 and "pid" in out.stderr
