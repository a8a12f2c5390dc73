"""SIMD lanes from Python: batches and Monte Carlo in lanes, exact (bit for bit), fast and f32."""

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


SPREAD = {"mass": 0.3, "wheel_friction": 0.3, "body_inertia": 0.3}


@pytest.mark.parametrize("controller", ["asmc_rbf", "smc", "asmc_rbf_normalized"])
def test_f32_lanes_give_the_sweeps_statistics_under_sign_switching(controller: str) -> None:
    # Under sign switching a run's steady-state error is chaotic at the 1e-4 m level: one run
    # in f32 differs from its f64 twin by up to 30 % (128 plants, ±30 %: SMC 29 %, the
    # normalised ASMC-RBF 13 %, the paper's 3.7 %). What holds is the sweep's: the median and
    # the 95th percentile over 64 plants agree within 3 % (measured: within 1.2 %).
    sc = omnismc.paper_scenario(controller, t_end=3.0)
    runs = {
        p: omnismc.monte_carlo(sc, 64, perturb=SPREAD, seed=7, progress=False, precision=p) for p in ("exact", "f32")
    }
    e, f = (runs[p].metrics["steady_state_error"] for p in ("exact", "f32"))
    assert np.isfinite(f).all() and not runs["f32"].diverged.any()
    for q in (50, 95):
        gap = abs(np.percentile(f, q) - np.percentile(e, q)) / np.percentile(e, q)
        assert gap < 0.03, (controller, q, gap)


@pytest.mark.parametrize("switching", [{"tanh": 0.02}, {"saturation": 0.05}])
def test_f32_lanes_follow_each_run_under_smooth_switching(switching: dict) -> None:
    # With a boundary layer there is no chattering to amplify rounding: each run within 1 %
    # (measured over 128 plants: 0.006 % for tanh, 0.7 % for saturation at worst).
    sc = omnismc.paper_scenario("asmc_rbf", t_end=3.0, surface={"switching": switching})
    runs = {
        p: omnismc.monte_carlo(sc, 64, perturb=SPREAD, seed=7, progress=False, precision=p) for p in ("exact", "f32")
    }
    e, f = (runs[p].metrics["steady_state_error"] for p in ("exact", "f32"))
    rel = np.abs(f - e) / e
    assert rel.max() < 0.01, rel.max()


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
