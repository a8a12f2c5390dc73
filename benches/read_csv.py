"""Time and peak memory of ``omnismc.logs.read_csv`` against ``pandas.read_csv`` on the same
files, each read in a fresh process (so that its peak RSS is its own). The times are the
reading's; the imports before it are timed apart (omnismc's read_csv imports pandas itself, when
installed, for a file of 8 MB or more: that import is in its time).

python benches/read_csv.py                      # 10^6 and 10^7 rows, in a temporary folder
python benches/read_csv.py --rows 1e6 --as-limit 4e9 --baseline /path/to/old/python

A file has the default columns ``t, x, y, phi, u1, u2, u3`` (t in ms, whole; the others with four
decimals, ~55 bytes a row). omnismc's is timed with pandas installed and as if it were not
(numpy's parser). ``--as-limit`` also reads each file with omnismc under that
address-space limit (``prlimit --as``); ``--baseline`` also times an other checkout's reader
(its ``python`` folder first on the path).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Dict, List, Optional

CHILD = """
import resource, sys, time
which, path = sys.argv[1], sys.argv[2]
t0 = time.perf_counter()
if which == "pandas":
    import pandas
    read = lambda: pandas.read_csv(path, comment="#")
else:
    if which == "omnismc-without-pandas":
        sys.modules["pandas"] = None  # as if it were not installed: numpy's parser
    from omnismc.logs import read_csv
    read = lambda: read_csv(path)
imports = time.perf_counter() - t0
with open("/proc/self/statm") as f:
    before = int(f.read().split()[1]) * resource.getpagesize()
t0 = time.perf_counter()
try:
    rows = len(read())
except Exception as e:  # the figure to report, whatever it is
    rows = f"{type(e).__name__}: {str(e)[:160]}"
seconds = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(repr({"seconds": seconds, "imports": imports, "peak": peak, "before": before, "rows": rows}))
"""


def write_log(path: Path, rows: int) -> None:
    """``rows`` rows, the time increasing (ms), the other cells from a pool of 4-decimal values."""
    import numpy as np

    rng = np.random.default_rng(0)
    pool = [",".join(f"{v:.4f}" for v in rng.standard_normal(6)) for _ in range(997)]
    with open(path, "w") as f:
        f.write("# units: t [ms]\nt,x,y,phi,u1,u2,u3\n")
        for start in range(0, rows, 100_000):
            f.write("".join(f"{k},{pool[k % 997]}\n" for k in range(start, min(rows, start + 100_000))))


def measure(which: str, path: Path, python_path: Optional[str] = None, limit: Optional[int] = None) -> Dict:
    env = dict(os.environ)
    if python_path:
        env["PYTHONPATH"] = python_path + os.pathsep + env.get("PYTHONPATH", "")
    command: List[str] = [sys.executable, "-c", CHILD, which, str(path)]
    if limit:
        command = ["prlimit", f"--as={limit}", *command]
    out = subprocess.run(command, capture_output=True, text=True, env=env, check=True)
    return eval(out.stdout.strip().splitlines()[-1])  # noqa: S307 - our own child's repr


def report(label: str, m: Dict, reference: Optional[Dict] = None) -> None:
    ratio = ""
    if reference is not None and isinstance(m["rows"], int):
        ratio = (
            f"  ({m['seconds'] / reference['seconds']:.2f}x the time, {m['peak'] / reference['peak']:.2f}x the peak)"
        )
    rows = m["rows"] if isinstance(m["rows"], str) else f"{m['rows']:,} rows"
    print(
        f"  {label:<28} {m['seconds']:7.2f} s (imports before {m['imports']:.2f} s)  "
        f"peak RSS {m['peak'] / 1e9:5.2f} GB (after imports {m['before'] / 1e9:4.2f} GB)  {rows}{ratio}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rows", nargs="+", type=float, default=[1e6, 1e7])
    parser.add_argument("--dir", type=Path, default=None, help="where the files are written (default: a temp dir)")
    parser.add_argument("--as-limit", type=float, default=None, help="also read under this address-space limit, B")
    parser.add_argument("--baseline", default=None, help="a python folder whose read_csv is timed too")
    args = parser.parse_args()
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")
    with tempfile.TemporaryDirectory(dir=args.dir) as folder:
        for n in (int(r) for r in args.rows):
            path = Path(folder) / f"log_{n}.csv"
            t0 = time.perf_counter()
            write_log(path, n)
            print(f"{n:,} rows, {path.stat().st_size / 1e9:.3f} GB (written in {time.perf_counter() - t0:.1f} s):")
            pandas = measure("pandas", path)
            report("pandas.read_csv", pandas)
            report("omnismc.logs.read_csv", measure("omnismc", path), pandas)
            report("  without pandas", measure("omnismc-without-pandas", path), pandas)
            if args.as_limit:
                limit = int(args.as_limit)
                report(f"  under --as={limit / 1e9:g} GB", measure("omnismc", path, limit=limit), pandas)
            if args.baseline:
                report("  baseline read_csv", measure("omnismc", path, python_path=args.baseline), pandas)
            path.unlink()


if __name__ == "__main__":
    main()
