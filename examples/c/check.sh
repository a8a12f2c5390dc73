#!/usr/bin/env bash
# Builds the C API, compiles examples/c/paper.c as strict C11 against include/omnismc.h, runs it,
# and checks its steady-state error against the Rust run of the same scenario (<= 1e-12 relative);
# then examples/c/family.c: every preset of the sliding-mode family, in double and float, within
# 1e-4 m, its refusals named.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -p omnismc-capi --lib
out=target/c-example
mkdir -p "$out"
cc -std=c11 -Wall -Wextra -Werror -pedantic -Iinclude examples/c/paper.c \
   target/release/libomnismc_capi.a -lm -lpthread -ldl -o "$out/paper"
cc -std=c11 -Wall -Wextra -Werror -pedantic -Iinclude examples/c/family.c \
   target/release/libomnismc_capi.a -lm -lpthread -ldl -o "$out/family"
"$out/family"
"$out/paper" | tee "$out/c.txt"
cargo run --quiet --release -p omnismc-capi --example paper_reference | tee "$out/rust.txt"
c=$(tail -n 1 "$out/c.txt" | awk '{print $3}')
rust=$(tail -n 1 "$out/rust.txt" | awk '{print $3}')
awk -v c="$c" -v r="$rust" 'BEGIN {
    d = c - r; if (d < 0) d = -d; a = r < 0 ? -r : r
    if (d <= 1e-12 * a) { printf "C and Rust agree: %s vs %s (relative %.1e)\n", c, r, d / a; exit 0 }
    printf "C and Rust differ: %s vs %s\n", c, r; exit 1 }'
