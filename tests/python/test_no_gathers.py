"""The gather guard (docs/architecture.md, lanes): the lane kernels in the installed extension, as
pip built it, disassembled with objdump. The AVX2 and baseline kernels hold no gather instruction;
the AVX-512 ones hold only the crate's exp reading its two tables (a base register and an index
scaled by 8), a few of them. A gather of any other kind (each run's values loaded through a vector
of pointers or strides, as a reordered `&` fold and the trace's lane extraction once made) fails
the test, wherever it creeps in."""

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
#: The exp's table reads: 64-bit indices into a table of 64-bit entries, from a base register.
TABLE_READ = re.compile(r"^v(p?)gatherqp?[dq]\s+(0x[0-9a-f]+)?\(%r\w+,%[xyz]mm\d+,8\)")
#: At most this many gathers in all the AVX-512 kernels together: the f64 exp's two tables, in one
#: kernel (the f32 lanes' exp has none, `exp::exp_f32` is table-free; a table read anywhere else,
#: such as an f32 kernel gone back to the f64 exp, makes more).
MOST_TABLE_READS = 2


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
    """What breaks the rule: any gather in a V3 kernel or outside the kernels; in a V4 kernel, one
    that is not a table read, or more than MOST_TABLE_READS."""
    found = []
    table_reads = 0
    for name, found_here in functions.items():
        if not found_here:
            continue
        if name.startswith(KERNEL["V4"]):
            table_reads += len(found_here)
            if any(not TABLE_READ.match(g) for g in found_here):
                found.append(f"{name}: {found_here}")
        else:
            found.append(f"{name}: {found_here}")
    if table_reads > MOST_TABLE_READS:
        found.append(f"{table_reads} table reads in the AVX-512 kernels, more than {MOST_TABLE_READS}")
    return found


def test_the_rule_catches_what_once_crept_in() -> None:
    # The gathers the lanes once had, as objdump printed them (main at c427186 on an Ice Lake-SP).
    v4 = KERNEL["V4"] + "3imp17h0000000000000000E"
    table = ["vgatherqpd (%r12,%zmm2,8),%zmm4{%k1}", "vpgatherqq 0x0(%r13,%zmm2,8),%zmm3{%k1}"]
    assert offences({v4: table}) == []
    pointers = "vgatherqpd 0x0(,%zmm0,1),%zmm10{%k2}"  # a `&` fold over the weights, run by run
    strided = "vgatherdpd (%r14,%ymm1,1),%zmm0{%k1}"  # a lane's trace row, from the stack
    assert offences({v4: table + [pointers]}) and offences({v4: [strided]})
    assert offences({v4: table * 2})  # four table reads: more than the exp's
    assert offences({v4: table, v4.replace("h0", "h1", 1): table})  # the same in a second kernel
    # A repeated name keeps the gathers of each copy.
    listing = f"0 <{v4}>:\n  1:\t{pointers}\n\n2 <{v4}>:\n  3:\tvaddpd %zmm0,%zmm1,%zmm2\n"
    assert gathers(listing) == {v4: [pointers]}
    assert offences({KERNEL["V3"] + "3imp17h0000000000000000E": table[:1]})
    assert offences({"_ZN7omnismc5lanes4step17h0000000000000000E": table[:1]})


def test_no_gathers_in_the_lane_kernels_but_the_exps_table_reads() -> None:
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
    # The guard sees gathers where they are: the exp's table reads in the AVX-512 kernels.
    v4_reads = [g for name, found in functions.items() if name.startswith(KERNEL["V4"]) for g in found]
    assert v4_reads, "no gather found in any AVX-512 kernel: the guard would not see one"
    assert offences(functions) == []
