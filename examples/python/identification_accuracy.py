"""The identification accuracy table of docs/robot-to-firmware.md: noise × rate × parameter.

    pip install '.[test]' && python examples/python/identification_accuracy.py [--seeds 5]

A robot unlike Table 1 (12 kg, I_v 0.9 kg·m², c 0.3, I_w 0.015 kg·m², r 0.03 m, L 0.2 m,
k 0.5) is logged through the identification experiment (30 s of a figure-eight with yaw and a
multisine on the inputs, :func:`omnismc.identify.simulate_experiment`) at each rate, with pose
noise of each level (the heading's: noise / 0.2 m) drawn by each seed; each log is identified
with 0.5 s segments (the default) and 0.2 s ones for comparison, the geometry and the drive gain
known. Each cell: the median and the largest |error| over the seeds, and the median stated
standard deviation, in %; then the equation-error yardstick on the same logs and the interval
coverage.
"""

import argparse
import time

import numpy as np

import omnismc
from omnismc.identify import COEFFICIENTS, coefficients_of, identify, simulate_experiment
from omnismc.logs import Log

ROBOT = omnismc.RobotParams(
    mass=12.0,
    body_inertia=0.9,
    wheel_distance=0.2,
    drive_gain=0.5,
    wheel_friction=0.3,
    wheel_inertia=0.015,
    wheel_radius=0.03,
)
KNOWN = {k: getattr(ROBOT, k) for k in ("wheel_distance", "wheel_radius", "drive_gain")}
PARAMS = ("mass", "body_inertia", "wheel_friction", "wheel_inertia")


def identify_cell(clean: Log, noise: float, method: str, segment: float, seeds: int) -> tuple:
    """One cell of the table: ``clean`` with pose noise of ``noise`` m (seeds 1000, 1001, …)
    identified ``seeds`` times. Returns the |error| % per name over the seeds, the stated
    standard deviation % per parameter, how many intervals covered the truth, and the median
    seconds per identification."""
    truth = {**ROBOT.to_dict(), **coefficients_of(ROBOT.to_dict())}
    names = PARAMS + COEFFICIENTS
    err, std, hit, secs = {n: [] for n in names}, {n: [] for n in PARAMS}, {n: 0 for n in PARAMS}, []
    for seed in range(seeds):
        rng = np.random.default_rng(1000 + seed)
        pose = clean.pose + rng.standard_normal(clean.pose.shape) * np.array([noise, noise, noise / 0.2])
        t0 = time.perf_counter()
        ident = identify(Log(clean.t, pose, clean.inputs), KNOWN, method=method, segment=segment)
        secs.append(time.perf_counter() - t0)
        values = {**ident.estimate, **ident.coefficients}
        for n in names:
            err[n].append(abs(values[n] / truth[n] - 1) * 100)
        for n in PARAMS:
            std[n].append(100 * ident.std[n] / ident.estimate[n])
            lo, hi = ident.interval[n]
            hit[n] += lo <= truth[n] <= hi
    return err, std, hit, float(np.median(secs))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--rates", type=float, nargs="+", default=[100.0, 200.0, 500.0])
    parser.add_argument("--noises", type=float, nargs="+", default=[5e-5, 5e-4])
    args = parser.parse_args()
    names = PARAMS + COEFFICIENTS
    rows = {}
    for rate in args.rates:
        clean = simulate_experiment(ROBOT, duration=30.0, rate=rate, noise=0.0, seed=0)
        for noise in args.noises:
            for method, segment in (("output_error", 0.2), ("output_error", 0.5), ("equation_error", 0.2)):
                rows[(rate, noise, method, segment)] = identify_cell(clean, noise, method, segment, args.seeds)
    for method, segment in (("output_error", 0.2), ("output_error", 0.5), ("equation_error", 0.2)):
        print(
            f"\n{method}, {segment} s segments: median / max |error| over {args.seeds} seeds, % "
            "(median stated standard deviation, %)"
        )
        keys = [(r, n) for r in args.rates for n in args.noises]
        print("| parameter | " + " | ".join(f"{n * 1e3:g} mm, {r:g} Hz" for r, n in keys) + " |")
        print("|---|" + "---|" * len(keys))
        for name in names:
            cells = []
            for r, n in keys:
                err, std, _, _ = rows[(r, n, method, segment)]
                cell = f"{np.median(err[name]):.2f} / {np.max(err[name]):.2f}"
                if name in std:
                    cell += f" ({np.median(std[name]):.2f})"
                cells.append(cell)
            print(f"| {name} | " + " | ".join(cells) + " |")
        cover = [sum(rows[(r, n, method, segment)][2].values()) for r, n in keys]
        total = args.seeds * len(PARAMS)
        print("| 95 % intervals covering the truth | " + " | ".join(f"{c}/{total}" for c in cover) + " |")
        print(
            "| seconds per identification (median) | "
            + " | ".join(f"{rows[(r, n, method, segment)][3]:.1f}" for r, n in keys)
            + " |"
        )


if __name__ == "__main__":
    main()
