"""The lanes' instruction set: measured at first use, named by OMNISMC_LANES_ISA or the
``lanes_isa`` keyword (the keyword wins), reported by ``lanes_info()`` and each result; every
instruction set gives the same bits."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import omnismc
from omnismc import ParameterError

ISAS = omnismc._core.LANES_ISAS
AVAILABLE = omnismc.lanes_info()["available"]


def scenarios(n: int = 10) -> list:
    base = omnismc.paper_scenario("asmc_rbf", "noise", t_end=0.2, metrics={"steady_state_from": 0.1})
    rng = np.random.default_rng(5)
    return [base.replace(plant_params={"mass": 9.4 * rng.uniform(0.7, 1.3)}, seed=10 + i) for i in range(n)]


def test_lanes_info_says_what_runs_here_and_why() -> None:
    info = omnismc.lanes_info()
    assert ISAS == ["avx512", "avx2", "baseline"]
    assert "baseline" in info["available"] and set(info["available"]) <= set(ISAS)
    for precision in ("exact", "fast", "f32"):
        p = info[precision]
        assert p["isa"] in info["available"]
        assert set(p["ns_per_lane_step"]) == set(info["available"])
        assert all(np.isfinite(v) and v > 0 for v in p["ns_per_lane_step"].values())
        assert p["measured_fastest"] == min(p["ns_per_lane_step"], key=p["ns_per_lane_step"].get)
        if info["env"] in (None, "", "auto"):
            assert p["source"] == "measured" and p["isa"] == p["measured_fastest"]
    # Cached: the second call measures nothing anew.
    assert omnismc.lanes_info() == info


@pytest.mark.parametrize("precision", ["exact", "fast", "f32"])
def test_every_instruction_set_gives_the_same_bits(precision) -> None:
    scs = scenarios()  # a group of 8 in lanes, 2 more in a group of their own
    runs = {isa: omnismc.simulate_batch(scs, precision=precision, lanes_isa=isa) for isa in AVAILABLE}
    first = runs[AVAILABLE[0]]
    for isa, results in runs.items():
        assert [r.lanes_isa for r in results] == [isa] * 10
        for a, b in zip(first, results):
            for k in ("t", "state", "control", "sliding", "estimate", "weights"):
                np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=f"{precision} {isa} {k}")
            assert a.metrics == b.metrics
    if precision == "exact":
        alone = omnismc.simulate(scs[3])
        np.testing.assert_array_equal(alone.state, first[3].state)
        assert alone.lanes_isa is None


def test_a_run_alone_says_so() -> None:
    (one,) = omnismc.simulate_batch(scenarios(1), lanes_isa="baseline")
    assert one.lanes_isa is None
    assert {r.lanes_isa for r in omnismc.simulate_batch(scenarios(3), precision="one_by_one")} == {None}


@pytest.mark.parametrize("bad", ["avx1024", "", 3, ["avx2"], 1e300, float("nan")])
def test_a_bad_keyword_names_itself(bad) -> None:
    with pytest.raises(ParameterError) as e:
        omnismc.simulate_batch(scenarios(2), lanes_isa=bad)
    assert e.value.field == "lanes_isa"
    with pytest.raises(ParameterError) as e:
        omnismc.monte_carlo(scenarios(1)[0], 4, lanes_isa=bad, progress=False)
    assert e.value.field == "lanes_isa"


@pytest.mark.skipif(set(AVAILABLE) == set(ISAS), reason="this CPU runs every instruction set")
def test_an_instruction_set_this_cpu_lacks_is_refused_by_name() -> None:
    missing = next(i for i in ISAS if i not in AVAILABLE)
    with pytest.raises(ParameterError, match=missing) as e:
        omnismc.simulate_batch(scenarios(2), lanes_isa=missing)
    assert e.value.field == "lanes_isa"


def test_monte_carlo_reports_the_instruction_set() -> None:
    sc = scenarios(1)[0]
    r = omnismc.monte_carlo(sc, 16, {"mass": 0.2}, progress=False, lanes_isa="baseline")
    assert r.lanes_isa == ("baseline",)
    # The names as simulate_batch reads them: any case, "scalar" for the baseline, "auto".
    assert omnismc.monte_carlo(sc, 8, progress=False, lanes_isa=" BaseLine ").lanes_isa == ("baseline",)
    assert omnismc.monte_carlo(sc, 8, progress=False, lanes_isa="scalar").lanes_isa == ("baseline",)
    assert omnismc.monte_carlo(sc, 8, progress=False, lanes_isa="auto").lanes_isa == (
        omnismc.lanes_info()["exact"]["isa"],
    )
    auto = omnismc.monte_carlo(sc, 16, {"mass": 0.2}, progress=False)
    assert auto.lanes_isa == (omnismc.lanes_info()["exact"]["isa"],)
    np.testing.assert_array_equal(r.metrics["iae"], auto.metrics["iae"])
    alone = omnismc.monte_carlo(sc, 3, {"mass": 0.2}, progress=False, precision="one_by_one")
    assert alone.lanes_isa == ()


def in_subprocess(env_value: str, code: str) -> dict:
    """`code` (which prints a JSON line) in a fresh interpreter with OMNISMC_LANES_ISA set."""
    env = dict(os.environ, OMNISMC_LANES_ISA=env_value)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


RUN = """
import json, omnismc
base = omnismc.paper_scenario("smc", t_end=0.05)
scs = [base.replace(seed=i) for i in range(8)]
out = {"batch": [r.lanes_isa for r in omnismc.simulate_batch(scs)],
       "keyword": [r.lanes_isa for r in omnismc.simulate_batch(scs, lanes_isa="baseline")]}
info = omnismc.lanes_info()
out["source"], out["isa"], out["env"] = info["exact"]["source"], info["exact"]["isa"], info["env"]
print(json.dumps(out))
"""


@pytest.mark.parametrize("isa", AVAILABLE)
def test_the_environment_names_the_instruction_set_and_the_keyword_wins(isa) -> None:
    out = in_subprocess(isa.upper(), RUN)  # case does not matter
    assert out["batch"] == [isa] * 8
    assert out["keyword"] == ["baseline"] * 8
    assert (out["source"], out["isa"], out["env"]) == ("env", isa, isa.upper())


def test_auto_in_the_environment_measures() -> None:
    out = in_subprocess("auto", RUN)
    assert out["source"] == "measured" and out["batch"] == [out["isa"]] * 8


@pytest.mark.parametrize("bad", ["avx9000", "v5", "avx2;rm -rf /"])
def test_a_bad_environment_value_is_a_clear_error(bad) -> None:
    code = """
import json, omnismc
base = omnismc.paper_scenario("smc", t_end=0.05)
try:
    omnismc.simulate_batch([base.replace(seed=i) for i in range(8)])
    print(json.dumps({"raised": None}))
except omnismc.ParameterError as e:
    print(json.dumps({"raised": e.field, "message": str(e)}))
"""
    out = in_subprocess(bad, code)
    assert out["raised"] == "OMNISMC_LANES_ISA", out
    assert "avx2" in out["message"] and bad in out["message"]
