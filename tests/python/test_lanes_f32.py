"""precision="f32" means f32: every run of an f32 batch runs in the f32 lanes (a group of one
fills one lane), each result says which precision ran it, and what the lanes cannot run is
refused before any run."""

import numpy as np
import pytest

import omnismc

TRACED = ("t", "state", "measured", "control", "sliding", "estimate", "weights")


def plants(n: int, controller: str = "smc", t_end: float = 0.3) -> list:
    """n paper scenarios with their own true plant and seed: one lane group (and more)."""
    base = omnismc.paper_scenario(controller, "noise", t_end=t_end, metrics={"steady_state_from": t_end / 2})
    rng = np.random.default_rng(11)
    return [
        base.replace(
            plant_params={"mass": 9.4 * rng.uniform(0.7, 1.3), "wheel_friction": 0.1889 * rng.uniform(0.7, 1.3)},
            seed=200 + i,
        )
        for i in range(n)
    ]


@pytest.mark.parametrize("controller", ["smc", "asmc_rbf"])
def test_an_f32_run_alone_is_the_run_it_is_in_a_group_of_eight(controller: str) -> None:
    scs = plants(8, controller)
    group = omnismc.simulate_batch(scs, threads=1, precision="f32")
    for sc, grouped in zip(scs, group):
        (alone,) = omnismc.simulate_batch([sc], threads=1, precision="f32")
        assert alone.precision == grouped.precision == "f32"
        assert alone.lanes_isa is not None  # a group of one runs in the lanes
        for k in TRACED:
            np.testing.assert_array_equal(getattr(alone, k), getattr(grouped, k), err_msg=k)
        assert alone.metrics == grouped.metrics
        # ... and it is an f32 run, not the f64 one.
        assert alone.metrics != omnismc.simulate(sc).metrics


def test_every_result_says_which_precision_ran_it() -> None:
    scs = plants(9)  # a group of 8 and one alone
    for precision, expected in (("exact", "f64"), ("fast", "f64"), ("one_by_one", "f64"), ("f32", "f32")):
        for trace in (True, False):
            runs = omnismc.simulate_batch(scs, precision=precision, trace=trace)
            assert [r.precision for r in runs] == [expected] * 9, (precision, trace)
    assert omnismc.simulate(scs[0]).precision == "f64"
    with pytest.raises(AttributeError):
        runs[0].precision = "f64"  # read-only
    mc = {p: omnismc.monte_carlo(scs[0], 9, progress=False, precision=p) for p in ("exact", "f32")}
    assert mc["exact"].precision == ("f64",)
    # The sweep's 9th run (a group of one) is f32 too: it is the run it is in a full group.
    assert mc["f32"].precision == ("f32",)
    eight = omnismc.monte_carlo(scs[0], 9, progress=False, precision="f32", chunk_size=3)
    for k, v in mc["f32"].metrics.items():
        np.testing.assert_array_equal(v, eight.metrics[k], err_msg=k)


@pytest.mark.parametrize(
    "overrides",
    [
        {"encoder_resolution": 4096},
        {"heading_wrap": True},
        {"sensor_dropout": 0.1},
    ],
)
def test_f32_runs_the_software_in_the_loop_sensor_in_its_lanes(overrides: dict) -> None:
    scs = plants(3)
    scs.insert(1, scs[0].replace(**overrides))
    f32 = omnismc.simulate_batch(scs, precision="f32", trace=False)
    f64 = omnismc.simulate_batch(scs, trace=False)
    assert [r.precision for r in f32] == ["f32"] * 4
    assert all(r.lanes_isa is not None for r in f32)  # every f32 run in the lanes
    a, b = f32[1].metrics.rmse, f64[1].metrics.rmse
    np.testing.assert_allclose(a, b, rtol=0.05, atol=1e-6)


def test_f32_runs_a_drifting_plant_and_refuses_a_python_controller() -> None:
    drifting = omnismc.paper_scenario("smc", "varying", t_end=0.3, metrics={"steady_state_from": 0.1})
    (r,) = omnismc.simulate_batch([drifting], precision="f32", trace=False)
    assert r.precision == "f32" and r.lanes_isa is not None
    mc = omnismc.monte_carlo(drifting, 4, progress=False, precision="f32")
    assert mc.precision == ("f32",)

    calls = []

    def controller(t, state, reference):
        calls.append(t)
        return [0.0, 0.0, 0.0]

    sc = plants(1)[0]
    for run in (
        lambda: omnismc.simulate_batch([sc], precision="f32", controller=controller),
        lambda: omnismc.monte_carlo(sc, 2, progress=False, precision="f32", controller=controller),
    ):
        with pytest.raises(omnismc.ParameterError, match="Python controller") as info:
            run()
        assert info.value.field == "precision"
    assert calls == []  # before any run
