#!/usr/bin/env bash
# The wheel in DIR installed into a fresh venv with matplotlib, then the README's main command
# (`python -m omnismc paper`) run where no cargo or rustc is on PATH: the wheel needs no Rust.
# Called by .ci/run (after the README command) and by .github/workflows/release.yml.
#   .ci/wheel-without-rust.sh DIR [PYTHON]     (PYTHON: the interpreter the venv is made with)
set -euo pipefail
dir=$(cd "${1:?usage: .ci/wheel-without-rust.sh DIR [PYTHON] (DIR holds the omnismc wheel)}" && pwd)
python=${2:-python3}
command -v "$python" > /dev/null || python=python # Windows runners have no python3
shopt -s nullglob
wheels=("$dir"/omnismc-*.whl)
shopt -u nullglob
[ ${#wheels[@]} -eq 1 ] ||
  { echo "error: $dir holds ${#wheels[@]} omnismc wheels, not one: ${wheels[*]}" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$python" -m venv "$work/venv"
bin=$work/venv/bin
[ -d "$bin" ] || bin=$work/venv/Scripts # Windows
# A PATH with the venv and the system's tools only: no ~/.cargo/bin, so no cargo, no rustc.
clean_path=$bin:/usr/bin:/bin
if PATH=$clean_path command -v cargo > /dev/null || PATH=$clean_path command -v rustc > /dev/null; then
  echo "error: cargo or rustc is on the clean PATH ($clean_path): the check would prove nothing" >&2
  exit 1
fi
start=$SECONDS
# --only-binary: pip must install the wheel and the dependencies' wheels, never build one.
PATH=$clean_path "$bin/python" -m pip install --quiet --only-binary :all: "${wheels[0]}" "matplotlib>=3.5"
echo "installed $(basename "${wheels[0]}") and matplotlib without Rust: $((SECONDS - start)) s"
start=$SECONDS
(cd "$work" && PATH=$clean_path "$bin/python" -m omnismc paper --out "$work/out" > "$work/paper.txt")
figures=$(find "$work/out" -name 'fig*.png' | wc -l)
grep -q "Table 4" "$work/paper.txt" || { cat "$work/paper.txt"; echo "error: no Table 4" >&2; exit 1; }
[ "$figures" -eq 6 ] || { cat "$work/paper.txt"; echo "error: $figures figures, not 6" >&2; exit 1; }
echo "python -m omnismc paper from the wheel: Table 4 and $figures figures in $((SECONDS - start)) s"
