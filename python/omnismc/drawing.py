"""Drawing the robot: its body, its three wheels, the reference path and its trail, one frame at a
time on a matplotlib ``Axes``. The gymnasium environment's ``render()`` draws its frames with it,
and an animation of a run can reuse it: build a [`RobotDrawing`][omnismc.drawing.RobotDrawing]
on the animation's Axes once, then call its [`update`][omnismc.drawing.RobotDrawing.update] per
frame (it moves the artists it made, and returns them, as
``matplotlib.animation.FuncAnimation`` wants).

Only ``Figure`` objects and the Agg canvas are used: pyplot's state and the backend are never
touched (needs matplotlib: ``pip install matplotlib``).
[`omnismc.plotting.animate`][omnismc.plotting.animate] draws a run's animation with the same
``RobotDrawing`` on a pyplot figure.

The geometry is the plant's: the body is a disc of radius ``wheel_distance`` (the centre-to-wheel
distance ``L``), with a triangle pointing along the body's x axis (the heading φ), and the wheels
sit on its rim 120° apart, where the wheel Jacobian ``J`` of eqs (13)–(15) puts them: wheel ``i``
rolls along ``(J[i, 0], J[i, 1])`` in the body frame, so that it sits 90° clockwise of that
direction — at 30°, 150° and 270° from the body's x axis
([`WHEEL_ANGLES`][omnismc.drawing.WHEEL_ANGLES]).
"""

from __future__ import annotations

import math
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _args
from ._extras import require

#: The wheels' angular positions on the body, rad, in the body frame (x axis: the heading):
#: 120° apart, each 90° clockwise of its rolling direction (rows of the plant's ``J``:
#: ``(−½, √3/2)``, ``(−½, −√3/2)``, ``(1, 0)``).
WHEEL_ANGLES: Tuple[float, float, float] = tuple(  # type: ignore[assignment]
    (math.atan2(jy, jx) - math.pi / 2) % (2 * math.pi)
    for jx, jy in ((-0.5, math.sqrt(3) / 2), (-0.5, -math.sqrt(3) / 2), (1.0, 0.0))
)

#: The longest input arrow, in body radii (a larger input is drawn this long).
MAX_ARROW = 2.0
#: Colours: the body, its heading triangle, wheels 1–3, the reference path, the trail.
BODY, HEADING = "#b8c4d6", "#34495e"
WHEELS = ("#d62728", "#2ca02c", "#1f77b4")
PATH, TRAIL = "#7f7f7f", "#ff7f0e"


#: A pose ``[x, y, φ]`` (m, m, rad): any sequence of three numbers, or an array.
Pose = Union[Sequence[float], npt.NDArray[np.float64]]


def wheel_positions(pose: Pose, wheel_distance: float) -> npt.NDArray[np.float64]:
    """The centres of the three wheels for the body at ``pose``.

    Parameters
    ----------
    pose : sequence of float or numpy.ndarray
        ``[x, y, φ]``, m, m, rad: three finite numbers.
    wheel_distance : float
        The centre-to-wheel distance ``L``, m (> 0).

    Returns
    -------
    numpy.ndarray, shape (3, 2)
        Each wheel's centre ``(x, y)``, m, wheels 1–3 in order (at
        [`WHEEL_ANGLES`][omnismc.drawing.WHEEL_ANGLES] from the heading).

    Raises
    ------
    ParameterError
        ``pose`` not three finite numbers, or ``wheel_distance`` not positive.

    Examples
    --------
    >>> from omnismc.drawing import wheel_positions
    >>> wheel_positions([0.0, 0.0, 0.0], 0.1).round(3).tolist()
    [[0.087, 0.05], [-0.087, 0.05], [-0.0, -0.1]]
    """
    x, y, phi = _args.pose("pose", pose)
    wheel_distance = _args.positive("wheel_distance", wheel_distance)
    a = phi + np.asarray(WHEEL_ANGLES)
    return np.column_stack([x + wheel_distance * np.cos(a), y + wheel_distance * np.sin(a)])


def _rectangle(centre: npt.NDArray[np.float64], along: float, length: float, width: float) -> npt.NDArray[np.float64]:
    """The corners of a rectangle of ``length`` along the direction ``along`` (rad) and ``width``
    across it, centred on ``centre``."""
    u = np.array([math.cos(along), math.sin(along)])
    v = np.array([-u[1], u[0]])
    h, w = length / 2, width / 2
    return np.array([centre + h * u + w * v, centre - h * u + w * v, centre - h * u - w * v, centre + h * u - w * v])


class RobotDrawing:
    """The artists of a frame on ``ax``: the reference path (drawn dashed), the trail of the
    robot, its body and its three wheels, and, when
    [`update`][omnismc.drawing.RobotDrawing.update] is given them, the wheel inputs as arrows
    and the reference's point now.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The Axes to draw in (its limits are set to ``limits``).
    path : array_like, shape (N, 2) or (N, 3)
        The reference's positions, m (a third column, the heading, is ignored).
    wheel_distance : float
        The centre-to-wheel distance ``L``, m (> 0): the body's radius.
    wheel_radius : float
        The wheels' radius ``r``, m (> 0).
    limits : tuple of float, optional
        The view ``(xmin, xmax, ymin, ymax)``, m, fixed at construction so that frames do not
        jump; default: the path with a margin
        ([`view_limits`][omnismc.drawing.view_limits]).
    input_scale : float, default 100.0
        The wheel input (N·m) drawn as an arrow one body radius long (> 0).

    Raises
    ------
    ParameterError
        Naming the argument: ``ax`` not an Axes, ``path`` not an (N, 2) or (N, 3) array of
        finite positions, a length not positive, ``limits`` not finite and increasing.
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> import numpy as np
    >>> from matplotlib.figure import Figure
    >>> from omnismc.drawing import RobotDrawing
    >>> angle = np.linspace(0.0, 2 * np.pi, 50)
    >>> drawing = RobotDrawing(Figure().add_subplot(), np.column_stack([np.cos(angle), np.sin(angle)]), 0.1, 0.03)
    >>> len(drawing.update([1.0, 0.0, np.pi / 2], inputs=[1.0, -1.0, 0.5], reference=(1.0, 0.05)))
    8
    """

    def __init__(
        self,
        ax: Any,
        path: Any,
        wheel_distance: float,
        wheel_radius: float,
        limits: Optional[Tuple[float, float, float, float]] = None,
        input_scale: float = 100.0,
    ) -> None:
        require("plot", "matplotlib", "omnismc.drawing")
        from matplotlib.patches import Circle, Polygon

        self.ax = _args.axes("ax", ax)
        self.wheel_distance = _args.positive("wheel_distance", wheel_distance)
        self.wheel_radius = _args.positive("wheel_radius", wheel_radius)
        self.path = _positions(path)
        self.input_scale = 100.0 if input_scale is None else _args.positive("input_scale", input_scale)
        xmin, xmax, ymin, ymax = limits if limits is not None else view_limits(self.path, self.wheel_distance)
        #: The view ``(xmin, xmax, ymin, ymax)``, m: a pose far outside it is refused.
        self.limits = (float(xmin), float(xmax), float(ymin), float(ymax))
        if not (all(map(math.isfinite, self.limits)) and xmin < xmax and ymin < ymax):
            raise _args.refuse("limits", limits, "(xmin, xmax, ymin, ymax), m, finite, xmin < xmax and ymin < ymax")
        (self.path_line,) = ax.plot(self.path[:, 0], self.path[:, 1], "--", color=PATH, lw=1.2, zorder=1)
        (self.trail_line,) = ax.plot([], [], "-", color=TRAIL, lw=1.5, zorder=2)
        self.body = Circle((0.0, 0.0), self.wheel_distance, facecolor=BODY, edgecolor=HEADING, lw=1.0, zorder=3)
        ax.add_patch(self.body)
        self.heading = Polygon(np.zeros((3, 2)), closed=True, facecolor=HEADING, edgecolor="none", zorder=4)
        ax.add_patch(self.heading)
        self.wheels = [
            Polygon(np.zeros((4, 2)), closed=True, facecolor=c, edgecolor="black", lw=0.5, zorder=5) for c in WHEELS
        ]
        for w in self.wheels:
            ax.add_patch(w)
        # The wheel inputs: an arrow per wheel along its rolling direction (hidden until given).
        self.arrows = ax.quiver(
            np.zeros(3),
            np.zeros(3),
            np.zeros(3),
            np.zeros(3),
            color=list(WHEELS),
            angles="xy",
            scale_units="xy",
            scale=1.0,
            width=0.01,
            zorder=6,
        )
        self.arrows.set_visible(False)
        (self.reference_mark,) = ax.plot([], [], "x", color=HEADING, ms=8, mew=1.8, zorder=7)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)

    def update(self, pose: Pose, trail: Any = None, inputs: Any = None, reference: Any = None) -> List[Any]:
        """Moves the robot, its trail, its input arrows and the reference's mark.

        Parameters
        ----------
        pose : sequence of float or numpy.ndarray
            ``[x, y, φ]``, m, m, rad.
        trail : array_like, shape (N, 2), optional
            Past positions, m; None: no trail.
        inputs : array_like, optional
            The three wheel inputs, N·m, drawn as arrows from each wheel along its rolling
            direction (a positive input drives it forward), ``input_scale`` to a body radius, at
            most [`MAX_ARROW`][omnismc.drawing.MAX_ARROW] radii; None: the arrows as they were.
        reference : sequence of float, optional
            The reference's position now ``(x, y)``, m, marked by a cross.

        Returns
        -------
        list of matplotlib.artist.Artist
            The artists that changed (as ``FuncAnimation`` with ``blit=True`` wants them).

        Raises
        ------
        ParameterError
            Naming ``pose``: not three finite numbers, or a position more than
            ``omnismc._args.POSE_VIEWS`` view sizes from the view (one in millimetres,
            typically).
        """
        x, y, phi = _args.pose("pose", pose, self.limits)
        L = self.wheel_distance
        self.body.center = (x, y)
        u = np.array([math.cos(phi), math.sin(phi)])
        v = np.array([-u[1], u[0]])
        c = np.array([x, y])
        self.heading.set_xy(
            np.array([c + 0.6 * L * u, c - 0.35 * L * u + 0.35 * L * v, c - 0.35 * L * u - 0.35 * L * v])
        )
        for wheel, centre, angle in zip(self.wheels, wheel_positions((x, y, phi), L), WHEEL_ANGLES):
            # A wheel rolls along the rim's tangent: its length along it, its width across.
            wheel.set_xy(
                _rectangle(
                    centre, phi + angle + math.pi / 2, 2 * self.wheel_radius, max(0.8 * self.wheel_radius, 0.06 * L)
                )
            )
        if trail is None or len(trail) == 0:
            self.trail_line.set_data([], [])
        else:
            t = np.asarray(trail, dtype=float)
            self.trail_line.set_data(t[:, 0], t[:, 1])
        if inputs is not None:
            u = np.nan_to_num(np.asarray(inputs, dtype=float)[:3], nan=0.0, posinf=0.0, neginf=0.0)
            rolling = phi + np.asarray(WHEEL_ANGLES) + math.pi / 2
            length = np.clip(u / self.input_scale, -MAX_ARROW, MAX_ARROW) * L
            self.arrows.set_offsets(wheel_positions((x, y, phi), L))
            self.arrows.set_UVC(length * np.cos(rolling), length * np.sin(rolling))
            self.arrows.set_visible(True)
        if reference is not None:
            self.reference_mark.set_data([float(reference[0])], [float(reference[1])])
        return [self.trail_line, self.body, self.heading, *self.wheels, self.arrows, self.reference_mark]


def _positions(path: Any) -> npt.NDArray[np.float64]:
    try:
        p = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise _args.refuse("path", path, "an (N, 2) or (N, 3) array of positions, m") from None
    if p.ndim != 2 or p.shape[1] not in (2, 3) or not np.isfinite(p).all():
        raise _args.refuse("path", path, f"an (N, 2) or (N, 3) array of finite positions, m (not of shape {p.shape})")
    return p[:, :2]


def view_limits(path: Any, wheel_distance: float, aspect: float = 1.0) -> Tuple[float, float, float, float]:
    """The view framing ``path`` with a margin of 1.5 body radii and a tenth of its extent,
    equal scales on both axes.

    Parameters
    ----------
    path : array_like, shape (N, 2) or (N, 3)
        Positions, m (non-finite rows are left out).
    wheel_distance : float
        The body's radius ``L``, m.
    aspect : float, default 1.0
        The frame's width / height.

    Returns
    -------
    tuple of float
        ``(xmin, xmax, ymin, ymax)``, m.

    Raises
    ------
    ParameterError
        Naming ``path``: not an (N, 2) or (N, 3) array of finite positions.

    Examples
    --------
    >>> from omnismc.drawing import view_limits
    >>> [round(float(v), 3) for v in view_limits([[0.0, 0.0], [1.0, 1.0]], 0.1)]
    [-0.15, 1.15, -0.15, 1.15]
    """
    p = _positions(path)
    p = p[np.isfinite(p).all(axis=1)]
    if len(p) == 0:
        p = np.zeros((1, 2))
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre, span = (lo + hi) / 2, float((hi - lo).max())
    half = span / 2 + max(1.5 * wheel_distance, 0.1 * span)
    hx, hy = half * max(1.0, aspect), half * max(1.0, 1.0 / aspect)
    return centre[0] - hx, centre[0] + hx, centre[1] - hy, centre[1] + hy


class FrameRenderer:
    """A figure of its own (an Agg canvas, no pyplot) that renders frames as images:
    ``renderer(pose, trail, label, inputs, reference)`` (the arguments of
    [`RobotDrawing.update`][omnismc.drawing.RobotDrawing.update], and a text at the top left)
    is an RGB image, a ``numpy.uint8`` array of shape ``(height, width, 3)``.

    Parameters
    ----------
    path : array_like, shape (N, 2) or (N, 3)
        The reference's positions, m, as for [`RobotDrawing`][omnismc.drawing.RobotDrawing].
    wheel_distance : float
        The centre-to-wheel distance ``L``, m (> 0).
    wheel_radius : float
        The wheels' radius ``r``, m (> 0).
    width, height : int, default 480
        The image's size, pixels.
    limits : tuple of float, optional
        The view ``(xmin, xmax, ymin, ymax)``, m; default: the path with a margin, at the
        image's aspect ([`view_limits`][omnismc.drawing.view_limits]).
    input_scale : float, default 100.0
        The wheel input (N·m) drawn one body radius long.

    Raises
    ------
    ParameterError
        Naming the argument, as for ``RobotDrawing``.
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> from omnismc.drawing import FrameRenderer
    >>> render = FrameRenderer([[0.0, 0.0], [1.0, 0.0]], 0.1, 0.03, width=160, height=120)
    >>> image = render([0.5, 0.0, 0.0], label="t = 0.5 s")
    >>> image.shape, image.dtype.name
    ((120, 160, 3), 'uint8')
    """

    def __init__(
        self,
        path: Any,
        wheel_distance: float,
        wheel_radius: float,
        width: int = 480,
        height: int = 480,
        limits: Optional[Tuple[float, float, float, float]] = None,
        input_scale: float = 100.0,
    ) -> None:
        require("plot", "matplotlib", "omnismc.drawing.FrameRenderer")
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        dpi = 100
        self.figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor="white")
        self.canvas: Any = FigureCanvasAgg(self.figure)  # matplotlib's canvas is untyped
        self.ax = self.figure.add_axes((0.0, 0.0, 1.0, 1.0))
        self.ax.set_axis_off()
        if limits is None:
            limits = view_limits(_positions(path), wheel_distance, width / height)
        self.drawing = RobotDrawing(self.ax, path, wheel_distance, wheel_radius, limits, input_scale)
        self.label = self.ax.text(
            0.02, 0.98, "", transform=self.ax.transAxes, va="top", ha="left", fontsize=9, color=HEADING
        )
        self.size = (height, width)

    def __call__(
        self, pose: Pose, trail: Any = None, label: str = "", inputs: Any = None, reference: Any = None
    ) -> npt.NDArray[np.uint8]:
        self.drawing.update(pose, trail, inputs, reference)
        self.label.set_text(label)
        self.canvas.draw()
        rgba = np.asarray(self.canvas.buffer_rgba())
        frame: npt.NDArray[np.uint8] = np.ascontiguousarray(rgba[..., :3], dtype=np.uint8)
        return frame

    def pixel(self, x: float, y: float) -> Tuple[int, int]:
        """Where a point is drawn in the image.

        Parameters
        ----------
        x, y : float
            The point, m.

        Returns
        -------
        tuple of int
            Its ``(row, column)`` in the image, pixels from the top left.

        Examples
        --------
        >>> from omnismc.drawing import FrameRenderer
        >>> render = FrameRenderer([[0.0, 0.0], [1.0, 0.0]], 0.1, 0.03, width=160, height=120)
        >>> render.pixel(0.5, 0.0)
        (60, 80)
        """
        px, py = self.ax.transData.transform((x, y))
        height = self.size[0]
        return int(height - py), int(px)


__all__ = [
    "RobotDrawing",
    "FrameRenderer",
    "view_limits",
    "wheel_positions",
    "WHEEL_ANGLES",
    "WHEELS",
    "BODY",
    "HEADING",
    "PATH",
    "TRAIL",
    "MAX_ARROW",
]
