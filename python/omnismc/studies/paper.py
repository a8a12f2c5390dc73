"""The paper's claims (Table 4 and the robustness remarks) checked against our runs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from .._api import SimResult, paper_scenario, simulate
from ..errors import ParameterError

#: Table 4 of the paper: steady-state error (m), settling time (s), overshoot (%).
PAPER_TABLE4: Dict[str, Dict[str, float]] = {
    "asmc_rbf": {"steady_state_error": 6.25e-5, "settling_time": 0.3, "overshoot_percent": 0.0399e-4},
    "smc": {"steady_state_error": 6.66e-5, "settling_time": 0.3, "overshoot_percent": 0.0401e-4},
}

#: What "still tracks" means for the perturbed scenarios (the paper shows figures, no numbers):
#: steady-state position error bound per scenario, m.
ROBUSTNESS_BOUND: Dict[str, float] = {"disturbance": 1e-3, "varying": 1e-3, "noise": 0.5}
"""The noise bound is five noise standard deviations (σ = √(0.001 / 0.1 s) = 0.1 m): bounded,
not precise, tracking; the others allow 16 times the nominal Table 4 figure."""


@dataclass
class Check:
    """One claim of the paper and what our run gave."""

    controller: str
    scenario: str
    quantity: str
    paper: Optional[float]
    ours: float
    bound: Optional[float]
    passed: Optional[bool]
    note: str = ""


@dataclass
class PaperReport:
    """Our runs against the paper. ``passed`` is False when a checked claim fails; ``results``
    keeps every run (keyed ``"controller/scenario"``) for figures."""

    checks: List[Check] = field(default_factory=list)
    results: Dict[str, SimResult] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """Every checked claim holds, and there is at least one."""
        return any(c.passed for c in self.checks) and all(c.passed is not False for c in self.checks)

    def table(self) -> str:
        """The report as a fixed-width text table."""
        head = f"{'controller':<12} {'scenario':<12} {'quantity':<20} {'paper':>11} {'ours':>11} {'bound':>11}  result"
        lines = [head, "-" * len(head)]

        def fmt(v: Optional[float]) -> str:
            return "—" if v is None else f"{v:.4g}"

        for c in self.checks:
            verdict = {True: "ok", False: "MISSED", None: "reported"}[c.passed]
            lines.append(
                f"{c.controller:<12} {c.scenario:<12} {c.quantity:<20} {fmt(c.paper):>11} {fmt(c.ours):>11} "
                f"{fmt(c.bound):>11}  {verdict}{'  (' + c.note + ')' if c.note else ''}"
            )
        lines.append("")
        lines.append("all checked claims hold" if self.passed else "some claims are MISSED")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def validate_paper(t_end: float = 5.0, scenarios: Optional[List[str]] = None) -> PaperReport:
    """Runs the paper's scenarios for ASMC-RBF and SMC and checks its claims.

    Nominal: Table 4, steady-state error at or under the paper's and settling within 0.3 s
    (overshoot is reported, not checked: the paper does not define it for tracking). Disturbance,
    parameter drift and noise: the run stays bounded with the steady-state error under
    :data:`ROBUSTNESS_BOUND` (the paper claims stability and shows figures only).
    """
    steady = paper_scenario().metrics["steady_state_from"]
    if not (isinstance(t_end, (int, float)) and t_end > steady):
        # Every claim is about t >= steady_state_from: a shorter run cannot check any.
        raise ParameterError(
            f"invalid t_end = {t_end!r}: expected a run longer than the steady-state window's "
            f"start ({steady:g} s), or no claim can be checked",
            field="t_end",
            value=t_end,
            expected=f"a number > {steady:g}",
        )
    report = PaperReport()
    names = scenarios or ["nominal", "disturbance", "varying", "noise"]
    for controller in ("asmc_rbf", "smc", "smc_no_model"):
        for name in names if controller != "smc_no_model" else ["nominal"]:
            result = simulate(paper_scenario(controller, name, t_end=t_end))
            report.results[f"{controller}/{name}"] = result
            m = result.metrics
            if controller == "smc_no_model":
                # The paper's "traditional SMC" may be this one (README, errata 8): reported.
                for q in ("steady_state_error", "settling_time", "overshoot_percent"):
                    report.checks.append(
                        Check(
                            controller,
                            name,
                            q,
                            PAPER_TABLE4["smc"][q],
                            getattr(m, q),
                            None,
                            None,
                            "another reading of the paper's SMC",
                        )
                    )
            elif name == "nominal":
                paper = PAPER_TABLE4[controller]
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "steady_state_error",
                        paper["steady_state_error"],
                        m.steady_state_error,
                        paper["steady_state_error"],
                        m.steady_state_error <= paper["steady_state_error"],
                        "max |e_x|,|e_y| for t >= 2 s",
                    )
                )
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "settling_time",
                        paper["settling_time"],
                        m.settling_time,
                        paper["settling_time"],
                        m.settling_time <= paper["settling_time"],
                        "6 mm band",
                    )
                )
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "overshoot_percent",
                        paper["overshoot_percent"],
                        m.overshoot_percent,
                        None,
                        None,
                        "definition differs, see docs",
                    )
                )
            else:
                bound = ROBUSTNESS_BOUND[name]
                ok = math.isfinite(m.steady_state_error) and m.steady_state_error <= bound
                report.checks.append(
                    Check(
                        controller,
                        name,
                        "steady_state_error",
                        None,
                        m.steady_state_error,
                        bound,
                        ok,
                        "paper: tracking is kept",
                    )
                )
    return report
