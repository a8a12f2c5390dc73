"""Figures say what they show: titles built from what the scenario is (the controller, the
plant's difference from its model, the drift, the disturbance, the noise), never from its name,
which stays "nominal" when the plant changes (issue 36)."""

import gc
from typing import Any

import pytest

import omnismc

matplotlib = pytest.importorskip("matplotlib")
import matplotlib.pyplot as plt  # noqa: E402

from omnismc import plotting  # noqa: E402

SHORT = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
HEAVIER = omnismc.RobotParams().scaled(mass=1.3, wheel_friction=2.0, body_inertia=1.2)


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


def test_a_heavier_plant_is_named_by_its_difference_not_by_the_scenario_name() -> None:
    sc = omnismc.paper_scenario("smc", plant_params=HEAVIER)
    assert sc.name == "nominal"  # what the title said before
    said = plotting.describe(sc)
    assert "nominal" not in said
    assert said.startswith("SMC — plant ")
    for part in ("M +30 %", "c ×2", "I_v +20 %"):
        assert part in said, said
    assert plotting.conditions(omnismc.paper_scenario("smc")) == "plant = model"


def test_the_notebooks_heavier_robot_comparison_reads_right() -> None:
    runs = [omnismc.simulate(omnismc.paper_scenario(n, plant_params=HEAVIER, **SHORT)) for n in ("asmc_rbf", "smc")]
    fig = plotting.compare(runs, labels=["ASMC-RBF (paper)", "SMC"])
    title = fig._suptitle.get_text()
    assert title.startswith("ASMC-RBF (paper) vs SMC — plant M +30 %"), title
    assert "nominal" not in title and "c ×2" in title
    # Runs on different plants: each label says its own.
    nominal = omnismc.simulate(omnismc.paper_scenario("smc", **SHORT))
    mixed = plotting.compare([runs[1], nominal], labels=["heavy", "light"])._suptitle.get_text()
    assert "heavy (plant M +30 %" in mixed and "light (plant = model)" in mixed, mixed


@pytest.mark.parametrize(
    "name, words",
    [
        ("disturbance", ["disturbance up to", "m/s²", "Hz"]),
        ("noise", ["noise σ = 0.1 m"]),
        ("varying", ["drift M +", "over 1–3 s"]),
    ],
)
def test_disturbance_drift_and_noise_are_said(name: str, words: list) -> None:
    said = plotting.describe(omnismc.paper_scenario("asmc_rbf", name))
    assert name not in said.split(" — ")[0]
    for w in words:
        assert w in said, said


@pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")
def test_every_figure_of_a_run_uses_the_same_words() -> None:
    r = omnismc.simulate(omnismc.paper_scenario("smc", "noise", **SHORT))
    said = plotting.conditions(r.scenario)
    assert said in r.plot()._suptitle.get_text()
    anim = r.animate(fps=2)
    assert said in anim.drawing.ax.get_title()
    del anim  # not shown: let it go here, where its warning is filtered
    gc.collect()
    assert said in plotting.plot_path({"smc": r}).axes[0].get_title()
    assert said in plotting.plot_states({"smc": r})._suptitle.get_text()
    assert said in plotting.plot_noise({"smc": r}).axes[0].get_title()


@pytest.mark.parametrize("preset", sorted(set(plotting.LABELS) - {"asmc_rbf", "smc", "smc_no_model"}))
def test_the_family_presets_are_named_not_sliding_mode(preset: str) -> None:
    assert plotting.describe(omnismc.paper_scenario(preset)).startswith(plotting.LABELS[preset] + " — ")


def test_a_composition_of_the_family_names_its_parts() -> None:
    d = omnismc.paper_scenario("integral_smc").to_dict()
    d["controller"]["sliding_mode"]["reaching"] = omnismc.paper_scenario("power_rate_smc").to_dict()["controller"][
        "sliding_mode"
    ]["reaching"]
    said = plotting.controller_label(omnismc.Scenario.from_dict(d))
    assert said == "SMC (integral surface, power rate reaching, nominal model)", said
