"""Refusals that say what is wrong, before any work: a float given for a whole number shown as the
float it is, an overflowing gain named where it was given, masked arrays refused where an array
enters the core, the figures' ``ax=``/``fig=``, the animation's rates, dpi and file checked
before drawing, a batch's precision checked with a Python controller too, and a pose in
millimetres refused."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable, Dict

import numpy as np
import pytest

import omnismc
from omnismc import drawing

matplotlib = pytest.importorskip("matplotlib")
import matplotlib.pyplot as plt  # noqa: E402

from omnismc import plotting  # noqa: E402

SHORT = dict(t_end=0.3, metrics={"steady_state_from": 0.1})


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def runs() -> Dict[str, omnismc.SimResult]:
    return {c: omnismc.simulate(omnismc.paper_scenario(c, **SHORT)) for c in ("asmc_rbf", "smc")}


def _no_drawing(monkeypatch: pytest.MonkeyPatch) -> None:
    """Makes any drawing of an animation fail the test: a refusal must come before it."""
    from omnismc import _animation

    def drawn(*_: Any, **__: Any) -> Any:
        raise AssertionError("the animation was drawn before the refusal")

    monkeypatch.setattr(_animation, "_animation", drawn)


# 1. A float where a whole number is expected: shown as given, called a float.


@pytest.mark.parametrize(
    "make",
    [
        lambda: omnismc.paper_scenario(record_every=2.0),
        lambda: omnismc.Scenario.from_toml("record_every = 2.0\n"),
        lambda: omnismc.paper_scenario(seed=np.float64(3.0)),
    ],
)
def test_a_float_for_a_whole_number_is_shown_as_the_float_given(make: Callable[[], Any]) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        make()
    text = str(e.value)
    assert e.value.field in ("record_every", "seed"), text
    assert f"{e.value.field} = {float(e.value.value)!r}:" in text, text  # 2.0, not 2
    assert "an integer, not a float" in text, text
    assert e.value.expected.startswith("a whole number in ["), text


def test_an_integer_out_of_range_is_still_shown_as_an_integer() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario(record_every=0)
    assert str(e.value).startswith("invalid record_every = 0: ") and "float" not in str(e.value)


# 2. An overflowing surface gain, named under surface.


@pytest.mark.parametrize("controller", ["asmc_rbf", "smc", "smc_no_model"])
@pytest.mark.parametrize("gain,index", [("lambda", 0), ("eta", 2)])
def test_an_overflowing_surface_gain_is_named_where_it_was_given(controller: str, gain: str, index: int) -> None:
    values = [1.0, 1.0, 1.0]
    values[index] = 1e308
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario(controller, surface={gain: values})
    assert e.value.field == f"surface.{gain}[{index}]", str(e.value)
    assert e.value.value == 1e308


# 3. Masked arrays: refused where an array enters the core, naming the argument.

MASKED = [
    np.ma.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0], mask=[0, 1, 0, 0, 0, 0]),
    np.ma.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0]),  # no entry masked: refused too (documented)
]


@pytest.mark.parametrize("state", MASKED)
def test_a_masked_state_is_refused_naming_it(state: Any) -> None:
    plant = omnismc.Plant()
    calls = {
        "state": [
            lambda: plant.derivative(state, [0.0, 0.0, 0.0]),
            lambda: plant.wheel_speeds(state),
            lambda: plant.integrate(state, [0.0, 0.0, 0.0], 1e-3, 2),
        ],
        "initial_state": [lambda: omnismc.paper_scenario(initial_state=state)],
        "u": [lambda: plant.derivative([0.0] * 6, state[:3])],
    }
    for field, fs in calls.items():
        for f in fs:
            with pytest.raises(omnismc.ParameterError) as e:
                f()
            assert e.value.field == field, str(e.value)
            assert "masked array" in str(e.value) and "filled" in e.value.expected, str(e.value)
    # The same values unmasked are taken.
    plant.derivative(np.asarray(state), [0.0, 0.0, 0.0])


def test_a_masked_controller_output_is_refused_naming_it() -> None:
    def controller(t: float, state: Any, reference: Any) -> Any:
        return np.ma.array([1.0, 2.0, 3.0], mask=[0, 0, t > 0.01])

    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(omnismc.paper_scenario(**SHORT), controller=controller)
    assert e.value.field == "controller output" and "masked" in str(e.value), str(e.value)


def test_a_masked_gym_action_is_refused_naming_it() -> None:
    pytest.importorskip("gymnasium")
    from omnismc.envs import OmniTrackEnv

    env = OmniTrackEnv(omnismc.paper_scenario("smc", **SHORT))
    env.reset(seed=0)
    for action in (np.ma.array([0.1, 0.2, 0.3], mask=[0, 1, 0]), np.ma.array([0.1, 0.2, 0.3])):
        with pytest.raises(omnismc.ParameterError) as e:
            env.step(action)
        assert e.value.field == "action" and "masked" in str(e.value), str(e.value)
    env.step(np.array([0.1, 0.2, 0.3]))


def test_a_masked_segment_input_is_refused_naming_it() -> None:
    plant = omnismc.Plant()
    starts = np.ma.zeros((1, 6))
    with pytest.raises(omnismc.ParameterError) as e:
        plant.simulate_segments(starts, np.zeros((3, 3)), np.array([0.0, 0.01, 0.02]), [0], [2])
    assert e.value.field == "starts" and "masked" in str(e.value), str(e.value)


# 4. ax= and fig=: a matplotlib Axes (x-y), a Figure, checked up front.


def _plots(runs: Dict[str, omnismc.SimResult]) -> Dict[str, Callable[..., Any]]:
    r = runs["asmc_rbf"]
    return {
        "plot_result": lambda **kw: plotting.plot_result(r, **kw),
        "SimResult.plot": lambda **kw: r.plot(**kw),
        "SimResult.plot (one panel)": lambda **kw: r.plot(["path"], **kw),
        "compare": lambda **kw: plotting.compare(list(runs.values()), **kw),
        "plot_states": lambda **kw: plotting.plot_states(runs, **kw),
        "plot_path": lambda **kw: plotting.plot_path(runs, **kw),
        "plot_path_zoom": lambda **kw: plotting.plot_path_zoom(runs, at=0.2, **kw),
        "plot_noise": lambda **kw: plotting.plot_noise(runs, **kw),
        # The Axes is checked before the report is read.
        "plot_mismatch": lambda **kw: plotting.plot_mismatch(None, **kw),  # type: ignore[arg-type]
        "plot_monte_carlo": lambda **kw: plotting.plot_monte_carlo(None, **kw),  # type: ignore[arg-type]
        "plot_firmware": lambda **kw: plotting.plot_firmware(None, **kw),  # type: ignore[arg-type]
        "plot_tuning": lambda **kw: plotting.plot_tuning(None, **kw),  # type: ignore[arg-type]
        "animate": lambda **kw: plotting.animate(r, **kw),
    }


@pytest.mark.parametrize("bad", ["ax", 3, object()])
def test_a_wrong_ax_is_refused_naming_it_in_every_plotting_function(runs: Any, bad: Any) -> None:
    for name, call in _plots(runs).items():
        with pytest.raises(omnismc.ParameterError) as e:
            call(ax=bad)
        assert e.value.field == "ax" and "matplotlib Axes" in e.value.expected, (name, str(e.value))


def test_a_polar_or_3d_axes_is_refused_as_the_wrong_kind(runs: Any) -> None:
    fig = plt.figure()
    for projection in ("polar", "3d"):
        ax = fig.add_subplot(projection=projection)
        for name, call in _plots(runs).items():
            with pytest.raises(omnismc.ParameterError) as e:
                call(ax=ax)
            assert e.value.field == "ax" and projection in e.value.expected, (name, str(e.value))


def test_a_wrong_fig_is_refused_naming_it(runs: Any) -> None:
    for call in (
        lambda: plotting.plot_result(runs["smc"], fig="figure"),
        lambda: plotting.plot_states(runs, fig=plt.gca()),
    ):
        with pytest.raises(omnismc.ParameterError) as e:
            call()
        assert e.value.field == "fig" and "Figure" in e.value.expected, str(e.value)


def test_the_robot_drawing_checks_its_axes() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        drawing.RobotDrawing("ax", np.zeros((3, 2)), 0.15, 0.05)
    assert e.value.field == "ax"


# 5. The animation's fps, speed and dpi: checked before any frame or drawing.


@pytest.mark.parametrize(
    "kw,field",
    [
        ({"fps": 1e300}, "fps"),
        ({"fps": 1e308, "speed": 1e-308}, "fps"),
        ({"speed": 1e-300}, "speed"),
        ({"dpi": 1e6}, "dpi"),
        ({"dpi": 5000}, "dpi"),  # a hostile pass's 3 frames ran over 100 s at 6.6 GB
        ({"dpi": math.nan}, "dpi"),
        ({"dpi": 0}, "dpi"),
        ({"dpi": "80"}, "dpi"),
    ],
)
def test_rates_and_dpi_are_refused_before_any_frame(
    runs: Any, kw: Dict[str, Any], field: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    _no_drawing(monkeypatch)
    with pytest.raises(omnismc.ParameterError) as e:
        runs["smc"].animate(**kw)
    assert e.value.field == field, str(e.value)
    if field != "dpi":  # the frame times are counted, not made, before they are refused
        with pytest.raises(omnismc.ParameterError) as e:
            plotting.frame_times(runs["smc"], kw.get("speed", 1.0), kw.get("fps", 30.0))
        assert e.value.field == field, str(e.value)


def test_a_dpi_whose_frames_do_not_fit_in_memory_is_refused_naming_dpi(
    runs: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _no_drawing(monkeypatch)
    out = tmp_path / "a.gif"
    # 1 200 dpi (the most taken): 6 600 pixels a side, 174 MB a frame, every frame kept by the GIF
    # writer, against a process allowed 100 MB.
    import omnismc._sampling

    monkeypatch.setattr(omnismc._sampling, "_memory_limit", lambda: 100 * 2**20)
    with pytest.raises(omnismc.ParameterError) as e:
        runs["smc"].animate(out, dpi=1200)
    assert e.value.field == "dpi" and "GB" in str(e.value), str(e.value)
    assert not out.exists() and list(tmp_path.iterdir()) == []


# 6. The output file: checked before drawing; an int is not a path.


def test_an_animation_onto_a_directory_is_refused_before_drawing(
    runs: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _no_drawing(monkeypatch)
    folder = tmp_path / "out.gif"
    folder.mkdir()
    for path, words in ((folder, "not a directory"), (tmp_path / "missing" / "a.gif", "exists")):
        with pytest.raises(omnismc.ParameterError) as e:
            runs["smc"].animate(path, fps=5)
        assert e.value.field == "path" and words in e.value.expected, str(e.value)
    assert folder.is_dir() and list(folder.iterdir()) == []


@pytest.mark.parametrize("bad", [3, b"a.gif", "", None])
def test_an_int_or_bytes_path_is_refused_by_every_function_that_writes(runs: Any, bad: Any) -> None:
    # The folder is checked first, before the report is read.
    calls = [("out", lambda out, fn=fn: fn(None, out)) for fn in _writers()]
    if bad is not None:
        calls.append(("path", lambda out: runs["smc"].animate(out)))
    for field, call in calls:
        with pytest.raises(omnismc.ParameterError) as e:
            call(bad)
        assert e.value.field == field and "file path" in e.value.expected, str(e.value)


def _writers() -> list:
    return [plotting.write_figures, plotting.write_robustness_figures, plotting.write_firmware_figure]


def test_the_figures_folder_is_not_a_file_and_the_format_is_a_parameter_error(tmp_path: Path) -> None:
    f = tmp_path / "file.txt"
    f.write_text("x")
    for write in _writers():
        with pytest.raises(omnismc.ParameterError) as e:
            write(None, f)
        assert e.value.field == "out" and "directory" in e.value.expected
        with pytest.raises(omnismc.ParameterError) as e:
            write(None, tmp_path, "jpeg")
        assert e.value.field == "fmt" and "png" in e.value.expected
    assert f.read_text() == "x"


# 7. A batch's settings: refused with a Python controller as without one.


def test_a_batch_with_a_python_controller_refuses_a_bogus_precision() -> None:
    s = omnismc.paper_scenario(**SHORT)
    calls = 0

    def controller(t: float, state: Any, reference: Any) -> Any:
        nonlocal calls
        calls += 1
        return [0.0, 0.0, 0.0]

    for kw, field in (
        ({"precision": "bogus"}, "precision"),
        ({"lanes_isa": "zzz"}, "lanes_isa"),
        ({"threads": 0}, "threads"),
    ):
        for user in (controller, None):
            with pytest.raises(omnismc.ParameterError) as e:
                omnismc.simulate_batch([s], controller=user, **kw)
            assert e.value.field == field, str(e.value)
    assert calls == 0  # refused before any run
    # f32 with a Python controller is refused too: it would run one by one in f64.
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate_batch([s], controller=controller, precision="f32", trace=False)
    assert e.value.field == "precision" and calls == 0
    omnismc.simulate_batch([s], controller=controller, precision="exact", trace=False)
    assert calls > 0


# 8. A pose: three finite numbers, in metres, near what is drawn.


def test_a_pose_in_millimetres_or_not_finite_is_refused_naming_pose() -> None:
    fig = plt.figure()
    path = np.column_stack([np.cos(np.linspace(0, 6.3, 50)), np.sin(np.linspace(0, 6.3, 50))])
    robot = drawing.RobotDrawing(fig.add_subplot(), path, 0.15, 0.05)
    robot.update([1.0, 0.0, 0.5])  # metres: drawn
    for pose, words in (([1000.0, 0.0, 0.5], "millimetres"), ([1.0, 0.0, math.nan], "finite"), ([1.0, 0.0], "three")):
        with pytest.raises(omnismc.ParameterError) as e:
            robot.update(pose)
        assert e.value.field == "pose" and words in e.value.expected, str(e.value)
    for pose in ([math.inf, 0.0, 0.0], [0.0, 0.0, True], "abc"):
        with pytest.raises(omnismc.ParameterError) as e:
            drawing.wheel_positions(pose, 0.15)  # type: ignore[arg-type]
        assert e.value.field == "pose"
    with pytest.raises(omnismc.ParameterError) as e:
        drawing.wheel_positions([0.0, 0.0, 0.0], -0.15)
    assert e.value.field == "wheel_distance"
    assert np.isfinite(drawing.wheel_positions([300.0, 0.0, 0.0], 0.15)).all()  # nothing to compare it to


def test_a_renderer_frame_of_a_pose_far_off_its_path_is_refused() -> None:
    renderer = drawing.FrameRenderer(np.array([[0.0, 0.0], [0.5, 0.0]]), 0.15, 0.05, width=64, height=64)
    assert renderer([0.25, 0.0, 0.0]).shape == (64, 64, 3)
    with pytest.raises(omnismc.ParameterError) as e:
        renderer([250.0, 0.0, 0.0])
    assert e.value.field == "pose" and "metres" in e.value.expected


@pytest.mark.parametrize("signals", [None, 5, ["path", 3]])
def test_plot_signals_must_be_names(signals) -> None:
    pytest.importorskip("matplotlib")
    r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.01))
    with pytest.raises(omnismc.ParameterError) as e:
        r.plot(signals=signals)
    assert e.value.field == "signals"


@pytest.mark.parametrize("times", [np.zeros((2, 2)), "abc", [0.0, "x"], 5.0])
def test_a_stepper_reference_path_names_times(times) -> None:
    st = omnismc._core.Stepper(omnismc.paper_scenario("smc", t_end=0.01))
    with pytest.raises(omnismc.ParameterError) as e:
        st.reference_path(times)
    assert e.value.field.startswith("times")
