"""The benchmark of the sliding-mode family (``omnismc.compare``, ``omnismc compare``): every
controller tuned alike and scored on plants the tuning never saw, the same numbers from the same
seeds; on a small budget (two controllers, a few plants, 2.5 s runs)."""

from __future__ import annotations

import math
from typing import Any, Dict

import numpy as np
import pytest

import omnismc
from omnismc import ParameterError, compare
from omnismc.benchmark import MONTE_CARLO, compare_budget

#: The smallest budget that tunes both: a generation of super_twisting (12 gains) is 24 candidates.
SMALL: Dict[str, Any] = {
    "budget": 24,
    "n_train": 2,
    "n_test": 4,
    "n_monte_carlo": 4,
    "t_end": 2.5,
    "progress": False,
}
PAIR = ["smc", "super_twisting"]


@pytest.fixture(scope="module")
def result() -> omnismc.CompareResult:
    return compare(PAIR, **SMALL)


def _numbers(r: omnismc.CompareResult) -> Dict[str, Any]:
    """Everything but the times, which vary from run to run."""
    return {k: v for k, v in r.to_dict().items() if k != "seconds_per_run"}


def test_a_row_per_controller_and_scenario_with_every_figure(result: omnismc.CompareResult) -> None:
    pd = pytest.importorskip("pandas")
    df = result.to_pandas()
    scenarios = omnismc.scenario_names() + [MONTE_CARLO]
    assert list(df.index) == [(c, s) for c in PAIR for s in scenarios]
    assert isinstance(df.index, pd.MultiIndex) and df.index.names == ["controller", "scenario"]
    figures = ["steady_state_error", "settling_time", "chattering", "effort"]
    for name in figures:
        assert {name, f"{name}_p95"} <= set(df.columns)
        assert df.attrs["units"][name] == df.attrs["units"][f"{name}_p95"] != ""
    assert {"diverged", "plants", "seconds_per_run", "evaluations", "train", "baseline_train"} <= set(df.columns)
    assert (df["diverged"] == 0).all() and (df["seconds_per_run"] > 0).all()
    assert list(df["plants"]) == [SMALL["n_test"]] * 4 + [SMALL["n_monte_carlo"]] + [SMALL["n_test"]] * 4 + [
        SMALL["n_monte_carlo"]
    ]
    # Each figure is a sample statistic: p95 between the median and the worst plant.
    for c in PAIR:
        for s in scenarios:
            got = result.samples[c][s]
            for name in figures:
                x = got[name]
                assert np.median(x) <= df.loc[(c, s), f"{name}_p95"] <= np.max(x)
    # Tracking, not just numbers: the noise-free scenarios hold the circle to far below 1 mm.
    clean = df.drop(index="noise", level="scenario")
    assert (clean["steady_state_error_p95"] < 1e-4).all() and np.isfinite(clean["settling_time_p95"]).all()
    assert (df["evaluations"] <= SMALL["budget"]).all() and (df["evaluations"] >= SMALL["budget"] // 2).all()


def test_the_same_seeds_give_the_same_numbers_and_another_test_seed_others(result: omnismc.CompareResult) -> None:
    # smc alone gives smc's rows of the pair, bit for bit: the same seeds, the same numbers, whichever
    # controllers are compared beside it, on one thread or several.
    again = compare(PAIR[:1], threads=1, **SMALL)
    a, b = _numbers(result), _numbers(again)
    rows = a["controller"] == PAIR[0]
    assert a.keys() == b.keys() and rows.sum() == len(b["controller"])
    for k in a:
        assert np.array_equal(a[k][rows], b[k], equal_nan=a[k].dtype.kind == "f"), k
    other = compare(PAIR[:1], test_seed=12345, **SMALL)
    for s in result.scenarios:
        assert not np.array_equal(
            other.samples["smc"][s]["steady_state_error"], result.samples["smc"][s]["steady_state_error"]
        )
    # The tuning is the same (the same training plants): only the held-out plants moved.
    assert other.tunings["smc"].settings == result.tunings["smc"].settings


def test_the_tuning_is_no_worse_than_the_preset_on_the_training_plants(result: omnismc.CompareResult) -> None:
    cols = result.to_dict()
    assert (cols["train"] <= cols["baseline_train"]).all()
    for c in PAIR:
        t = result.tunings[c]
        assert result.kept_preset[c] == (t.train > t.baseline_train)
        # The scored nominal plants are monte_carlo's draws by test_seed, with the gains scored.
        scored = t.best if not result.kept_preset[c] else omnismc.paper_scenario(c, t_end=SMALL["t_end"])
        perturb = {k: result.settings["spread"] for k in result.train_factors}
        mc = omnismc.monte_carlo(scored, SMALL["n_test"], perturb, seed=result.settings["test_seed"], progress=False)
        assert np.array_equal(mc.metrics["steady_state_error"], result.samples[c]["nominal"]["steady_state_error"])
        assert np.array_equal(mc.metrics["chattering"], result.samples[c]["nominal"]["chattering"])


def test_the_held_out_plants_are_not_the_training_plants(result: omnismc.CompareResult) -> None:
    train = np.column_stack([result.train_factors[k] for k in sorted(result.train_factors)])
    test = np.column_stack([result.test_factors[k] for k in sorted(result.test_factors)])
    assert train.shape == (SMALL["n_train"], 3) and test.shape == (SMALL["n_test"], 3)
    assert not any(np.allclose(a, b) for a in train for b in test)
    assert np.all(np.abs(test - 1) <= 0.2) and np.all(np.abs(train - 1) <= 0.2)
    assert result.settings["test_seed"] != result.settings["seed"]


def test_best_and_the_figure(result: omnismc.CompareResult) -> None:
    best = result.best()
    assert set(best) == set(result.scenarios) and set(best.values()) <= set(PAIR)
    cols = result.to_dict()
    for s, c in best.items():
        at = cols["scenario"] == s
        p95 = cols["steady_state_error_p95"]
        assert p95[at & (cols["controller"] == c)] == p95[at].min()
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    assert result.plot(ax=ax) is fig
    assert [t.get_text() for t in ax.get_yticklabels()] == PAIR and ax.get_xscale() == "log"
    assert len(ax.collections) == len(result.scenarios)
    plt.close(fig)


def test_the_command_line_prints_the_table_and_writes_csv_and_figure(tmp_path: Any, capsys: Any) -> None:
    pytest.importorskip("matplotlib")
    from omnismc.__main__ import main

    assert main(["compare", "--quick", "--controllers", " smc", "--out", str(tmp_path), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "nominal:" in out and "monte_carlo:" in out and "smc" in out
    lines = (tmp_path / "compare.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# units: controller, scenario, steady_state_error [m]")
    assert len(lines) == 2 + len(omnismc.scenario_names()) + 1
    assert all(line.startswith("smc,") for line in lines[2:])
    assert (tmp_path / "compare.png").stat().st_size > 10_000
    assert compare_budget("quick")["budget"] < compare_budget()["budget"]


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"controllers": ["smc", "pid"]}, "controllers"),
        ({"controllers": "smc"}, "controllers"),
        ({"controllers": ["smc", "smc"]}, "controllers"),
        ({"controllers": []}, "controllers"),
        ({"budget": 0}, "budget"),
        ({"budget": 2.5}, "budget"),
        ({"budget": 23}, "budget"),
        ({"budget": 10**9}, "budget"),  # was refused naming popsize, which compare does not take
        ({"n_train": 0}, "n_train"),
        ({"n_test": -1}, "n_test"),
        ({"spread": 1.0}, "spread"),
        ({"gain_spread": 1.0}, "gain_spread"),
        ({"t_end": 2.0}, "t_end"),
        ({"objective": "mean"}, "objective"),
        ({"seed": -1}, "seed"),
        ({"test_seed": 0}, "test_seed"),
        ({"progress": "no"}, "progress"),
        ({"threads": 0}, "threads"),
    ],
)
def test_refusals_name_the_argument_before_any_run(kw: Dict[str, Any], field: str, monkeypatch: Any) -> None:
    import omnismc.benchmark as module

    def no_run(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("a run before the arguments were checked")

    monkeypatch.setattr(module, "tune", no_run)
    monkeypatch.setattr(module, "_batch", no_run)
    args = {**SMALL, "controllers": PAIR, **kw}
    with pytest.raises(ParameterError) as e:
        compare(**args)
    assert e.value.field == field and field in str(e.value)


def test_an_unknown_controller_lists_the_known_ones() -> None:
    with pytest.raises(ParameterError) as e:
        compare(["smc", "pid"], **SMALL)
    assert all(c in str(e.value) for c in omnismc.controller_names()) and "'pid'" in str(e.value)
    assert not math.isnan(compare_budget("default")["t_end"])


def test_an_empty_out_is_refused_before_any_run(monkeypatch: Any, capsys: Any, tmp_path: Any) -> None:
    # --out '' wrote compare.csv and compare.png into the working folder after the whole run.
    import omnismc.benchmark as module
    from omnismc.__main__ import main

    def no_run(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("a run before --out was checked")

    monkeypatch.setattr(module, "compare", no_run)
    monkeypatch.chdir(tmp_path)
    assert main(["compare", "--controllers", "smc", "--out", "", "--quiet"]) == 2
    assert capsys.readouterr().err.strip() == "error: invalid --out = '': expected a folder path"
    assert list(tmp_path.iterdir()) == []
