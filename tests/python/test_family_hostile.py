"""A hostile user's pass over the sliding-mode family (issue 35) from Python: each refusal names the
setting and the value that is wrong, before any work (an axis's own bound, a table rather than a NaN it
never held, a setting that rounds out of its interval in f32, a spread whose bounds overflow)."""

import math
import sys

import pytest

import omnismc
from omnismc import ParameterError, paper_scenario
from omnismc.tuning import gain_space


def _adaptive(eta_min, eta_max):
    return {
        "sliding_mode": {
            "estimator": {
                "adaptive_gain": {
                    "gamma": [1, 1, 1],
                    "decay": [0, 0, 0],
                    "band": 1e-3,
                    "eta_min": eta_min,
                    "eta_max": eta_max,
                }
            }
        }
    }


def test_inverted_adaptive_gain_bounds_name_the_axis_and_its_value() -> None:
    # Only the third axis is inverted, and its eta_max (10) is not the smallest (5).
    with pytest.raises(ParameterError) as e:
        paper_scenario(_adaptive([1, 1, 20], [5, 5, 10]))
    assert e.value.field == "controller.sliding_mode.estimator.adaptive_gain.eta_max[2]"
    assert e.value.value == 10.0
    assert "eta_min" in e.value.expected


def test_an_adaptive_gain_without_a_law_it_adapts_shows_no_nan() -> None:
    c = _adaptive([1, 1, 1], [2, 2, 2])
    c["sliding_mode"]["reaching"] = {"power_rate": {"k": [60, 60, 60], "alpha": 0.5}}
    with pytest.raises(ParameterError) as e:
        paper_scenario(c)
    assert e.value.field == "controller.sliding_mode.estimator.adaptive_gain"
    assert "constant or exponential reaching law" in e.value.expected
    assert "nan" not in str(e.value) and not (isinstance(e.value.value, float) and math.isnan(e.value.value))


def test_a_power_that_rounds_to_its_bound_in_f32_is_named_by_the_f32_refusal() -> None:
    terminal = {"terminal": {"beta": [12.5, 12.5, 29.0], "power": 1 - 1e-10, "region": 1e-3}}
    s = paper_scenario({"sliding_mode": {"surface": terminal}}, t_end=0.05)
    with pytest.raises(ParameterError) as e:
        omnismc.simulate_batch([s], precision="f32")
    assert e.value.field == "precision"
    assert "surface.terminal.power = 1" in str(e.value) and "(0, 1)" in str(e.value)


def test_the_esos_refusal_at_its_period_says_what_the_euler_step_does() -> None:
    eso = {"sliding_mode": {"estimator": {"eso": {"bandwidth": [200, 1000, 200]}}}}
    with pytest.raises(ParameterError) as e:
        paper_scenario(eso, control_period=1e-3, dt=1e-4)
    assert e.value.field == "controller.sliding_mode.estimator.eso.bandwidth[1]"
    assert e.value.value == 1000.0
    assert "alternates in sign" in e.value.expected and "2/control_period" in e.value.expected
    # Just below 1/period it is accepted.
    eso["sliding_mode"]["estimator"]["eso"]["bandwidth"] = [200, 999, 200]
    paper_scenario(eso, control_period=1e-3, dt=1e-4)


@pytest.mark.parametrize(("spread", "first"), [(1e306, "k2[0]"), (1e308, "lambda[0]")])
def test_gain_space_refuses_a_spread_whose_bounds_overflow(spread: float, first: str) -> None:
    # super_twisting's k2 = 2000: 2000 × 1e306 is no float; 25 × 1e308 neither (its lambda).
    with pytest.raises(ParameterError) as e:
        gain_space(paper_scenario("super_twisting"), spread)
    assert e.value.field == "spread" and e.value.value == spread
    assert first in str(e.value) and "beyond what a float holds" in str(e.value)


def test_gain_space_bounds_are_normal_finite_numbers_when_accepted() -> None:
    for name in omnismc.controller_names():
        for spread in (1.5, 4.0, 1e100):
            for path, bounds in gain_space(paper_scenario(name), spread).items():
                for lo, hi in bounds:
                    assert sys.float_info.min <= lo < hi < math.inf, (name, spread, path)
