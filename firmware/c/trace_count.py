"""Checks the SysTick instruction count of firmware/c once another way: QEMU's exec trace.

    python firmware/c/trace_count.py cortex-m4f asmc_rbf [--samples 5]

runs the image twice on the same samples: under `-icount` (the firmware's own count, from SysTick)
and under `-singlestep -d exec,nochain` (one translation block per instruction, each logged), where
the instructions of each update are the trace lines from the entry of the controller's update to
the instruction after its call. Prints both per sample and their differences as JSON: the
difference is the counter's own reading overhead that the calibration does not take off and its
resolution (40/2^N instructions a SysTick tick).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import tempfile
from pathlib import Path

import drive

UPDATE = {"smc": "omnismc_smc_f32_update", "asmc_rbf": "omnismc_asmc_rbf_f32_update"}
UPDATE["asmc_rbf_normalized"] = UPDATE["asmc_rbf"]


def call_sites(elf: Path, function: str) -> tuple[int, int]:
    """The update's entry and the return address of its one call (from the disassembly)."""
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", str(elf)], capture_output=True, text=True, check=True).stdout
    entry = int(re.search(rf"^([0-9a-f]+) <{function}>:", dis, re.M).group(1), 16)
    call = re.search(rf"^\s*([0-9a-f]+):\s+([0-9a-f]{{4}} [0-9a-f]{{4}})\s+bl\s+[0-9a-f]+ <{function}>", dis, re.M)
    return entry, int(call.group(1), 16) + 4


def traced_counts(target: str, elf: Path, frames: list[bytes], entry: int, back: int) -> list[int]:
    board, cpu = drive.BOARDS[target]
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "exec.log"
        q = drive.Qemu(
            target, elf, timeout=120.0, extra=["-singlestep", "-d", "exec,nochain", "-D", str(log)], icount=False
        )
        try:
            q.read(12)
            for f in frames:
                q.send(f)
                q.read(drive.OUTPUT.size)
            q.send(b"Q")
            q.read(drive.BYE.size)
        finally:
            q.close()
        counts, inside = [], None
        pc = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")
        with log.open() as lines:
            for line in lines:
                m = pc.match(line)
                if not m:
                    continue
                at = int(m.group(1), 16) & ~1
                if at == entry and inside is None:
                    inside = 0
                if inside is not None:
                    if at == back:
                        counts.append(inside)
                        inside = None
                    else:
                        inside += 1
        return counts


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("target", choices=sorted(drive.BOARDS))
    p.add_argument("kind", choices=sorted(drive.KINDS))
    p.add_argument("--samples", type=int, default=5)
    p.add_argument("--shift", type=int, default=3)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scenario = drive.paper_scenario_file(a.kind, Path(tmp))
        elf = Path(tmp) / "fw.elf"
        drive.build(a.target, a.kind, elf, scenario)
        frames = drive.paper_samples(a.samples, scenario)
        q = drive.Qemu(a.target, elf, a.shift)
        try:
            q.read(12)
            systick = []
            for f in frames:
                q.send(f)
                systick.append(drive.OUTPUT.unpack(q.read(drive.OUTPUT.size))[5])
            q.send(b"Q")
            q.read(drive.BYE.size)
        finally:
            q.close()
        traced = traced_counts(a.target, elf, frames, *call_sites(elf, UPDATE[a.kind]))
    diff = [s - t for s, t in zip(systick, traced)]
    print(
        json.dumps({"target": a.target, "kind": a.kind, "systick": systick, "exec_trace": traced, "difference": diff})
    )


if __name__ == "__main__":
    main()
