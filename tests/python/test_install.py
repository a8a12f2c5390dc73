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


# Issue 36: `--help` printed lines of the script's own header, and an unknown option one line without the usage.
def test_help_is_a_usage_text_naming_every_option_what_is_installed_where_and_examples():
    out = _install("--help")
    assert out.returncode == 0 and out.stderr == ""
    text = out.stdout
    assert text.startswith("Usage: capi/install.sh ")
    for option in ("--prefix DIR", "--destdir DIR", "--firmware", "--target TRIPLE", "-h, --help"):
        assert f"\n  {option}" in text, option
    for installed in ("include/omnismc.h", "lib/libomnismc.a", "omnismc-static.pc", "omnismc-config.cmake"):
        assert installed in text, installed
    assert "\nExamples:\n" in text and "\nExit status:" in text
    # The usage, not the script's code: no line of it is a comment or a shell statement.
    assert not any(line.startswith(("#", "set ", "case ", "prefix=")) for line in text.splitlines())
    assert _install("-h").stdout == text


@pytest.mark.parametrize("args", [["--frobnicate"], ["--prefix"], ["--target"], ["--prefix", "relative/dir"]])
def test_a_refused_argument_prints_the_usage_on_stderr_and_exits_2(args, tmp_path):
    out = _install(*args, "--destdir", str(tmp_path / "stage")) if args == ["--frobnicate"] else _install(*args)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.startswith("error: ") and "\nUsage: capi/install.sh " in out.stderr
    assert "Compiling" not in out.stderr and not (tmp_path / "stage").exists()


# Found by a hostile pass: `--destdir --firmware` took --firmware as the staging folder, dropped the flag and
# built, installing into ./--firmware/usr/local.
@pytest.mark.parametrize(
    "args, said",
    [
        (["--destdir", "--firmware"], "--destdir needs a folder, not the option --firmware"),
        (["--prefix", "--destdir", "/tmp/stage"], "--prefix needs a folder, not the option --destdir"),
        (["--target", "--firmware"], "--target needs a Rust target triple, e.g. thumbv7em-none-eabihf, not the option"),
    ],
)
def test_an_option_given_as_a_value_is_refused_before_anything_is_built(args, said, tmp_path):
    out = subprocess.run(["bash", str(INSTALL), *args], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 2 and out.stderr.startswith(f"error: {said}")
    assert "Compiling" not in out.stderr and list(tmp_path.iterdir()) == []


def _needed(binary):
    """The shared libraries an ELF program names (readelf -d's NEEDED entries)."""
    out = subprocess.run(["readelf", "-d", str(binary)], capture_output=True, text=True, check=True).stdout
    return [line.split("[")[1].rstrip("]") for line in out.splitlines() if "(NEEDED)" in line]


# Issue 36: `pkg-config --static --libs omnismc` gave -lomnismc, which picks the shared library beside the archive:
# the "static" program needed libomnismc.so.0 and failed to start where it was not on the loader's path.
@pytest.mark.skipif(
    any(shutil.which(t) is None for t in ("cargo", "pkg-config", "cc", "readelf")), reason="cargo, pkg-config, cc"
)
def test_the_static_pkg_config_links_the_archive_and_the_program_runs_without_the_shared_library(tmp_path):
    prefix = tmp_path / "prefix"
    out = _install("--prefix", str(prefix))
    assert out.returncode == 0, out.stdout + out.stderr
    env = {"PKG_CONFIG_PATH": str(prefix / "lib" / "pkgconfig"), "PATH": "/usr/bin:/bin"}

    def flags(*a):
        r = subprocess.run(["pkg-config", "--cflags", "--libs", *a], capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr
        return r.stdout.split()

    def build_and_run(name, cc_flags, pc_flags):
        program = tmp_path / name
        cmd = ["cc", "-std=c11", "-Wall", "-Werror", *cc_flags, str(ROOT / "examples/c/paper.c"), *pc_flags, "-lm"]
        r = subprocess.run([*cmd, "-o", str(program)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        # Run with no library path: the loader must not need to find libomnismc.
        ran = subprocess.run([str(program)], capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"}, timeout=600)
        assert ran.returncode == 0, ran.stderr
        assert "steady" in ran.stdout.splitlines()[-1]
        return _needed(program)

    assert flags("omnismc-static")[-4:] == [f"{prefix}/lib/libomnismc.a", "-lm", "-lpthread", "-ldl"]
    needed = build_and_run("paper_static", [], flags("omnismc-static"))
    assert needed and not any("omnismc" in n for n in needed), needed
    # `cc -static` with omnismc.pc's --static flags: the whole program static, the C library too.
    libc_a = subprocess.run(["cc", "-print-file-name=libc.a"], capture_output=True, text=True).stdout.strip()
    if Path(libc_a).is_absolute():  # the C library's static archive is installed
        assert build_and_run("paper_all_static", ["-static"], flags("--static", "omnismc")) == []
    # The shared library, for contrast: the same check sees its NEEDED entry.
    shared = flags("omnismc") + [f"-Wl,-rpath,{prefix}/lib"]
    assert "libomnismc.so.0" in build_and_run("paper_shared", [], shared)
