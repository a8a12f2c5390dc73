"""Processor in the loop: the firmware image a PIL run boots, built (or found in the cache).

The Rust firmware is the crate ``firmware/`` of the source tree, built by cargo for the target
with the scenario's controller (``omnismc export rust``) into a cache folder; the C firmware is
``firmware/c/build.sh TARGET KIND OUT.elf SCENARIO.toml``. A missing tool (cargo, the rustup
target, the arm toolchain) is a [`SimulationError`][omnismc.errors.SimulationError] naming what to install."""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional

try:
    import fcntl
except ImportError:  # not POSIX: builds sharing a cache are not serialised
    fcntl = None  # type: ignore[assignment]

from .errors import SimulationError

#: Each target: the Rust target triple, QEMU's board and CPU.
TARGETS: Dict[str, Dict[str, str]] = {
    "cortex-m4f": {"triple": "thumbv7em-none-eabihf", "board": "mps2-an386", "cpu": "cortex-m4"},
    # QEMU has no Cortex-M0+ board: the thumbv6m image (a subset of ARMv7-M) runs on the M3's.
    "cortex-m0plus": {"triple": "thumbv6m-none-eabi", "board": "mps2-an385", "cpu": "cortex-m3"},
}
FIRMWARES = ("rust", "c")
#: The cargo profiles of the Rust firmware: opt-level "s" (the crate's firmware profile) and 3.
PROFILES = ("firmware", "firmware-o3")
#: The protocol's controller kinds, by kind byte.
KINDS = ("smc", "asmc_rbf", "asmc_rbf_normalized", "sliding_mode")
#: How long one build may take, s.
BUILD_TIMEOUT = 900.0


@dataclass(frozen=True)
class Image:
    """A firmware image: its ELF file and its size (bytes)."""

    elf: Path
    #: Code memory: vector table, code and read-only data (and .data's initial values).
    flash_bytes: int
    #: RAM: .data and .bss (the stack comes on top: see the BYE frame).
    ram_bytes: int


def source_dir(need: str = "Cargo.toml") -> Path:
    """The firmware sources (a folder holding ``need``: the Rust crate's ``Cargo.toml`` or the C
    firmware's ``c/build.sh``): ``$OMNISMC_FIRMWARE_DIR``, else ``firmware/`` of the source tree
    this package runs from, else ``firmware/`` of the working directory (an installed package run
    from a checkout)."""
    env = os.environ.get("OMNISMC_FIRMWARE_DIR")
    if env:
        candidates = [Path(env)]
    else:
        candidates = [Path(__file__).resolve().parents[2] / "firmware", Path.cwd() / "firmware"]
    for root in candidates:
        if (root / need).is_file():
            return root
    raise SimulationError(
        f"the firmware sources are not at {' or '.join(str(c) for c in candidates)} (no {need}): run from a "
        "source checkout of omnismc, or set OMNISMC_FIRMWARE_DIR to its firmware/ folder"
    )


def cache_dir(given: Optional[Path]) -> Path:
    """Where images are built: ``given``, else ``$XDG_CACHE_HOME/omnismc/firmware`` (or
    ``~/.cache/omnismc/firmware``)."""
    if given is not None:
        return given
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "omnismc" / "firmware"


def _tool(name: str, install: str) -> str:
    found = shutil.which(name)
    if found is None:
        raise SimulationError(f"{name} is not on PATH: install {install}")
    return found


SIZE_TOOL = ("arm-none-eabi-size", "binutils-arm-none-eabi (apt-get install binutils-arm-none-eabi)")


def check_tools(firmware: Optional[str], target: str) -> None:
    """Before any work: QEMU, the arm binutils and (to build) cargo or the C build's gcc are on
    PATH, or a SimulationError names what to install."""
    _tool("qemu-system-arm", "QEMU's ARM system emulator (apt-get install qemu-system-arm)")
    _tool(*SIZE_TOOL)
    triple = TARGETS[target]["triple"]
    if firmware == "rust":
        _tool("cargo", f"Rust (rustup: https://rustup.rs) and its target: rustup target add {triple}")
    elif firmware == "c":
        _tool("arm-none-eabi-gcc", "the arm cross compiler (apt-get install gcc-arm-none-eabi)")


def _run(cmd: List[str], env: Dict[str, str], cwd: Path, what: str) -> None:
    try:
        done = subprocess.run(
            cmd, cwd=cwd, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=BUILD_TIMEOUT
        )
    except subprocess.TimeoutExpired:
        raise SimulationError(f"{what} took more than {BUILD_TIMEOUT:g} s: stopped") from None
    if done.returncode != 0:
        tail = "\n".join(done.stderr.strip().splitlines()[-15:])
        hint = ""
        if "can't find crate for `core`" in done.stderr or "target may not be installed" in done.stderr:
            hint = f"\n(the Rust target is missing: rustup target add {cmd[cmd.index('--target') + 1]})"
        raise SimulationError(f"{what} failed (exit {done.returncode}):\n{tail}{hint}")


def size_of(elf: Path) -> Image:
    """The image's flash and RAM bytes, from its section headers (``arm-none-eabi-size -A``)."""
    size = _tool(*SIZE_TOOL)
    out = subprocess.run([size, "-A", str(elf)], capture_output=True, text=True, check=False, timeout=60)
    if out.returncode != 0:
        raise SimulationError(f"arm-none-eabi-size could not read {elf}: {out.stderr.strip()}")
    sections = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1].isdigit():
            sections[parts[0]] = int(parts[1])
    flash_names = (".vector_table", ".vectors", ".isr_vector", ".text", ".rodata", ".data", ".ARM.exidx")
    flash = sum(v for k, v in sections.items() if k in flash_names)
    ram = sections.get(".data", 0) + sections.get(".bss", 0)
    return Image(elf=elf, flash_bytes=flash, ram_bytes=ram)


def _rust_image(scenario: Any, target: str, kind: str, profile: str, cache: Path) -> Path:
    from .export import export_rust

    triple = TARGETS[target]["triple"]
    cargo = _tool("cargo", f"Rust (rustup: https://rustup.rs) and its target: rustup target add {triple}")
    src = source_dir()
    text = export_rust(scenario, reference=False)
    key = hashlib.sha256(text.encode()).hexdigest()[:16]
    settings = cache / "settings" / f"{key}.rs"
    settings.parent.mkdir(parents=True, exist_ok=True)
    if not settings.exists():
        settings.write_text(text)
    env = dict(os.environ, OMNISMC_SETTINGS=str(settings), OMNISMC_KIND=kind, CARGO_TARGET_DIR=str(cache / "target"))
    cmd = [cargo, "build", "--quiet", "--profile", profile, "--target", triple]
    _run(cmd, env, src, f"cargo build of the {target} firmware")
    built = cache / "target" / triple / profile / "omnismc-firmware"
    out = cache / "images" / f"rust-{target}-{profile}-{key}.elf"
    return _into_place(out, lambda path: shutil.copyfile(built, path))


def _c_image(scenario: Any, target: str, kind: str, profile: str, cache: Path) -> Path:
    try:
        script = source_dir("c/build.sh") / "c" / "build.sh"
    except SimulationError as e:
        raise SimulationError(
            "--firmware c needs the C firmware's build script firmware/c/build.sh "
            f"(TARGET KIND OUT.elf SCENARIO.toml): {e}"
        ) from None
    text = scenario.to_toml()
    key = hashlib.sha256(text.encode()).hexdigest()[:16]
    toml = cache / "scenarios" / f"{key}.toml"
    toml.parent.mkdir(parents=True, exist_ok=True)
    toml.write_text(text)
    out = cache / "images" / f"c-{target}-{profile}-{key}.elf"
    # build.sh exports the settings with this Python's omnismc, at the profile's opt-level.
    opt = "3" if profile == "firmware-o3" else "s"
    env = dict(os.environ, PYTHON=sys.executable, OMNISMC_OPT_LEVEL=opt)
    env.setdefault("CARGO_TARGET_DIR", str(cache / "target"))

    def build(path: Path) -> None:
        path.unlink()  # build.sh writes it: none left when it writes none
        _run(["bash", str(script), target, kind, str(path), str(toml)], env, script.parent, "the C firmware's build")
        if not path.is_file():
            raise SimulationError(f"firmware/c/build.sh wrote no {out}")

    return _into_place(out, build)


@contextlib.contextmanager
def _builds_in_turn(cache: Path) -> Iterator[None]:
    """Holds the cache's build lock (``cache/build.lock``, across processes): runs sharing a
    cache build one at a time, since they share cargo's target folder and the C archive."""
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / "build.lock", "a") as lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)
        yield


def _into_place(out: Path, write: Any) -> Path:
    """``write(path)`` to a fresh file beside ``out``, then renamed to ``out`` at once: a run
    booting ``out`` meanwhile reads the old image or the new, never half of one."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=out.parent, prefix=f".{out.stem}-", suffix=".elf")
    os.close(fd)
    try:
        write(Path(name))
        os.replace(name, out)
    except BaseException:
        Path(name).unlink(missing_ok=True)
        raise
    return out


def build_image(scenario: Any, target: str, firmware: str, kind: str, profile: str, cache: Path) -> Image:
    """The image of ``scenario``'s controller for ``target``: built by cargo (Rust) or
    firmware/c/build.sh (C), or as cached; then sized. Builds sharing ``cache`` take turns."""
    with _builds_in_turn(cache):
        if firmware == "rust":
            elf = _rust_image(scenario, target, kind, profile, cache)
        else:
            elf = _c_image(scenario, target, kind, profile, cache)
    return size_of(elf)
