"""What every figure of the package draws with (the ``plot`` extra: matplotlib, imported when a
figure is drawn): the controllers' labels and line styles, the Axes or Figure to draw in
(``ax=``/``fig=``, see [`omnismc.plotting`][omnismc.plotting]), legends outside the data, long
signals as their envelope, the path against the reference, titles in words, figures for files.

The bottom of the figures: a run's (``omnismc._overview``, ``omnismc._animation``), the
studies' (``omnismc.studies``), the tuning's and ``omnismc.plotting``, which
gathers them all, import it; it imports none of them.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _args
from ._extras import require
from .errors import ParameterError

if TYPE_CHECKING:  # the results live in _api, which draws through this module
    from ._api import SimResult


LABELS = {
    "asmc_rbf": "ASMC-RBF",
    "smc": "SMC",
    "smc_no_model": "SMC (no model)",
    "asmc_rbf_normalized": "ASMC-RBF (normalised)",
    "super_twisting": "Super-twisting SMC",
    "integral_smc": "Integral SMC",
    "terminal_smc": "Terminal SMC",
    "nonsingular_terminal_smc": "Nonsingular terminal SMC",
    "fast_terminal_smc": "Fast terminal SMC",
    "exponential_reaching_smc": "SMC, exponential reaching",
    "power_rate_smc": "SMC, power-rate reaching",
    "eso_smc": "SMC with ESO",
    "adaptive_gain_smc": "SMC, adaptive gain",
}
STYLES: Dict[str, Dict[str, Any]] = {
    "asmc_rbf": dict(color="C0", ls="-", lw=1.4),
    "smc": dict(color="C1", ls="--", lw=1.2),
    "smc_no_model": dict(color="C2", ls=":", lw=2.0),
    "asmc_rbf_normalized": dict(color="C3", ls="-.", lw=1.2),
}
REFERENCE: Dict[str, Any] = dict(color="k", ls=(0, (4, 3)), lw=1.0, zorder=5)
FORMATS = ("png", "svg", "pdf")
#: Floor of the log-scale error axes: below it an error is drawn at the floor.
LOG_FLOOR = 1e-9
#: Time bins of a long signal's envelope: a signal of more than twice as many samples is drawn
#: as the range and mean of each bin (about one bin per pixel column of a figure).
BINS = 600
#: Line styles of the signals of one panel in ``omnismc.plotting.compare`` (the runs differ by
#: colour).
SIGNAL_STYLES = ("-", "--", ":", "-.")


def _matplotlib(feature: str) -> None:
    require("plot", "matplotlib", feature)


def _pyplot(feature: str) -> Any:
    _matplotlib(feature)
    import matplotlib.pyplot as plt

    return plt


def _root(figure: Any) -> Any:
    """The top-level ``Figure`` of a Figure or SubFigure."""
    top = getattr(figure, "figure", None)
    return figure if top is None or top is figure else _root(top)


def _one_axes(ax: Any, figsize: Tuple[float, float], feature: str) -> Tuple[Any, Any]:
    """``(figure, axes)`` to draw one panel in: ``ax``, or a new pyplot figure's."""
    if ax is None:
        plt = _pyplot(feature)
        fig = plt.figure(figsize=figsize, layout="constrained")
        return fig, fig.add_subplot()
    _matplotlib(feature)
    _args.axes("ax", ax)
    return _root(ax.figure), ax


def _area(ax: Any, fig: Any, figsize: Tuple[float, float], feature: str) -> Tuple[Any, Any]:
    """``(figure, area)``: a Figure or SubFigure to lay several panels in — ``fig``, a SubFigure
    in the place of ``ax`` in its grid, or a new pyplot figure."""
    if ax is not None and fig is not None:
        raise ParameterError("give ax or fig, not both", field="ax", value=ax, expected="ax or fig, not both")
    if fig is not None:
        _matplotlib(feature)
        _args.figure("fig", fig)
        return _root(fig), fig
    if ax is not None:
        _matplotlib(feature)
        _args.axes("ax", ax)
        spec = ax.get_subplotspec()
        if spec is None:
            raise ParameterError(
                f"{feature} draws several panels: ax must be an Axes of a grid (from plt.subplots "
                "or fig.add_subplot), whose place they share; or give fig=",
                field="ax",
                value=ax,
                expected="an Axes of a grid, or fig=",
            )
        parent = ax.figure
        ax.remove()
        return _root(parent), parent.add_subfigure(spec)
    plt = _pyplot(feature)
    new = plt.figure(figsize=figsize, layout="constrained")
    return new, new


def _legend_right(ax: Any, **kw: Any) -> Any:
    """A legend beside the panel, to its right: never over the data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, **kw)


def _legend_below(ax: Any, ncol: int = 2, **kw: Any) -> Any:
    """A legend under the panel (and its x label): never over the data."""
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), borderaxespad=0.0, fontsize=8, ncol=ncol, **kw)


def _log_abs(v: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.maximum(np.abs(v), LOG_FLOOR)
    return out


# --- titles -------------------------------------------------------------------------------------


def controller_label(scenario: Any) -> str:
    """The scenario's controller in words.

    Parameters
    ----------
    scenario : omnismc.Scenario
        The scenario run.

    Returns
    -------
    str
        ``"ASMC-RBF"``, ``"ASMC-RBF (normalised)"``, ``"SMC"``, ``"SMC (no model)"``, a
        sliding-mode family preset's (``"Super-twisting SMC"``: [`LABELS`][omnismc.plotting.LABELS])
        or a composition's parts (``"SMC (integral surface, exponential reaching, eso model)"``).

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import controller_label
    >>> controller_label(omnismc.paper_scenario("asmc_rbf")), controller_label(omnismc.paper_scenario("super_twisting"))
    ('ASMC-RBF', 'Super-twisting SMC')
    """
    c = scenario.controller
    kind, table = (c, {}) if isinstance(c, str) else next(iter(dict(c).items()), ("controller", {}))
    fields: Dict[str, Any] = dict(table or {})
    if kind == "smc":
        model = fields.get("model", "nominal")
        return "SMC" if model == "nominal" else "SMC (no model)" if model == "none" else f"SMC ({model} model)"
    if kind == "asmc_rbf":
        scale = fields.get("input_scale")
        ones = isinstance(scale, list) and all(v == 1.0 for row in scale for v in row)
        return "ASMC-RBF" if scale is None or ones else "ASMC-RBF (normalised)"
    if kind == "sliding_mode":
        surface, reaching, estimator = (_kind(fields.get(p, "")) for p in ("surface", "reaching", "estimator"))
        parts = (surface, reaching, estimator)
        preset = FAMILY.get(parts)
        if preset is not None:
            return LABELS[preset]
        return f"SMC ({parts[0]} surface, {parts[1]} reaching, {parts[2]} model)".replace("_", " ")
    return str(kind)


def _kind(part: Any) -> str:
    """A part of the sliding-mode family by its kind: ``"eso"`` or ``{"eso": {...}}`` → ``"eso"``."""
    return part if isinstance(part, str) else next(iter(dict(part or {"": None})))


#: The sliding-mode family's presets by their parts' kinds (surface, reaching law, estimator).
FAMILY = {
    ("linear", "super_twisting", "nominal"): "super_twisting",
    ("integral", "constant", "nominal"): "integral_smc",
    ("terminal", "constant", "nominal"): "terminal_smc",
    ("nonsingular_terminal", "constant", "nominal"): "nonsingular_terminal_smc",
    ("fast_terminal", "constant", "nominal"): "fast_terminal_smc",
    ("linear", "exponential", "nominal"): "exponential_reaching_smc",
    ("linear", "power_rate", "nominal"): "power_rate_smc",
    ("linear", "constant", "eso"): "eso_smc",
    ("linear", "constant", "adaptive_gain"): "adaptive_gain_smc",
}


#: The robot's parameters as the paper writes them (Table 1), for titles.
SYMBOLS = {
    "mass": "M",
    "body_inertia": "I_v",
    "wheel_distance": "L",
    "drive_gain": "k",
    "wheel_friction": "c",
    "wheel_inertia": "I_w",
    "wheel_radius": "r",
}


def _ratio_text(symbol: str, ratio: float) -> str:
    """A parameter's plant-to-model ratio in words: ``"M +30 %"``, ``"c ×2"``, ``"r −10 %"``."""
    if 0.5 <= ratio <= 1.5:
        percent = (ratio - 1.0) * 100.0
        sign = "+" if percent > 0 else "−"
        return f"{symbol} {sign}{abs(percent):.3g} %"
    return f"{symbol} ×{ratio:.3g}"


def plant_difference(model: Any, plant: Any) -> List[str]:
    """How ``plant`` differs from ``model`` (two ``RobotParams`` dicts), parameter by
    parameter in the paper's symbols.

    Parameters
    ----------
    model, plant : mapping
        The robot's parameters (``Scenario.to_dict()["params"]`` and ``["plant_params"]``), SI
        units.

    Returns
    -------
    list of str
        One entry per parameter that differs by more than 0.05 %, e.g. ``["M +30 %", "c ×2"]``;
        empty when the plant is the model.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import plant_difference
    >>> model = omnismc.RobotParams()
    >>> plant_difference(model.to_dict(), model.scaled(mass=1.3, wheel_friction=2.0).to_dict())
    ['M +30 %', 'c ×2']
    """
    out = []
    for name, symbol in SYMBOLS.items():
        m, p = float(model.get(name, math.nan)), float(plant.get(name, math.nan))
        if math.isfinite(m) and math.isfinite(p) and m != 0.0 and abs(p / m - 1.0) > 5e-4:
            out.append(_ratio_text(symbol, p / m))
    return out


def conditions(scenario: Any) -> str:
    """What the controller faces, in words: the plant's difference from its model, the drift,
    the disturbance and the measurement noise; not the scenario's name.

    Parameters
    ----------
    scenario : omnismc.Scenario
        The scenario run.

    Returns
    -------
    str
        e.g. ``"plant M +30 %, c ×2; disturbance up to 0.5 m/s² at 1 Hz; noise σ = 0.1 m"``,
        or ``"plant = model"`` when nothing differs.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import conditions
    >>> conditions(omnismc.paper_scenario("smc"))
    'plant = model'
    >>> conditions(omnismc.paper_scenario("smc", plant_params=omnismc.RobotParams().scaled(mass=1.3)))
    'plant M +30 %'
    """
    d = scenario.to_dict()
    parts = []
    differs = plant_difference(d.get("params") or {}, d.get("plant_params") or {})
    if differs:
        parts.append("plant " + ", ".join(differs))
    drift = d.get("drift")
    if drift:
        to = plant_difference(d.get("plant_params") or {}, drift.get("target") or {})
        start, length = float(drift.get("start", 0.0)), float(drift.get("duration", 0.0))
        parts.append(f"drift {', '.join(to) or 'none'} over {start:g}–{start + length:g} s")
    disturbance = (d.get("disturbance") or {}).get("sinusoid")
    if disturbance:
        amplitude = max(abs(float(a)) for a in disturbance.get("amplitude", [0.0]))
        offset = max(abs(float(a)) for a in disturbance.get("offset", [0.0]))
        hz = sorted({float(f) for f in disturbance.get("frequency", [0.0])})
        text = f"disturbance up to {amplitude:.3g} m/s² at {'/'.join(f'{f:g}' for f in hz)} Hz"
        parts.append(text + (f", offset {offset:.3g} m/s²" if offset else ""))
    noise = d.get("noise")
    if noise:
        sigma = math.sqrt(float(noise["power"]) / float(noise["sample_time"]))
        parts.append(f"noise σ = {sigma:.3g} m")
    return "; ".join(parts) if parts else "plant = model"


def describe(scenario: Any) -> str:
    """A title in words: the scenario's controller, its
    [`conditions`][omnismc.plotting.conditions], its reference and its length; never its name
    (which stays ``"nominal"`` when the plant changes).

    Parameters
    ----------
    scenario : omnismc.Scenario
        The scenario run.

    Returns
    -------
    str
        e.g. ``"ASMC-RBF — plant M +30 %, c ×2; circle reference, 5 s"``.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import describe
    >>> describe(omnismc.paper_scenario("smc", "noise"))
    'SMC — noise σ = 0.1 m; circle reference, 5 s'
    """
    return f"{controller_label(scenario)} — {conditions(scenario)}; {_run_text(scenario)}"


def _run_text(scenario: Any) -> str:
    """The scenario's reference and length: ``"circle reference, 5 s"``."""
    ref = scenario.reference
    kind = next(iter(ref)) if isinstance(ref, dict) and ref else str(ref)
    return f"{kind.replace('_', ' ')} reference, {scenario.t_end:g} s"


def shared_title(labels: Sequence[str], scenarios: Sequence[Any]) -> str:
    """The title of runs overlaid: their labels, then the
    [`conditions`][omnismc.plotting.conditions] they share (each label with its own when they
    differ), then the reference and length when shared.

    Parameters
    ----------
    labels : sequence of str
        One per run, as the legend names them.
    scenarios : sequence of omnismc.Scenario
        The runs' scenarios, in the same order.

    Returns
    -------
    str
        e.g. ``"ASMC-RBF vs SMC — plant M +30 %, c ×2; circle reference, 5 s"``.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import shared_title
    >>> shared_title(["ASMC-RBF", "SMC"], [omnismc.paper_scenario("asmc_rbf"), omnismc.paper_scenario("smc")])
    'ASMC-RBF vs SMC — plant = model; circle reference, 5 s'
    """
    said = [conditions(s) for s in scenarios]
    runs = [_run_text(s) for s in scenarios]
    tail = f"; {runs[0]}" if len(set(runs)) == 1 else ""
    if len(set(said)) == 1:
        return f"{' vs '.join(labels)} — {said[0]}{tail}"
    return " vs ".join(f"{lab} ({c})" for lab, c in zip(labels, said)) + (f" — {runs[0]}" if tail else "")


def titled(title: str, scenarios: Sequence[Any]) -> str:
    """``title`` followed by the ``conditions`` the ``scenarios`` share (``title`` alone
    when they differ, as each run's label then says its own)."""
    said = {conditions(s) for s in scenarios}
    return f"{title} — {said.pop()}" if len(said) == 1 else title


# --- signals ------------------------------------------------------------------------------------


def _bins(t: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The centre times, minimum, maximum and mean of ``BINS`` bins of ``y`` (NaN ignored)."""
    starts = np.linspace(0, len(t), BINS + 1).astype(int)[:-1]
    finite = np.isfinite(y)
    counts = np.add.reduceat(finite.astype(float), starts)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.add.reduceat(np.where(finite, y, 0.0), starts) / counts
        centre = np.add.reduceat(t, starts) / np.diff(np.append(starts, len(t)))
    lo = np.fmin.reduceat(np.where(finite, y, np.nan), starts)
    hi = np.fmax.reduceat(np.where(finite, y, np.nan), starts)
    return centre, lo, hi, mean


def _signal(
    ax: Any,
    t: np.ndarray,
    y: np.ndarray,
    *,
    log: bool,
    color: str,
    ls: str = "-",
    lw: float = 1.0,
    label: Optional[str] = None,
) -> bool:
    """Draws one signal against time; returns whether it was drawn as an envelope. A long
    signal: the range of each bin filled and its mean on top (log: the largest ``|y|`` of each
    bin, the envelope of an error); a short one: as it is."""
    if log:
        y = _log_abs(y)
    if len(t) <= 2 * BINS:
        ax.plot(t, y, color=color, ls=ls, lw=lw, label=label)
        return False
    centre, lo, hi, mean = _bins(t, y)
    if log:
        ax.plot(centre, hi, color=color, ls=ls, lw=lw, label=label)
    else:
        ax.fill_between(centre, lo, hi, color=color, alpha=0.22, lw=0)
        ax.plot(centre, mean, color=color, ls=ls, lw=lw, label=label)
    return True


def _duration(seconds: float) -> str:
    return f"{seconds * 1e3:.2g} ms" if seconds < 1 else f"{seconds:.3g} s"


def _draw_path(ax: Any, runs: Sequence[Tuple[str, SimResult, Dict[str, Any]]]) -> None:
    """Paths against the reference (drawn on top, dashed), with the start and the direction."""
    r0 = runs[0][1]
    for label, r, style in runs:
        ax.plot(r.state[:, 0], r.state[:, 1], label=label, **style)
    ax.plot(r0.reference[:, 0], r0.reference[:, 1], label="reference", **REFERENCE)
    ax.plot(*r0.reference[0, :2], "ko", ms=5, zorder=6, label="start of the reference")
    # The direction: a short arrow along the reference from its start.
    ref = r0.reference[:, :2]
    extent = max(float(np.ptp(ref, axis=0).max()), 1e-12) if len(ref) else 1.0
    away: Any = np.nonzero(np.linalg.norm(ref - ref[0], axis=1) > 0.12 * extent)[0] if len(ref) else []
    if len(away):
        ax.annotate(
            "",
            xy=tuple(ref[away[0]]),
            xytext=tuple(ref[0]),
            arrowprops=dict(arrowstyle="-|>", color="k", lw=1.5),
            zorder=6,
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)


# --- figures for files --------------------------------------------------------------------------


def _new_figure(figsize: Tuple[float, float]) -> Any:
    """A figure for a file: no pyplot (nothing to show, nothing kept after it is saved)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


#: The resolution figures are written at, dots per inch.
SAVE_DPI = 120


def _settle(fig: Any) -> None:
    """Lays ``fig`` out at ``SAVE_DPI`` before it is written: constrained layout learns
    its texts' sizes from a drawing, and from the first one alone an equal-aspect panel's
    title (Figure 8's) and the legend under it end outside the picture."""
    fig.set_dpi(SAVE_DPI)
    fig.draw_without_rendering()


def _save(fig: Any, path: Path, paths: List[Path]) -> None:
    """Writes ``fig`` to ``path`` (its suffix the format), laid out first (``_settle``),
    and adds ``path`` to ``paths``."""
    _settle(fig)
    fig.savefig(path, dpi=SAVE_DPI)
    paths.append(path)


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        raise _args.refuse("fmt", fmt, f"one of {FORMATS}")


def _out_dir(out: Any, fmt: str) -> Path:
    """The folder the ``write_*`` functions save their figures into (made if needed), and their
    format, checked before any figure is drawn."""
    _check_format(fmt)
    return _args.directory("out", out)
