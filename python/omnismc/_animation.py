"""A run animated ([`animate`][omnismc.plotting.animate], ``SimResult.animate()``): the robot
drawn by [`RobotDrawing`][omnismc.drawing.RobotDrawing] at
[`frame_times`][omnismc.plotting.frame_times], saved as a GIF or an MP4 whole or not at all.
Imported by ``omnismc._api`` for ``SimResult.animate()``, so it names ``SimResult`` in
annotations only."""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, List, Union, cast

import numpy as np

from . import _args
from ._args import positive as _positive
from ._extras import optional
from ._figure import _matplotlib, _one_axes, _root, describe
from .errors import ParameterError
from .files import _umask

if TYPE_CHECKING:  # the results live in _api, which animates its runs through this module
    from ._api import SimResult


#: Frames per second of ``animate`` (the default).
FPS = 30
#: An animation's frame count above which ``animate`` refuses (lower ``fps`` or raise ``speed``).
MAX_FRAMES = 20_000
#: The largest ``dpi`` ``animate`` takes: print resolution (a 5.5-inch frame of 6 600 pixels a
#: side). A hostile pass's 3 frames at 5 000 dpi ran over 100 s at 6.6 GB before it was stopped.
MAX_DPI = 1_200.0
#: The size of ``animate``'s own figure, inches.
FIGSIZE = (5.5, 5.5)


def frame_times(result: SimResult, speed: float = 1.0, fps: float = FPS) -> np.ndarray:
    """The simulated instants [`animate`][omnismc.plotting.animate] draws: from the trace's
    first to its last, ``speed / fps`` apart (and the last one).

    Parameters
    ----------
    result : SimResult
        The run.
    speed : float, default 1.0
        Simulated seconds per second of animation (> 0).
    fps : float, default 30
        Frames per second (> 0).

    Returns
    -------
    numpy.ndarray
        ``1 + ceil(duration · fps / speed)`` times, s (none for a run without a trace).

    Raises
    ------
    ParameterError
        Naming ``speed`` or ``fps``: not positive, or more than
        [`MAX_FRAMES`][omnismc.plotting.MAX_FRAMES] frames (``fps`` when it is above the
        default, else ``speed``), before any is made.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import frame_times
    >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
    >>> frame_times(r, speed=0.5, fps=10).round(2).tolist()
    [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
    """
    speed = _positive("speed", speed)
    fps = _positive("fps", fps)
    t = result.t
    if len(t) == 0:
        return np.zeros(0)
    frames = _frame_count(result, speed, fps)
    times: np.ndarray = np.minimum(t[0] + np.arange(frames) * (speed / fps), t[-1])
    return times


def _frame_count(result: SimResult, speed: float, fps: float) -> int:
    """How many frames ``frame_times`` gives, counted without making them; more than
    ``MAX_FRAMES`` refused, naming ``fps`` when it is above the default, else ``speed``."""
    t = result.t
    duration = float(t[-1] - t[0]) if len(t) else 0.0
    seconds = duration * fps / speed  # of animation; inf for an fps of 1e308
    frames = 1 + math.ceil(round(seconds, 9)) if seconds <= MAX_FRAMES else MAX_FRAMES + 1
    if frames > MAX_FRAMES:
        field, value = ("fps", fps) if fps > FPS else ("speed", speed)
        count = f"{frames}" if seconds <= MAX_FRAMES else f"about {seconds:.3g}"
        raise _args.refuse(
            field,
            value,
            f"at most {MAX_FRAMES} frames",
            shown=f"{value:g}",
            why=f"{count} frames at {fps:g} frames/s, more than {MAX_FRAMES}; raise speed or lower fps",
        )
    return frames


def _frame_memory(figsize: Any, dpi: float, frames: int, suffix: str) -> None:
    """Refuses, naming ``dpi``, an animation whose frames would not fit in memory: a frame is
    ``width × height`` RGBA pixels (4 bytes each) at ``dpi``, and a GIF's writer keeps every
    frame until the end (an MP4's pipes them to ffmpeg one at a time)."""
    from ._sampling import _memory_limit

    width, height = (max(1, round(float(s) * dpi)) for s in figsize)
    kept = frames if suffix == ".gif" else 1
    need = width * height * 4 * kept
    limit = _memory_limit()
    if need > limit:
        raise _args.refuse(
            "dpi",
            dpi,
            f"a dpi whose frames fit in {limit / 2**30:.3g} GB",
            shown=f"{dpi:g}",
            why=f"{kept} frame{'s' if kept > 1 else ''} of {width} × {height} pixels need {need / 2**30:.3g} GB, "
            f"more than the {limit / 2**30:.3g} GB this process may use; lower dpi (or, for a GIF, the frame "
            "count: raise speed or lower fps)",
        )


def _animation_suffix(path: Union[str, os.PathLike[str]], field: str = "path") -> str:
    """The animation file's suffix, ``.gif`` or ``.mp4``; anything else refused, naming ``field``."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise _args.refuse(field, str(path), "a .gif or .mp4 file")
    return suffix


def animate(
    result: SimResult,
    path: Union[str, os.PathLike[str], None] = None,
    speed: float = 1.0,
    *,
    fps: float = FPS,
    ax: Any = None,
    dpi: float = 80.0,
    progress: bool = True,
) -> Any:
    """The run as a ``matplotlib.animation.FuncAnimation``: the robot (its body, its heading,
    its three wheels at their angles and, as arrows along each wheel's rolling direction, the
    mean wheel input of the frame's interval: the 95th percentile of them 1.5 body radii long,
    none longer than [`MAX_ARROW`][omnismc.drawing.MAX_ARROW] radii), the reference path and the
    reference's point now (a cross), the trail of the robot and the time. Drawn by
    [`RobotDrawing`][omnismc.drawing.RobotDrawing], as the gymnasium environment's frames are.
    In Jupyter, show it with ``IPython.display.HTML(anim.to_jshtml())``.

    A GIF is drawn by blitting (the still parts once, the robot, trail and clock per frame) and
    plays at ``speed`` exactly: each frame lasts until the next one's simulated time (divided by
    ``speed``), rounded so that the frames' durations add up to the run's duration / ``speed``
    to 10 ms (a GIF counts in hundredths of a second).

    Parameters
    ----------
    result : SimResult
        The run (with a trace).
    path : str or os.PathLike, optional
        Also save it there, ``.gif`` (pillow) or ``.mp4`` (needs ffmpeg), written whole or not
        at all.
    speed : float, default 1.0
        Simulated seconds per second of animation (0.25: four times slower).
    fps : float, default 30
        Frames per second; frames fall at [`frame_times`][omnismc.plotting.frame_times]
        (``1 + ceil(duration · fps / speed)`` of them, at most
        [`MAX_FRAMES`][omnismc.plotting.MAX_FRAMES]).
    ax : matplotlib.axes.Axes, optional
        The Axes to draw in; default: a new pyplot figure (5.5 × 5.5 inches).
    dpi : float, default 80.0
        The file's resolution, dots per inch (440 × 440 pixels at 80; at most 1200, and the
        frames must fit in memory: a GIF's writer keeps them all).
    progress : bool, default True
        A progress bar (tqdm, when installed) while a file of more than 300 frames is written.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        With ``frame_times`` (s) and ``drawing`` (its ``RobotDrawing``).

    Raises
    ------
    ParameterError
        Naming the argument (``path``, ``speed``, ``fps``, ``dpi``, ``ax``, ``progress``, or
        ``result`` without a trace); every one, the file's folder included, checked before
        anything is drawn.
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import animate
    >>> r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, metrics={"steady_state_from": 0.1}))
    >>> anim = animate(r, speed=0.5, fps=10)
    >>> len(anim.frame_times), anim.drawing.wheel_distance
    (7, 0.178)
    """
    progress = _args.flag("progress", progress)
    speed = _positive("speed", speed)
    fps = _positive("fps", fps)
    dpi = _positive("dpi", dpi, MAX_DPI)
    target = suffix = None
    if path is not None:
        suffix = _animation_suffix(_args.path("path", path))
        target = _args.output_file("path", path)  # before the drawing, not after it
    if len(result.t) < 1:
        raise ParameterError(
            "the run has no trace to animate (run it with a trace)",
            field="result",
            value=result,
            expected="a SimResult with a trace",
        )
    frames = _frame_count(result, speed, fps)
    _matplotlib("SimResult.animate()")
    if ax is not None:
        _args.axes("ax", ax)
    writer = tmp = None
    if target is not None and suffix is not None:
        figsize = _root(ax.figure).get_size_inches() if ax is not None else FIGSIZE
        _frame_memory(figsize, dpi, frames, suffix)
        writer = _writer(target, suffix, fps)
        tmp = _temporary(target, suffix)  # the folder can be written: checked before drawing
    times = frame_times(result, speed, fps)
    try:
        anim = _animation(result, times, ax, fps)
        if suffix == ".gif" and tmp is not None and target is not None:
            _write_gif(anim, times, speed, fps, tmp, target, dpi, progress)
        elif writer is not None and tmp is not None and target is not None:
            _save_animation(anim, writer, tmp, target, dpi)
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return anim


def _animation(result: SimResult, times: np.ndarray, ax: Any, fps: float) -> Any:
    """The FuncAnimation of ``animate``, its frames at ``times``, ``fps`` a second."""
    figure, a = _one_axes(ax, FIGSIZE, "SimResult.animate()")
    from matplotlib.animation import FuncAnimation

    from .drawing import RobotDrawing, view_limits

    t, state, control = result.t, result.state, result.control
    rows = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    # The mean input of each frame's interval (a chattering input averages to what it drives).
    starts = np.concatenate([[0], rows[:-1] + 1])
    inputs = np.array(
        [control[min(s, e) : e + 1].mean(axis=0) if len(control) else np.zeros(3) for s, e in zip(starts, rows)]
    )
    plant = result.scenario.plant_params or result.scenario.params
    wheel_distance, wheel_radius = float(plant["wheel_distance"]), float(plant["wheel_radius"])
    # An arrow 1.5 body radii long for the 95th percentile of the inputs drawn (the start-up's
    # peak would shrink the rest to nothing), at most MAX_ARROW radii.
    finite = np.abs(inputs[np.isfinite(inputs)])
    scale = float(np.percentile(finite, 95)) / 1.5 if finite.size else 1.0
    limits = view_limits(np.vstack([result.reference[:, :2], state[:, :2]]), wheel_distance)
    drawing = RobotDrawing(a, result.reference, wheel_distance, wheel_radius, limits, input_scale=scale or 1.0)
    a.set_aspect("equal")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_title(describe(result.scenario), fontsize=9)
    clock = a.text(0.02, 0.98, "", transform=a.transAxes, va="top", ha="left", fontsize=9)
    # Thin a long trail to about 2000 points a frame (the line looks the same).
    stride = max(1, len(t) // 2000)

    def frame(k: int) -> List[Any]:
        i = int(rows[k])
        trail = state[: i + 1 : stride, :2]
        trail = np.vstack([trail, state[i, :2]])
        artists = drawing.update(state[i, :3], trail, inputs=inputs[k], reference=result.reference[i, :2])
        clock.set_text(f"t = {times[k]:.2f} s")
        return [*artists, clock]

    anim = FuncAnimation(figure, frame, frames=len(times), interval=1000.0 / fps, blit=False, repeat=True)
    anim.drawing = drawing  # type: ignore[attr-defined]  # for callers that move it further
    anim.frame_times = times  # type: ignore[attr-defined]
    anim.draw_frame = frame  # type: ignore[attr-defined]  # what a file's blitting loop draws
    return anim


#: A file of more frames than this is written with a progress bar (when tqdm is installed).
LONG = 300


def gif_durations(times: np.ndarray, speed: float, fps: float) -> np.ndarray:
    """How long each frame at ``times`` (simulated s) is shown in a GIF, ms: until the next
    frame's time, divided by ``speed`` (the last one ``1 / fps``), in whole hundredths of a
    second (a GIF's unit) rounded on the running total, so that they add up to the run's
    duration / ``speed`` to 10 ms. A frame whose share rounds to nothing gets 0 (it is left
    out of the file); the last gets 10 when all would.

    Parameters
    ----------
    times : numpy.ndarray
        The frames' simulated times, s, increasing (``frame_times``).
    speed : float
        Simulated seconds per second of animation.
    fps : float
        Frames per second (the last frame is shown ``1 / fps``).

    Returns
    -------
    numpy.ndarray
        Each frame's duration, ms, a whole multiple of 10.
    """
    shown = np.append(np.diff(times) / speed, 1.0 / fps) * 1000.0
    ends = np.round(np.cumsum(shown) / 10.0).astype(np.int64)
    out: np.ndarray = np.diff(np.concatenate([[0], ends])) * 10
    if len(out) and out.sum() == 0:
        out[-1] = 10  # one frame shown at least: a GIF's shortest
    return out


def _write_gif(
    anim: Any, times: np.ndarray, speed: float, fps: float, tmp: str, path: Path, dpi: float, progress: bool
) -> None:
    """Writes ``anim``'s frames at ``times`` as a GIF into ``tmp``, then renames it ``path``:
    on an Agg canvas of its own at ``dpi``, the still parts drawn once and the moving artists
    blitted over them per frame; each frame shown for ``gif_durations``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    figure = anim._fig
    durations = gif_durations(times, speed, fps)
    bar = None
    if progress and len(times) > LONG:
        tqdm = optional("progress", "tqdm.auto", "the animation's progress bar")
        bar = None if tqdm is None else tqdm.tqdm(total=len(times), unit="frame", desc="animate")
    canvas, dpi_was = figure.canvas, figure.dpi
    moving = anim.draw_frame(0)
    images = []
    try:
        agg = FigureCanvasAgg(figure)  # the figure's own canvas (pyplot's) is put back after
        figure.dpi = dpi
        for artist in moving:
            artist.set_animated(True)
        agg.draw()  # type: ignore[no-untyped-call]  # everything that does not move, once
        still = agg.copy_from_bbox(figure.bbox)  # type: ignore[no-untyped-call]
        for k in range(len(times)):
            artists = anim.draw_frame(k)
            if durations[k] > 0:
                agg.restore_region(still)  # type: ignore[no-untyped-call]
                for artist in sorted(artists, key=lambda a: a.get_zorder()):
                    figure.draw_artist(artist)
                rgb = np.asarray(agg.buffer_rgba())[..., :3]  # type: ignore[no-untyped-call]
                images.append((Image.fromarray(np.ascontiguousarray(rgb)), int(durations[k])))
            if bar is not None:
                bar.update(1)
    finally:
        for artist in moving:
            artist.set_animated(False)
        figure.dpi = dpi_was
        figure.set_canvas(canvas)
        if bar is not None:
            bar.close()
    anim._draw_was_started = True  # the file is its drawing: no "deleted without rendering" warning
    # One palette for every frame, from the first, middle and last (the trail grown, the
    # arrows shown): each frame then maps to it (fast), not quantised on its own (slow).
    frames = [im for im, _ in images]
    picks = [frames[0], frames[len(frames) // 2], frames[-1]]
    montage = Image.new("RGB", (sum(im.width for im in picks), frames[0].height))
    for i, im in enumerate(picks):
        montage.paste(im, (i * frames[0].width, 0))
    palette = montage.quantize(colors=255, method=Image.Quantize.FASTOCTREE)
    first, *rest = (im.quantize(palette=palette, dither=Image.Dither.NONE) for im in frames)
    try:
        first.save(tmp, format="GIF", save_all=True, append_images=rest, duration=[d for _, d in images], loop=0)
        os.chmod(tmp, 0o666 & ~_umask())  # as a new file would be (mkstemp makes it 0600)
        os.replace(tmp, path)
    except OSError as e:
        raise _args.cannot("path", path, "write the file", e, "a file that can be written") from None


def _writer(path: Path, suffix: str, fps: float) -> Any:
    """The writer of ``path``'s format: pillow for a GIF, ffmpeg for an MP4."""
    from matplotlib import animation

    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            why = "an MP4 needs ffmpeg, which is not installed; write a .gif instead"
            raise _args.cannot("path", path, "write", why, "a .gif, or ffmpeg installed")
        return animation.FFMpegWriter(fps=cast(Any, fps))  # a float rate is fine for ffmpeg
    return animation.PillowWriter(fps=cast(Any, fps))


def _temporary(path: Path, suffix: str) -> str:
    """A temporary file beside ``path`` (the same folder, so that a rename replaces it whole)."""
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=f".partial{suffix}")
        os.close(fd)
    except OSError as e:
        raise _args.cannot("path", path, "write the file", e, "a file that can be written") from None
    return tmp


def _save_animation(anim: Any, writer: Any, tmp: str, path: Path, dpi: float) -> None:
    """Saves ``anim`` into ``tmp`` and renames it ``path``: the file whole or not at all."""
    try:
        anim.save(tmp, writer=writer, dpi=dpi)
        os.chmod(tmp, 0o666 & ~_umask())  # as a new file would be (mkstemp makes it 0600)
        os.replace(tmp, path)
    except OSError as e:
        raise _args.cannot("path", path, "write the file", e, "a file that can be written") from None
