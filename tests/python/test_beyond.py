"""Beyond the paper: the normalised ASMC-RBF, the robustness study, switching functions."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.studies.robustness import MISMATCH, robustness_study, switching_study

TRUE_PLANT = omnismc.RobotParams().scaled(**MISMATCH)


def test_paper_config_loses_tracking_under_mismatch_and_normalised_holds_it() -> None:
    paper = omnismc.simulate(omnismc.paper_scenario("asmc_rbf", plant_params=TRUE_PLANT)).metrics
    norm = omnismc.simulate(omnismc.paper_scenario("asmc_rbf_normalized", plant_params=TRUE_PLANT))
    assert paper.steady_state_error > 1e-2  # centimetres
    assert norm.metrics.steady_state_error <= 1e-4
    assert norm.metrics.settling_time <= 0.3
    # It learned: f1 moved from 0 toward the true a1 (−14.5), weights stayed in the box.
    a1 = TRUE_PLANT.coefficients()["a1"]
    assert norm.estimate[-1, 0] < 0.5 * a1
    assert np.abs(norm.weights).max() <= 100.0


def rbf(sc: omnismc.Scenario) -> dict:
    return sc.to_dict()["controller"]["asmc_rbf"]


def test_normalised_scales_are_derived_unless_given() -> None:
    sc = omnismc.paper_scenario("asmc_rbf_normalized")
    assert rbf(sc)["input_scale"] == "auto"
    assert rbf(sc)["learning_rate"] == [1000.0] * 3
    fixed = sc.replace(controller={"asmc_rbf": {"input_scale": [[1.0] * 5] * 3}})
    assert rbf(fixed)["input_scale"] == [[1.0] * 5] * 3
    # A preset name replaces the controller, settings and all; a table merges into it.
    back = sc.replace(controller="asmc_rbf")
    assert rbf(back)["learning_rate"] == [0.5] * 3 and rbf(back)["momentum"] == 0.05
    tuned = back.replace(controller={"asmc_rbf": {"momentum": 0.1}})
    assert rbf(tuned)["learning_rate"] == [0.5] * 3 and rbf(tuned)["momentum"] == 0.1
    with pytest.raises(omnismc.ParameterError) as e:
        sc.replace(controller={"asmc_rbf": {"weight_bound": -1.0}})
    assert e.value.field == "controller.asmc_rbf.weight_bound" and e.value.value == -1.0
    with pytest.raises(omnismc.ParameterError) as e:
        sc.replace(controller={"asmc_rbf": {"leakage": float("nan")}})
    assert e.value.field == "controller.asmc_rbf.leakage"


def test_robustness_study_claims_hold() -> None:
    report = robustness_study(n=16, seed=5, t_end=3.0, progress=False)
    assert report.passed, report.table()
    assert set(report.monte_carlo) == {"smc", "asmc_rbf", "asmc_rbf_normalized"}
    # Common random numbers: every controller saw the same plants.
    f = [mc.factors["mass"] for mc in report.monte_carlo.values()]
    assert all(np.array_equal(f[0], x) for x in f)


def test_boundary_layers_remove_chattering() -> None:
    rows = {(r["controller"], r["switching"], r["width"]): r for r in switching_study(t_end=2.0, widths=(0.02,))}
    sign = rows[("smc", "sign", None)]
    sat = rows[("smc", "saturation", 0.02)]
    tanh = rows[("smc", "tanh", 0.02)]
    assert sign["chattering"] > 100 * sat["chattering"]
    assert sign["chattering"] > 100 * tanh["chattering"]
    assert sat["steady_state_error"] < 1e-4


def test_cli_robustness(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", "robustness", "--n", "8", "--t-end", "3", "--quiet", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "claims" in out.stdout


def test_feasibility_refuses_warns_and_limits_hold() -> None:
    sc = omnismc.paper_scenario("asmc_rbf_normalized")
    need = omnismc.feasibility(sc)
    assert 40 < need["peak_input"] < 50  # the circle's feed-forward peaks near 46
    with pytest.raises(omnismc.ParameterError) as e:
        sc.replace(input_limit=0.9 * need["peak_input"])
    assert e.value.field == "input_limit"
    with pytest.raises(omnismc.ParameterError) as e:
        sc.replace(rate_limit=0.5 * need["peak_rate"])
    assert e.value.field == "rate_limit"
    with pytest.warns(omnismc.FeasibilityWarning):
        omnismc.simulate(sc.replace(input_limit=1.1 * need["peak_input"], t_end=0.5))
    # The mismatched plant needs about 75 (its friction doubled): at 80 the start saturates,
    # adaptation pauses while it does, and tracking is still reached.
    assert 70 < omnismc.feasibility(sc.replace(params=TRUE_PLANT))["peak_input"] < 80
    r = omnismc.simulate(sc.replace(input_limit=80.0, plant_params=TRUE_PLANT))
    assert np.abs(r.control).max() == 80.0
    assert r.metrics.steady_state_error <= 1e-4


REFERENCES = {
    "line": {"line": {"start": [0.0, 0.0, 0.0], "velocity": [0.5, 0.2, 0.1]}},
    "figure_eight": {"figure_eight": {"width": 0.4, "height": 0.3, "frequency": 0.5, "yaw_rate": 0.2}},
    "waypoints": {"waypoints": {"times": [0, 1, 2, 3], "points": [[0, 0, 0], [0.5, 0, 0.5], [0.5, 0.5, 1], [0, 0, 0]]}},
    "samples": {
        "samples": {
            "times": np.linspace(0, 3, 61),
            "values": np.stack([0.2 * np.sin(np.linspace(0, 3, 61)), np.linspace(0, 0.3, 61), np.zeros(61)], 1),
        }
    },
}


@pytest.mark.parametrize("name", list(REFERENCES))
@pytest.mark.parametrize("controller", ["smc", "asmc_rbf_normalized"])
def test_other_references_are_tracked(name: str, controller: str) -> None:
    sc = omnismc.paper_scenario(controller, reference=REFERENCES[name], t_end=3.0, metrics={"steady_state_from": 1.0})
    r = omnismc.simulate(sc)
    assert r.metrics.steady_state_error < 1e-4
    # The robot starts at rest on the reference's start pose unless told otherwise.
    np.testing.assert_allclose(r.state[0, :3], r.reference[0], atol=1e-15)
    again = omnismc.Scenario.paper().replace(**sc.to_dict())
    assert again == sc


def field_of(call) -> str:  # type: ignore[no-untyped-def]
    with pytest.raises(omnismc.ParameterError) as e:
        call()
    return e.value.field


def test_reference_errors() -> None:
    line = omnismc.paper_scenario(reference=REFERENCES["line"])
    # A typo in a nested dict names the typo; the valid keys are listed.
    with pytest.raises(omnismc.ParameterError) as e:
        line.replace(reference={"line": {"velocty": [0, 0, 0]}})
    assert e.value.field == "reference.line.velocty" and "velocity" in e.value.expected
    assert field_of(lambda: omnismc.paper_scenario(reference={"spiral": {}})) == "reference.spiral"
    assert (
        field_of(lambda: omnismc.paper_scenario(reference={"samples": {"times": [0, 2, 1], "values": [[0, 0, 0]] * 3}}))
        == "reference.samples.times"
    )
    assert (
        field_of(lambda: omnismc.paper_scenario(reference={"waypoints": {"times": [0, 1], "points": [[0, 0]] * 2}}))
        == "reference.waypoints.points[0]"
    )
    assert field_of(lambda: omnismc.paper_scenario(reference={"circle": {"radus": 0.5}})) == "reference.circle.radus"
    circle = omnismc.paper_scenario(reference={"circle": {"radius": 0.5}}).to_dict()["reference"]["circle"]
    assert circle["radius"] == 0.5 and circle["frequency"] == 1.0


def test_centres_and_widths_are_configurable() -> None:
    sc = omnismc.paper_scenario("asmc_rbf_normalized").replace(
        controller={"asmc_rbf": {"centers": [[-2, -1, 0, 1, 2]] * 5, "widths": [0.5] * 5}}
    )
    d = rbf(sc)
    assert d["centers"][0] == [-2.0, -1.0, 0.0, 1.0, 2.0] and d["widths"] == [0.5] * 5
    grid = [[float(i + j) for j in range(5)] for i in range(5)]
    assert rbf(sc.replace(controller={"asmc_rbf": {"centers": grid}}))["centers"] == grid
    assert (
        field_of(lambda: sc.replace(controller={"asmc_rbf": {"centers": [1, 2, 3]}}))
        == "controller.asmc_rbf.centers[0]"
    )
    assert (
        field_of(lambda: sc.replace(controller={"asmc_rbf": {"widths": [0.0] * 5}})) == "controller.asmc_rbf.widths[0]"
    )
    # The settings take effect: narrow neurons on a wider grid see less of the operating range
    # and learn less of the mismatch than the default net.
    narrow = omnismc.simulate(sc.replace(plant_params=TRUE_PLANT, t_end=2.0))
    default = omnismc.simulate(omnismc.paper_scenario("asmc_rbf_normalized", plant_params=TRUE_PLANT, t_end=2.0))
    assert abs(narrow.estimate[-1, 0]) < abs(default.estimate[-1, 0])


def test_the_normalised_asmc_rbf_survives_a_far_start() -> None:
    # 1 m and 0.5 rad off the circle with the actuators limited: it reaches and tracks.
    far = omnismc.paper_scenario(
        "asmc_rbf_normalized",
        initial_state=[1.3, 0.0, 0.5, 0, 0, 0],
        input_limit=68.24,
        metrics={"steady_state_from": 3.0},
    )
    r = omnismc.simulate(far)
    assert r.metrics.steady_state_error <= 1e-4 and r.metrics.settling_time < 2.5
    # Its estimates stayed physical: 0 <= f2 <= 1 (the true a2 is 0.85), f1 and f3 <= 0.
    assert (r.estimate[:, 1] >= 0).all() and (r.estimate[:, 1] <= 1).all()
    assert (r.estimate[:, [0, 2]] <= 0).all()
    # Without the range it winds up and loses the robot (what the issue measured).
    old = omnismc.simulate_metrics(far.replace(controller={"asmc_rbf": {"estimate_range": None}}))
    assert old.steady_state_error > 1e-2
    # Mismatch and the paper's nominal claims still hold.
    mismatch = omnismc.simulate_metrics(omnismc.paper_scenario("asmc_rbf_normalized", plant_params=TRUE_PLANT))
    assert mismatch.steady_state_error <= 5e-5
    nominal = omnismc.simulate_metrics(omnismc.paper_scenario("asmc_rbf_normalized"))
    assert nominal.steady_state_error <= 6.25e-5 and nominal.settling_time <= 0.3
