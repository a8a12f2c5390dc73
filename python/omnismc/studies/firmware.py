"""Software in the loop: tracking against computation delay, encoder resolution and the encoder
observer's bandwidth, at a 1 kHz control rate with the yaw wrapped to ±π as an IMU reports it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .._api import paper_scenario, simulate_batch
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
    """One swept field: its values and, per controller, the steady-state position (m) and
    heading (rad) errors at each."""

    field: str
    values: List[Any]
    position: Dict[str, np.ndarray]
    heading: Dict[str, np.ndarray]


@dataclass
class FirmwareReport(ClaimsReport):
    """The sweeps, the firmware operating point per controller (ideal 1 kHz loop beside it,
    and with PWM quantisation and 1 % lost samples added), the checked claims and ``passed``."""

    sweeps: List[Sweep]
    point: Dict[str, Dict[str, Tuple[float, float]]]
    claims: List[Tuple[str, bool]] = field(default_factory=list)

    def table(self) -> str:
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
    """Runs the paper's circle for each controller preset at the firmware operating point
    :data:`FIRMWARE`, and sweeps the computation delay, the encoder resolution and the encoder
    observer's bandwidth around it (``t_end`` s each; steady state from 2 s)."""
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
