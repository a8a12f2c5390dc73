"""firmware/c: the C firmware (issue 34, item 3) in QEMU on both targets, checked bit for bit against the same
main.c and C API on the host (firmware/c/drive.py), and build.sh's refusals."""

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


def _rust_target(triple):
    if shutil.which("rustc") is None:
        return False
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True).stdout.strip()
    return (Path(sysroot) / "lib" / "rustlib" / triple / "lib").is_dir()


TRIPLES = {"cortex-m4f": "thumbv7em-none-eabihf", "cortex-m0plus": "thumbv6m-none-eabi"}
TOOLS = ["qemu-system-arm", "arm-none-eabi-gcc", "arm-none-eabi-size", "cargo", "cc"]


def _needs(target):
    missing = [t for t in TOOLS if shutil.which(t) is None]
    if missing or not _rust_target(TRIPLES[target]):
        pytest.skip(f"needs {', '.join(missing) or 'rustup target add ' + TRIPLES[target]}")


@pytest.mark.parametrize(
    ("target", "kind"),
    [
        ("cortex-m4f", "asmc_rbf"),
        ("cortex-m0plus", "asmc_rbf"),
        ("cortex-m4f", "smc"),
        ("cortex-m4f", "asmc_rbf_normalized"),
    ],
)
def test_the_c_firmware_answers_as_the_host_bit_for_bit(target, kind):
    _needs(target)
    samples = 150
    r = drive.run(target, kind, samples=samples)
    assert r["hello_ok"] and r["host_hello_equal"], r["hello"]
    # Every output (u and status) equals the host's, and the outputs move: the check compares something.
    assert r["sil_equal"]
    assert r["distinct_outputs"] > samples // 2
    # The refused samples: NaN and inf measurements and a reference of 1e30 hold the output, a period of 0
    # or below is an invalid parameter; the good sample after them is taken.
    assert r["statuses"] == [4, 4, 2, 2, 4, 0]
    assert r["garbage_answered"]
    assert r["updates"] == samples + 6 and r["exit_code"] == 0
    # The painted stack's mark sits inside its reserve; the image fits the linker script's 256 KB.
    assert 0 < r["stack_bytes"] < r["stack_reserve_bytes"]
    assert 0 < r["flash_bytes"] <= 256 * 1024 and 0 < r["ram_bytes"] <= 64 * 1024 - r["stack_reserve_bytes"]
    n = r["instructions_per_update"]
    assert 0 < n["min"] <= n["mean"] <= n["max"]


def _build(*args, env=None):
    return subprocess.run(
        ["/bin/bash", str(FW / "build.sh"), *args], capture_output=True, text=True, env=env, timeout=900
    )


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["cortex-m7", "asmc_rbf", "/tmp/x.elf"], "TARGET 'cortex-m7' is none of cortex-m4f, cortex-m0plus"),
        (["cortex-m4f", "pid", "/tmp/x.elf"], "KIND 'pid' is none of smc, asmc_rbf, asmc_rbf_normalized"),
        (["cortex-m4f", "smc"], "usage: firmware/c/build.sh TARGET KIND OUT.elf"),
        (["cortex-m4f", "smc", "/no/such/folder/x.elf"], "OUT.elf '/no/such/folder/x.elf': its folder does not exist"),
        (["cortex-m4f", "smc", "/tmp/x.elf", "/no/such.toml"], "SCENARIO '/no/such.toml' is no file"),
    ],
)
def test_build_sh_refuses_a_bad_argument_before_building(args, says):
    r = _build(*args)
    assert r.returncode == 2 and says in r.stderr, r.stderr
    assert "Compiling" not in r.stderr


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="arm-none-eabi-gcc")
def test_build_sh_refuses_a_kind_the_scenario_does_not_hold(tmp_path):
    paper = ROOT / "examples" / "scenarios" / "paper_nominal.toml"
    smc = ROOT / "examples" / "scenarios" / "firmware_export_smc.toml"
    env = dict(os.environ, PYTHON=sys.executable)
    for kind, scenario, held in [("smc", paper, "asmc_rbf"), ("asmc_rbf_normalized", paper, "asmc_rbf"),
                                 ("asmc_rbf", smc, "smc")]:  # fmt: skip
        r = _build("cortex-m4f", kind, str(tmp_path / "x.elf"), str(scenario), env=env)
        assert r.returncode == 2, r.stderr
        assert f"KIND {kind}, but SCENARIO '{scenario}' holds the {held} controller" in r.stderr
        assert not (tmp_path / "x.elf").exists() and "Compiling" not in r.stderr


def test_build_sh_without_the_arm_toolchain_names_what_to_install(tmp_path):
    # A PATH with what the script needs before its check, and no arm-none-eabi-gcc.
    (tmp_path / "dirname").symlink_to(shutil.which("dirname"))
    r = _build("cortex-m4f", "smc", str(tmp_path / "x.elf"), env=dict(os.environ, PATH=str(tmp_path)))
    assert r.returncode == 2
    assert "arm-none-eabi-gcc not found" in r.stderr and "apt-get install gcc-arm-none-eabi" in r.stderr
