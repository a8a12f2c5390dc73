#!/usr/bin/env bash
# Instructions per step of a paper run and per lane-step of each lane precision, counted by
# callgrind (valgrind, Debian's package): the difference of two horizons of
# `examples/profile_run`, so that start-up and the trace's allocation cancel. Callgrind counts
# instructions, not time, and the same binary gives the same count on a loaded machine.
# Callgrind has no AVX-512: the code paths it sees are the AVX2 (x86-64-v3) ones, whatever the
# host would pick natively.
#
#   benches/instructions.sh [modes...]     (default: metrics exact fast f32)
set -euo pipefail
cd "$(dirname "$0")/.."
modes=("$@")
[ ${#modes[@]} -gt 0 ] || modes=(metrics exact fast f32)
cargo build --quiet --release --example profile_run
bin=target/release/examples/profile_run
# The AVX2 path, named: under valgrind the calibration would time the emulation.
export OMNISMC_LANES_ISA=${ISA:-avx2}
count() { # t_end mode -> instructions
    local out
    out=$(mktemp)
    valgrind --tool=callgrind --callgrind-out-file="$out" "$bin" "$1" "$2" >/dev/null 2>&1
    callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
    rm -f "$out"
}
for mode in "${modes[@]}"; do
    short=$(count 0.2 "$mode")
    long=$(count 0.6 "$mode")
    # 4000 steps between the horizons (dt = 1e-4 s); lanes: 8 runs a step.
    per=$(( (long - short) / 4000 ))
    case "$mode" in
        exact|fast|f32) echo "$mode: $(( per / 8 )) instructions a lane-step ($per a step of 8 lanes)" ;;
        *) echo "$mode: $per instructions a step" ;;
    esac
done
