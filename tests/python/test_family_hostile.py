"""A hostile user's pass over the sliding-mode family (issue 35) from Python: each refusal names the
setting and the value that is wrong, before any work (an axis's own bound, a table rather than a NaN it
never held, a setting that rounds out of its interval in f32, a spread whose bounds overflow)."""

import math
import sys

import pytest

import omnismc
from omnismc import ParameterError, paper_scenario
from omnismc.tuning import gain_space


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
