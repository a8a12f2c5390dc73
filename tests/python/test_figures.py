"""Figures that fit matplotlib's habits: ax=/fig=, pyplot figures, signals, overlays, envelopes,
legends outside the data, one unit per axis, titles in words; and the animation."""

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any, Callable, Dict

import numpy as np
import pytest

import omnismc

matplotlib = pytest.importorskip("matplotlib")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from omnismc import plotting  # noqa: E402
from omnismc.studies.firmware import FirmwareReport, Sweep  # noqa: E402
from omnismc.studies.paper import PaperReport  # noqa: E402
from omnismc.studies.robustness import RobustnessReport  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
SHORT = dict(t_end=1.0, metrics={"steady_state_from": 0.5})


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def runs() -> Dict[str, omnismc.SimResult]:
    # Every step recorded: 10 001 rows, drawn as envelopes of BINS bins.
    return {c: omnismc.simulate(omnismc.paper_scenario(c, **SHORT), record_every=1) for c in ("asmc_rbf", "smc")}


@pytest.fixture(scope="module")
def reports(runs: Dict[str, omnismc.SimResult]) -> Dict[str, Any]:
    mc = {
        c: omnismc.monte_carlo(
            omnismc.paper_scenario(c, t_end=0.6, metrics={"steady_state_from": 0.3}),
            4,
            perturb={"mass": 0.2},
            progress=False,
        )
        for c in ("smc", "asmc_rbf")
    }
    firmware = FirmwareReport(
        sweeps=[
            Sweep("compute_delay", [0.0, 1e-3], {"smc": np.array([1e-5, 1e-4])}, {"smc": np.array([1e-4, 1e-3])}),
            Sweep("encoder_resolution", [1024, None], {"smc": np.array([1e-4, 1e-5])}, {"smc": np.array([1e-3, 1e-4])}),
        ],
        point={},
    )
    tuned = omnismc.tune(
        omnismc.paper_scenario("smc", t_end=0.6, metrics={"steady_state_from": 0.3}),
        {"surface.lambda": (5, 100)},
        {"mass": 0.2},
        n_plants=2,
        max_evaluations=20,
        popsize=10,
        progress=False,
    )
    figures = {"steady_state_error": [1e-5, 3e-5], "settling_time": [0.1, np.inf], "chattering": [1e3, 2e3]}
    figures["effort"] = [1e4, 2e4]
    one = {k: np.array(v) for k, v in figures.items()}
    benchmark = omnismc.CompareResult(
        controllers=["smc"],
        scenarios=["nominal", "noise"],
        samples={"smc": {s: {**one, "diverged": np.array([False, s == "noise"])} for s in ("nominal", "noise")}},
        seconds_per_run={"smc": {"nominal": 1e-3, "noise": 1e-3}},
        tunings={"smc": tuned},
        kept_preset={"smc": False},
    )
    return {
        "robustness": RobustnessReport(mismatch=runs, monte_carlo=mc),
        "firmware": firmware,
        "tune": tuned,
        "compare": benchmark,
    }


def _calls(runs: Dict[str, omnismc.SimResult], reports: Dict[str, Any]) -> Dict[str, Callable[..., Any]]:
    """Every plotting function of the package, called on suitable data (keyword arguments go on)."""
    pair = list(runs.items())
    return {
        "plot_result": lambda **kw: plotting.plot_result(runs["asmc_rbf"], **kw),
        "SimResult.plot": lambda **kw: runs["asmc_rbf"].plot(**kw),
        "compare": lambda **kw: plotting.compare(list(runs.values()), **kw),
        "plot_states": lambda **kw: plotting.plot_states(pair, **kw),
        "plot_errors": lambda **kw: plotting.plot_errors(runs, **kw),
        "plot_sliding": lambda **kw: plotting.plot_sliding(runs, **kw),
        "plot_path": lambda **kw: plotting.plot_path(runs, **kw),
        "plot_path_zoom": lambda **kw: plotting.plot_path_zoom(runs, at=0.8, **kw),
        "plot_noise": lambda **kw: plotting.plot_noise(runs, **kw),
        "plot_mismatch": lambda **kw: plotting.plot_mismatch(reports["robustness"], **kw),
        "plot_monte_carlo": lambda **kw: plotting.plot_monte_carlo(reports["robustness"], **kw),
        "plot_firmware": lambda **kw: plotting.plot_firmware(reports["firmware"], **kw),
        "plot_tuning": lambda **kw: plotting.plot_tuning(reports["tune"], **kw),
        "TuneResult.plot": lambda **kw: reports["tune"].plot(**kw),
        "plot_comparison": lambda **kw: plotting.plot_comparison(reports["compare"], **kw),
        "CompareResult.plot": lambda **kw: reports["compare"].plot(**kw),
    }


PLOTS = [
    "plot_result",
    "SimResult.plot",
    "compare",
    "plot_states",
    "plot_errors",
    "plot_sliding",
    "plot_path",
    "plot_path_zoom",
    "plot_noise",
    "plot_mismatch",
    "plot_monte_carlo",
    "plot_firmware",
    "plot_tuning",
    "TuneResult.plot",
    "plot_comparison",
    "CompareResult.plot",
]
#: Those that draw several panels, and so take fig= too.
PANELS = [
    "plot_result",
    "SimResult.plot",
    "compare",
    "plot_states",
    "plot_errors",
    "plot_sliding",
    "plot_noise",
    "plot_monte_carlo",
    "plot_firmware",
]


def test_every_plotting_function_is_tested_here() -> None:
    public = {n for n in plotting.__all__ if n.startswith("plot_") or n == "compare"}
    assert public <= set(PLOTS), public - set(PLOTS)


@pytest.mark.parametrize("name", PLOTS)
def test_every_plotting_function_accepts_ax_and_returns_a_figure_pyplot_knows(
    name: str, runs: Any, reports: Any
) -> None:
    before = matplotlib.get_backend()
    call = _calls(runs, reports)[name]
    # Without ax: a figure of pyplot's own (plt.show() shows it, fig.show() works).
    fig = call()
    assert isinstance(fig, Figure) and plt.fignum_exists(fig.number)
    # In the user's Axes: their figure, which pyplot knows; the panels share that Axes' place.
    mine, (left, right) = plt.subplots(1, 2, figsize=(14, 6))
    got = call(ax=right)
    assert got is mine and plt.fignum_exists(got.number)
    assert left in mine.axes and len(mine.axes) >= 2
    mine.canvas.draw()
    assert matplotlib.get_backend() == before


@pytest.mark.parametrize("name", PANELS)
def test_figures_of_several_panels_fill_a_subfigure(name: str, runs: Any, reports: Any) -> None:
    fig = plt.figure(figsize=(16, 8), layout="constrained")
    a, b = fig.subfigures(1, 2)
    got = _calls(runs, reports)[name](fig=b)
    assert got is fig and len(b.axes) >= 2 and not a.axes
    with pytest.raises(omnismc.ParameterError, match="ax or fig"):
        _calls(runs, reports)[name](fig=b, ax=b.axes[0])


def test_an_axes_outside_a_grid_is_refused_for_panels(runs: Any) -> None:
    fig = plt.figure()
    ax = fig.add_axes((0.1, 0.1, 0.8, 0.8))
    with pytest.raises(omnismc.ParameterError) as e:
        runs["smc"].plot(ax=ax)
    assert e.value.field == "ax"
    # One panel goes into any Axes.
    assert runs["smc"].plot(signals=["u1"], ax=ax) is fig and ax.get_lines()


def _ylabel_units(fig: Any) -> list:
    units = []
    for ax in fig.axes:
        label = ax.get_ylabel()
        if label:
            found = re.findall(r"\(([^()]*)\)\s*$", label)
            assert len(found) == 1, label  # one unit, at the end, in parentheses
            units.append(found[0])
    return units


def _overlap(a: Any, b: Any) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_the_overview_has_one_unit_per_axis_legends_outside_and_a_title_in_words(runs: Any) -> None:
    fig = runs["asmc_rbf"].plot()
    fig.canvas.draw()
    units = _ylabel_units(fig)
    # Metres and radians never share an axis: |e| in m and in rad, S in m/s and in rad/s.
    assert units == ["m", "m", "rad", "N·m", "m/s", "rad/s"], units
    assert all("," not in u for u in units)
    renderer = fig.canvas.get_renderer()
    legends = 0
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            legends += 1
            assert not _overlap(legend.get_window_extent(renderer), ax.get_window_extent(renderer)), ax.get_ylabel()
    assert legends == len(fig.axes)
    title = fig._suptitle.get_text()
    assert "Scenario(" not in title and "plant = model" in title and "ASMC-RBF" in title and "circle" in title, title
    assert plotting.describe(omnismc.paper_scenario("smc_no_model", "noise")).startswith(
        "SMC (no model) — noise σ = 0.1 m"
    )
    assert plotting.controller_label(omnismc.paper_scenario("asmc_rbf_normalized")) == "ASMC-RBF (normalised)"


def test_a_chattering_input_is_a_band_with_its_mean_on_top(runs: Any) -> None:
    r = runs["smc"]  # sign switching: the input jumps by about 170 every step
    assert np.abs(np.diff(r["u1"][3000:])).max() > 50
    fig = r.plot(signals=["u1"])
    (ax,) = fig.axes
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(bands) == 1
    verts = bands[0].get_paths()[0].vertices
    # The band spans the signal's range; the line on top is each bin's mean, BINS points.
    assert verts[:, 1].max() == pytest.approx(r["u1"].max()) and verts[:, 1].min() == pytest.approx(r["u1"].min())
    (line,) = ax.get_lines()
    assert len(line.get_xdata()) == plotting.BINS
    y = line.get_ydata()
    assert r["u1"].min() < y.min() and y.max() < r["u1"].max()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0] == "u1" and any(t.startswith("range per") for t in labels) and "its mean" in labels
    # A short trace is drawn as it is.
    short = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.1, metrics={"steady_state_from": 0.0}))
    (line,) = short.plot(signals=["u1"]).axes[0].get_lines()
    np.testing.assert_array_equal(line.get_ydata(), short["u1"])


def test_signals_choose_the_panels(runs: Any) -> None:
    r = runs["asmc_rbf"]
    assert len(r.plot(signals=["path"]).axes) == 1
    fig = r.plot(signals=["pose", "e_phi", "W0", "V0"])
    assert _ylabel_units(fig) == ["m", "rad", "rad", "1/s", "dimensionless"]
    assert fig.axes[2].get_yscale() == "log" and fig.axes[0].get_yscale() == "linear"
    with pytest.raises(omnismc.ParameterError) as e:
        r.plot(signals=["path", "speed"])
    assert e.value.field == "signals" and e.value.value == "speed"
    with pytest.raises(omnismc.ParameterError):
        runs["smc"].plot(signals=["weights"])  # SMC does not adapt


def test_compare_overlays_runs_with_their_labels(runs: Any) -> None:
    fig = plotting.compare(runs, signals=["path", "error", "u1"])
    # The path; |e| in m (x and y by line style) and in rad; u1.
    assert len(fig.axes) == 4
    texts = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert texts[:4] == ["asmc_rbf", "smc", "e_x", "e_y"]
    assert "asmc_rbf vs smc — plant = model; circle reference, 1 s" == fig._suptitle.get_text()
    fig = plotting.compare(list(runs.values()), labels=["mine", "theirs"], signals=["u1"])
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()][:2] == ["mine", "theirs"]
    assert fig.axes[0].get_ylabel() == "u1 (N·m)"
    default = plotting.compare(list(runs.values()), signals=["path"])
    assert [t.get_text() for t in default.axes[0].get_legend().get_texts()][:2] == ["ASMC-RBF", "SMC"]
    with pytest.raises(omnismc.ParameterError) as e:
        plotting.compare(list(runs.values()), labels=["one"])
    assert e.value.field == "labels"


def test_write_figures_uses_no_pyplot(runs: Any, tmp_path: Path) -> None:
    report = PaperReport(results={f"{c}/nominal": r for c, r in runs.items()})
    before = plt.get_fignums()
    paths = plotting.write_figures(report, tmp_path, "png")
    assert [p.name for p in paths] == [
        "fig5_states.png",
        "fig6_errors.png",
        "fig7_sliding.png",
        "fig8_path.png",
        "fig9_path_zoom.png",
    ]
    assert plt.get_fignums() == before  # nothing kept open in pyplot


def test_figures_show_in_a_headless_pyplot_session() -> None:
    # A fresh session: the figure is pyplot's current one (what plt.show() and Jupyter's inline
    # backend show), made without a warning, the backend as the user set it.
    code = textwrap.dedent("""
        import warnings
        warnings.simplefilter("error")
        import matplotlib.pyplot as plt
        import omnismc
        r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
        fig = r.plot()
        assert plt.gcf() is fig
        import matplotlib
        print(matplotlib.get_backend(), len(plt.get_fignums()))
    """)
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "agg"},
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["agg", "1"]


# --- the animation ------------------------------------------------------------------------------


def test_the_animation_writes_a_gif_of_the_expected_frames(tmp_path: Path) -> None:
    from PIL import Image

    from omnismc.drawing import RobotDrawing

    r = omnismc.simulate(omnismc.paper_scenario("asmc_rbf", t_end=0.5, metrics={"steady_state_from": 0.1}))
    out = tmp_path / "robot.gif"
    anim = r.animate(out, speed=0.5, fps=10)
    # 0.5 s at half speed is 1 s of animation: frames at 0, 0.05, …, 0.5 s of the run.
    assert len(anim.frame_times) == 11 and anim.frame_times[-1] == pytest.approx(0.5)
    np.testing.assert_allclose(np.diff(anim.frame_times), 0.05)
    with Image.open(out) as gif:
        assert gif.n_frames == 11 and gif.format == "GIF"
        assert gif.info["duration"] == 100  # ms a frame: 10 frames/s
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robot.gif"]  # no temporary file left
    # The drawing is the environment's: body, three wheels, arrows of the inputs, the reference
    # (as the last frame left them).
    assert isinstance(anim.drawing, RobotDrawing) and len(anim.drawing.wheels) == 3
    assert anim.drawing.arrows.get_visible() and np.abs(anim.drawing.arrows.U).max() > 0
    assert len(anim.drawing.trail_line.get_xdata()) > 1 and len(anim.drawing.reference_mark.get_xdata()) == 1
    assert plt.fignum_exists(anim.drawing.ax.figure.number)
    # Frames fall every speed / fps s of the run, the last at its end.
    assert len(plotting.frame_times(r, 1.0, 30)) == 16


def test_an_mp4_needs_ffmpeg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib import animation

    r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.2, metrics={"steady_state_from": 0.1}))
    if animation.writers.is_available("ffmpeg"):
        r.animate(tmp_path / "robot.mp4", fps=10)
        assert (tmp_path / "robot.mp4").stat().st_size > 0
        assert (tmp_path / "robot.mp4").read_bytes()[4:8] == b"ftyp"  # an MP4 container
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(omnismc.ParameterError, match="needs ffmpeg") as e:
        r.animate(tmp_path / "other.mp4")
    assert e.value.field == "path" and not (tmp_path / "other.mp4").exists()


def test_the_animation_refuses_what_it_cannot_write(tmp_path: Path) -> None:
    r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.2, metrics={"steady_state_from": 0.1}))
    for kw, field in [
        ({"path": tmp_path / "a.avi"}, "path"),
        ({"speed": 0.0}, "speed"),
        ({"speed": np.inf}, "speed"),
        ({"fps": -1}, "fps"),
        ({"speed": 1e-6}, "speed"),
    ]:
        with pytest.raises(omnismc.ParameterError) as e:
            r.animate(**kw)
        assert e.value.field == field, kw
    with pytest.raises(omnismc.ParameterError, match="cannot write"):
        r.animate(tmp_path / "missing" / "a.gif", fps=5)
    assert list(tmp_path.iterdir()) == []


def test_cli_run_animates(tmp_path: Path) -> None:
    from PIL import Image

    f = tmp_path / "s.toml"
    f.write_text("controller = 'smc'\nt_end = 0.4\n[metrics]\nsteady_state_from = 0.2\n")
    out = tmp_path / "robot.gif"
    run = subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(f), "--animate", str(out), "--speed", "2", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert "animation written to" in run.stdout and "7 frames" in run.stdout
    with Image.open(out) as gif:
        assert gif.n_frames == 7  # 0.4 s at twice the speed: 0.2 s at 30 frames/s, and the last
    bad = subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(f), "--speed", "2"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stderr.startswith("error: --speed")
