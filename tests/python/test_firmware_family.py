"""The sliding-mode family on the microcontroller (issue 35): a preset in float in the C firmware and in the
Rust one, in QEMU on both targets, checked bit for bit against the host reference (firmware/c/drive.py), and
build.sh's refusals of a preset that is none and of a scenario it cannot build (before building)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FW = ROOT / "firmware" / "c"
sys.path.insert(0, str(FW))
import drive  # noqa: E402

TOOLS = ["qemu-system-arm", "arm-none-eabi-gcc", "arm-none-eabi-size", "cargo", "cc"]


def _needs(target):
    missing = [t for t in TOOLS if shutil.which(t) is None]
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True).stdout.strip()
    installed = (Path(sysroot) / "lib" / "rustlib" / drive.RUST_TRIPLES[target] / "lib").is_dir()
    if missing or not installed:
        pytest.skip(f"needs {', '.join(missing) or 'rustup target add ' + drive.RUST_TRIPLES[target]}")


@pytest.mark.parametrize(
    ("target", "preset", "firmware", "state_len"),
    [
        ("cortex-m4f", "super_twisting", "c", 3),
        ("cortex-m0plus", "eso_smc", "c", 6),
        ("cortex-m4f", "eso_smc", "rust", 6),
        ("cortex-m0plus", "super_twisting", "rust", 3),
    ],
)
def test_a_family_preset_runs_on_the_firmware_as_on_the_host(target, preset, firmware, state_len):
    _needs(target)
    samples = 150
    r = drive.run(target, "sliding_mode", samples=samples, preset=preset, firmware=firmware)
    # HELLO: kind 3 (sliding_mode), the firmware's language, the preset's internal state length.
    assert r["hello_ok"] and r["host_hello_equal"], r["hello"]
    assert r["hello"][5] == 3 and r["hello"][8] == state_len
    assert r["sil_equal"] and r["distinct_outputs"] > samples // 2
    # NaN, inf and a 1e30 reference are held; a period of 0 or below is refused (the C API: invalid
    # parameter; the Rust firmware: its controller's held status); the next good sample is taken.
    refused_period = 2 if firmware == "c" else 4
    assert r["statuses"] == [4, 4, refused_period, refused_period, 4, 0]
    assert r["garbage_answered"] and r["updates"] == samples + 6 and r["exit_code"] == 0
    assert 0 < r["flash_bytes"] <= 256 * 1024
    n = r["instructions_per_update"]
    assert 0 < n["min"] <= n["mean"] <= n["max"]


def test_build_sh_refuses_a_preset_that_is_none_before_building(tmp_path):
    for preset in ["nosuch", "", "super twisting"]:
        r = subprocess.run(
            ["/bin/bash", str(FW / "build.sh"), "cortex-m4f", "sliding_mode", str(tmp_path / "x.elf"), preset],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 2, r.stderr
        assert "KIND sliding_mode needs a PRESET, one of: super_twisting" in r.stderr
        assert "Compiling" not in r.stderr and not (tmp_path / "x.elf").exists()


def test_drive_refuses_a_preset_without_its_kind():
    with pytest.raises(ValueError, match="--preset goes with KIND sliding_mode"):
        drive.run("cortex-m4f", "smc", preset="eso_smc")
    with pytest.raises(ValueError, match="--firmware rust runs a family preset"):
        drive.run("cortex-m4f", "smc", firmware="rust")


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="arm-none-eabi-gcc")
@pytest.mark.parametrize(
    ("kind", "scenario", "says"),
    [
        # A family composition in a file, built as another kind.
        ("asmc_rbf", "family_integral_eso.toml", "KIND asmc_rbf, but SCENARIO"),
        ("smc", "paper_nominal.toml", "KIND smc, but SCENARIO"),
    ],
)
def test_build_sh_refuses_a_scenario_it_cannot_build_before_building_the_archive(tmp_path, kind, scenario, says):
    # A PATH with what the script needs before its checks, and no cargo: the refusal must come
    # before the C API's archive is built (which would fail here for want of cargo).
    tools = tmp_path / "bin"
    tools.mkdir()
    for tool in ("dirname", "arm-none-eabi-gcc"):
        (tools / tool).symlink_to(shutil.which(tool))
    path = ROOT / "examples" / "scenarios" / scenario
    env = dict(os.environ, PYTHON=sys.executable, PATH=str(tools), CARGO_TARGET_DIR=str(tmp_path / "target"))
    r = subprocess.run(
        ["/bin/bash", str(FW / "build.sh"), "cortex-m4f", kind, str(tmp_path / "x.elf"), str(path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert says in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "target").exists() and not (tmp_path / "x.elf").exists()
