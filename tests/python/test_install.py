"""capi/install.sh: a prefix its pkg-config file cannot hold is refused before anything is built or
written; a plain one is written so that pkg-config reads it back."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
INSTALL = ROOT / "capi" / "install.sh"


def _install(*args):
    return subprocess.run(["bash", str(INSTALL), *args], capture_output=True, text=True, timeout=1800)


# Found by hostile passes: a prefix with a space, `#` or a non-ASCII letter wrote a broken omnismc.pc, and
# returned 0.
@pytest.mark.parametrize(
    "prefix",
    [
        "/opt/my robot",
        "/opt/robot#2",
        "/opt/$HOME",
        "/opt/a\\b",
        "/opt/it's",
        '/opt/"q"',
        "/opt/a\tb",
        "/opt/a\nb",
        # pkg-config escapes each non-ASCII byte, so a .pc with one gives paths that do not exist.
        "/opt/pré",
        "/opt/a\u00a0b",
    ],
)
def test_a_prefix_omnismc_pc_cannot_hold_is_refused_before_anything_is_written(prefix, tmp_path):
    stage = tmp_path / "stage"
    out = _install("--prefix", prefix, "--destdir", str(stage))
    assert out.returncode == 2, out.stdout + out.stderr
    assert "--prefix" in out.stderr and "omnismc.pc cannot hold" in out.stderr
    # Refused before the build (no cargo output) and before any file.
    assert "Compiling" not in out.stderr and "Finished" not in out.stderr
    assert not stage.exists()


@pytest.mark.skipif(shutil.which("cargo") is None or shutil.which("pkg-config") is None, reason="cargo, pkg-config")
def test_a_plain_prefix_gives_a_pc_file_pkg_config_reads_back(tmp_path):
    stage = tmp_path / "stage"
    prefix = "/opt/omnismc-robot_1.0+x"
    out = _install("--prefix", prefix, "--destdir", str(stage))
    assert out.returncode == 0, out.stdout + out.stderr
    pc = stage / prefix.lstrip("/") / "lib" / "pkgconfig"
    env = {"PKG_CONFIG_PATH": str(pc), "PATH": "/usr/bin:/bin"}

    def ask(*a):
        r = subprocess.run(["pkg-config", *a, "omnismc"], capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr
        return r.stdout.strip()

    assert ask("--variable=prefix") == prefix
    assert ask("--cflags") == f"-I{prefix}/include"
    assert ask("--libs") == f"-L{prefix}/lib -lomnismc"


# Issue 34: `--firmware` built its archive for x86-64 only, which arm-none-eabi-gcc refuses ("file format not
# recognized"); `--target TRIPLE` cross-builds it for a microcontroller.
def _sysroot_has(target):
    if shutil.which("rustc") is None:
        return False
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    return (Path(sysroot) / "lib" / "rustlib" / target / "lib").is_dir()


@pytest.mark.skipif(shutil.which("rustc") is None, reason="rustc")
def test_an_unknown_target_is_refused_before_anything_is_built(tmp_path):
    stage = tmp_path / "stage"
    out = _install("--target", "thumbv9-none-eabi", "--prefix", "/opt/fw", "--destdir", str(stage))
    assert out.returncode == 2, out.stdout + out.stderr
    assert "--target thumbv9-none-eabi is no Rust target" in out.stderr and "rustup target add" in out.stderr
    assert "Compiling" not in out.stderr and not stage.exists()


@pytest.mark.parametrize("target", ["riscv32imac-unknown-none-elf", "thumbv8m.main-none-eabihf"])
def test_a_target_rustup_has_not_installed_is_refused_naming_rustup_target_add(target, tmp_path):
    if shutil.which("rustc") is None or _sysroot_has(target):
        pytest.skip(f"rustc missing, or {target} installed here")
    stage = tmp_path / "stage"
    out = _install("--target", target, "--prefix", "/opt/fw", "--destdir", str(stage))
    assert out.returncode == 2, out.stdout + out.stderr
    assert f"rustup target add {target}" in out.stderr
    assert "Compiling" not in out.stderr and not stage.exists()


def _first_object_machine(archive):
    """e_machine of the archive's first ELF member (40: ARM, 62: x86-64)."""
    data = archive.read_bytes()
    at = data.index(b"\x7fELF")
    assert data[at + 4] == 1 and data[at + 5] == 1, "a 32-bit little-endian ELF object"
    return int.from_bytes(data[at + 18 : at + 20], "little")


@pytest.mark.parametrize("target", ["thumbv7em-none-eabihf", "thumbv6m-none-eabi"])
def test_a_cross_target_installs_an_arm_archive_its_header_and_pc_files_only(target, tmp_path):
    if shutil.which("cargo") is None or shutil.which("pkg-config") is None or not _sysroot_has(target):
        pytest.skip(f"cargo, pkg-config and `rustup target add {target}`")
    stage = tmp_path / "stage"
    prefix = f"/opt/omnismc-{target}"
    out = _install("--target", target, "--prefix", prefix, "--destdir", str(stage))
    assert out.returncode == 0, out.stdout + out.stderr
    root = stage / prefix.lstrip("/")
    archive = root / "lib" / "libomnismc_firmware.a"
    assert _first_object_machine(archive) == 40
    assert (root / "include" / "omnismc.h").read_bytes() == (ROOT / "include" / "omnismc.h").read_bytes()
    # No hosted library: it would be the host's, which the microcontroller's linker refuses.
    assert sorted(p.name for p in (root / "lib").iterdir()) == ["cmake", "libomnismc_firmware.a", "pkgconfig"]
    assert [p.name for p in (root / "lib" / "pkgconfig").iterdir()] == ["omnismc-firmware.pc"]
    env = {"PKG_CONFIG_PATH": str(root / "lib" / "pkgconfig"), "PATH": "/usr/bin:/bin"}

    def ask(*a):
        r = subprocess.run(["pkg-config", *a, "omnismc-firmware"], capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr
        return r.stdout.strip()

    assert ask("--libs") == f"{prefix}/lib/libomnismc_firmware.a"
    assert ask("--variable=target") == target
    cmake = (root / "lib" / "cmake" / "omnismc" / "omnismc-config.cmake").read_text()
    assert 'EXISTS "${_omnismc_prefix}/lib/libomnismc.so.' in cmake


def test_a_target_without_rust_names_rustup(tmp_path):
    # A PATH with what the script needs before its check, and no rustc or cargo.
    for tool in ("dirname", "sed", "head"):
        (tmp_path / tool).symlink_to(shutil.which(tool))
    out = subprocess.run(
        ["/bin/bash", str(INSTALL), "--target", "thumbv6m-none-eabi", "--prefix", "/opt/fw"],
        capture_output=True,
        text=True,
        env={"PATH": str(tmp_path)},
    )
    assert out.returncode == 2, out.stderr
    assert "needs rustc and cargo" in out.stderr and "rustup target add thumbv6m-none-eabi" in out.stderr
