"""Processor in the loop (``omnismc.pil``): the Rust firmware in QEMU against the host's plant,
equal to the host's f32 run bit for bit; the link's failures (a firmware gone silent, garbage,
a missing QEMU) as clear errors, never a hang; the refusals before any work.

The runs in QEMU need qemu-system-arm, the arm binutils, cargo and the two rustup targets (CI
installs them); without QEMU they are skipped, saying so. The failure tests use a fake
``qemu-system-arm`` (a Python script put first on PATH) and need none of them."""

from __future__ import annotations

import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

import omnismc
from omnismc._pil_link import Link
from omnismc.files import load_scenario

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "examples/scenarios/paper_nominal.toml"
HAVE_QEMU = shutil.which("qemu-system-arm") is not None
needs_qemu = pytest.mark.skipif(
    not HAVE_QEMU, reason="qemu-system-arm is not installed (apt-get install qemu-system-arm)"
)

FAKE_QEMU = r'''#!/usr/bin/env python3
"""A fake qemu-system-arm: connects to the PIL's UART socket and does what $FAKE_QEMU says."""
import os, socket, struct, sys, time
path = next(a.split("path=")[1].split(",")[0] for a in sys.argv if a.startswith("socket,"))
s = socket.socket(socket.AF_UNIX); s.connect(path)
mode = os.environ["FAKE_QEMU"]
if "FAKE_QEMU_PID" in os.environ:
    open(os.environ["FAKE_QEMU_PID"], "w").write(str(os.getpid()))
if mode == "garbage":
    s.sendall(b"hello world!")
else:
    s.sendall(b"OSMC" + struct.pack("<BBBBI", 1, 1, 0, 0, 15))
if mode == "silent":
    s.recv(1)
if mode == "bang":
    s.recv(69); s.sendall(b"!S")
time.sleep(60)
'''
FAKE_SIZE = """#!/bin/sh
printf 'x  :\\nsection size addr\\n.vector_table 1024 0\\n.text 2000 1024\\n.bss 8 536870912\\n'
"""


@pytest.fixture(autouse=True)
def firmware_sources(monkeypatch):
    """The checkout's firmware/, wherever the package is installed (CI installs it in a venv)."""
    monkeypatch.setenv("OMNISMC_FIRMWARE_DIR", str(ROOT / "firmware"))


@pytest.fixture
def fake_tools(tmp_path, monkeypatch):
    """A PATH whose qemu-system-arm and arm-none-eabi-size are fakes, and a fake image."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name, text in (("qemu-system-arm", FAKE_QEMU), ("arm-none-eabi-size", FAKE_SIZE)):
        p = bin_dir / name
        p.write_text(text.replace("/usr/bin/env python3", sys.executable))
        p.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    elf = tmp_path / "image.elf"
    elf.write_bytes(b"\x7fELF")
    return elf


def _paper():
    return load_scenario(PAPER)[0]


@pytest.mark.parametrize(
    ("mode", "match"),
    [("silent", "stopped answering: 0 of the 1 bytes of its OUTPUT frame"), ("garbage", "garbage on the link")],
)
def test_a_silent_or_garbled_firmware_is_an_error_within_the_timeout(fake_tools, monkeypatch, mode, match):
    monkeypatch.setenv("FAKE_QEMU", mode)
    start = time.monotonic()
    with pytest.raises(omnismc.SimulationError, match=match):
        omnismc.pil(_paper(), elf=fake_tools, t_end=0.01, frame_timeout=1.0)
    assert time.monotonic() - start < 15.0


def test_ctrl_c_stops_the_run_and_kills_qemu(fake_tools, monkeypatch, tmp_path):
    pid_file = tmp_path / "qemu.pid"
    monkeypatch.setenv("FAKE_QEMU", "silent")
    monkeypatch.setenv("FAKE_QEMU_PID", str(pid_file))
    code = (
        "import omnismc; from omnismc.files import load_scenario; "
        f"omnismc.pil(load_scenario({str(PAPER)!r})[0], elf={str(fake_tools)!r}, t_end=0.01, frame_timeout=600)"
    )
    run = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not (pid_file.exists() and pid_file.read_text()) and time.monotonic() < deadline:
        time.sleep(0.1)
    pid = int(pid_file.read_text())
    time.sleep(0.5)
    run.send_signal(signal.SIGINT)
    _, err = run.communicate(timeout=30)
    assert run.returncode != 0 and b"KeyboardInterrupt" in err
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_a_sample_answered_with_a_refusal_is_garbage_named(fake_tools, monkeypatch):
    monkeypatch.setenv("FAKE_QEMU", "bang")
    with pytest.raises(omnismc.SimulationError, match=r"answered a SAMPLE with b'!S'"):
        omnismc.pil(_paper(), elf=fake_tools, t_end=0.01, frame_timeout=1.0)


def test_without_qemu_the_error_names_the_package_before_any_build(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(
        omnismc.SimulationError, match=r"qemu-system-arm is not on PATH.*apt-get install qemu-system-arm"
    ):
        omnismc.pil(_paper(), t_end=0.01, cache=tmp_path / "cache")
    assert not (tmp_path / "cache").exists()


def test_a_missing_c_build_script_is_named(fake_tools, monkeypatch, tmp_path):
    if shutil.which("arm-none-eabi-gcc") is None:
        (fake_tools.parent / "bin" / "arm-none-eabi-gcc").symlink_to("/bin/true")
    firmware = tmp_path / "firmware"
    firmware.mkdir()
    (firmware / "Cargo.toml").write_text("")
    monkeypatch.setenv("OMNISMC_FIRMWARE_DIR", str(firmware))
    with pytest.raises(omnismc.SimulationError, match=r"firmware/c/build\.sh"):
        omnismc.pil(_paper(), firmware="c", t_end=0.01, cache=tmp_path / "cache")


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"target": "cortex-m7"}, "target"),
        ({"firmware": "ada"}, "firmware"),
        ({"profile": "debug"}, "profile"),
        ({"t_end": -1.0}, "t_end"),
        ({"t_end": 10.0}, "t_end"),  # beyond the scenario's 5 s: its controller would differ
        ({"frame_timeout": 0.0}, "frame_timeout"),
        ({"elf": "/no/such/image.elf"}, "elf"),
    ],
)
def test_bad_arguments_are_refused_by_name(kwargs, field):
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.pil(_paper(), **kwargs)
    assert e.value.field == field


def test_a_scenario_that_is_not_one_is_refused():
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.pil(str(PAPER))
    assert e.value.field == "scenario"


@needs_qemu
@pytest.mark.parametrize("target", ["cortex-m4f", "cortex-m0plus"])
def test_the_paper_controller_in_qemu_equals_the_hosts_f32_run(target):
    """500 samples: with glibc's expf and sincosf on the host (before f32 took libm's with std
    too) the first output differed at sample 260."""
    r = omnismc.pil(_paper(), target=target, t_end=0.05)
    assert r.sil_equal and r.first_mismatch is None
    assert r.updates == 500 and r.refused == 0
    assert r.controller == "asmc_rbf" and r.firmware == "rust"
    ins = r.instructions_per_update
    assert 100 < ins["mean"] <= ins["max"] < 200_000
    assert 0 < r.flash_bytes < 64 * 1024 and r.ram_bytes < 1024 and 0 < r.stack_bytes < 32 * 1024
    # No panic path is left in the image (LTO dropped core::panicking: nothing can reach it).
    symbols = subprocess.run(["arm-none-eabi-nm", r.elf], capture_output=True, text=True, check=True).stdout
    assert "panic" not in symbols


@needs_qemu
@pytest.mark.parametrize(
    ("file", "controller"),
    [("firmware_export_smc.toml", "smc"), ("firmware_export.toml", "asmc_rbf_normalized")],
)
def test_smc_and_the_normalised_asmc_rbf_equal_the_hosts_run(file, controller):
    scenario = load_scenario(ROOT / "examples/scenarios" / file)[0]
    r = omnismc.pil(scenario, target="cortex-m4f", t_end=100 * scenario.control_period)
    assert r.controller == controller and r.sil_equal and r.updates == 100


def _family(name):
    """A family scenario short enough for QEMU: 1 kHz control (the firmware operating point's),
    600 samples, the steady-state window over the last 0.2 s (in f64: 2.5e-6 m for
    super-twisting, 1.6e-5 m for the ESO preset)."""
    base = omnismc.paper_scenario(name, t_end=0.6, control_period=1e-3, metrics={"steady_state_from": 0.4})
    if name == "eso_smc":
        # The scenario's own gains and an input limit, not the preset's: the firmware is built
        # from the exported settings.
        settings = base.to_dict()["controller"]["sliding_mode"]
        settings["estimator"] = {"eso": {"bandwidth": [150.0, 150.0, 250.0]}}
        base = base.replace(controller={"sliding_mode": settings}, input_limit=300.0)
    return base


@needs_qemu
@pytest.mark.parametrize(("name", "state_len"), [("super_twisting", 3), ("eso_smc", 6)])
def test_a_family_controller_in_qemu_tracks_and_equals_the_hosts_f32_run(name, state_len):
    scenario = _family(name)
    r = omnismc.pil(scenario, target="cortex-m4f")
    assert r.controller == "sliding_mode" and r.firmware == "rust"
    assert r.sil_equal and r.first_mismatch is None and r.updates == 600 and r.refused == 0
    # The circle tracked in f32 on the target: within the presets' 1e-4 m (measured: 2.4e-6 m
    # for super-twisting, 1.4e-5 m for the ESO composition; their f64 runs 2.5e-6 and 1.6e-5 m).
    assert 0.0 < r.steady_state_error <= 1e-4, r.steady_state_error
    assert 100 < r.instructions_per_update["mean"] <= r.instructions_per_update["max"] < 200_000
    with Link(Path(r.elf), "mps2-an386", "cortex-m4") as link:
        hello = link.hello()
        assert (hello.kind, hello.adaptation_len) == (3, state_len)
        link.bye()


@needs_qemu
@pytest.mark.skipif(
    not (ROOT / "firmware/c/build.sh").is_file(), reason="the C firmware (firmware/c/build.sh) is not in this tree"
)
@pytest.mark.parametrize("target", ["cortex-m4f", "cortex-m0plus"])
def test_the_c_firmware_equals_the_hosts_f32_run_as_the_rust_one_does(target):
    r = omnismc.pil(_paper(), target=target, firmware="c", t_end=0.02)
    assert r.firmware == "c" and r.sil_equal and r.updates == 200


@needs_qemu
@pytest.mark.skipif(
    not (ROOT / "firmware/c/build.sh").is_file(), reason="the C firmware (firmware/c/build.sh) is not in this tree"
)
def test_the_c_firmware_runs_a_family_scenarios_own_composition():
    """build.sh takes a sliding_mode scenario (its exported OmnismcSlidingModeSettings) as it takes
    a preset."""
    scenario = _family("eso_smc")
    r = omnismc.pil(scenario, target="cortex-m4f", firmware="c", t_end=0.05)
    assert r.firmware == "c" and r.controller == "sliding_mode" and r.sil_equal and r.updates == 50


@needs_qemu
def test_the_firmware_answers_garbage_and_a_nan_sample_without_stopping():
    """A byte that starts no frame is answered '!' and the byte; a NaN sample is refused (status
    4, the held output, zeros before any good sample); the firmware goes on and says BYE."""
    r = omnismc.pil(_paper(), target="cortex-m4f", t_end=1e-4)
    with Link(Path(r.elf), "mps2-an386", "cortex-m4") as link:
        hello = link.hello()
        assert (hello.version, hello.kind, hello.language, hello.adaptation_len) == (1, 1, "rust", 15)
        link.send(b"Z")
        assert link.read(2, "refusal") == b"!Z"
        u, status, _ = link.exchange(struct.pack("<17f", *([float("nan")] * 17)))
        assert status == 4 and struct.unpack("<3f", u) == (0.0, 0.0, 0.0)
        stack, updates = link.bye()
        assert updates == 1 and stack > 0


@needs_qemu
def test_the_command_line_prints_one_json_object():
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", "pil", str(PAPER), "--t-end", "0.005", "--json"],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    for key in ("target", "firmware", "updates", "sil_equal", "steady_state_error", "flash_bytes", "ram_bytes"):
        assert key in d
    assert d["updates"] == 50 and d["sil_equal"] is True and d["steady_state_error"] is None
    assert set(d["instructions_per_update"]) == {"mean", "max"}


def test_the_committed_paper_settings_are_current():
    """firmware/settings/paper_nominal.rs (the firmware's default settings) is its scenario
    exported now (OMNISMC_BLESS=1 rewrites it)."""
    source = "examples/scenarios/paper_nominal.toml"
    text = omnismc.export_rust(load_scenario(ROOT / source)[0], source=source)
    path = ROOT / "firmware/settings/paper_nominal.rs"
    if os.environ.get("OMNISMC_BLESS"):
        path.write_text(text)
    assert path.read_text() == text, f"{path} is stale: OMNISMC_BLESS=1 python -m pytest {__file__}"
