"""Robust tuning over a plant distribution: it improves held-out plants, it is reproducible
whatever the executor, failures never score well, and bad input names the field."""

import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.tuning import FAILURE

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3}
SHORT = dict(t_end=1.5, metrics={"steady_state_from": 1.0})


def small(**kw):  # type: ignore[no-untyped-def]
    args = dict(
        space={"surface.lambda": (5, 100), "surface.eta": (5, 60)},
        perturb=PERTURB,
        n_plants=4,
        seed=3,
        max_evaluations=40,
        progress=False,
    )
    args.update(kw)
    return omnismc.tune(omnismc.paper_scenario("asmc_rbf", **SHORT), **args)


def test_tuning_beats_the_paper_gains_on_held_out_plants() -> None:
    r = small()
    assert r.evaluations == 40 and r.history[-1][0] == 40
    assert r.train <= r.baseline_train and r.test < r.baseline_test
    assert r.test < 1e-4  # the sliding mode is kept on plants it never saw
    lam = r.best.surface["lambda"]
    assert lam[0] == lam[1] == lam[2] == r.settings["surface.lambda"][0]
    assert 5 <= lam[0] <= 100


def test_the_same_seed_gives_the_same_result_whatever_the_executor() -> None:
    serial = small()
    with ThreadPoolExecutor(2) as threads:
        threaded = small(executor=threads)
    with ProcessPoolExecutor(2) as processes:
        pooled = small(executor=processes)
    for other in (threaded, pooled):
        assert other.settings == serial.settings and other.test == serial.test and other.history == serial.history


def test_per_axis_bounds_callable_objectives_and_cmaes() -> None:
    r = small(
        space={"surface.eta": [(5, 60), (5, 60), (10, 30)]},
        objective=lambda m: float(np.mean(m["rmse"])),
        penalties={"chattering": 1e-9},
    )
    assert len(set(r.settings["surface.eta"])) == 3 and 10 <= r.settings["surface.eta"][2] <= 30
    pytest.importorskip("cmaes")
    c = small(method="cmaes")
    assert c.evaluations <= 40 and c.test < c.baseline_test * 1.5


def test_a_diverging_plant_is_a_failure_never_a_good_score() -> None:
    from omnismc.tuning import _score

    metrics = {"steady_state_error": np.array([1e-9, np.nan]), "iae": np.zeros((2, 3))}
    assert _score("max_steady_state_error", {}, metrics, np.array([False, True])) == FAILURE
    assert _score("max_steady_state_error", {}, metrics, np.array([False, False])) == FAILURE  # NaN: no samples
    # Gains so weak that every plant is lost score FAILURE, and are not chosen.
    r = small(space={"surface.eta": (1e-3, 2e-3)}, max_evaluations=20, objective="max_steady_state_error")
    assert r.train == FAILURE or r.train > 1e-3


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"space": {"surface.etta": (1, 2)}}, "space.surface.etta"),
        ({"space": {"surface.eta": (2, 1)}}, "space.surface.eta"),
        ({"space": {"name": (1, 2)}}, "space.name"),
        ({"space": {}}, "space"),
        ({"objective": "fast"}, "objective"),
        ({"n_plants": 0}, "n_plants"),
        ({"method": "pso"}, "method"),
        ({"max_evaluations": 3}, "max_evaluations"),
        ({"penalties": {"speed": 1}}, "penalties.speed"),
        ({"space": {"seed": (0, 9)}}, "space.seed"),
        ({"space": {"record_every": (1, 9)}}, "space.record_every"),
    ],
)
def test_bad_tuning_input_names_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        small(**kwargs)
    assert e.value.field == field


def test_cli_tune(tmp_path: Path) -> None:
    f = tmp_path / "t.toml"
    f.write_text(
        "controller = 'smc'\nt_end = 1.5\n[metrics]\nsteady_state_from = 1.0\n[tune]\nn_plants = 3\n"
        "max_evaluations = 20\n[tune.space]\n'surface.lambda' = [5.0, 100.0]\n[tune.perturb]\nmass = 0.2\n"
    )
    out = tmp_path / "best.toml"
    run = subprocess.run(
        [sys.executable, "-m", "omnismc", "tune", str(f), "--quiet", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert "held-out" in run.stdout
    best = omnismc.Scenario.from_toml(out.read_text())
    assert best.surface["lambda"] != [25.0, 25.0, 58.0]
    bad = tmp_path / "bad.toml"
    bad.write_text("[tune]\nspace = 3\n")
    run = subprocess.run([sys.executable, "-m", "omnismc", "tune", str(bad)], capture_output=True, text=True)
    assert run.returncode == 2 and run.stderr.startswith("error:")
