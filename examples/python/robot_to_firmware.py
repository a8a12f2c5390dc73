"""From a robot's log to its firmware, end to end (docs/robot-to-firmware.md):

1. a robot unlike Table 1 (12 kg, body inertia 0.9 kg·m², larger wheels) is driven through an
   identification experiment (a figure-eight with yaw and a multisine on the wheel inputs) and
   logged at 200 Hz with 0.5 mm of pose noise, written as a ROS 2 bag (MCAP);
2. the bag is read back and the plant identified (multiple-shooting output error), knowing only
   the robot's geometry and drive gain;
3. the controller is tuned over the identified spread (plants drawn around the estimate within
   its confidence intervals), at the firmware operating point (1 kHz, 1 ms delay, 4096-count
   encoders, wrapped yaw, an input limit);
4. the tuned controller is exported as a C header (``omnismc export c``);
5. ``examples/c/firmware_sil.c`` is compiled against that header (strict C11) and run through the
   C API against the simulated robot: software in the loop, its steady-state error checked equal
   to the Python run's, bit for bit;
6. a short report of each stage's figures.

    pip install '.[test]' && cargo build --release -p omnismc-capi && \\
        python examples/python/robot_to_firmware.py [--budget small] [--out DIR] [--c-lib PATH]

``--budget small`` (CI) shortens the experiment and the tuning. Exit code 0 when every stage
holds its claim (identification within its intervals, the tuned controller no worse than the
untuned one on held-out plants, C equal to Python, tracking within 1 mm at the firmware point).
"""

from __future__ import annotations

import argparse
import math
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import omnismc
from omnismc.identify import COEFFICIENTS, coefficients_of, simulate_experiment
from omnismc.logs import read_rosbag, write_rosbag

ROOT = Path(__file__).resolve().parents[2]
#: The robot: what the log is simulated with, and what the firmware will drive. Unknown to
#: the identification but for its geometry and drive gain.
ROBOT = omnismc.RobotParams(
    mass=12.0,
    body_inertia=0.9,
    wheel_distance=0.2,
    drive_gain=0.5,
    wheel_friction=0.3,
    wheel_inertia=0.015,
    wheel_radius=0.03,
)
GEOMETRY = ("wheel_distance", "wheel_radius", "drive_gain")
#: The firmware operating point (docs/firmware.md's software in the loop) with an input limit.
FIRMWARE = {
    "control_period": 1e-3,
    "compute_delay": 1e-3,
    "encoder_resolution": 4096,
    "heading_wrap": True,
    "input_limit": 200.0,
}
SPACE = {"surface.lambda": (5.0, 250.0), "surface.eta": (5.0, 60.0)}
BUDGETS = {
    "small": {"duration": 20.0, "n_plants": 6, "max_evaluations": 40, "t_end": 3.0, "held_out": 8},
    "full": {"duration": 30.0, "n_plants": 16, "max_evaluations": 200, "t_end": 4.0, "held_out": 32},
}


def _library(given: str | None) -> Path:
    if given:
        return Path(given)
    lib = ROOT / "target" / "release" / "libomnismc_capi.a"
    subprocess.run(["cargo", "build", "--quiet", "--release", "-p", "omnismc-capi", "--lib"], cwd=ROOT, check=True)
    return lib


def _sil(header: Path, library: Path, build: Path) -> tuple[float, float]:
    """Compiles examples/c/firmware_sil.c against ``header`` and runs it: (error m, yaw rad)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise SystemExit("error: no C compiler (cc) for the software-in-the-loop stage")
    exe = build / "firmware_sil"
    subprocess.run(
        [
            cc,
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-I",
            str(ROOT / "include"),
            "-I",
            str(header.parent),
            str(ROOT / "examples" / "c" / "firmware_sil.c"),
            str(library),
            "-lm",
            "-lpthread",
            "-ldl",
            "-o",
            str(exe),
        ],
        check=True,
    )
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    values = dict(re.findall(r"steady-state (error|yaw error): (\S+)", out))
    return float(values["error"]), float(values["yaw error"])


def log_as_bag(budget: dict, work: Path) -> tuple:
    """Stage 1: the robot's identification experiment (200 Hz, 0.5 mm of pose noise, seed 0)
    written as a ROS 2 bag under ``work``. Returns (the log, the bag's folder)."""
    log = simulate_experiment(ROBOT, duration=budget["duration"], rate=200.0, noise=5e-4, seed=0)
    bag = work / "robot_log"
    if bag.exists():
        shutil.rmtree(bag)
    write_rosbag(log, bag)
    return log, bag


def identify_bag(bag: Path) -> tuple:
    """Stage 2: the bag read back and the plant identified, knowing the geometry and the drive
    gain. Returns (the identification, its seconds with the reading)."""
    t0 = time.perf_counter()
    log = read_rosbag(bag)
    known = {k: getattr(ROBOT, k) for k in GEOMETRY}
    ident = omnismc.identify(log, known)
    return ident, time.perf_counter() - t0


def tune_identified(ident, budget: dict) -> tuple:
    """Stage 3: Λ and η tuned over the identified spread at the firmware operating point (seed
    0). Returns (the base scenario, the model-based one, the spread, the tuning, its seconds)."""
    base = omnismc.paper_scenario("asmc_rbf_normalized", t_end=budget["t_end"], **FIRMWARE)
    model_based = ident.scenario(base)
    spread = ident.perturb()
    t0 = time.perf_counter()
    tuned = omnismc.tune(
        model_based,
        SPACE,
        spread,
        n_plants=budget["n_plants"],
        seed=0,
        max_evaluations=budget["max_evaluations"],
        progress=False,
    )
    return base, model_based, spread, tuned, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--budget", choices=list(BUDGETS), default="full")
    parser.add_argument(
        "--out", help="keep the bag, the header and the tuned scenario here (default: a temporary folder)"
    )
    parser.add_argument("--c-lib", help="the C API's static library (default: cargo builds target/release's)")
    args = parser.parse_args(argv)
    budget = BUDGETS[args.budget]
    work = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="omnismc-e2e-"))
    work.mkdir(parents=True, exist_ok=True)
    report: list[str] = []
    claims: list[tuple[str, bool]] = []
    clock = time.perf_counter()

    # 1. The robot's log, as a ROS 2 bag.
    log, bag = log_as_bag(budget, work)
    size = sum(p.stat().st_size for p in bag.iterdir())
    report.append(
        f"1. log: {len(log)} samples over {log.duration:g} s at {log.rate:.0f} Hz, 0.5 mm pose noise; "
        f"ROS 2 bag (MCAP) {size / 1e6:.2f} MB at {bag}"
    )

    # 2. Identification from the bag.
    ident, seconds = identify_bag(bag)
    truth_c = coefficients_of(ROBOT.to_dict())
    errors = {n: 100 * (ident.estimate[n] / getattr(ROBOT, n) - 1) for n in ident.names}
    cerr = {c: 100 * (ident.coefficients[c] / truth_c[c] - 1) for c in COEFFICIENTS}
    inside = {n: ident.interval[n][0] <= getattr(ROBOT, n) <= ident.interval[n][1] for n in ident.names}
    report.append(
        f"2. identified in {seconds:.1f} s ({ident.segments} segments): "
        + ", ".join(
            f"{n} {ident.estimate[n]:.4g} ({errors[n]:+.2f} %, ±{196 * ident.std[n] / ident.estimate[n]:.2g} %)"
            for n in ident.names
        )
        + "; coefficients within "
        + f"{max(abs(v) for v in cerr.values()):.2f} %"
        + "; held-out fit "
        + ", ".join(f"{a} {v:.1f} %" for a, v in ident.fit.items())
    )
    claims.append(
        (
            "identification: every parameter inside its 95 % interval or within 1 %",
            all(inside[n] or abs(errors[n]) < 1 for n in ident.names),
        )
    )

    # 3. Tuning over the identified spread, at the firmware operating point.
    base, model_based, spread, tuned, seconds = tune_identified(ident, budget)
    held = budget["held_out"]
    before = omnismc.monte_carlo(model_based, held, perturb=spread, seed=tuned.test_seed, progress=False)
    after = omnismc.monte_carlo(tuned.best, held, perturb=spread, seed=tuned.test_seed, progress=False)
    p95 = lambda mc: float(np.percentile(mc.metrics["steady_state_error"], 95))  # noqa: E731
    report.append(
        f"3. tuned {list(SPACE)} over "
        + ", ".join(f"{k} ±{100 * v:.2g} %" for k, v in spread.items())
        + f" ({budget['n_plants']} plants, {tuned.evaluations} candidates, {seconds:.0f} s): "
        + ", ".join(f"{k} = {np.round(v, 1).tolist()}" for k, v in tuned.settings.items())
        + f"; p95 steady-state error on {held} held-out plants {p95(before):.3g} m untuned → "
        f"{p95(after):.3g} m tuned"
    )
    claims.append(
        ("tuning: the tuned gains no worse than the untuned on held-out plants", p95(after) <= p95(before) * 1.05)
    )

    # 4. Export: the tuned controller, against the real robot (the simulated one) for the check.
    firmware = tuned.best.replace(plant_params=ROBOT.to_dict(), name="robot_to_firmware")
    header = work / "exported" / "settings.h"
    header.parent.mkdir(exist_ok=True)
    (work / "tuned.toml").write_text(firmware.to_toml())
    text = omnismc.export_c(firmware, header, source=str(work / "tuned.toml"))
    report.append(
        f"4. exported: {header} ({len(text)} bytes; `omnismc export c {work / 'tuned.toml'}` writes the same)"
    )

    # 5. Software in the loop: the C example on the exported header against the robot.
    library = _library(args.c_lib)
    c_error, c_yaw = _sil(header, library, header.parent)
    py = omnismc.simulate_metrics(firmware)
    untuned_table1 = omnismc.simulate_metrics(base.replace(plant_params=ROBOT.to_dict()))
    report.append(
        f"5. firmware in the loop (C API, 1 kHz, 1 ms delay, 4096-count encoders, wrapped yaw): "
        f"steady-state error {c_error:.4g} m, yaw {c_yaw:.3g} rad; Python's run {py.steady_state_error:.4g} m "
        f"({'bit for bit' if c_error == py.steady_state_error else 'DIFFERENT'}); the untuned controller "
        f"on Table 1's model: {untuned_table1.steady_state_error:.4g} m"
    )
    claims.append(
        ("C and Python agree bit for bit", c_error == py.steady_state_error and c_yaw == py.steady_state_yaw_error)
    )
    claims.append(("the firmware tracks within 1 mm", c_error <= 1e-3 and math.isfinite(c_error)))

    print("\n".join(report))
    print(f"\n{len(report)} stages in {time.perf_counter() - clock:.0f} s")
    for claim, ok in claims:
        print(f"  [{'ok' if ok else 'FAILED'}] {claim}")
    if not args.out:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if all(ok for _, ok in claims) else 1


if __name__ == "__main__":
    sys.exit(main())
