#!/usr/bin/env bash
# Builds examples/c against an omnismc installed under PREFIX (capi/install.sh) the two ways C users
# do: CMake's find_package (then ctest runs them) and pkg-config; runs the exported controller
# against its robot (firmware_sil, examples/c/exported/settings.h); reports the libraries' sizes.
#   examples/c/cmake.sh PREFIX
set -euo pipefail
prefix=$(cd "${1:?usage: examples/c/cmake.sh PREFIX (where capi/install.sh installed omnismc)}" && pwd)
cd "$(dirname "$0")/../.."
build=target/c-cmake
rm -rf "$build"
cmake -S examples/c -B "$build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$build.log" \
  || { cat "$build.log"; exit 1; }
cmake --build "$build" -j 2 > "$build.build.log" || { cat "$build.build.log"; exit 1; }
ctest --test-dir "$build" --output-on-failure
"$build/firmware_sil"
# pkg-config, against the shared library (found at run time through the rpath).
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
echo "pkg-config: omnismc $(pkg-config --modversion omnismc): $(pkg-config --cflags --libs omnismc)"
# shellcheck disable=SC2046 # pkg-config's words are separate arguments
cc -std=c11 -Wall -Wextra -Werror -pedantic examples/c/paper.c $(pkg-config --cflags --libs omnismc) \
   -lm -Wl,-rpath,"$prefix/lib" -o "$build/paper_pkg_config"
"$build/paper_pkg_config" | tail -n 1
if pkg-config --exists omnismc-firmware; then
  # shellcheck disable=SC2046
  cc -std=c11 -Wall -Wextra -Werror -pedantic examples/c/paper.c $(pkg-config --cflags --libs omnismc-firmware) \
     -lm -o "$build/paper_firmware_pkg_config"
  "$build/paper_firmware_pkg_config" | tail -n 1
fi
bytes() { stat -c %s "$1"; }
echo "libraries: static (hosted) $(bytes "$prefix/lib/libomnismc.a") bytes, shared $(bytes "$prefix/lib/libomnismc.so.0.1.0") bytes"
if [ -f "$prefix/lib/libomnismc_firmware.a" ]; then
  fw="$prefix/lib/libomnismc_firmware.a"
  text=$(size -t "$fw" | tail -n 1 | awk '{print $1 + $2}')
  echo "lean firmware archive (no_std, panic = abort, LTO): $(bytes "$fw") bytes, code and data $text bytes"
  echo "a program using it links: $(ldd "$build/paper_firmware" | awk '{print $1}' | tr '\n' ' ')"
  prog() { size "$1" | tail -n 1 | awk '{print $1 + $2}'; }
  echo "paper.c linked against the firmware archive: $(prog "$build/paper_firmware") bytes of code and data;" \
       "against the hosted static library: $(prog "$build/paper_static")"
fi
