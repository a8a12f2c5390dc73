"""Trust at every border (issue 22): data keeps its integers, equal metrics compare equal,
overflowing spreads are refused naming the perturb key."""

import csv
import math
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.files import load_scenario

SWEEP = """controller = "smc"
t_end = 0.4
[metrics]
steady_state_from = 0.2
[sweep]
n = 6
seed = 11
[sweep.perturb]
mass = 0.3
wheel_friction = 0.3
disturbance = 0.5
"""


def test_a_sweep_csv_keeps_its_integers_and_reproduces_every_run(tmp_path: Path) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(SWEEP)
    out = tmp_path / "runs.csv"
    run = subprocess.run(
        [sys.executable, "-m", "omnismc", "sweep", str(f), "--csv", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    with out.open() as fh:
        assert fh.readline().startswith("# units: run, seed, diverged, completed, mass_factor [1]")
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6
    base, sweep = load_scenario(f)
    mc = omnismc.monte_carlo(base, 6, perturb=sweep["perturb"], seed=sweep["seed"], progress=False)
    # Integer columns are integers, exactly: the seeds are distinct and the sweep's own.
    for k, row in enumerate(rows):
        for name in ("run", "seed", "samples"):
            assert row[name].isdigit(), (name, row[name])
        assert int(row["run"]) == k and row["diverged"] == "False" and row["completed"] == "True"
        assert int(row["seed"]) == int(mc.seeds[k])
    assert len({row["seed"] for row in rows}) == 6
    # Run k again from its row alone, as monte_carlo builds it: the same metrics, bit for bit.
    plant = base.plant_params
    for k in (0, 3, 5):
        row = rows[k]
        sc = base.replace(
            plant_params={p: plant[p] * float(row[f"{p}_factor"]) for p in ("mass", "wheel_friction")},
            seed=int(row["seed"]),
            disturbance={"sinusoid": {"offset": [float(row[f"offset_{a}"]) for a in ("x", "y", "phi")]}},
        )
        m = omnismc.simulate_metrics(sc)
        for name, value in m.to_dict().items():
            if isinstance(value, tuple):
                got = tuple(float(row[f"{name}_{a}"]) for a in ("x", "y", "phi"))
            elif name == "samples":
                got = int(row[name])
            else:
                got = float(row[name])
            assert got == value or (got != got and value != value), (k, name, got, value)


def test_metrics_of_identical_runs_are_equal_even_with_nan_and_survive_pickling() -> None:
    sc = omnismc.paper_scenario("smc", t_end=1.0)  # steady_state_from 2 s: the window is empty
    a, b = omnismc.simulate_metrics(sc), omnismc.simulate_metrics(sc)
    assert math.isnan(a.steady_state_error) and np.isnan(a.steady_state_rmse).all()
    assert a == b and not a != b and hash(a) == hash(b)
    copy = pickle.loads(pickle.dumps(a))
    assert copy == a and hash(copy) == hash(a)
    assert len({a, b, copy}) == 1
    # Different runs still differ; NaN equals only NaN.
    other = omnismc.simulate_metrics(sc.replace(t_end=1.1))
    assert other != a
    assert a != a.__class__(**{**a.to_dict(), "steady_state_error": 0.0})
    assert a.__eq__(3) is NotImplemented


@pytest.mark.parametrize(
    "perturb, key",
    [
        ({"disturbance": 1e308}, "disturbance"),
        ({"disturbance": float(np.finfo(float).max)}, "disturbance"),
        ({"mass": 0.5, "disturbance": 9e307}, "disturbance"),
    ],
)
def test_an_overflowing_spread_names_its_perturb_key(perturb: dict, key: str) -> None:
    sc = omnismc.paper_scenario("smc", t_end=0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning either
        with pytest.raises(omnismc.ParameterError) as e:
            omnismc.monte_carlo(sc, 3, perturb=perturb, progress=False)
        assert e.value.field == f"perturb.{key}", str(e.value)
        assert "overflow" in str(e.value)
        with pytest.raises(omnismc.ParameterError) as e:
            omnismc.tune(sc, {"surface.lambda": (5, 100)}, perturb, n_plants=2, max_evaluations=10, progress=False)
        assert e.value.field == f"perturb.{key}", str(e.value)


@pytest.mark.parametrize(
    "plant, perturb, words",
    [
        # A spread is < 1, and a valid plant's parameters sit far below 1e308 (its input gains
        # within [1e-12, 1e12]): a spread that overflows a float is the test above. Here a
        # draw leaves the valid plants: 8e12 kg has b1 = 1.1e-12, and 1.25 times it is refused.
        ({"mass": 8e12}, {"mass": 0.9}, "refused"),
        ({"body_inertia": 2e12}, {"body_inertia": 0.9}, "refused"),  # b2 = 1.6e-12
    ],
)
def test_a_plant_spread_that_overflows_or_breaks_the_plant_names_its_key(
    plant: dict, perturb: dict, words: str
) -> None:
    key = next(iter(perturb))
    sc = omnismc.paper_scenario("smc", t_end=0.05, plant_params=plant)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", omnismc.ShortRunWarning)  # 0.05 s: no steady state, and that is known
        with pytest.raises(omnismc.ParameterError, match=words) as e:
            omnismc.monte_carlo(sc, 8, perturb=perturb, progress=False)
        assert e.value.field == f"perturb.{key}", str(e.value)
        with pytest.raises(omnismc.ParameterError, match=words) as e:
            omnismc.tune(sc, {"surface.lambda": (5, 100)}, perturb, n_plants=8, max_evaluations=10, progress=False)
        assert e.value.field == f"perturb.{key}", str(e.value)
