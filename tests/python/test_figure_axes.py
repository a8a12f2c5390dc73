"""``r.plot(ax=...)`` takes the array ``plt.subplots`` returns: one panel in each Axes, any
shape, flattened; a wrong count refused naming ``ax`` (issue 36)."""

from typing import Any

import numpy as np
import pytest

import omnismc

matplotlib = pytest.importorskip("matplotlib")
import matplotlib.pyplot as plt  # noqa: E402

from omnismc import plotting  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def run() -> omnismc.SimResult:
    return omnismc.simulate(omnismc.paper_scenario("asmc_rbf", t_end=0.3, metrics={"steady_state_from": 0.1}))


@pytest.mark.parametrize("shape", [(2, 3), (6, 1), (1, 6)])
def test_the_array_of_plt_subplots_gets_one_panel_in_each_axes(run: Any, shape: Any) -> None:
    fig, axs = plt.subplots(*shape, figsize=(10, 8))
    assert run.plot(ax=axs) is fig
    flat = list(np.ravel(axs))
    # The six panels of the default: path, |e| in m and in rad, the inputs, S in m/s and in rad/s.
    assert len(fig.axes) == 6  # no Axes added, none removed: the user's grid is kept
    assert flat[0].get_xlabel() == "x (m)" and flat[0].get_aspect() == 1.0  # the path first
    labels = [a.get_ylabel() for a in flat[1:]]
    groups = ["|error|", "|error|", "wheel input torque u", "sliding variable S", "sliding variable S"]
    assert [lab.split(" (")[0] for lab in labels] == groups, labels
    assert all(a.get_xlabel() == "t (s)" for a in flat[1:])  # each panel says its time axis
    assert all(a.get_lines() for a in flat)
    assert "ASMC-RBF" in fig._suptitle.get_text()


def test_a_list_of_axes_and_one_axes_for_one_signal(run: Any) -> None:
    fig, (a, b) = plt.subplots(1, 2)
    assert run.plot(["e_x", "u2"], ax=[a, b]) is fig
    assert b.get_ylabel().startswith("wheel input") and [ln.get_label() for ln in b.get_lines()] == ["u2"]
    one, axs = plt.subplots(1, 1, squeeze=False)
    assert run.plot(["u1"], ax=axs) is one and axs[0, 0].get_lines()


def test_compare_takes_the_array_too(run: Any) -> None:
    other = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
    fig, axs = plt.subplots(1, 3)
    assert plotting.compare([run, other], signals=["path", "e_x", "u1"], ax=axs) is fig
    assert all(len(a.get_lines()) >= 2 for a in axs)


@pytest.mark.parametrize("shape", [(2, 2), (1, 3)])
def test_a_wrong_count_is_refused_naming_ax_before_drawing(run: Any, shape: Any) -> None:
    fig, axs = plt.subplots(*shape)
    with pytest.raises(omnismc.ParameterError) as e:
        run.plot(ax=axs)
    n = shape[0] * shape[1]
    assert e.value.field == "ax"
    shown = f"{n} Axes ({shape[0]} × {shape[1]})" if shape[0] > 1 else f"{n} Axes"
    assert str(e.value).startswith(f"invalid ax = {shown}: expected 6 Axes, one per panel (path, error in m, ")
    assert not any(a.get_lines() or a.get_ylabel() for a in np.ravel(axs))


def test_an_array_holding_something_else_is_refused(run: Any) -> None:
    fig, axs = plt.subplots(1, 2)
    with pytest.raises(omnismc.ParameterError) as e:
        run.plot(["error", "u1"], ax=[axs[0], "right"])
    assert e.value.field == "ax"


def test_one_axes_given_for_two_panels_is_refused(run: Any) -> None:
    # [ax] * 6 drew the six panels over each other in one Axes, their labels overwritten.
    fig, axs = plt.subplots(1, 5)
    with pytest.raises(omnismc.ParameterError) as e:
        run.plot(ax=[*axs, axs[2]])
    assert e.value.field == "ax"
    assert "the same Axes for panels 3 and 6 (error in rad, sliding in rad/s)" in str(e.value)
    assert not any(a.get_lines() or a.get_ylabel() for a in axs)
