"""The sliding-mode family from Python: every preset by name tracks the paper's nominal circle,
its internal state is named in the result, a composition is a dict, refusals name the field's
path, the command line runs a preset, and tune searches the family's gains by their paths."""

from __future__ import annotations

import io
from contextlib import redirect_stdout
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import omnismc
from omnismc import ParameterError, paper_scenario

#: The family's presets and the internal state each keeps (``scenario.adaptation_names``).
FAMILY: Dict[str, List[str]] = {
    "super_twisting": ["twist_v"],
    "integral_smc": ["integral"],
    "terminal_smc": [],
    "nonsingular_terminal_smc": [],
    "fast_terminal_smc": [],
    "exponential_reaching_smc": [],
    "power_rate_smc": [],
    "eso_smc": ["eso_z1", "eso_z2"],
    "adaptive_gain_smc": ["eta"],
}


def test_the_family_presets_are_controller_names() -> None:
    names = omnismc.controller_names()
    assert set(FAMILY) <= set(names) and len(names) == len(set(names)) == 4 + len(FAMILY)
    from omnismc.plotting import LABELS

    assert set(names) <= set(LABELS)  # every preset has a label in figures


@pytest.mark.parametrize("name", list(FAMILY))
def test_each_preset_tracks_the_nominal_circle_and_names_its_state(name: str) -> None:
    r = omnismc.simulate(paper_scenario(name))
    assert r.failure is None and np.isfinite(r.state).all()
    assert r.metrics.steady_state_error <= 1e-4, r.metrics.steady_state_error
    # And finite on a plant 30 % heavier (mass and body inertia) than its model.
    table1 = paper_scenario().params
    heavy = {"mass": 1.3 * table1["mass"], "body_inertia": 1.3 * table1["body_inertia"]}
    h = omnismc.simulate(paper_scenario(name, plant_params=heavy))
    assert h.failure is None and np.isfinite(h.state).all() and np.isfinite(h.weights).all()
    state = FAMILY[name]
    assert r.scenario.adaptation_names == state
    if not state:
        assert r.weights.shape == (len(r.t), 0)
        return
    assert r.weights.shape == (len(r.t), len(state), 3)
    assert np.isfinite(r.weights).all() and np.abs(r.weights).max() > 0
    units = r.units
    for i, vector in enumerate(state):
        for axis in range(3):
            column = f"{vector}[{axis}]"
            assert column in r.columns
            assert np.array_equal(r[column], r.weights[:, i, axis])
            assert units[column] and ("rad" in units[column]) == (axis == 2), (column, units[column])
    assert not any(c[0] in "WVZ" and c[1:].isdigit() for c in r.columns)


def test_the_eso_estimates_the_model_error_of_a_heavier_plant() -> None:
    """The ESO's z₁ follows the measured velocity and z₂ is the lumped disturbance: on a plant
    30 % heavier than its model it is away from zero, and the run still tracks."""
    heavy = {"mass": 1.3 * paper_scenario().params["mass"]}
    r = omnismc.simulate(paper_scenario("eso_smc", plant_params=heavy))
    steady = r.t >= 2.0
    velocity = r.state[steady, 3:]
    assert np.abs(r["eso_z1[0]"][steady] - velocity[:, 0]).max() < 1e-2 * np.abs(velocity[:, 0]).max()
    assert np.abs(r.weights[steady, 1, :2]).max() > 1e-3
    assert r.metrics.steady_state_error <= 1e-4


def test_a_composition_is_a_dict_of_parts() -> None:
    controller = {
        "sliding_mode": {
            "surface": {"integral": {"lambda": [25, 25, 58], "k_i": [100, 100, 400], "integral_bound": [0.01] * 3}},
            "reaching": {"super_twisting": {"k1": [70] * 3, "k2": [2000] * 3, "integrator_bound": [50] * 3}},
            "estimator": {"eso": {"bandwidth": [200] * 3}},
        }
    }
    s = paper_scenario(controller, t_end=3.0)
    assert s.adaptation_names == ["integral", "twist_v", "eso_z1", "eso_z2"]
    r = omnismc.simulate(s)
    assert r.weights.shape[1:] == (4, 3) and r.metrics.steady_state_error <= 1e-4
    # A part replaced by the override rules; the others kept.
    t = s.replace(controller={"sliding_mode": {"estimator": "nominal"}})
    assert t.adaptation_names == ["integral", "twist_v"]
    assert t.to_dict()["controller"]["sliding_mode"]["surface"] == s.to_dict()["controller"]["sliding_mode"]["surface"]
    # And a dict round trip, a pickle and TOML give it back.
    import pickle

    assert omnismc.Scenario.from_dict(s.to_dict()) == s == pickle.loads(pickle.dumps(s))
    assert omnismc.Scenario.from_toml(s.to_toml()) == s


@pytest.mark.parametrize(
    "controller, overrides, field",
    [
        (
            {"sliding_mode": {"surface": {"terminal": {"beta": [1, 1, 1], "power": 1.5, "region": 1e-3}}}},
            {},
            "controller.sliding_mode.surface.terminal.power",
        ),
        (
            {"sliding_mode": {"reaching": {"power_rate": {"k": [60, 60, 60], "alpha": 1.0}}}},
            {},
            "controller.sliding_mode.reaching.power_rate.alpha",
        ),
        (
            {"sliding_mode": {"estimator": {"eso": {"bandwith": [1, 1, 1]}}}},
            {},
            "controller.sliding_mode.estimator.eso.bandwith",
        ),
        ("eso_smc", {"control_period": 1e-2, "dt": 1e-3}, "controller.sliding_mode.estimator.eso.bandwidth[0]"),
        ("super_twisting", {"surface": {"eta": [30, 20, 20]}}, "surface.eta[0]"),
        ("super_twistin", {}, "controller"),
    ],
)
def test_a_refusal_names_the_fields_path(controller: Any, overrides: Dict[str, Any], field: str) -> None:
    with pytest.raises(ParameterError) as e:
        paper_scenario(controller, **overrides)
    assert e.value.field == field, str(e.value)
    assert field in str(e.value) and e.value.expected


def _cli(*argv: str) -> str:
    from omnismc.__main__ import _parser

    args = _parser().parse_args(list(argv))
    out = io.StringIO()
    with redirect_stdout(out):
        assert args.func(args) in (0, None)
    return out.getvalue()


def test_the_cli_runs_a_preset(tmp_path: Path) -> None:
    csv = tmp_path / "st.csv"
    text = _cli("run", "--controller", "super_twisting", "--csv", str(csv), "--quiet")
    assert "controller=super_twisting" in text and "steady_state_error" in text
    header = csv.read_text().splitlines()[1].split(",")
    assert {"twist_v[0]", "twist_v[1]", "twist_v[2]"} <= set(header)
    # In place of a file's controller too.
    file = tmp_path / "short.toml"
    file.write_text('t_end = 0.5\ncontroller = "smc"\n')
    assert "controller=eso_smc" in _cli("run", str(file), "--controller", "eso_smc", "--quiet")
    with pytest.raises(ParameterError) as e:
        _cli("run", "--quiet")
    assert e.value.field == "file"
    with pytest.raises(ParameterError) as e:
        _cli("run", "--controller", "pid", "--quiet")
    assert e.value.field == "controller" and "super_twisting" in e.value.expected


def test_gain_space_spans_each_controllers_gains_by_their_paths() -> None:
    from omnismc.tuning import gain_space

    space = gain_space(paper_scenario("integral_smc"), spread=2.0)
    assert list(space) == [
        f"controller.sliding_mode.{p}"
        for p in (
            "surface.integral.lambda",
            "surface.integral.k_i",
            "surface.integral.integral_bound",
            "reaching.constant.eta",
        )
    ]
    assert space["controller.sliding_mode.surface.integral.k_i"] == [(50, 200), (50, 200), (200, 800)]
    # The adaptive gain's decay of 0 has no scale: left out. ESO: its bandwidth.
    assert "controller.sliding_mode.estimator.adaptive_gain.decay" in paper_scenario("adaptive_gain_smc").gain_paths
    assert "controller.sliding_mode.estimator.eso.bandwidth" in gain_space(paper_scenario("eso_smc"))
    assert list(gain_space(paper_scenario("smc"))) == ["surface.lambda", "surface.eta"]
    assert "controller.asmc_rbf.learning_rate" in gain_space(paper_scenario("asmc_rbf"))
    for bad in (1.0, 0.5, float("nan"), "4"):
        with pytest.raises(ParameterError) as e:
            gain_space(paper_scenario("smc"), spread=bad)  # type: ignore[arg-type]
        assert e.value.field == "spread"


def test_tune_searches_a_family_presets_gains_by_their_paths() -> None:
    base = paper_scenario("integral_smc", t_end=1.5, metrics={"steady_state_from": 1.0})
    r = omnismc.tune(
        base,
        {
            "controller.sliding_mode.surface.integral.k_i": [(20, 400), (20, 400), (50, 800)],
            "controller.sliding_mode.reaching.constant.eta": (5, 60),
        },
        {"mass": 0.3, "wheel_friction": 0.3},
        n_plants=4,
        seed=5,
        max_evaluations=32,
        popsize=4,
        progress=False,
    )
    # Measured: 2.4e-4 → 1.1e-5 m on the tuning plants (the preset's integral still settling at
    # 1 s), 2.6e-4 → 9.5e-6 m on the held-out ones.
    assert r.train <= r.baseline_train and r.test < r.baseline_test
    k_i = r.best.controller["sliding_mode"]["surface"]["integral"]["k_i"]
    assert k_i == r.settings["controller.sliding_mode.surface.integral.k_i"]
    assert 20 <= k_i[0] <= 400 and 50 <= k_i[2] <= 800
    assert r.parameters[:3] == [f"controller.sliding_mode.surface.integral.k_i[{i}]" for i in range(3)]
    # A path of another part is refused, naming it and listing the tunable ones.
    with pytest.raises(ParameterError) as e:
        omnismc.tune(base, {"controller.sliding_mode.surface.linear.lambda": (5, 50)}, n_plants=2, progress=False)
    assert e.value.field.startswith("space.") and "k_i" in str(e.value)
    # The scenario's surface is not the family's: not offered, and refused naming the family's.
    assert "surface.lambda," not in str(e.value).replace("integral.lambda,", "")
    with pytest.raises(ParameterError) as e:
        omnismc.tune(base, {"surface.lambda": (5, 50)}, n_plants=2, progress=False)
    assert "controller.sliding_mode.surface" in str(e.value)


@pytest.mark.parametrize(("name", "state_len"), [("super_twisting", 3), ("integral_smc", 3), ("eso_smc", 6)])
def test_the_firmware_loop_and_the_exports_take_a_family_scenario(name: str, state_len: int) -> None:
    """The processor-in-the-loop's host side runs the family as kind 3 (sliding_mode) with the
    composition's internal state; the exports write its composition (they refused it before)."""
    import struct

    from omnismc._core import _FirmwareLoop
    from omnismc.export import export_c, export_rust

    s = paper_scenario(name, t_end=0.1)
    host = _FirmwareLoop(s)
    assert (host.kind, host.adaptation_len) == (3, state_len)
    outputs = set()
    for _ in range(20):
        u, status = host.host_update(host.sample())
        assert status == 0 and all(np.isfinite(struct.unpack("<3f", u)))
        outputs.add(u)
        host.step(u)
    assert len(outputs) == 20
    assert "Result<SlidingMode<T>, Error>" in export_rust(s)
    assert "omnismc_settings_sliding_mode(void)" in export_c(s)


@pytest.mark.parametrize("name", ["super_twisting", "eso_smc", "adaptive_gain_smc", "terminal_smc"])
def test_tune_over_a_presets_gain_space_improves_it_within_a_small_budget(name: str) -> None:
    """Four evaluations a parameter (24 to 72). Measured p95 steady-state errors, tuned against
    the preset on the held-out plants: super-twisting 9.7e-8 vs 2.1e-7 m, ESO 9.9e-7 vs 3.6e-6 m,
    adaptive gain 7.5e-6 vs 1.3e-5 m, terminal 4.0e-6 vs 5.3e-6 m."""
    from omnismc.tuning import gain_space

    base = paper_scenario(name, t_end=1.5, metrics={"steady_state_from": 1.0})
    space = gain_space(base, 2.0)
    n = sum(len(v) for v in space.values())
    r = omnismc.tune(
        base, space, {"mass": 0.3, "wheel_friction": 0.3}, 4, seed=1, max_evaluations=4 * n, popsize=2, progress=False
    )
    assert r.evaluations == 4 * n and r.parameters[0].startswith("controller.sliding_mode.")
    assert r.train <= r.baseline_train and r.test <= r.baseline_test, (
        r.train,
        r.baseline_train,
        r.test,
        r.baseline_test,
    )
