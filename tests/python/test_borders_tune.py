"""Trust at every border (issue 22): ``tune``. No failed "best" when nothing can be scored, sizes
checked up front, objectives and executors that misbehave named, a warning on a bound, and a
held-out score anyone can recompute."""

import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import omnismc
from omnismc import tuning

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3}
SHORT = dict(t_end=1.5, metrics={"steady_state_from": 1.0})


def small(scenario=None, **kw):  # type: ignore[no-untyped-def]
    args = dict(
        space={"surface.lambda": (5, 100)}, perturb=PERTURB, n_plants=3, seed=3, max_evaluations=20, progress=False
    )
    args.update(kw)
    return omnismc.tune(scenario or omnismc.paper_scenario("smc", **SHORT), **args)


def test_when_every_plant_diverges_tune_says_so_instead_of_returning_a_failed_best() -> None:
    hopeless = omnismc.paper_scenario("smc", **SHORT).replace(params=omnismc.RobotParams(drive_gain=1e-3))
    for method in ("differential_evolution", "cmaes"):
        with pytest.raises(omnismc.ParameterError, match="no candidate could be scored.*diverge") as e:
            small(hopeless, space={"surface.eta": (1e-3, 2e-3)}, method=method)
        assert e.value.field == "space"
        assert "plant 0" in str(e.value) and "state_bound" in str(e.value)


def test_an_empty_metric_window_is_named_before_the_search() -> None:
    short = omnismc.paper_scenario("smc", t_end=0.5, metrics={"steady_state_from": 1.0})
    with pytest.raises(omnismc.ParameterError, match="steady_state_error has no samples") as e:
        small(short)
    assert e.value.field == "metrics.steady_state_from"
    with pytest.raises(omnismc.ParameterError, match="sliding_max has no samples") as e:
        small(short, objective="mean_iae", penalties={"sliding_max": 1.0})
    assert e.value.field == "penalties.sliding_max"


def test_an_objective_that_is_never_finite_is_named() -> None:
    with pytest.raises(omnismc.ParameterError, match="gives nan") as e:
        small(objective=lambda m: float("nan"))
    assert e.value.field == "objective"
    # Finite on the untuned scenario (scored first), never on a candidate: found after the search.
    calls = []

    def objective(m):  # type: ignore[no-untyped-def]
        calls.append(1)
        return 1.0 if len(calls) == 1 else float("inf")

    with pytest.raises(omnismc.ParameterError, match="no candidate could be scored.*inf on every candidate") as e:
        small(objective=objective)
    assert e.value.field == "objective" and len(calls) > 20


@pytest.mark.parametrize("returned", [np.zeros(3), [1.0, 2.0], "0.1", None, 1 + 2j, True, {"score": 1.0}])
def test_an_objective_that_returns_no_single_number_is_named(returned) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(omnismc.ParameterError, match=r"invalid objective = \S*<lambda>: it returned") as e:
        small(objective=lambda m: returned)
    assert e.value.field == "objective"


def test_a_numpy_scalar_objective_is_a_number() -> None:
    r = small(objective=lambda m: np.float32(np.mean(m["rmse"])), max_evaluations=10)
    assert r.train < tuning.FAILURE


class ShortMap:
    """An executor whose map loses the last result."""

    def map(self, fn, items):  # type: ignore[no-untyped-def]
        return [fn(x) for x in list(items)[:-1]]


class WrongMap:
    """An executor whose map returns what it was given."""

    def map(self, fn, items):  # type: ignore[no-untyped-def]
        return list(items)


@pytest.mark.parametrize("method", ["differential_evolution", "cmaes"])
@pytest.mark.parametrize(
    "executor, words", [(ShortMap(), "returned 9 results for 10 candidates"), (WrongMap(), "not a score")]
)
def test_an_executor_whose_map_misbehaves_is_named(method: str, executor, words: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(omnismc.ParameterError, match=words) as e:
        small(executor=executor, method=method)
    assert e.value.field == "executor" and e.value.value is executor
    assert type(executor).__name__ in str(e.value)


def test_an_objective_error_in_a_thread_pool_is_ours_not_scipys() -> None:
    with ThreadPoolExecutor(2) as pool, pytest.raises(omnismc.ParameterError) as e:
        small(executor=pool, objective=lambda m: m["rmse"])
    assert e.value.field == "objective"


def test_too_many_plants_for_memory_are_refused_up_front() -> None:
    # In a child under a memory limit: a tune that tried would take the machine.
    code = textwrap.dedent("""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        import omnismc
        try:
            omnismc.tune(omnismc.paper_scenario("smc", t_end=0.1), {"surface.lambda": (5, 100)}, {"mass": 0.1},
                         n_plants=10**12, progress=False)
        except omnismc.ParameterError as e:
            print("ParameterError", e.field, "GB" in str(e))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["ParameterError", "n_plants", "True"], out.stdout + out.stderr


def test_plants_that_fit_the_machine_but_not_an_address_space_limit_are_refused_not_aborted() -> None:
    # Found by a hostile pass: 200 000 plants (4.9 GB) fit half of this machine's memory, so the
    # check passed, and under `prlimit --as=1.5 GB` an allocation in the core aborted the process
    # (SIGABRT, "memory allocation of 5368 bytes failed").
    code = textwrap.dedent("""
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (1500 << 20, 1500 << 20))
        import omnismc
        try:
            omnismc.tune(omnismc.paper_scenario("smc", t_end=0.1), {"surface.lambda": (5, 100)}, {"mass": 0.1},
                         n_plants=200_000, max_evaluations=4, popsize=2, progress=False)
        except omnismc.ParameterError as e:
            print("ParameterError", e.field, "address-space limit" in str(e))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and "memory allocation" not in out.stderr, out.stderr[-2000:]
    assert out.stdout.split() == ["ParameterError", "n_plants", "True"], out.stdout + out.stderr[-2000:]


def test_a_tuned_value_on_a_bound_warns() -> None:
    sc = omnismc.paper_scenario("asmc_rbf", **SHORT)
    with pytest.warns(
        omnismc.BoundWarning,
        match=r"surface.lambda = 99\.\d+ is on the upper bound of its range "
        r"\(5, 100\)",
    ) as w:
        r = omnismc.tune(
            sc,
            {"surface.lambda": (5, 100), "surface.eta": (5, 60)},
            PERTURB,
            n_plants=4,
            seed=3,
            max_evaluations=40,
            progress=False,
        )
    assert r.at_bounds == ["surface.lambda"] and "surface.lambda" in r.table()
    assert w[0].filename == __file__  # reported at the caller's line
    # Inside the range: no warning.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", omnismc.BoundWarning)
        r = small(space={"surface.lambda": (5, 1000)}, max_evaluations=10)
    assert r.at_bounds == []


def test_the_held_out_score_can_be_recomputed_with_monte_carlo() -> None:
    sc = omnismc.paper_scenario("smc", **SHORT)
    r = small(scenario=sc, n_plants=5)
    assert r.seed == 3 and r.test_seed == tuning.held_out_seed(3) != 3
    mc = omnismc.monte_carlo(r.best, 5, perturb=PERTURB, seed=r.test_seed, progress=False)
    assert float(np.percentile(mc.metrics["steady_state_error"], 95)) == r.test
    base = omnismc.monte_carlo(sc, 5, perturb=PERTURB, seed=r.test_seed, progress=False)
    assert float(np.percentile(base.metrics["steady_state_error"], 95)) == r.baseline_test
    # And the training plants are monte_carlo's with the tuning's own seed.
    train = omnismc.monte_carlo(r.best, 5, perturb=PERTURB, seed=r.seed, progress=False)
    assert float(np.percentile(train.metrics["steady_state_error"], 95)) == r.train


def test_a_population_beyond_any_search_is_refused_naming_popsize() -> None:
    # Found by a hostile pass: popsize=10**9 blamed max_evaluations, or numpy ran out of memory.
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.tune(
            omnismc.paper_scenario("smc", t_end=2.5),
            {"surface.eta": [(5, 60)] * 3},
            n_plants=2,
            popsize=10**9,
            progress=False,
        )
    assert e.value.field == "popsize" and "candidates" in str(e.value), str(e.value)
