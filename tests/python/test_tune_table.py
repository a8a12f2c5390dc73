"""A tuning's table holds every candidate it scored (issue 36): its generation, its index in it,
each tuned parameter by field path with its unit, its score and whether it was the best so far;
the per-generation history stays reachable."""

import math
from typing import Any

import numpy as np
import pytest

import omnismc

pd = pytest.importorskip("pandas")
pytest.importorskip("scipy")

QUICK = dict(t_end=0.6, metrics={"steady_state_from": 0.3})
SPACE = {"surface.lambda": (5, 100), "surface.eta": [(5, 60)] * 3}


@pytest.fixture(scope="module", params=["differential_evolution", "cmaes"])
def tuned(request: Any) -> Any:
    if request.param == "cmaes":
        pytest.importorskip("cmaes")
    return omnismc.tune(
        omnismc.paper_scenario("smc", **QUICK),
        SPACE,
        {"mass": 0.2},
        n_plants=2,
        max_evaluations=60,
        popsize=5,
        method=request.param,
        progress=False,
    )


def test_a_row_per_candidate_scored(tuned: Any) -> None:
    df = tuned.to_pandas()
    assert len(df) == tuned.evaluations == tuned.history[-1][0]  # every candidate, not one a generation
    assert list(df.columns) == ["generation", "candidate", *tuned.parameters, "objective", "best_so_far"]
    assert tuned.parameters == ["surface.lambda", "surface.eta[0]", "surface.eta[1]", "surface.eta[2]"]
    # Generations 1, 2, … (the initial population the first) of the population's size,
    # candidates 0 … n-1 in each; the history's counts fall at their ends.
    sizes = df.groupby("generation").size()
    assert list(sizes.index) == list(range(1, len(sizes) + 1)) and sizes.nunique() == 1
    assert all(evaluations % sizes.iloc[0] == 0 for evaluations, _ in tuned.history)
    assert (df.groupby("generation")["candidate"].apply(list) == [list(range(sizes.iloc[0]))] * len(sizes)).all()
    # Every candidate within its bounds.
    assert df["surface.lambda"].between(5, 100).all()
    assert all(df[f"surface.eta[{i}]"].between(5, 60).all() for i in range(3))


def test_best_so_far_and_the_history_agree(tuned: Any) -> None:
    df = tuned.to_pandas()
    score = df["objective"].to_numpy()
    running = np.minimum.accumulate(score)
    first = [k == 0 or score[k] < running[k - 1] for k in range(len(score))]
    assert df["best_so_far"].tolist() == first and df["best_so_far"].iloc[0]
    # The best after each generation (the history) is the best of the candidates scored by then.
    for evaluations, best in tuned.history:
        assert running[evaluations - 1] == pytest.approx(best, rel=1e-12) or math.isclose(
            running[evaluations - 1], best
        )
    best_row = df.loc[df["objective"].idxmin()]
    assert best_row["objective"] == pytest.approx(tuned.train, rel=1e-9)
    assert [best_row[f"surface.eta[{i}]"] for i in range(3)] == pytest.approx(tuned.settings["surface.eta"])


def test_units_and_the_draw_are_in_attrs(tuned: Any) -> None:
    df = tuned.to_pandas()
    units = df.attrs["units"]
    assert (
        units["surface.lambda"] == "1/s" and units["surface.eta[0]"] == "m/s²" and units["surface.eta[2]"] == "rad/s²"
    )
    assert units["objective"] == "m"  # the p95 steady-state error
    assert df.attrs["seed"] == tuned.seed and df.attrs["test_seed"] == tuned.test_seed


def test_the_per_generation_table_stays_and_per_is_checked(tuned: Any) -> None:
    old = tuned.to_pandas(per="generation")
    assert len(old) == len(tuned.history) and list(old.columns[:2]) == ["evaluations", "best"]
    assert old.attrs["units"]["best"] == "m"
    with pytest.raises(omnismc.ParameterError) as e:
        tuned.to_pandas(per="row")
    assert e.value.field == "per" and str(e.value) == "invalid per = 'row': expected one of ['candidate', 'generation']"
