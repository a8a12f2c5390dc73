"""The animation in a few seconds and at the speed asked (issue 36): a GIF drawn by blitting on
one canvas (the still parts once), its frames lasting until the next one's simulated time, so
that they add up to the run's duration / speed; a progress bar on long ones."""

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import omnismc

matplotlib = pytest.importorskip("matplotlib")
Image = pytest.importorskip("PIL.Image")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from omnismc import _animation  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::omnismc.ShortRunWarning")


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def run() -> omnismc.SimResult:
    return omnismc.simulate(omnismc.paper_scenario("smc", t_end=1.0))


def _durations(path: Path) -> list:
    with Image.open(path) as gif:
        out = []
        for k in range(gif.n_frames):
            gif.seek(k)
            out.append(gif.info["duration"])
    return out


@pytest.mark.parametrize("speed, fps", [(1.0, 30.0), (0.5, 20.0), (2.0, 30.0), (1.0, 12.5), (0.3, 24.0)])
def test_the_gif_plays_at_the_speed_asked(run: Any, tmp_path: Path, speed: float, fps: float) -> None:
    out = tmp_path / "robot.gif"
    anim = run.animate(out, speed=speed, fps=fps, dpi=30)
    durations = _durations(out)
    played = sum(durations) / 1000.0
    wanted = float(run.t[-1] - run.t[0]) / speed
    # Within one frame (the last one is shown 1 / fps too), and not shorter: 30 fps used to be
    # written as 30 ms frames, 10 % fast.
    assert wanted <= played + 0.01 and played <= wanted + 1.0 / fps + 0.01, (played, wanted)
    assert all(d % 10 == 0 and d > 0 for d in durations)
    assert len(durations) == len(anim.frame_times)


def test_durations_add_up_on_the_running_total() -> None:
    times = np.minimum(np.arange(151) / 30.0, 5.0)  # frame_times of a 5 s run at 30 fps
    d = _animation.gif_durations(times, 1.0, 30.0)
    assert (d % 10 == 0).all() and abs(d.sum() - (5000 + 1000 / 30)) <= 10
    # Each within 10 ms of its share: 30 and 40 ms frames, none of 0.
    assert set(d[:-1].tolist()) <= {30, 40}
    # Frames faster than a GIF counts (200 frames/s) get 0 where their share rounds to nothing.
    fast = _animation.gif_durations(np.arange(201) / 200.0, 1.0, 200.0)
    assert abs(fast.sum() - 1005) <= 10 and set(fast.tolist()) <= {0, 10}
    # A run of one sample at 1000 frames/s: one frame, shown for a GIF's shortest.
    assert _animation.gif_durations(np.zeros(1), 1.0, 1000.0).tolist() == [10]


def test_the_still_parts_are_drawn_once_and_the_canvas_is_put_back(run: Any, tmp_path: Path, monkeypatch: Any) -> None:
    draws = []
    full = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: (draws.append(1), full(self, renderer))[1])
    fig = plt.figure()
    canvas, dpi = fig.canvas, fig.dpi
    anim = run.animate(tmp_path / "robot.gif", fps=10, ax=fig.add_subplot(), dpi=40)
    assert len(anim.frame_times) == 11 and len(draws) == 1  # one full drawing for 11 frames
    assert fig.canvas is canvas and fig.dpi == dpi and plt.fignum_exists(fig.number)
    assert not any(a.get_animated() for a in fig.axes[0].get_children())


def test_a_run_of_one_sample_animates_at_any_rate(tmp_path: Path) -> None:
    one = omnismc.simulate(omnismc.paper_scenario("smc", t_end=1e-4), record_every=10)
    assert len(one.t) == 2
    one.animate(tmp_path / "one.gif", fps=5000, dpi=30)
    assert sum(_durations(tmp_path / "one.gif")) >= 10


def test_a_long_one_shows_a_progress_bar(run: Any, tmp_path: Path, monkeypatch: Any, capsys: Any) -> None:
    pytest.importorskip("tqdm")
    monkeypatch.setattr(_animation, "LONG", 5)
    run.animate(tmp_path / "long.gif", fps=10, dpi=30)
    err = capsys.readouterr().err
    assert "animate" in err and "11/11" in err, err
    run.animate(tmp_path / "quiet.gif", fps=10, dpi=30, progress=False)
    assert "animate" not in capsys.readouterr().err
    with pytest.raises(omnismc.ParameterError) as e:
        run.animate(tmp_path / "x.gif", progress="yes")
    assert e.value.field == "progress"
