"""The gather guard (docs/architecture.md, lanes): the installed extension, as pip built it,
disassembled with objdump, holds no gather instruction anywhere: in the AVX-512 and AVX2 lane
kernels (which must be found), the baseline ones, or any other function. Gathers cost ~27 cycles on some AVX-512 hosts;
the ones that once crept in were a reordered `&` fold loading each run's values through a vector
of pointers, a trace row's lane extraction from the stack, and the `exp`'s two 8-byte table
reads (now one 16-byte entry, which no gather loads)."""

from __future__ import annotations

import platform
import re
import shutil
import subprocess
from typing import Dict, List

import pytest

import omnismc

pytestmark = pytest.mark.skipif(
    platform.machine() not in ("x86_64", "AMD64"),
    reason="the kernels for AVX-512 and AVX2 exist on x86-64 only",
)

#: The lane kernels: pulp's `vectorize` compiled for AVX-512 (V4) and for AVX2 (V3), legacy mangling.
KERNEL = {"V4": "_ZN4pulp3x862v42V49vectorize", "V3": "_ZN4pulp3x862v32V39vectorize"}


def gathers(disassembly: str) -> Dict[str, List[str]]:
    """Each function of objdump's `disassembly` (``-d --no-show-raw-insn``) with its gather
    instructions, as written."""
    out: Dict[str, List[str]] = {}
    name = None
    for line in disassembly.splitlines():
        head = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if head:
            name = head.group(1)
            out.setdefault(name, [])  # a name may repeat: its gathers add up
            continue
        parts = line.split("\t")
        if name is not None and len(parts) > 1 and "gather" in parts[1].split(" ")[0]:
            out[name].append(parts[1].strip())
    return out


def offences(functions: Dict[str, List[str]]) -> List[str]:
    """What breaks the rule: any gather, in any function."""
    return [f"{name}: {found}" for name, found in functions.items() if found]


def test_the_rule_catches_what_once_crept_in() -> None:
    # The gathers the lanes once had, as objdump printed them (main at c427186 and 51756f0).
    v4 = KERNEL["V4"] + "3imp17h0000000000000000E"
    table = ["vgatherqpd (%r12,%zmm2,8),%zmm4{%k1}", "vpgatherqq 0x0(%r13,%zmm2,8),%zmm3{%k1}"]
    pointers = "vgatherqpd 0x0(,%zmm0,1),%zmm10{%k2}"  # a `&` fold over the weights, run by run
    strided = "vgatherdpd (%r14,%ymm1,1),%zmm0{%k1}"  # a lane's trace row, from the stack
    for found in (table, table[:1], [pointers], [strided]):
        assert offences({v4: found})
    assert offences({KERNEL["V3"] + "3imp17h0000000000000000E": table[:1]})
    assert offences({"_ZN7omnismc5lanes4step17h0000000000000000E": table[:1]})
    assert offences({v4: []}) == []
    # A repeated name keeps the gathers of each copy; a gather's name, not its operands, counts.
    listing = (
        f"0 <{v4}>:\n  1:\t{pointers}\n\n2 <{v4}>:\n  3:\tvaddpd %zmm0,%zmm1,%zmm2\n"
        f"  4:\tvmovdqa 0x10(%rip),%xmm0        # 8 <gather_table>\n"
    )
    assert gathers(listing) == {v4: [pointers]}


def test_no_gathers_in_the_extension() -> None:
    objdump = shutil.which("objdump")
    assert objdump, "objdump (Debian's binutils) is needed: .ci/run installs it"
    library = omnismc._core.__file__
    assert library is not None
    listing = subprocess.run(
        [objdump, "-d", "--no-show-raw-insn", library], capture_output=True, text=True, check=True
    ).stdout
    functions = gathers(listing)
    for kind, prefix in KERNEL.items():
        assert any(name.startswith(prefix) for name in functions), f"no {kind} lane kernel in {library}"
    # Not vacuous: the AVX-512 kernels are disassembled as such (their zmm registers are seen).
    v4 = [line for line in kernel_lines(listing, KERNEL["V4"]) if "%zmm" in line]
    assert v4, "no AVX-512 instruction seen in the V4 lane kernels"
    assert offences(functions) == []


def kernel_lines(disassembly: str, prefix: str) -> List[str]:
    """The instruction lines of the functions whose names start with `prefix`."""
    out, inside = [], False
    for line in disassembly.splitlines():
        head = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if head:
            inside = head.group(1).startswith(prefix)
        elif inside and "\t" in line:
            out.append(line)
    return out
