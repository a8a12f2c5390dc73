"""Software in the loop: tracking against computation delay, encoder resolution and the encoder
observer's bandwidth, at a 1 kHz control rate with the yaw wrapped to ±π as an IMU reports it."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .._api import paper_scenario
from .._batch import simulate_batch
from .._figure import LABELS, STYLES, _area, _legend_right, _matplotlib, _new_figure, _out_dir, _save
from .claims import ClaimsReport

CONTROLLERS = ["smc", "asmc_rbf_normalized", "asmc_rbf", "smc_no_model"]
#: The firmware operating point: 1 kHz control, 1 ms computation delay, 4096-count encoders,
#: wrapped yaw.
FIRMWARE: Dict[str, Any] = {
    "control_period": 1e-3,
    "compute_delay": 1e-3,
    "encoder_resolution": 4096,
    "heading_wrap": True,
}
DELAYS = (0.0, 2e-4, 5e-4, 1e-3)
RESOLUTIONS: Tuple[Optional[int], ...] = (256, 1024, 4096, 16384, 65536, None)
BANDWIDTHS = (150.0, 300.0, 600.0, 1000.0, 2000.0, 4000.0)
#: The bounds at the firmware operating point (steady-state position m, heading rad).
BOUNDS = (1e-3, 1e-2)


@dataclass
class Sweep:
    """One swept field of [`firmware_study`][omnismc.studies.firmware_study].

    Attributes
    ----------
    field : str
        The scenario field swept (``compute_delay``, ``encoder_resolution``,
        ``encoder_bandwidth``).
    values : list
        Its values, in the field's unit.
    position, heading : dict of str to numpy.ndarray
        Per controller, the steady-state position (m) and heading (rad) errors at each value.
    """

    field: str
    values: List[Any]
    position: Dict[str, np.ndarray]
    heading: Dict[str, np.ndarray]


@dataclass
class FirmwareReport(ClaimsReport):
    """What [`firmware_study`][omnismc.studies.firmware_study] found; ``str()`` is its table.

    Attributes
    ----------
    sweeps : list of Sweep
        The swept fields.
    point : dict
        Per controller, the steady-state position (m) and heading (rad) errors at the firmware
        operating point (``"firmware"``), the ideal 1 kHz loop beside it (``"ideal"``), and with
        PWM quantisation and 1 % lost samples added (``"harsh"``).
    claims : list of (str, bool)
        The checked claims, each with whether it holds; ``passed``: all of them.
    """

    sweeps: List[Sweep]
    point: Dict[str, Dict[str, Tuple[float, float]]]
    claims: List[Tuple[str, bool]] = field(default_factory=list)

    def table(self) -> str:
        """The report as text: the operating point per controller, the sweeps, then the claims.

        Returns
        -------
        str
            The table.
        """
        rows = [
            "Firmware operating point: 1 kHz control, 1 ms delay, 4096 counts/rev, wrapped yaw "
            "(steady-state position m / heading rad)\n",
            f"{'controller':<22} {'ideal 1 kHz':>20} {'firmware':>20} {'+ PWM 1000, 1 % lost':>22}",
        ]
        for c, p in self.point.items():
            cells = [f"{p[k][0]:.2e} / {p[k][1]:.1e}" for k in ("ideal", "firmware", "harsh")]
            rows.append(f"{c:<22} {cells[0]:>20} {cells[1]:>20} {cells[2]:>22}")
        for s in self.sweeps:
            rows += [
                "",
                f"{s.field} (the others at the operating point): steady-state position error, m",
                f"{'controller':<22} " + " ".join(f"{_label(v):>9}" for v in s.values),
            ]
            for c, e in s.position.items():
                rows.append(f"{c:<22} " + " ".join(f"{x:>9.2e}" for x in e))
        rows += self.claim_lines()
        return "\n".join(rows)


def _label(v: Any) -> str:
    if v is None:
        return "exact"
    if isinstance(v, float) and v < 0.1:
        return f"{v * 1e3:g} ms"
    return f"{v:g}"


def _errors(scenarios: Sequence[Any], threads: Optional[int]) -> List[Tuple[float, float]]:
    results = simulate_batch(scenarios, threads, trace=False)
    return [(r.metrics.steady_state_error, r.metrics.steady_state_yaw_error) for r in results]


def firmware_study(
    t_end: float = 5.0, controllers: Sequence[str] = CONTROLLERS, threads: Optional[int] = None
) -> FirmwareReport:
    """The controllers at the firmware operating point and around it.

    Runs the paper's circle for each controller preset at the firmware operating point
    [`FIRMWARE`][omnismc.studies.firmware.FIRMWARE], and sweeps the computation delay, the
    encoder resolution and the encoder observer's bandwidth around it (steady state from 2 s).

    Parameters
    ----------
    t_end : float, default 5.0
        Each run's length, s.
    controllers : sequence of str
        The presets (default: SMC, the normalised ASMC-RBF, the paper's ASMC-RBF, SMC without a
        model).
    threads : int, optional
        The batches' threads; None: one per core.

    Returns
    -------
    FirmwareReport
        The sweeps, the operating point and the claims.

    Raises
    ------
    ParameterError
        An unknown preset, naming it.

    Examples
    --------
    >>> from omnismc.studies import firmware_study
    >>> report = firmware_study(t_end=2.2, controllers=("smc",))
    >>> [s.field for s in report.sweeps], list(report.point)
    (['compute_delay', 'encoder_resolution', 'encoder_bandwidth'], ['smc'])
    """
    sweeps = []
    for name, values in (
        ("compute_delay", list(DELAYS)),
        ("encoder_resolution", list(RESOLUTIONS)),
        ("encoder_bandwidth", list(BANDWIDTHS)),
    ):
        position, heading = {}, {}
        for c in controllers:
            runs = []
            for v in values:
                kw: Dict[str, Any] = {**FIRMWARE, name: v}
                if name == "encoder_resolution" and v is None:
                    kw.pop("encoder_bandwidth", None)
                runs.append(paper_scenario(c, t_end=t_end, **kw))
            errs = np.array(_errors(runs, threads))
            position[c], heading[c] = errs[:, 0], errs[:, 1]
        sweeps.append(Sweep(name, values, position, heading))
    point: Dict[str, Dict[str, Tuple[float, float]]] = {}
    for c in controllers:
        ideal, fw, harsh = _errors(
            [
                paper_scenario(c, t_end=t_end, control_period=1e-3),
                paper_scenario(c, t_end=t_end, **FIRMWARE),
                paper_scenario(
                    c, t_end=t_end, **FIRMWARE, input_limit=300.0, pwm_resolution=1000, sensor_dropout=0.01, seed=1
                ),
            ],
            threads,
        )
        point[c] = {"ideal": ideal, "firmware": fw, "harsh": harsh}
    report = FirmwareReport(sweeps=sweeps, point=point)
    for c in ("smc", "asmc_rbf_normalized"):
        if c in point:
            e, yaw = point[c]["firmware"]
            report.claims.append(
                (
                    f"{c} at the firmware operating point: {e:.2e} m <= {BOUNDS[0]:g} m and "
                    f"{yaw:.2e} rad <= {BOUNDS[1]:g} rad",
                    e <= BOUNDS[0] and yaw <= BOUNDS[1],
                )
            )
    finite = all(np.isfinite(v).all() for p in point.values() for v in p.values())
    report.claims.append(
        ("every run stays finite, with 1 % of the samples lost (NaN) and the output held", bool(finite))
    )
    return report


# --- figures ------------------------------------------------------------------------------------


def plot_firmware(report: FirmwareReport, *, ax: Any = None, fig: Any = None) -> Any:
    """Steady-state error against each swept software-in-the-loop field, one line per controller, the
    bound of the firmware operating point dashed.

    Parameters
    ----------
    report : FirmwareReport
        The study to draw.
    ax : matplotlib.axes.Axes, optional
        Draws in the area of this Axes; None: a new figure.
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draws in this figure instead.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn in.

    Raises
    ------
    MissingExtraError
        matplotlib is not installed.

    Examples
    --------
    >>> from omnismc.studies import firmware_study
    >>> from omnismc.plotting import plot_firmware
    >>> len(plot_firmware(firmware_study(t_end=2.2, controllers=("smc",))).axes)
    3
    """
    figure, area = _area(ax, fig, (12.0, 4.6), "plot_firmware")
    axes = np.atleast_1d(area.subplots(1, max(len(report.sweeps), 1), sharey=True))
    titles = {
        "compute_delay": ("computation delay (ms)", 1e3),
        "encoder_resolution": ("encoder resolution (counts/rev)", 1.0),
        "encoder_bandwidth": ("encoder observer bandwidth (rad/s)", 1.0),
    }
    for a, sweep in zip(axes, report.sweeps):
        xlabel, scale = titles.get(sweep.field, (sweep.field, 1.0))
        finite = [v for v in sweep.values if v is not None]
        exact = 4.0 * max(finite) if len(finite) < len(sweep.values) else None
        x = np.array([exact if v is None else v * scale for v in sweep.values], dtype=float)
        for c, e in sweep.position.items():
            a.plot(x, e, marker="o", label=LABELS.get(c, c), **STYLES.get(c, {}))
        a.axhline(BOUNDS[0], color="k", ls="--", lw=0.8, label="1 mm bound")
        if sweep.field != "compute_delay":
            a.set_xscale("log")
            a.minorticks_off()
            a.set_xticks(x, ["exact" if v is None else f"{v:g}" for v in sweep.values], fontsize=8)
        a.set_yscale("log")
        a.set_xlabel(xlabel)
        a.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("steady-state position error (m)")
    _legend_right(axes[-1])
    area.suptitle(
        "Software in the loop at 1 kHz, yaw wrapped to ±π: each panel varies one field, the others at "
        "1 ms delay, 4096 counts/rev, 1000 rad/s",
        fontsize=9,
    )
    return figure


def write_firmware_figure(report: FirmwareReport, out: Path, fmt: str = "png") -> List[Path]:
    """The software-in-the-loop figure ([`plot_firmware`][omnismc.plotting.plot_firmware]), written as
    ``fmt``.

    Parameters
    ----------
    report : FirmwareReport
        The study to draw.
    out : os.PathLike
        The folder the files go into (made when missing).
    fmt : str, default "png"
        The files' format (a matplotlib one: ``"png"``, ``"pdf"``, ``"svg"`` …).

    Returns
    -------
    list of pathlib.Path
        The files written.

    Raises
    ------
    ParameterError
        A format matplotlib does not write, or a folder that cannot be made, naming it.
    MissingExtraError
        matplotlib is not installed.
    """
    out = _out_dir(out, fmt)
    _matplotlib("write_firmware_figure")
    out.mkdir(parents=True, exist_ok=True)
    paths: List[Path] = []
    _save(plot_firmware(report, fig=_new_figure((12, 4.6))), out / f"firmware_sil.{fmt}", paths)
    return paths
