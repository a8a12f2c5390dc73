"""What precision="f32" holds against exact f64, over every controller preset × true plants
within ±30 % (Table 1's and seeded draws) × switching kinds: the tracking metrics move by a
number of f32 ulps of the position (the resolution of an f32 position on the 0.3 m circle,
3e-8 m), plus, under sign switching only, a part of the metric itself (the chattering amplifies
rounding). No relative bound alone holds: the nominal SMC's steady-state error, 2.5e-7 m, is
about eight ulps, and f32 moves it by +23 % (tanh 0.02) to +150 % (tanh 0.005).

The bounds are the largest measured (benches/f32_accuracy.py, ``measure``: seeds 0–3, 32 plants
each, runs of 1.5 s and 3 s) with a margin of about 2; docs/benchmarks.md ("f32 accuracy")
shows the table."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "benches" / "f32_accuracy.py"
spec = importlib.util.spec_from_file_location("f32_accuracy", BENCH)
assert spec is not None and spec.loader is not None
f32_accuracy = importlib.util.module_from_spec(spec)
sys.modules["f32_accuracy"] = f32_accuracy  # its dataclass looks its module up
spec.loader.exec_module(f32_accuracy)

#: Per switching class and metric: (ulps of the position, part of the f64 value) such that
#: |f32 − f64| <= ulps · ulp32(scale) + part · f64. Measured maxima in the comments.
BOUNDS = {
    "smooth": {
        "steady_state_error": (12, 0.0),  # 6.7 ulps
        "steady_state_rmse_x": (4, 0.0),  # 2.2 ulps
        "steady_state_rmse_y": (4, 0.0),  # 2.1 ulps
    },
    "sign": {
        "steady_state_error": (16, 0.8),  # 0.41 of the value past 16 ulps
        "steady_state_rmse_x": (16, 0.1),  # 0.032 past 16 ulps
        "steady_state_rmse_y": (16, 0.1),  # 0.051 past 16 ulps
    },
}


@pytest.fixture(scope="module")
def rows() -> list:
    # Seed 0, 12 plants a preset and switching, 1.5 s: under 10 s of one core.
    return f32_accuracy.measure(draws=12, t_end=1.5, seed=0)


def test_f32_moves_the_tracking_metrics_by_ulps_of_the_position(rows) -> None:
    assert {r.preset for r in rows} == set(f32_accuracy.omnismc.controller_names())
    moved = 0
    for r in rows:
        kind = "sign" if r.switching == "sign" else "smooth"
        for metric, (ulps, part) in BOUNDS[kind].items():
            bound = ulps * f32_accuracy.ulp32(r.scale) + part * r.f64[metric]
            gap = r.gap(metric)
            assert np.isfinite(gap).all(), (r.preset, r.switching, metric)
            worst = int(np.argmax(gap - bound))
            assert gap[worst] <= bound[worst], (
                f"{r.preset}, {r.switching}, {metric}: |Δ| {gap[worst]:.3g} m "
                f"({r.ulps(metric)[worst]:.1f} ulps) over {bound[worst]:.3g} m (f64 {r.f64[metric][worst]:.3g} m)"
            )
            moved += int((gap > 0).sum())
    # The f32 runs are f32's: most of them differ from f64's.
    assert moved > 0.8 * sum(len(r.f64[m]) for r in rows for m in BOUNDS["smooth"])


def test_no_relative_bound_holds_where_the_error_is_a_few_ulps(rows) -> None:
    # The claim this replaces ("each run within 1 % with smooth switching"): the nominal SMC
    # (Table 1's plant, the first of each row) tracks to a few ulps, and f32 moves it by more.
    smc = [r for r in rows if r.preset == "smc" and r.switching != "sign"]
    assert smc
    for r in smc:
        e, gap = r.f64["steady_state_error"][0], r.gap("steady_state_error")[0]
        assert e < 20 * f32_accuracy.ulp32(r.scale), (r.switching, e)
        assert gap > 0.01 * e, (r.switching, gap, e)
