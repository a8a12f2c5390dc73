"""SIMD lanes from Python: batches and Monte Carlo in lanes, exact (bit for bit) and fast (f32:
test_lanes_f32.py, test_f32_accuracy.py)."""

import numpy as np
import pytest

import omnismc

PERTURB = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3, "disturbance": 0.5}


def perturbed(n: int, t_end: float = 0.4, **overrides) -> list:
    """n paper scenarios with their own true plant, disturbance and seed (one group of lanes,
    or more: n need not be a multiple of the lanes)."""
    base = omnismc.paper_scenario(
        "asmc_rbf_normalized", "noise", t_end=t_end, metrics={"steady_state_from": t_end / 2}, **overrides
    )
    rng = np.random.default_rng(3)
    return [
        base.replace(
            plant_params={"mass": 9.4 * rng.uniform(0.7, 1.3), "wheel_friction": 0.1889 * rng.uniform(0.7, 1.3)},
            disturbance={"sinusoid": {"offset": rng.uniform(-0.5, 0.5, 3).tolist()}},
            seed=100 + i,
        )
        for i in range(n)
    ]


def test_the_module_says_its_lanes_and_precisions() -> None:
    assert omnismc._core.LANES == 8
    assert omnismc._core.PRECISIONS == ["exact", "fast", "f32", "one_by_one"]


@pytest.mark.parametrize("threads", [1, 2])
def test_exact_lanes_give_each_run_bit_for_bit(threads) -> None:
    scs = perturbed(11)  # a full group of 8 and 3 more
    lanes = omnismc.simulate_batch(scs, threads=threads, precision="exact")
    for sc, b in zip(scs, lanes):
        s = omnismc.simulate(sc)
        for k in ("t", "state", "measured", "control", "sliding", "estimate", "weights"):
            np.testing.assert_array_equal(getattr(s, k), getattr(b, k), err_msg=k)
        assert s.metrics == b.metrics
    # The default is exact.
    default = omnismc.simulate_batch(scs, threads=threads, trace=False)
    assert [r.metrics for r in default] == [r.metrics for r in lanes]


def test_fast_lanes_stay_close_to_exact() -> None:
    scs = perturbed(8, t_end=1.0)
    exact = omnismc.simulate_batch(scs, trace=False)
    other = omnismc.simulate_batch(scs, trace=False, precision="fast")
    for e, o in zip(exact, other):
        assert o.failure is None
        gap = abs(o.metrics.steady_state_error - e.metrics.steady_state_error)
        assert gap <= 0.02 * e.metrics.steady_state_error, gap


def test_a_bad_precision_is_refused_naming_the_field() -> None:
    scs = perturbed(2)
    for bad in ("fastest", 3, None.__class__):
        with pytest.raises(omnismc.ParameterError, match="precision") as info:
            omnismc.simulate_batch(scs, precision=bad)
        assert isinstance(info.value, ValueError)
        assert info.value.field == "precision"
    with pytest.raises(omnismc.ParameterError, match="precision"):
        omnismc.monte_carlo(scs[0], 4, precision="f16", progress=False)


def test_the_old_name_of_one_by_one_is_still_read() -> None:
    sc = omnismc.paper_scenario("smc", t_end=0.05, metrics={"steady_state_from": 0.01})
    (new,) = omnismc.simulate_batch([sc], precision="one_by_one")
    (old,) = omnismc.simulate_batch([sc], precision="scalar")
    np.testing.assert_array_equal(new["x"], old["x"])
    old_mc = omnismc.monte_carlo(sc, 2, precision="scalar", progress=False)
    new_mc = omnismc.monte_carlo(sc, 2, precision="one_by_one", progress=False)
    np.testing.assert_array_equal(old_mc.metrics["iae"], new_mc.metrics["iae"])


def test_monte_carlo_in_lanes_is_the_runs_one_by_one() -> None:
    base = omnismc.paper_scenario("asmc_rbf", t_end=0.3, metrics={"steady_state_from": 0.1})
    exact = omnismc.monte_carlo(base, 21, perturb=PERTURB, seed=5, progress=False)
    scalar = omnismc.monte_carlo(base, 21, perturb=PERTURB, seed=5, precision="one_by_one", progress=False)
    for field, values in exact.metrics.items():
        np.testing.assert_array_equal(values, scalar.metrics[field], err_msg=field)
    fast = omnismc.monte_carlo(base, 21, perturb=PERTURB, seed=5, precision="fast", progress=False)
    np.testing.assert_allclose(fast.metrics["steady_state_error"], exact.metrics["steady_state_error"], rtol=0.05)
