#!/usr/bin/env bash
# Builds omnismc's C API with cargo and installs it under a prefix as C users expect (the
# header, the shared and static libraries, pkg-config and CMake files): `capi/install.sh --help`.
#
# This does what cargo-c's `cargo cinstall` would, with cargo alone: cargo-c is no part of the Rust
# toolchain and would first be built from crates.io (see docs/robot-to-firmware.md).
set -euo pipefail
usage() {
  cat <<'EOF'
Usage: capi/install.sh [--prefix DIR] [--destdir DIR] [--firmware] [--target TRIPLE]
       capi/install.sh --help

Builds omnismc's C API with cargo (release profile) and installs it under a prefix.

Options:
  --prefix DIR     where the files will live (default /usr/local). Recorded in the pkg-config
                   files, so an absolute path of ASCII letters, digits and / . _ + - @ : ~ , =
                   only (no space, #, $, backslash, quote or control character).
  --destdir DIR    a staging root the files are copied into (packaging's DESTDIR): they land in
                   DIR/PREFIX but name PREFIX. Default: none.
  --firmware       also build and install the lean no_std archive libomnismc_firmware.a.
  --target TRIPLE  cross-build only the firmware archive for a Rust target, e.g.
                   thumbv7em-none-eabihf (Cortex-M4F, hard float) or thumbv6m-none-eabi
                   (Cortex-M0/M0+); implies --firmware; one prefix per target. Needs rustc,
                   cargo and `rustup target add TRIPLE`.
  -h, --help       print this text and exit.

Installed under PREFIX:
  include/omnismc.h                        the header (OMNISMC_VERSION_MAJOR/MINOR/PATCH)
  lib/libomnismc.so.X.Y.Z, .so.X, .so      the shared library (SONAME libomnismc.so.X)
  lib/libomnismc.a                         the static library (hosted: std; needs -lm -lpthread -ldl)
  lib/libomnismc_firmware.a                with --firmware or --target: the lean no_std archive
                                           (libm crate's maths, panic = "abort", LTO; needs nothing)
  lib/pkgconfig/omnismc.pc                 the shared library: pkg-config --cflags --libs omnismc
  lib/pkgconfig/omnismc-static.pc          the static library and its system libraries:
                                           pkg-config --cflags --libs omnismc-static
  lib/pkgconfig/omnismc-firmware.pc        with --firmware or --target
  lib/cmake/omnismc/omnismc-config.cmake   find_package(omnismc): omnismc::omnismc (shared),
                                           omnismc::static, omnismc::firmware (when installed)
  lib/cmake/omnismc/omnismc-config-version.cmake
With --target: only the header, the firmware archive, omnismc-firmware.pc and the CMake files.

Examples:
  capi/install.sh --prefix "$HOME/.local"
  cc app.c $(pkg-config --cflags --libs omnismc) -Wl,-rpath,"$HOME/.local/lib"   # shared
  cc app.c $(pkg-config --cflags --libs omnismc-static)      # runs without libomnismc.so
  cc -static app.c $(pkg-config --static --cflags --libs omnismc)   # fully static, libc too
  sudo capi/install.sh --firmware                                   # under /usr/local
  capi/install.sh --prefix /usr --destdir "$PWD/pkgroot"            # staged, for a package
  capi/install.sh --target thumbv7em-none-eabihf --prefix /opt/omnismc-m4f

Exit status: 0 when installed (or for --help); 2 for a refused argument, before anything is
built or written; otherwise the failed build's.
EOF
}
# A refused argument: the reason, then the usage, on standard error; exit 2.
refuse() {
  printf 'error: %s\n\n' "$1" >&2
  usage >&2
  exit 2
}
# An option's value: the next argument, when there is one and it is not another option
# (`--destdir --firmware` took --firmware as the staging folder, dropped the flag and built).
needs() { # OPTION WHAT [NEXT]
  [ $# -ge 3 ] || refuse "$1 needs $2"
  case "$3" in
    -*) refuse "$1 needs $2, not the option $3" ;;
  esac
}
prefix=/usr/local
destdir=
firmware=0
target=
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) needs "$1" "a folder" "${@:2:1}"; prefix=$2; shift 2 ;;
    --prefix=*) prefix=${1#--prefix=}; shift ;;
    --destdir) needs "$1" "a folder" "${@:2:1}"; destdir=$2; shift 2 ;;
    --destdir=*) destdir=${1#--destdir=}; shift ;;
    --firmware) firmware=1; shift ;;
    --target)
      needs "$1" "a Rust target triple, e.g. thumbv7em-none-eabihf" "${@:2:1}"
      target=$2; shift 2 ;;
    --target=*) target=${1#--target=}; shift ;;
    -h|--help) usage; exit 0 ;;
    *) refuse "unknown argument $1" ;;
  esac
done
case "$prefix" in
  /*) ;;
  *) refuse "--prefix must be an absolute path (got $prefix)" ;;
esac
# The prefix is written into omnismc.pc, where a space splits a value, `#` starts a comment, `$`
# names a variable, a backslash or a quote escapes, and pkg-config escapes every non-ASCII byte
# (`-I/opt/pr\�\�/include` for /opt/pré): only the characters a .pc value holds as they are
# are taken (ASCII letters, digits and / . _ + - @ : ~ , =), the rest refused before anything is
# built or written.
LC_ALL=C
case "$prefix" in
  *[!A-Za-z0-9/._+@:~,=-]*)
    printf 'error: --prefix %q holds a character omnismc.pc cannot hold as it is (only ASCII letters, digits and / . _ + - @ : ~ , = are taken: not a space, a control character, #, $, a backslash, a quote, a backtick or a non-ASCII letter): install under a prefix without one (e.g. a symbolic link to that folder)\n' "$prefix" >&2
    exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
if [ -n "$target" ]; then
  command -v rustc > /dev/null && command -v cargo > /dev/null ||
    { echo "error: --target $target needs rustc and cargo: install Rust with rustup (https://rustup.rs), then \`rustup target add $target\`" >&2; exit 2; }
  # Refused before anything is built: a triple rustc does not know, or one whose standard
  # library (core, compiler_builtins) rustup has not installed.
  if ! (cd "$root" && rustc --print target-list) | grep -qxF -- "$target"; then
    printf 'error: --target %q is no Rust target (`rustc --print target-list` lists them; for firmware: thumbv7em-none-eabihf for a Cortex-M4F, thumbv6m-none-eabi for a Cortex-M0/M0+, then `rustup target add` it)\n' "$target" >&2
    exit 2
  fi
  if [ ! -d "$(cd "$root" && rustc --print sysroot)/lib/rustlib/$target/lib" ]; then
    echo "error: --target $target: its standard library is not installed; install it with \`rustup target add $target\`" >&2
    exit 2
  fi
  firmware=1
fi
version=$(sed -n 's/^version = "\(.*\)"/\1/p' "$root/capi/Cargo.toml" | head -n 1)
major=${version%%.*}
target_dir=${CARGO_TARGET_DIR:-$root/target}

# The hosted libraries are built for the host only: a cross target (--target) has no std.
firmware_dir=$target_dir/firmware
if [ -z "$target" ]; then
  cargo build --release -p omnismc-capi --lib --manifest-path "$root/Cargo.toml"
else
  firmware_dir=$target_dir/$target/firmware
fi
if [ "$firmware" = 1 ]; then
  # `cargo rustc --crate-type staticlib`: rustc skips LTO when an rlib is built beside (the crate's
  # crate-type lists three), and the archive would carry every crate's objects unoptimised.
  cargo rustc --profile firmware -p omnismc-capi --lib --no-default-features --features libm \
    --crate-type staticlib --manifest-path "$root/Cargo.toml" ${target:+--target "$target"}
fi

out=$destdir$prefix
libdir=$out/lib
install -d "$out/include" "$libdir/pkgconfig" "$libdir/cmake/omnismc"
install -m 644 "$root/include/omnismc.h" "$out/include/omnismc.h"
if [ -z "$target" ]; then
  install -m 644 "$target_dir/release/libomnismc_capi.a" "$libdir/libomnismc.a"
  install -m 755 "$target_dir/release/libomnismc_capi.so" "$libdir/libomnismc.so.$version"
  ln -sf "libomnismc.so.$version" "$libdir/libomnismc.so.$major"
  ln -sf "libomnismc.so.$major" "$libdir/libomnismc.so"
fi
if [ "$firmware" = 1 ]; then
  install -m 644 "$firmware_dir/libomnismc_capi.a" "$libdir/libomnismc_firmware.a"
fi

if [ -z "$target" ]; then
  cat > "$libdir/pkgconfig/omnismc.pc" <<EOF
prefix=$prefix
exec_prefix=\${prefix}
libdir=\${exec_prefix}/lib
includedir=\${prefix}/include

Name: omnismc
Description: ASMC-RBF and SMC for a three-wheeled omnidirectional robot: the plant, the controllers and the firmware kit in caller-provided storage
Version: $version
Libs: -L\${libdir} -lomnismc
Libs.private: -lm -lpthread -ldl
Cflags: -I\${includedir}
EOF
  # The static library by its path (-lomnismc would pick the shared one beside it), with the
  # system libraries it needs in Libs: a program linked so runs without libomnismc.so. (`cc
  # -static` with `pkg-config --static omnismc` makes a fully static program, libc included.)
  cat > "$libdir/pkgconfig/omnismc-static.pc" <<EOF
prefix=$prefix
exec_prefix=\${prefix}
libdir=\${exec_prefix}/lib
includedir=\${prefix}/include

Name: omnismc-static
Description: omnismc's C API as a static library (hosted: std), linked into the program
Version: $version
Libs: \${libdir}/libomnismc.a -lm -lpthread -ldl
Cflags: -I\${includedir}
EOF
fi
if [ "$firmware" = 1 ]; then
  cat > "$libdir/pkgconfig/omnismc-firmware.pc" <<EOF
prefix=$prefix
exec_prefix=\${prefix}
libdir=\${exec_prefix}/lib
includedir=\${prefix}/include
target=${target:-host}

Name: omnismc-firmware
Description: omnismc's C API as a lean no_std static library for firmware (no heap, no std, abort on panic), for ${target:-the host}
Version: $version
Libs: \${libdir}/libomnismc_firmware.a
Cflags: -I\${includedir}
EOF
fi

cat > "$libdir/cmake/omnismc/omnismc-config.cmake" <<'EOF'
# omnismc's C API. find_package(omnismc) defines the imported targets
#   omnismc::omnismc   the shared library
#   omnismc::static    the static library (hosted; brings its system libraries)
#   omnismc::firmware  the lean no_std static library, when installed (capi/install.sh --firmware,
#                      or --target TRIPLE for a microcontroller: then the only one)
# each with the header's folder as its include directory.
get_filename_component(_omnismc_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET omnismc::omnismc AND EXISTS "${_omnismc_prefix}/lib/libomnismc.so.@VERSION@")
  add_library(omnismc::omnismc SHARED IMPORTED)
  set_target_properties(omnismc::omnismc PROPERTIES
    IMPORTED_LOCATION "${_omnismc_prefix}/lib/libomnismc.so.@VERSION@"
    IMPORTED_SONAME "libomnismc.so.@MAJOR@"
    INTERFACE_INCLUDE_DIRECTORIES "${_omnismc_prefix}/include")
  add_library(omnismc::static STATIC IMPORTED)
  set_target_properties(omnismc::static PROPERTIES
    IMPORTED_LOCATION "${_omnismc_prefix}/lib/libomnismc.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_omnismc_prefix}/include"
    INTERFACE_LINK_LIBRARIES "m;pthread;dl")
endif()
if(NOT TARGET omnismc::firmware AND EXISTS "${_omnismc_prefix}/lib/libomnismc_firmware.a")
  add_library(omnismc::firmware STATIC IMPORTED)
  set_target_properties(omnismc::firmware PROPERTIES
    IMPORTED_LOCATION "${_omnismc_prefix}/lib/libomnismc_firmware.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_omnismc_prefix}/include")
endif()
unset(_omnismc_prefix)
EOF
sed -i "s/@VERSION@/$version/; s/@MAJOR@/$major/" "$libdir/cmake/omnismc/omnismc-config.cmake"

minor=${version#*.}
minor=${minor%%.*}
cat > "$libdir/cmake/omnismc/omnismc-config-version.cmake" <<EOF
# omnismc $version: compatible with a request for the same major version at or below it (before
# 1.0, the same minor version too, as semantic versioning has it).
set(PACKAGE_VERSION "$version")
set(PACKAGE_VERSION_COMPATIBLE FALSE)
if(NOT PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION
   AND "\${PACKAGE_FIND_VERSION_MAJOR}" STREQUAL "$major"
   AND ("$major" STREQUAL "0" AND "\${PACKAGE_FIND_VERSION_MINOR}" STREQUAL "$minor" OR NOT "$major" STREQUAL "0"))
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
if(PACKAGE_FIND_VERSION STREQUAL PACKAGE_VERSION)
  set(PACKAGE_VERSION_EXACT TRUE)
endif()
EOF

echo "installed omnismc $version under $out:"
(cd "$out" && find include lib -maxdepth 4 \( -name 'omnismc*' -o -name 'libomnismc*' \) | sort | sed 's/^/  /')
