"""The computations behind the pages' figures: each source runs what a page describes (the
same code as the example or study the page names) and returns its values by name.

A source is deterministic (a seed, a fixed budget) unless it times something; its values are
the numbers the figures in ``doc_doc_registry.py`` format. Sources are cached: a page's figures from one
source cost one run.
"""

from __future__ import annotations

import functools
import importlib.util
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Dict

import numpy as np

import omnismc
from omnismc.identify import COEFFICIENTS, simulate_experiment

ROOT = Path(__file__).resolve().parents[2]


def example(name: str) -> Any:
    """examples/python/NAME.py as a module (its constants are the page's settings)."""
    path = ROOT / "examples" / "python" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"omnismc_example_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@functools.cache
def robot_identified() -> Dict[str, Any]:
    """docs/robot-to-firmware.md, stages 1–2 at the full budget, through the example's own
    functions: the robot's log written as a ROS 2 bag, read back and identified. Errors and 95 %
    half-widths in %, the held-out fit in %, the time in s."""
    e2e = example("robot_to_firmware")
    budget = e2e.BUDGETS["full"]
    with tempfile.TemporaryDirectory(prefix="omnismc-figures-") as work:
        _, bag = e2e.log_as_bag(budget, Path(work))
        ident, seconds = e2e.identify_bag(bag)
    out: Dict[str, Any] = {"seconds": seconds, "ident": ident, "e2e": e2e, "budget": budget}
    for n in ident.names:
        out[f"error.{n}"] = 100 * (ident.estimate[n] / getattr(e2e.ROBOT, n) - 1)
        out[f"halfwidth.{n}"] = 196 * ident.std[n] / ident.estimate[n]
    out["fit.min"], out["fit.max"] = min(ident.fit.values()), max(ident.fit.values())
    return out


@functools.cache
def robot_tuned() -> Dict[str, Any]:
    """docs/robot-to-firmware.md, stages 3 and 5 at the full budget: Λ and η tuned over the
    identified spread (the example's ``tune_identified``), the held-out p95 steady-state errors
    (m) before and after, the tuned controller's steady-state error on the robot (m; the C
    firmware's, bit for bit, which the example checks) and the untuned one on Table 1's model."""
    identified = robot_identified()
    e2e, budget = identified["e2e"], identified["budget"]
    base, model_based, spread, tuned, seconds = e2e.tune_identified(identified["ident"], budget)

    def p95(sc: Any) -> float:
        mc = omnismc.monte_carlo(sc, budget["held_out"], perturb=spread, seed=tuned.test_seed, progress=False)
        return float(np.percentile(mc.metrics["steady_state_error"], 95))

    firmware = tuned.best.replace(plant_params=e2e.ROBOT.to_dict(), name="robot_to_firmware")
    return {
        "seconds": seconds,
        "n_plants": budget["n_plants"],
        "candidates": tuned.evaluations,
        "lambda": float(np.ravel(tuned.settings["surface.lambda"])[0]),
        "eta": float(np.ravel(tuned.settings["surface.eta"])[0]),
        "p95.before": p95(model_based),
        "p95.after": p95(tuned.best),
        "in_loop": omnismc.simulate_metrics(firmware).steady_state_error,
        "untuned_table1": omnismc.simulate_metrics(base.replace(plant_params=e2e.ROBOT.to_dict())).steady_state_error,
    }


@functools.cache
def switching() -> Dict[str, Any]:
    """docs/beyond.md's chattering table: ``omnismc.studies.robustness.switching_study()``."""
    from omnismc.studies.robustness import switching_study

    return {"rows": switching_study()}


@functools.cache
def robustness() -> Dict[str, Any]:
    """docs/beyond.md's mismatch table and Monte Carlo: ``robustness_study(n=200, seed=0)``,
    what ``python -m omnismc robustness`` runs."""
    from omnismc.studies.robustness import robustness_study

    report = robustness_study(n=200, seed=0, progress=False)
    return {"mismatch": report.mismatch, "monte_carlo": report.monte_carlo}


@functools.cache
def identification_accuracy() -> Dict[str, Any]:
    """docs/robot-to-firmware.md's accuracy table: ``examples/python/identification_accuracy.py``'s
    cells for output error on 0.5 s segments, 5 seeds, at 100, 200 and 500 Hz and 0.05 and
    0.5 mm of noise: the |error| % per name over the seeds and the intervals that covered the
    truth."""
    acc = example("identification_accuracy")
    cells = {}
    for rate in (100.0, 200.0, 500.0):
        clean = simulate_experiment(acc.ROBOT, duration=30.0, rate=rate, noise=0.0, seed=0)
        for noise in (5e-5, 5e-4):
            err, _, hit, _ = acc.identify_cell(clean, noise, "output_error", 0.5, 5)
            cells[(noise, rate)] = {"error": err, "covered": sum(hit.values()), "of": 5 * len(hit)}
    return {"cells": cells, "params": acc.PARAMS, "coefficients": COEFFICIENTS}


@functools.cache
def paper_nominal() -> Dict[str, Any]:
    """docs/paper.md's table: the nominal scenario (5 s, Table 1–3) for the paper's ASMC-RBF and
    SMC with and without the model, as ``validate_paper`` runs it."""
    return {c: omnismc.simulate_metrics(omnismc.paper_scenario(c)) for c in ("asmc_rbf", "smc", "smc_no_model")}


@functools.cache
def firmware_point() -> Dict[str, Any]:
    """docs/firmware.md's software-in-the-loop table and sweeps: ``firmware_study()``, what
    ``omnismc firmware`` runs."""
    from omnismc.studies.firmware import firmware_study

    report = firmware_study()
    return {"point": report.point, "sweeps": {s.field: s for s in report.sweeps}}


@functools.cache
def tuning_study() -> Dict[str, Any]:
    """docs/beyond.md's robust-tuning table: ``examples/python/tuning_study.py``'s rows (Λ and η
    tuned for the p95 over 16 plants, 400 candidates, then 64 held-out plants) and the
    normalised ASMC-RBF tuned for the max over 32 plants. Several minutes."""
    study = example("tuning_study")
    rows = []
    for c in study.CONTROLLERS:
        paper_row, tuned_row, _ = study.tune_and_hold_out(c)
        rows += [paper_row, tuned_row]
    _, worst_case, _ = study.tune_and_hold_out("asmc_rbf_normalized", n_plants=32, objective="max_steady_state_error")
    return {"rows": rows, "worst_case": worst_case}


def _code_and_data(path: Path) -> int:
    """text + data bytes (``size -t``'s total line for an archive, its one line for a program)."""
    out = subprocess.run(["size", "-t", str(path)], capture_output=True, text=True, check=True).stdout
    text, data = out.strip().splitlines()[-1].split()[:2]
    return int(text) + int(data)


@functools.cache
def c_library_sizes() -> Dict[str, Any]:
    """docs/robot-to-firmware.md's library sizes: ``capi/install.sh --firmware`` into a
    temporary prefix (a release build), then ``examples/c/paper.c`` linked against the hosted
    and the firmware archive as ``examples/c/cmake.sh`` does (Release: -O3). Bytes."""
    with tempfile.TemporaryDirectory(prefix="omnismc-sizes-") as tmp:
        prefix = Path(tmp) / "prefix"
        subprocess.run(["bash", str(ROOT / "capi" / "install.sh"), "--prefix", str(prefix), "--firmware"], check=True)
        lib = prefix / "lib"
        programs = {}
        for name, archive, system in (
            ("static", "libomnismc.a", ["-lm", "-lpthread", "-ldl"]),
            ("firmware", "libomnismc_firmware.a", ["-lm"]),
        ):
            exe = Path(tmp) / f"paper_{name}"
            cmd = ["cc", "-O3", "-DNDEBUG", "-std=c11", f"-I{prefix / 'include'}", str(ROOT / "examples/c/paper.c")]
            subprocess.run([*cmd, str(lib / archive), *system, "-o", str(exe)], check=True)
            programs[name] = _code_and_data(exe)
        firmware = lib / "libomnismc_firmware.a"
        members = subprocess.run(["ar", "tv", str(firmware)], capture_output=True, text=True, check=True).stdout
        builtins = sum(int(line.split()[2]) for line in members.splitlines() if "compiler_builtins" in line)
        with tempfile.TemporaryDirectory() as unpack:
            subprocess.run(["ar", "x", str(firmware)], cwd=unpack, check=True)
            own = sum(_code_and_data(p) for p in Path(unpack).glob("omnismc_capi*.o"))
        return {
            "hosted_archive": (lib / "libomnismc.a").stat().st_size,
            "firmware_archive": firmware.stat().st_size,
            "firmware_builtins": builtins,
            "firmware_code": _code_and_data(firmware),
            "capi_object": own,
            "paper_firmware": programs["firmware"],
            "paper_static": programs["static"],
        }


#: docs/beyond.md's far starts: (position offset m along x, heading offset rad) from the
#: circle's start pose (0.3, 0, 0).
FAR_STARTS = [(d, yaw) for d in (0.0, 0.1, 0.3, 1.0) for yaw in (0.0, 0.5)]


@functools.cache
def far_start() -> Dict[str, Any]:
    """docs/beyond.md's far-start table: each controller from each offset under
    ``input_limit = 68.24``, steady state from 3 s (the scenario of test_beyond.py's far start)."""
    runs = {}
    for d, yaw in FAR_STARTS:
        for c in ("smc", "asmc_rbf", "asmc_rbf_normalized"):
            sc = omnismc.paper_scenario(
                c, initial_state=[0.3 + d, 0.0, yaw, 0, 0, 0], input_limit=68.24, metrics={"steady_state_from": 3.0}
            )
            runs[(d, yaw, c)] = omnismc.simulate_metrics(sc)
    return {"runs": runs}


#: docs/adaptation.md's learning laws (the normalised ASMC-RBF's ``controller.asmc_rbf``
#: settings) and its cases (5 s runs, steady state from 2 s).
LAWS = {
    "as before": {"estimate_range": None},
    "normalised gradient, band s₀ = 0.01 m/s": {"estimate_range": None, "adaptation_band": 0.01},
    "normalised gradient, s₀ = 0.3 m/s": {"estimate_range": None, "adaptation_band": 0.3},
    "e-modification σₑ = 10 /m": {"estimate_range": None, "e_modification": 10.0},
    "band 0.1 + e-modification 10": {"estimate_range": None, "adaptation_band": 0.1, "e_modification": 10.0},
    "**physical range of the estimates, κ = 5**": {},
}


@functools.cache
def learning_laws() -> Dict[str, Any]:
    """docs/adaptation.md's table: each law from 1 m and 0.5 rad off and from 0.3 m off under
    ``input_limit = 68.24``, with the mismatch plant (``robustness.MISMATCH``) and on the
    nominal one; the chosen law's far start also with the steady state from 3 s."""
    from omnismc.studies.robustness import MISMATCH

    cases = {
        "far": {"initial_state": [1.3, 0.0, 0.5, 0, 0, 0], "input_limit": 68.24},
        "off": {"initial_state": [0.6, 0.0, 0.0, 0, 0, 0], "input_limit": 68.24},
        "mismatch": {"plant_params": omnismc.RobotParams().scaled(**MISMATCH)},
        "nominal": {},
    }
    errors = {}
    for law, settings in LAWS.items():
        for case, kw in cases.items():
            sc = omnismc.paper_scenario("asmc_rbf_normalized", **kw)
            sc = sc.replace(controller={"asmc_rbf": settings}) if settings else sc
            errors[(law, case)] = omnismc.simulate_metrics(sc).steady_state_error
    far3 = omnismc.paper_scenario("asmc_rbf_normalized", metrics={"steady_state_from": 3.0}, **cases["far"])
    return {"errors": errors, "far_from_3s": omnismc.simulate_metrics(far3).steady_state_error}


@functools.cache
def identification_variants() -> Dict[str, Any]:
    """docs/robot-to-firmware.md's comparisons beside the accuracy table: the same logs
    identified by output error on 0.2 s segments and by equation error (the yardstick), as
    ``examples/python/identification_accuracy.py`` does, and by output error on 0.5 s segments
    for the ratios. Median |error| % per cell and name, and the 0.2 s segments' largest. Minutes."""
    acc = example("identification_accuracy")
    cells = {}
    for rate in (100.0, 200.0, 500.0):
        clean = simulate_experiment(acc.ROBOT, duration=30.0, rate=rate, noise=0.0, seed=0)
        for noise in (5e-5, 5e-4):
            for method, segment in (("output_error", 0.2), ("output_error", 0.5), ("equation_error", 0.2)):
                err, _, _, _ = acc.identify_cell(clean, noise, method, segment, 5)
                cells[(noise, rate, method, segment)] = err
    return {"cells": cells, "params": acc.PARAMS, "coefficients": COEFFICIENTS}


@functools.cache
def compare_default() -> Dict[str, Any]:
    """docs/compare.md's tables and figure: ``omnismc.compare()`` at the default budget, what
    ``python -m omnismc compare`` runs (every controller tuned and scored). Several minutes."""
    return {"result": omnismc.compare(progress=False)}
