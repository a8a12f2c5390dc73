"""Where a firmware update's instructions go, from QEMU's exec trace, and an independent check of
the SysTick count the firmware reports.

QEMU runs the image with ``-singlestep -d exec,nochain`` (every instruction its own block,
logged each time it runs); a scenario's first ``--samples`` control samples are exchanged as in
``omnismc pil``. The script then

* counts the instructions executed between the firmware's two SysTick reads around each update
  (the addresses of the loads from SysTick's current-value register, 0xE000E018) and compares
  them with what the firmware reported (the OUTPUT frames' count);
* splits the instructions of all updates by function, through the debug info's inlining chains
  (LTO inlines the controller into ``serve``): libm's and compiler_builtins' functions (expf,
  sincosf, soft-float f64) by name, the rest by the innermost omnismc function.

Run: ``PYTHONPATH=python python benches/firmware_profile.py examples/scenarios/paper_nominal.toml
--target cortex-m4f --samples 50``.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import tempfile
from collections import Counter
from pathlib import Path
from typing import Dict, List

import omnismc
from omnismc._core import _FirmwareLoop
from omnismc._pil_build import KINDS, TARGETS, build_image, cache_dir
from omnismc._pil_link import Link
from omnismc.files import load_scenario

SYST_CVR = 0xE000E018


def systick_reads(elf: Path) -> List[int]:
    """Addresses of the loads of SysTick's current value: ``ldr rY, [rX, #off]`` where ``rX``
    was last set to an address (``movw``/``movt`` pair, or a literal-pool load the disassembly
    annotates) with address + off = 0xE000E018."""
    dis = subprocess.run(
        ["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    words = {
        int(m.group(1), 16): int(m.group(2), 16)
        for m in re.finditer(r"^\s*([0-9a-f]+):\s+\.word\s+0x([0-9a-f]+)", dis, re.MULTILINE)
    }
    reads = []
    regs: Dict[str, int] = {}
    for line in dis.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(\S+)\s+([^@;]*)(.*)", line)
        if not m:
            continue
        addr, op, args, note = int(m.group(1), 16), m.group(2), m.group(3).strip(), m.group(4)
        dst = args.split(",")[0].strip()
        imm = re.search(r"#(\d+)", args)
        if op.startswith("movw") and imm:
            regs[dst] = int(imm.group(1))
        elif op.startswith("movt") and imm and dst in regs:
            regs[dst] = (regs[dst] & 0xFFFF) | (int(imm.group(1)) << 16)
        elif op.startswith("ldr") and "[pc" in args:
            pool = re.search(r"\(([0-9a-f]+) <", note)
            regs[dst] = words.get(int(pool.group(1), 16), -1) if pool else -1
        else:
            mm = re.match(r"ldr(?:\.w)?$", op)
            base = re.match(r"\w+, \[(\w+)(?:, #(\d+))?\]$", args)
            if mm and base and regs.get(base.group(1), -1) + int(base.group(2) or 0) == SYST_CVR:
                reads.append(addr)
            if dst in regs and not op.startswith(("str", "cmp", "tst", "b")):
                regs.pop(dst, None)
    return reads


def owners(elf: Path, pcs: List[int]) -> Dict[int, str]:
    """Each address's owner for the split, through its inlining chain (``addr2line -i``,
    innermost first): the outermost libm or compiler_builtins function (expf, sincosf,
    soft-float, mem*), else the innermost omnismc one, else the innermost."""
    unique = sorted(set(pcs))
    out = subprocess.run(
        ["arm-none-eabi-addr2line", "-f", "-i", "-C", "-a", "-e", str(elf), *[hex(a) for a in unique]],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    chains: Dict[int, List[str]] = {}
    current, lines = -1, 0
    for line in out:
        if re.fullmatch(r"0x[0-9a-f]+", line):
            current, lines = int(line, 16), 0
            chains[current] = []
            continue
        if lines % 2 == 0:  # function names and file:line locations alternate
            chains[current].append(re.sub(r"::h[0-9a-f]{16}$", "", line))
        lines += 1

    def plain(name: str) -> str:
        while re.search(r"<[^<>]*>", name):
            name = re.sub(r"<[^<>]*>", "", name)
        return name

    def owner(chain: List[str]) -> str:
        maths = [n for n in chain if n.startswith(("libm::", "compiler_builtins::", "__aeabi"))]
        if maths:
            return plain(maths[-1])
        ours = [n for n in chain if "omnismc::" in n]
        return plain(ours[0]) if ours else (chain[0] if chain else "?")

    return {a: owner(chains.get(a, [])) for a in unique}


def trace_pcs(log: Path) -> List[int]:
    """The PC of every instruction executed, in order, from a ``-singlestep -d exec`` log."""
    pcs = []
    pat = re.compile(rb"Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/")
    with open(log, "rb") as f:
        for line in f:
            m = pat.match(line)
            if m:
                pcs.append(int(m.group(1), 16))
            elif line.startswith(b"cpu_io_recompile") and pcs:
                # An I/O access under -icount: the block is rewound and run again (logged twice).
                pcs.pop()
    return pcs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file")
    ap.add_argument("--target", choices=tuple(TARGETS), default="cortex-m4f")
    ap.add_argument("--profile", default="firmware")
    ap.add_argument("--samples", type=int, default=50)
    ap.add_argument("--controller", help="the paper's scenario with this controller preset, instead of the file's")
    ap.add_argument(
        "--heading", type=float, help="start at this heading, rad (libm's sincosf is quicker near 0 than elsewhere)"
    )
    args = ap.parse_args()
    scenario, _ = load_scenario(args.file)
    if args.controller:
        scenario = omnismc.paper_scenario(controller=args.controller)
    if args.heading is not None:
        start = list(scenario.initial_state or [0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
        scenario = scenario.replace(initial_state=[*start[:2], args.heading, *start[3:]])
    host = _FirmwareLoop(scenario)
    image = build_image(scenario, args.target, "rust", KINDS[host.kind], args.profile, cache_dir(None))
    spec = TARGETS[args.target]
    reported = []
    with tempfile.TemporaryDirectory() as d:
        log = Path(d) / "exec.log"
        extra = ["-singlestep", "-d", "exec,nochain", "-D", str(log)]
        with Link(image.elf, spec["board"], spec["cpu"], 120.0, extra) as link:
            link.hello()
            for _ in range(args.samples):
                payload = host.sample()
                u, _, n = link.exchange(payload)
                reported.append(n)
                host.step(u)
            link.bye()
        pcs = trace_pcs(log)
    reads = set(systick_reads(image.elf))
    at = [i for i, pc in enumerate(pcs) if pc in reads]
    # Pairs of reads: the calibration pair at boot, then one pair per update.
    pairs = [(at[i], at[i + 1]) for i in range(0, len(at) - 1, 2)]
    updates = pairs[1:]
    counts = [b - a - 1 for a, b in updates]
    inside = [pc for a, b in updates for pc in pcs[a + 1 : b]]
    owner = owners(image.elf, inside)
    split: Counter = Counter(owner[pc] for pc in inside)
    total = sum(split.values())
    print(f"{image.elf}: {len(updates)} updates traced")
    if counts:
        diffs = [abs(c - r) for c, r in zip(counts, reported)]
        print(
            f"  trace: {sum(counts) / len(counts):.1f} mean, {max(counts)} max instructions between the SysTick reads"
        )
        print(f"  SysTick: {sum(reported) / len(reported):.1f} mean, {max(reported)} max (the firmware's report)")
        print(f"  largest difference {max(diffs)} instructions (the calibration subtracts the reads' own)")
    print("  instructions by function (all traced updates):")
    for name, n in split.most_common(15):
        print(f"    {100 * n / total:5.1f} %  {n / len(updates):8.1f} per update  {name}")


if __name__ == "__main__":
    main()
