"""Batches and Monte Carlo: bit-identical results whatever the threads, chunks or executor."""

from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import omnismc

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3}


def noisy_scenarios(k: int) -> list:
    # Steady state from 0.1 s: inside the run, so its metrics are numbers (an empty window is NaN).
    return [
        omnismc.paper_scenario("asmc_rbf", "noise", t_end=0.5, seed=i, metrics={"steady_state_from": 0.1})
        for i in range(k)
    ]


@pytest.mark.parametrize("threads", [1, 2, None])
def test_batch_is_bit_identical_to_serial(threads) -> None:
    scs = noisy_scenarios(6)
    batch = omnismc.simulate_batch(scs, threads=threads)
    for sc, b in zip(scs, batch):
        s = omnismc.simulate(sc)
        for k in ("t", "state", "control", "sliding", "weights"):
            np.testing.assert_array_equal(getattr(s, k), getattr(b, k))
        assert s.metrics == b.metrics
    assert not np.array_equal(batch[0].state, batch[1].state)


def test_batch_summary_only_and_errors() -> None:
    scs = noisy_scenarios(3)
    thin = omnismc.simulate_batch(scs, trace=False)
    assert all(len(r.t) == 0 for r in thin)
    assert [r.metrics for r in thin] == [omnismc.simulate_metrics(s) for s in scs]
    with pytest.raises(omnismc.ParameterError, match="threads"):
        omnismc.simulate_batch(scs, threads=0)
    bad = omnismc.Scenario.paper("nominal", "smc").replace(t_end=1.0, params=omnismc.RobotParams(drive_gain=1e-3))
    with pytest.raises(omnismc.DivergenceError, match="scenario 1"):
        omnismc.simulate_batch([scs[0], bad])


def test_monte_carlo_is_reproducible_whatever_the_chunks() -> None:
    base = omnismc.paper_scenario("smc", "noise", t_end=0.5)
    a = omnismc.monte_carlo(base, 12, perturb={**PERTURB, "disturbance": 2.0}, seed=3, progress=False)
    b = omnismc.monte_carlo(base, 12, perturb={**PERTURB, "disturbance": 2.0}, seed=3, chunk_size=5, progress=True)
    assert b.chunks == 3
    for k in a.metrics:
        np.testing.assert_array_equal(a.metrics[k], b.metrics[k])
    np.testing.assert_array_equal(a.seeds, b.seeds)
    assert len(set(a.seeds.tolist())) == 12
    for k in PERTURB:
        assert np.all(np.abs(a.factors[k] - 1) <= 0.3) and a.factors[k].std() > 0
    assert np.all(np.abs(a.disturbance) <= 2.0)
    c = omnismc.monte_carlo(base, 12, perturb=PERTURB, seed=4, progress=False)
    assert not np.array_equal(a.metrics["rmse"], c.metrics["rmse"])


def test_monte_carlo_on_a_process_pool_and_with_trajectories() -> None:
    base = omnismc.paper_scenario("asmc_rbf", t_end=0.3)
    serial = omnismc.monte_carlo(base, 6, perturb=PERTURB, seed=1, progress=False, trajectories=True)
    with ProcessPoolExecutor(2) as pool:
        pooled = omnismc.monte_carlo(base, 6, perturb=PERTURB, seed=1, executor=pool, chunk_size=2, progress=False)
    for k in serial.metrics:
        np.testing.assert_array_equal(serial.metrics[k], pooled.metrics[k])
    assert serial.results is not None and len(serial.results) == 6
    assert serial.results[2].metrics.rmse[0] == serial.metrics["rmse"][2, 0]
    mapped = omnismc.monte_carlo(base, 6, perturb=PERTURB, seed=1, map=map, chunk_size=4, progress=False)
    np.testing.assert_array_equal(serial.metrics["iae"], mapped.metrics["iae"])


def test_monte_carlo_on_a_dask_cluster() -> None:
    distributed = pytest.importorskip("dask.distributed")
    base = omnismc.paper_scenario("smc", "noise", t_end=0.5)
    serial = omnismc.monte_carlo(base, 10, perturb=PERTURB, seed=11, progress=False)
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = omnismc.monte_carlo(
            base, 10, perturb=PERTURB, seed=11, executor=client.get_executor(), chunk_size=3, progress=False
        )
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2
    assert remote.chunks == 4
    for k in serial.metrics:
        np.testing.assert_array_equal(serial.metrics[k], remote.metrics[k])


def test_monte_carlo_records_divergence_instead_of_raising() -> None:
    base = omnismc.paper_scenario("smc", t_end=1.0, params=omnismc.RobotParams(drive_gain=1e-3))
    mc = omnismc.monte_carlo(base, 3, seed=0, progress=False)
    assert mc.diverged.all() and np.isnan(mc.metrics["steady_state_error"]).all()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n": 0}, "n"),
        ({"perturb": {"gravity": 0.1}}, "gravity"),
        ({"perturb": {"mass": 1.5}}, "mass"),
        ({"seed": -1}, "seed"),
        ({"chunk_size": 0}, "chunk_size"),
    ],
)
def test_monte_carlo_validates(kwargs, match) -> None:
    args = {"n": 2, **kwargs}
    with pytest.raises(omnismc.ParameterError, match=match):
        omnismc.monte_carlo(omnismc.paper_scenario(t_end=0.1), progress=False, **args)


def test_scenarios_pickle_by_value() -> None:
    import pickle

    sc = omnismc.paper_scenario("smc_no_model", "varying", t_end=1.5, seed=99)
    assert pickle.loads(pickle.dumps(sc)) == sc
    p = omnismc.RobotParams(mass=2.0, wheel_friction=0.0)
    q = pickle.loads(pickle.dumps(p))
    assert q == p and q.wheel_friction == 0.0
