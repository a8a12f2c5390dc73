"""Writes ``docs/benchmarks.md``: runs ``benches/compare.py`` (omnismc against numba, numpy, scipy
and python-control, and the Monte Carlo rows; it also rewrites ``benches/compare.json``) and
``benches/monte_carlo.py`` (the lanes' speed-ups), then puts their numbers on the page with the
machine they ran on (CPU model and cores from /proc/cpuinfo), the date, the commit and the code
path the CPU selects.

    pip install '.[bench]' && python benches/benchmarks_page.py [--quick] [--out docs/benchmarks.md]

Takes a few minutes on a 2-core machine (``--quick``: under one, with fewer rounds, for trying
the page out; the page says which). Run it on a quiet machine: the numbers are wall times, and
the page records the load average before and after.
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
import statistics
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path
from typing import Dict, List, Optional, Tuple

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import lanes_paths  # noqa: E402  (benches/lanes_paths.py)
import monte_carlo  # noqa: E402  (benches/monte_carlo.py)

import omnismc  # noqa: E402


def cpuinfo() -> Dict[str, object]:
    """The CPU model, the logical cores and the SIMD flags that choose the code path."""
    model, cores, flags = platform.processor() or platform.machine(), 0, set()
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        text = ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if key == "processor":
            cores += 1
        elif key == "model name":
            model = value.strip()
        elif key == "flags" and not flags:
            flags = set(value.split())
    return {"model": model, "cores": cores or None, "flags": flags}


def code_path(flags: set) -> str:
    """The code paths that ran: single runs' step loop in AVX2 when the CPU has x86-64-v3
    (src/scenario/cpu.rs), the lanes on the instruction set the calibration measured fastest (or
    OMNISMC_LANES_ISA named) for each precision (src/scenario/isa.rs, ``omnismc.lanes_info()``)."""
    v3 = {"avx", "avx2", "fma", "bmi1", "bmi2", "abm", "movbe", "f16c"} <= flags  # abm: lzcnt
    single = "AVX2 (x86-64-v3)" if v3 else "baseline x86-64"
    info = omnismc.lanes_info()
    lanes = ", ".join(f"{p} {info[p]['isa']} ({info[p]['source']})" for p in ("exact", "fast", "f32"))
    return f"single runs: {single} step loop; lanes: {lanes}"


def loadavg() -> str:
    """The 1-minute load average (what else the machine was running), or "unknown"."""
    try:
        return Path("/proc/loadavg").read_text().split()[0]
    except (OSError, IndexError):
        return "unknown"


def git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def sig(x: float) -> str:
    """A table's number: three figures or so, thousands grouped, millions in words."""
    if x >= 1e6:
        return f"{x / 1e6:.1f} million"
    if x >= 100:
        return f"{x:,.0f}".replace(",", " ")
    return f"{x:.1f}" if x >= 10 else f"{x:.2f}"


def row_table(rows: List[Dict[str, object]], names: Dict[str, str]) -> List[str]:
    out = ["| implementation | ns per step | × omnismc | max position gap to omnismc |", "|---|---|---|---|"]
    for r in rows:
        name = str(r["name"])
        if name.startswith("Monte Carlo") or name not in names:
            continue
        gap = r.get("max_position_diff_vs_omnismc_m")
        label = names[name]
        if "compile_seconds" in r:
            label += f" (compile {float(r['compile_seconds']):.1f} s, not counted)"  # type: ignore[arg-type]
        out.append(
            f"| {label} | {sig(float(r['ns_per_step']))} | {sig(float(r['ratio_to_omnismc']))} | "  # type: ignore[arg-type]
            f"{'—' if gap is None else f'{float(gap):.1e} m'} |"  # type: ignore[arg-type]
        )
    return out


SINGLE_NAMES = {
    "omnismc (default: every 10th step kept)": "omnismc, default trace (every 10th step)",
    "omnismc (metrics only)": "omnismc, metrics only",
    "omnismc (decimated 1/100)": "omnismc, every 100th step kept",
    "omnismc (full trace)": "omnismc, full trace (every step, 40 values)",
    "numba @njit loop": "numba `@njit` loop",
    "numpy RK4 loop": "numpy RK4 loop",
    "scipy solve_ivp per sample (ZOH)": "scipy `solve_ivp` restarted every sample (faithful ZOH)",
    "python-control input_output_response": (
        "python-control `input_output_response` (the loop as a discrete-time system)"
    ),
    "scipy solve_ivp, controller in RHS": "scipy `solve_ivp` with the controller in the right-hand side (no hold)",
}


def mc_table(rows: List[Dict[str, object]], summary: Dict[str, object]) -> List[str]:
    out = [
        "| implementation | ns per simulation step | million steps / s / core | × one by one (paired rounds) |",
        "|---|---|---|---|",
    ]
    for r in rows:
        name = str(r["name"])
        if not name.startswith("Monte Carlo"):
            continue
        short = name.split(": ", 1)[1]
        ratio = summary.get(f"{name}: × one by one, paired rounds")
        out.append(
            f"| {short} | {sig(float(r['ns_per_step']))} | {float(r['steps_per_s_per_core']) / 1e6:.2f} | "  # type: ignore[arg-type]
            f"{'—' if ratio is None else f'{float(ratio):.2f}'} |"  # type: ignore[arg-type]
        )
    return out


def lanes_table(ratios: Dict[str, List[float]]) -> List[str]:
    out = ["| variant | × one by one, median | range |", "|---|---|---|"]
    for name, v in ratios.items():
        out.append(f"| {name} | {statistics.median(v):.2f} | {min(v):.2f}–{max(v):.2f} |")
    return out


def paths_table(paths: Dict[Tuple[str, str, int], List[Tuple[float, float]]]) -> List[str]:
    info = omnismc.lanes_info()
    out = ["| precision | instruction set | threads | ns per lane-step | × one by one, median | range |"]
    out.append("|---|---|---|---|---|---|")
    for (precision, isa, threads), v in paths.items():
        r = [x for _, x in v]
        picked = " (picked)" if info[precision]["isa"] == isa else ""
        ns = statistics.median(x for x, _ in v)
        spread = f"{min(r):.2f}–{max(r):.2f}"
        out.append(f"| {precision} | {isa}{picked} | {threads} | {ns:.1f} | {statistics.median(r):.2f} | {spread} |")
    return out


def page(
    data: Dict[str, object],
    ratios: Dict[str, List[float]],
    paths: Dict[Tuple[str, str, int], List[Tuple[float, float]]],
    info: Dict[str, object],
    args: argparse.Namespace,
    command: str,
) -> str:
    rows: List[Dict[str, object]] = data["rows"]  # type: ignore[assignment]
    summary: Dict[str, object] = data["summary"]  # type: ignore[assignment]
    flags: set = info["flags"]  # type: ignore[assignment]
    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    # This script's own outputs do not count as changes to the code measured.
    outputs = (":!benches/compare.json", ":!docs/benchmarks.md")
    changed = git("status", "--porcelain", "--untracked-files=no", "--", ".", *outputs)
    dirty = " (with uncommitted changes)" if changed else ""
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")

    def s(key: str) -> float:
        return float(summary.get(key, float("nan")))  # type: ignore[arg-type]

    steps = f"{int(round(args.t_end / 1e-4)):,}".replace(",", " ")
    lines = [
        "# Benchmarks",
        "",
        "<!-- Generated by benches/benchmarks_page.py: edit that script, then run it again. -->",
        "",
        "This page is written by `benches/benchmarks_page.py`, which runs `benches/compare.py` and",
        "`benches/monte_carlo.py` and puts their numbers here; run it again to measure your machine",
        "(`pip install '.[bench]' && python benches/benchmarks_page.py`). Every number is a wall time",
        "measured in this run, on this machine:",
        "",
        "| | |",
        "|---|---|",
        f"| date | {when} |",
        f"| CPU | {info['model']}, {info['cores']} logical cores (/proc/cpuinfo) |",
        f"| code path | {code_path(flags)} |",
        f"| code | omnismc {version('omnismc')}, commit `{commit}`{dirty} |",
        f"| Python | {platform.python_version()}; numpy {version('numpy')}, numba {version('numba')}, "
        f"scipy {version('scipy')}, python-control {version('control')} |",
        f"| load average (1 min) | {info['load_before']} before, {info['load_after']} after "
        "(other work on the machine slows every row, the threaded ones most) |",
        f"| command | `{command}` |",
        "",
        "A shared or busy machine swings by up to 1.7× from one minute to the next, so the fast runs",
        "are interleaved in shuffled rounds and each ratio is the median of the rounds' own ratios",
        "(paired), not a ratio of medians taken one after the other.",
        "",
        "Paragraphs marked *as measured when written* are not this run's: they are the figures behind",
        "choices in the code, measured when each choice was made (on the machine named, where it is",
        "known) and kept here so that the code's comments keep only the reasons.",
        "",
        "## One closed loop",
        "",
        "The paper's closed loop (ASMC-RBF, dt = 1e-4 s, the controller sampled every step and held, RK4)",
        "run in one process by omnismc and as a user would write it instead. omnismc and numba run",
        f"{args.t_end:g} s ({steps} steps) in {args.repeat} interleaved rounds; the",
        f"numpy, scipy and python-control loops run {args.slow_t_end:g} s and are compared per step (each",
        "step does the same work, so the per-step cost does not depend on the horizon); the",
        f"in-right-hand-side `solve_ivp` runs {args.rhs_t_end:g} s only (sgn makes the adaptive solver crawl)",
        "and is not the same controller, hence its larger gap.",
        "",
        *row_table(rows, SINGLE_NAMES),
        "",
        f"Python call overhead of a 10-step run: {s('call_overhead_10_steps_us'):.0f} µs. The trace's cost over",
        f"metrics only: default trace {100 * s('default_trace_overhead'):+.0f} %, full trace",
        f"{100 * s('full_trace_overhead'):+.0f} %. `simulate_batch` of 32 short runs: "
        f"{s('batch_speedup_2_threads'):.2f}× faster on 2 threads than on 1.",
        f"omnismc's default trace against numba's loop: {s('wheel / numba (goal <= 0.9), paired rounds'):.2f} "
        "(paired rounds; the project aims for at most 0.9).",
        "",
        "*As measured when written*, the figures behind choices in the code:",
        "",
        "- The single run's step loop compiled for AVX2 (x86-64-v3, `src/scenario/cpu.rs`) against the",
        "  baseline: 2408 instructions a paper step instead of 2827 (callgrind), 0.7–0.9× the time. In",
        "  AVX-512 the same loop was 1.2–1.35× slower than in AVX2 (this project's machine, an Intel",
        "  Xeon): single runs stop at AVX2, the lanes take AVX-512.",
        "- `STEP_COST` = 250 ns (`python/omnismc/_api.py`), the estimate of a paper step that sizes",
        "  Monte Carlo chunks and decides on progress bars: a 2-core x86_64 machine.",
        "- `SHORT_RUN` = 100 000 steps (`src/py/detach.rs`), below which a run goes without a watcher",
        "  thread: about 25 ms of a paper run. `CHECK_EVERY` = 4096 steps (`src/sim/mod.rs`) between two",
        "  checks for a stop: about 1 ms of a paper run, so that an interrupted run stops within about a",
        "  millisecond.",
        "- A trace page's first touch (`src/scenario/buffers.rs`): a few µs each in a VM, hence the",
        "  helper thread that touches the pages of a long trace ahead of the writer.",
        "",
        "## Monte Carlo",
        "",
        f"{args.mc_runs} paper runs of {args.mc_t_end:g} s (mass, wheel friction and body inertia × U(0.7, 1.3),",
        f"a constant disturbance up to 0.5 m/s²), {args.mc_repeat} interleaved rounds, on every core but",
        "the first row:",
        "",
        *mc_table(rows, summary),
        "",
        "numba's Monte Carlo agrees with omnismc's steady-state errors to "
        f"{s('monte_carlo_ss_error_gap_vs_numba_m'):.1e} m.",
        "",
        "## SIMD lanes",
        "",
        "`simulate_batch`, `monte_carlo` and Rust's `run_batch`/`run_lanes` group scenarios that are",
        "equal but for the true plant, the start, the seed, the disturbance and the recording, and step",
        "each group of 8 together in structure-of-arrays lanes (`src/lanes/`): one vector instruction",
        "advances 8 runs (one AVX-512 register, or two AVX2 ones; the instruction set is the one",
        "measured fastest at the first batch, `src/scenario/isa.rs`). Each lane does the scalar code's",
        "arithmetic in its order; a diverged",
        "lane is masked and ends as its own run; noise, disturbances, metrics and traces are per lane.",
        "Scenarios with a drifting plant or a software-in-the-loop sensor run one by one.",
        "",
        "| `precision` | maths | error |",
        "|---|---|---|",
        "| `\"exact\"` (default) | the single run's: the crate's `exp` and `sin_cos` (`src/exp.rs`, "
        "`src/trig.rs`), vectorised | none: every result bit-identical to `simulate` (tests) |",
        '| `"fast"` | the same as `"exact"` (its vector `sin_cos` is now every run\'s) | none |',
        '| `"f32"` | every lane in `f32` (time, reference, noise, metrics in `f64`); `exp` in `f32` '
        "(`exp::exp_f32`, table-free); `sin_cos` the `f64` lanes' of the widened angle, rounded "
        "| with tanh or saturation switching each run within 1 % of f64's; under sign switching a single "
        "run's steady-state error is chaotic at 1e-4 m and can differ by tens of percent, a sweep's median "
        "and p95 over ≥ 64 plants within 3 % |",
        "",
        f"Speed-ups over the same runs one by one with `simulate_metrics` (`benches/monte_carlo.py`: "
        f"{args.lanes_runs} paper runs of 1 s, ±30 % mass, friction and inertia and a constant disturbance, "
        f"{args.lanes_repeat} interleaved repeats):",
        "",
        *lanes_table(ratios),
        "",
        f"Each instruction set this CPU runs, forced with `lanes_isa` (`benches/lanes_paths.py`: "
        f"{args.paths_runs} paper runs of {args.paths_t_end:g} s, {args.paths_rounds} shuffled rounds; "
        "ns per lane-step is one run's step; × one by one against `simulate_metrics` on one core):",
        "",
        *paths_table(paths),
        "",
        "*As measured when written*:",
        "",
        "- libm's `exp`, called lane by lane, was half of a lane-step's instructions: hence the crate's",
        "  own `exp` (`src/exp.rs`), vectorised and bit-identical in a single run and in every lane.",
        "- libm's `sin_cos`, called lane by lane, was about 13 % of an exact lane-step's instructions:",
        '  hence the crate\'s own `sin_cos` (`src/trig.rs`, the branch-free one that only `"fast"` lanes',
        "  had). On this project's machine (an Intel Xeon, cpuid family 6 model 167, 2 cores, a KVM",
        "  guest; the lanes forced to the AVX2 path; 2 × 31 interleaved rounds, medians; the machine",
        "  loaded): a single run 324–328 ns a step before, 319–346 after (0.99–1.00× paired, no slowdown",
        "  beyond the noise), an exact lane-step 137–144 ns before, 119–129 after (0.90–0.93× paired);",
        "  exact lanes 2.36–2.41× faster than their own single run before, 2.63× after. Callgrind (AVX2):",
        "  2423 instructions a single step before, 2371 after; 947 an exact lane-step before, 844 after.",
        "- Gathers on the AVX-512 path (the same machine, quiet): `within`'s `&` fold over the weights and",
        "  a trace row's lane extraction made 16 and 1 gathers a kernel; without them an exact lane-step",
        "  took 77.5–82.1 ns against 82.7–86.9 (3 paired runs), and AVX2's 838 instructions did not move.",
        "  The `exp`'s two table reads read out of line instead (not kept): AVX-512 exact 159 → 175 ns,",
        "  fast 134 → 144, f32 158 → 142, AVX2 exact 239 → 281 (loaded), +10 % instructions on AVX2.",
        "  Kept: both values of an entry in one 16-byte entry, which no gather loads (`exp::TABLE`): the",
        "  AVX-512 kernels read each lane's entry with scalar loads, as AVX2 did (LLVM splits it in two",
        "  8-byte loads: 16 loads and 22 shuffles an exp of 8 lanes where 2 gathers were, about 250 more",
        "  instructions an exact lane-step, counted in the disassembly; callgrind cannot run AVX-512).",
        "  Both builds in one process (`benches/two_builds.py`, 256 runs of 1 s, 5 processes of 9–25",
        "  interleaved rounds; before 51756f0, after with f32's `sin_cos` below): exact lanes × one by",
        "  one 3.10/3.12/3.69/3.99/3.16 before, 3.05/2.99/3.59/3.63/3.02 after (0.91–0.98 paired, median",
        "  0.96), `monte_carlo` exact on 2 threads 0.82–0.99 (median 0.93), f32 0.99–1.13 (median",
        "  1.06). So the rule costs exact lanes about 4 % on this host, where gathers are fast; where a",
        "  gather costs ~27 cycles it saves 90 of them a step. Across processes (5 alternated, 16 runs)",
        "  the difference was lost in the noise. Callgrind (AVX2): 838 → 848 instructions an exact",
        "  lane-step, 2337 → 2335 a single step.",
        "- A Monte Carlo draw's scenario (`Scenario.replace` of the paper's): 195 µs, 99 % of it the",
        "  reference's 2001-sample check, repeated for every run; 42 µs once the check is kept when the",
        "  reference, `t_end` and `state_bound` do not change and paths are formatted only for errors.",
        '- `"f32"` under sign switching (`simulate_batch`, `monte_carlo`): one run differed from its f64',
        "  twin by up to 30 % (128 plants, ±30 %: SMC 29 %, the normalised ASMC-RBF 13 %, the paper's",
        "  3.7 %); the sweep's median and 95th percentile over 64 plants within 1.2 % (what the tests",
        "  require: 3 %). An f32 run alone (`expf`) against the same run in a lane: up to 3e-7 m apart",
        "  with the f64 `exp` rounded, 4.6e-6 m with `exp_f32`, 4.2e-6 m with the f64 `sin_cos` rounded too",
        "  (8 paper runs of 5 s); `exp_f32` took an",
        "  f32 lane-step from 655 to 506 instructions (callgrind, AVX2).",
        "",
        "## Memory and identification",
        "",
        "*As measured when written*, the figures behind the up-front checks and a default:",
        "",
        "- Building a scenario from Python (`src/py/convert.rs`): peaks of ~85 bytes a number given",
        "  (arrays included) and ~46 bytes a byte of TOML text, against reservations of 128 and 64; a",
        "  numpy array's element takes ~32 bytes as a value in Rust and ~85 to build from, against a",
        "  check of 160. Before the check, reading 10⁶ rows under a 300 MB limit aborted the process.",
        "- A tuning (`python/omnismc/tuning.py`): 19 KB a plant for a batch of 20 000 SMC or ASMC-RBF",
        "  plants, against `BYTES_PER_PLANT` = 24 KB.",
        "- `omnismc.identify` of a 30 s, 200 Hz log: 0.3 s with one BLAS thread, 2.4–3 s with",
        "  OpenBLAS's two threads beside a busy core (8 times slower): hence the one BLAS thread",
        "  (`python/omnismc/identify.py`).",
        "",
        "## Elsewhere",
        "",
        "- `cargo bench` (criterion, `benches/core.rs`): the plant derivative, an RK4 step, each",
        "  controller's update, a 10 s paper run, the lanes per precision, and the floor of the",
        "  transcendental calls a step must make (3 `sin_cos`, 15 `exp`).",
        "- `benches/instructions.sh` (callgrind): instructions per step of a paper run and per",
        "  lane-step of each precision; counts, unlike times, do not move on a loaded machine.",
        "- `examples/update_cost.rs`: instructions of one controller update in `f32` and `f64` (see",
        "  [Firmware and the C API](firmware.md#cost-of-one-update)).",
        "- `benches/env_steps.py`: steps per second of the gymnasium environment.",
        "- `benches/two_builds.py`: two builds (two commits) in one process, rounds interleaved, for a",
        "  difference of a few percent that the noise between processes hides.",
        "",
    ]
    return "\n".join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    ap.add_argument("--quick", action="store_true", help="fewer rounds and runs (to try the page out)")
    args = ap.parse_args(argv)
    quick = args.quick
    args.t_end, args.slow_t_end, args.rhs_t_end = 10.0, 1.0, 0.005
    args.repeat, args.mc_runs, args.mc_t_end, args.mc_repeat = (5, 200, 1.0, 2) if quick else (15, 1000, 1.0, 3)
    args.lanes_runs, args.lanes_repeat = (64, 2) if quick else (128, 5)
    # The per-path table: long enough that a round outlasts the host's noise (64 runs of 0.5 s
    # gave ranges of ±30 %).
    args.paths_runs, args.paths_t_end, args.paths_rounds = (32, 0.5, 2) if quick else (256, 1.0, 7)
    if quick:
        args.slow_t_end, args.rhs_t_end = 0.3, 0.002
    command = "python benches/benchmarks_page.py" + (" --quick" if quick else "")
    load_before = loadavg()
    with tempfile.TemporaryDirectory() as tmp:
        out_json = ROOT / "benches" / "compare.json" if not quick else Path(tmp) / "compare.json"
        compare = [
            sys.executable,
            str(HERE / "compare.py"),
            f"--t-end={args.t_end}",
            f"--slow-t-end={args.slow_t_end}",
            f"--rhs-t-end={args.rhs_t_end}",
            f"--repeat={args.repeat}",
            f"--mc-runs={args.mc_runs}",
            f"--mc-t-end={args.mc_t_end}",
            f"--mc-repeat={args.mc_repeat}",
            f"--json={out_json}",
        ]
        print("+", " ".join(compare[1:]), flush=True)
        subprocess.run(compare, check=True)
        data = json.loads(out_json.read_text())
    print(f"+ monte_carlo.measure({args.lanes_runs} runs, {args.lanes_repeat} repeats)", flush=True)
    ratios = monte_carlo.measure(args.lanes_runs, 1.0, args.lanes_repeat)
    print(f"+ lanes_paths.measure({args.paths_runs} runs, {args.paths_rounds} rounds)", flush=True)
    paths, _ = lanes_paths.measure(args.paths_runs, args.paths_t_end, args.paths_rounds)
    info = {**cpuinfo(), "load_before": load_before, "load_after": loadavg()}
    text = page(data, ratios, paths, info, args, command)
    Path(args.out).write_text(text, encoding="utf-8")
    print(f"written {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
