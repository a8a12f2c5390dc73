"""Every figure of the package (needs matplotlib: ``pip install matplotlib``): a run at a glance
([`plot_result`][omnismc.plotting.plot_result], ``SimResult.plot()``), runs overlaid
([`compare`][omnismc.plotting.compare]), a run animated
([`animate`][omnismc.plotting.animate], ``SimResult.animate()``), Figures 5–10 of the paper, the
robustness, firmware and tuning figures.

They follow matplotlib's habits:

- every function takes ``ax=`` (an ``Axes`` to draw in; a figure of several panels divides that
  Axes' place in its grid) and, when it has several panels, ``fig=`` (a ``Figure`` or
  ``SubFigure`` to fill); without either it makes its figure through pyplot, so that
  ``plt.show()``, ``fig.show()`` and Jupyter all show it. Each returns the ``Figure`` drawn in
  (``animate``: the ``FuncAnimation``). The backend is never changed.
- one unit per axis (metres and radians on separate axes), legends outside the data, a title in
  words (the controller and what it faces: the plant's difference from its model, disturbance,
  noise; see [`describe`][omnismc.plotting.describe] and
  [`conditions`][omnismc.plotting.conditions]), never the scenario's name.
- long signals are drawn as their envelope: the range of each of
  [`BINS`][omnismc.plotting.BINS] time bins filled,
  its mean on top, so that a chattering input reads as a band around the input it averages to;
  errors, on a log scale, as the largest ``|e|`` of each bin (the error's envelope).

``write_figures``, ``write_robustness_figures`` and ``write_firmware_figure`` (the CLI's) draw
into figures of their own, without pyplot, save them and let them go.

Each figure is written beside what it draws and gathered here: a run's in
``omnismc._overview`` and ``omnismc._animation`` (which ``SimResult.plot()`` and
``SimResult.animate()`` call), the paper's, robustness and firmware figures beside their studies
(``omnismc.studies``), the tuning's beside
[`TuneResult`][omnismc.TuneResult], the benchmark's beside
[`CompareResult`][omnismc.CompareResult]; all of them draw with ``omnismc._figure``.
"""

from __future__ import annotations

from typing import Any, List, Mapping, Optional, Sequence, Union

# The figures are gathered from beside what they draw (see above); every name this module defined
# before they moved is importable here still (``X as X``: not in __all__).
from ._animation import FPS as FPS
from ._animation import MAX_FRAMES as MAX_FRAMES
from ._animation import animate, frame_times
from ._api import SimResult
from ._args import refuse
from ._compare_result import plot_comparison
from ._figure import BINS, FORMATS, conditions, controller_label, describe, plant_difference, shared_title
from ._figure import LABELS as LABELS
from ._figure import LOG_FLOOR as LOG_FLOOR
from ._figure import REFERENCE as REFERENCE
from ._figure import SIGNAL_STYLES as SIGNAL_STYLES
from ._figure import STYLES as STYLES
from ._overview import DEFAULT_SIGNALS, GROUPS, _overview, plot_result
from ._overview import GROUP_TITLES as GROUP_TITLES
from ._tuning_result import plot_tuning
from .studies.firmware import plot_firmware, write_firmware_figure
from .studies.paper import Runs as Runs
from .studies.paper import plot_errors, plot_noise, plot_path, plot_path_zoom, plot_sliding, plot_states, write_figures
from .studies.robustness import plot_mismatch, plot_monte_carlo, write_robustness_figures


def _labels(runs: Sequence[SimResult], labels: Optional[Sequence[str]]) -> List[str]:
    if labels is not None:
        out = [str(v) for v in labels]
        if len(out) != len(runs):
            why = f"{len(out)} labels for {len(runs)} runs"
            raise refuse("labels", list(labels), f"{len(runs)} labels, one per run", shown="", why=why)
        return out
    out = [controller_label(r.scenario) for r in runs]
    if len(set(out)) < len(out):
        out = [f"{lab}, {conditions(r.scenario)}" for lab, r in zip(out, runs)]
    if len(set(out)) < len(out):
        out = [f"{lab} #{i + 1}" for i, lab in enumerate(out)]
    return out


def compare(
    runs: Union[Sequence[SimResult], Mapping[str, SimResult]],
    labels: Optional[Sequence[str]] = None,
    *,
    signals: Sequence[str] = ("path", "error", "input"),
    ax: Any = None,
    fig: Any = None,
    title: Optional[str] = None,
) -> Any:
    """Runs overlaid, one colour each (e.g. your controller against SMC).

    Parameters
    ----------
    runs : sequence of SimResult, or mapping of str to SimResult
        The runs; a mapping gives each its label.
    labels : sequence of str, optional
        One per run. Default: each run's controller
        ([`controller_label`][omnismc.plotting.controller_label]), with what it faces when two
        share one.
    signals : sequence of str, default ("path", "error", "input")
        As for [`plot_result`][omnismc.plotting.plot_result], one signal per panel but for the
        errors (whose signals differ by line style).
    ax : matplotlib.axes.Axes or numpy.ndarray of Axes, optional
        Where to draw, as for ``plot_result``.
    fig : matplotlib.figure.Figure or SubFigure, optional
        A figure to fill instead.
    title : str, optional
        Default: the labels and the conditions they share
        ([`shared_title`][omnismc.plotting.shared_title]).

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    ParameterError
        Naming ``runs`` (one ``SimResult``, or none), ``labels`` (not one per run), ``signals``,
        ``ax`` or ``fig``.

    Examples
    --------
    >>> import omnismc
    >>> from omnismc.plotting import compare
    >>> short = dict(t_end=0.3, metrics={"steady_state_from": 0.1})
    >>> runs = [omnismc.simulate(omnismc.paper_scenario(c, **short)) for c in ("asmc_rbf", "smc")]
    >>> fig = compare(runs)
    >>> fig.get_suptitle()
    'ASMC-RBF vs SMC — plant = model; circle reference, 0.3 s'
    """
    if isinstance(runs, SimResult):
        raise refuse(
            "runs",
            runs,
            "a sequence of SimResult, or a mapping label → SimResult",
            shown="",
            why="one SimResult: expected a sequence of them (compare([run]), or run.plot() for one)",
        )
    if isinstance(runs, Mapping):
        labels = list(runs) if labels is None else labels
        runs = list(runs.values())
    runs = list(runs)
    if not runs or not all(isinstance(r, SimResult) for r in runs):
        raise refuse("runs", runs, "one or more omnismc.SimResult", shown="")
    names = _labels(runs, labels)
    if title is None:
        title = shared_title(names, [r.scenario for r in runs])
    return _overview(
        [(lab, r, f"C{i}") for i, (lab, r) in enumerate(zip(names, runs))],
        signals,
        ax,
        fig,
        title,
        "omnismc.plotting.compare()",
    )


__all__ = [
    "plot_result",
    "compare",
    "animate",
    "frame_times",
    "describe",
    "conditions",
    "plant_difference",
    "shared_title",
    "controller_label",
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
    "plot_comparison",
    "write_figures",
    "write_robustness_figures",
    "write_firmware_figure",
    "FORMATS",
    "GROUPS",
    "BINS",
    "DEFAULT_SIGNALS",
]
