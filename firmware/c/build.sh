#!/usr/bin/env bash
# Builds the C firmware of the PIL link (main.c, startup.c, link/mps2-*.ld) with arm-none-eabi-gcc,
# against the C API's firmware archive cross-built for the target (capi/install.sh --target) and
# the settings `omnismc export c` writes from a scenario file (settings.h, made here).
#
# Usage: firmware/c/build.sh TARGET KIND OUT.elf [SCENARIO.toml]
#        firmware/c/build.sh TARGET sliding_mode OUT.elf PRESET|SCENARIO.toml
#   TARGET   cortex-m4f     QEMU mps2-an386, thumbv7em-none-eabihf, hard float (fpv4-sp-d16)
#            cortex-m0plus  QEMU mps2-an385 (a Cortex-M3 running the M0+ code), thumbv6m-none-eabi
#            host           the same main.c on this machine over standard input and output
#                           (board_host.c), with the archive built for the host: the reference
#                           run the firmware's outputs are checked against (firmware/c/drive.py)
#   KIND     smc | asmc_rbf | asmc_rbf_normalized: the scenario's controller (the SMC, the
#            ASMC-RBF with input scales all 1, any other ASMC-RBF), refused when it is not
#            sliding_mode: a composition of the sliding-mode family, the scenario's (a
#            SCENARIO.toml whose controller is a sliding_mode table or a family preset, exported
#            as the other kinds are) or a PRESET (super_twisting, integral_smc, terminal_smc,
#            nonsingular_terminal_smc, fast_terminal_smc, exponential_reaching_smc,
#            power_rate_smc, eso_smc, adaptive_gain_smc) on the Table 1 robot, from the C API's
#            presets (no scenario, no Python)
#   OUT.elf  the image (its directory must exist)
#   SCENARIO default: examples/scenarios/paper_nominal.toml (the paper's)
# Environment:
#   PYTHON                   the Python with omnismc installed (default python3)
#   OMNISMC_OPT_LEVEL        s (default, the crate's firmware profile) or 3: the C code's -O and the
#                            Rust archive's opt-level
#   OMNISMC_FIRMWARE_PREFIX  an installed prefix (capi/install.sh --target) to link instead of
#                            building one under the cargo target directory
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
here=$root/firmware/c
fail() {
  echo "error: $*" >&2
  exit 2
}
[ $# -ge 3 ] && [ $# -le 4 ] || fail "usage: firmware/c/build.sh TARGET KIND OUT.elf [SCENARIO.toml | PRESET] (TARGET cortex-m4f or cortex-m0plus, KIND smc, asmc_rbf, asmc_rbf_normalized or sliding_mode)"
case "$1" in
  cortex-m4f) triple=thumbv7em-none-eabihf board=mps2-an386
    cpu=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16) ;;
  cortex-m0plus) triple=thumbv6m-none-eabi board=mps2-an385
    cpu=(-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft -masm-syntax-unified) ;;
  host) triple=$(rustc -vV | sed -n 's/^host: //p') board= cpu=() ;;
  *) fail "TARGET '$1' is none of cortex-m4f, cortex-m0plus (or host)" ;;
esac
case "$2" in
  smc) kind=0 ;;
  asmc_rbf) kind=1 ;;
  asmc_rbf_normalized) kind=2 ;;
  sliding_mode) kind=3 ;;
  *) fail "KIND '$2' is none of smc, asmc_rbf, asmc_rbf_normalized, sliding_mode" ;;
esac
out=$3
[ -d "$(dirname "$out")" ] || fail "OUT.elf '$out': its folder does not exist"
presets=" super_twisting integral_smc terminal_smc nonsingular_terminal_smc fast_terminal_smc exponential_reaching_smc power_rate_smc eso_smc adaptive_gain_smc "
preset=
if [ "$kind" = 3 ] && ! [ -f "${4:-}" ]; then
  preset=${4:-}
  case "$presets" in
    *" $preset "*) [ -n "$preset" ] ;;
    *) false ;;
  esac || fail "KIND sliding_mode needs a PRESET, one of:$presets(got '$preset'), or a SCENARIO.toml file"
else
  scenario=${4:-$root/examples/scenarios/paper_nominal.toml}
  [ -f "$scenario" ] || fail "SCENARIO '$scenario' is no file"
fi
opt=${OMNISMC_OPT_LEVEL:-s}
case "$opt" in
  s | 3) ;;
  *) fail "OMNISMC_OPT_LEVEL '$opt' is neither s nor 3" ;;
esac
if [ -n "$board" ]; then
  command -v arm-none-eabi-gcc > /dev/null ||
    fail "arm-none-eabi-gcc not found: install the Arm GNU toolchain (Debian/Ubuntu: apt-get install gcc-arm-none-eabi binutils-arm-none-eabi)"
else
  command -v "${CC:-cc}" > /dev/null || fail "no C compiler '${CC:-cc}' for the host build: install one or set CC"
fi
python=${PYTHON:-python3}
if [ -z "$preset" ]; then
  "$python" -c 'import omnismc' 2> /dev/null ||
    fail "'$python' cannot import omnismc (it writes settings.h): install the package, or set PYTHON to a Python that has it"
fi
if [ -z "$preset" ]; then
# KIND names the scenario's controller (the protocol's kind byte): refused when it does not.
held=$("$python" - "$scenario" <<'PY'
import sys

import omnismc

with open(sys.argv[1], encoding="utf-8") as f:
    c = omnismc.Scenario.from_toml(f.read()).to_dict()["controller"]
if "smc" in c:
    print("smc")
elif "sliding_mode" in c:
    print("sliding_mode")
else:
    scale = c["asmc_rbf"]["input_scale"]  # "auto" or 3 rows of 5
    raw = not isinstance(scale, str) and all(v == 1.0 for row in scale for v in row)
    print("asmc_rbf" if raw else "asmc_rbf_normalized")
PY
) || fail "SCENARIO '$scenario' could not be read (above)"
[ "$held" = "$2" ] || fail "KIND $2, but SCENARIO '$scenario' holds the $held controller: build it with KIND $held"
fi

prefix=${OMNISMC_FIRMWARE_PREFIX:-}
if [ -z "$prefix" ]; then
  # One prefix per target and opt-level; install.sh names `rustup target add` for a missing target.
  prefix=${CARGO_TARGET_DIR:-$root/target}/c-firmware/$triple-O$opt
  CARGO_PROFILE_FIRMWARE_OPT_LEVEL=$opt "$root/capi/install.sh" --target "$triple" --prefix "$prefix" > /dev/null
fi
archive=$prefix/lib/libomnismc_firmware.a
[ -f "$archive" ] || fail "no $archive: capi/install.sh --target $triple --prefix $prefix installs it"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -n "$preset" ]; then
  defines=(-DOMNISMC_FW_PRESET="\"$preset\"")
else
  defines=()
"$python" -m omnismc export c "$scenario" --out "$work/settings.h" >&2
fi
common=(-std=c11 "-O$opt" -g -Wall -Wextra -Werror -DOMNISMC_FW_KIND=$kind "${defines[@]}" -I"$prefix/include" -I"$work")
if [ -z "$board" ]; then
  "${CC:-cc}" "${common[@]}" "$here/board_host.c" "$here/main.c" "$archive" -o "$out"
  exit 0
fi
# -nostdlib and no libgcc: the Rust archive brings all the image needs (compiler_builtins: memcpy,
# memset, __aeabi_memclr4, the soft-float and 64-bit division routines), so a missing routine fails
# the link here instead of mixing in libgcc's. No loop becomes a memset call before .bss is zeroed.
arm-none-eabi-gcc "${cpu[@]}" "${common[@]}" -ffunction-sections -fdata-sections \
  -fno-tree-loop-distribute-patterns -nostdlib -T "$here/link/$board.ld" -Wl,--gc-sections \
  -Wl,-z,noexecstack "$here/startup.c" "$here/board_mps2.c" "$here/main.c" "$archive" -o "$out"
arm-none-eabi-size "$out" >&2
