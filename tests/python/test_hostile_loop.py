"""A hostile user's pass on the one closed loop (issue 33): the environment's stepper against
:func:`omnismc.simulate` where the two could part, the lanes at the edges of the options."""

import os
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import omnismc

ROOT = Path(__file__).resolve().parents[2]
SHORT = dict(t_end=0.05, metrics={"steady_state_from": 0.025}, control_period=1e-3, record_every=10)


@pytest.mark.parametrize("yaw", [50.0, -7.0, 4.0])
@pytest.mark.parametrize("heading_wrap", [False, True])
def test_the_steppers_error_is_the_runs_error_whatever_the_start_heading(yaw, heading_wrap) -> None:
    # A start whole turns (or more than π) from the reference's heading: the run's error (and
    # its metrics, and the controllers, and the stepper's own observation) take the heading's
    # modulo 2π, in (−π, π]; the stepper's error() gave the raw difference, so the
    # environment's reward counted whole turns as heading error.
    sc = omnismc.paper_scenario("asmc_rbf_normalized", **SHORT).replace(
        heading_wrap=heading_wrap, initial_state=[0.3, 0.0, yaw, 0.0, 0.0, 0.0]
    )
    run = omnismc.simulate(sc)
    stepper = omnismc._core.Stepper(sc)
    for row in range(len(run.t)):
        e = stepper.error()
        assert -np.pi < e[2] <= np.pi, (row, e)
        np.testing.assert_array_equal(e, run.error[row], err_msg=f"row {row}")
        # The observation's pose error is the measured one: without noise, the true one (to
        # rounding: a wrapped measurement is wrapped before the reference is taken off).
        np.testing.assert_allclose(stepper.observe()[:3], e, rtol=0, atol=1e-12, err_msg=f"row {row}")
        if stepper.done:
            break
        stepper.step(stepper.builtin())
    assert row == len(run.t) - 1


@pytest.mark.parametrize("t_end", [1e-300, 4.9e-5, 9.9e-5])
def test_a_pil_run_shorter_than_one_control_period_is_refused_before_any_work(tmp_path, t_end) -> None:
    # It ran no sample and reported sil_equal = True: an equality of nothing. Refused before
    # the tools are looked for or any image built (the cache stays empty).
    sc = omnismc.paper_scenario("asmc_rbf")
    with pytest.raises(omnismc.ParameterError, match=r"from the control period \(0\.0001\)") as e:
        omnismc.pil(sc, t_end=t_end, cache=tmp_path / "cache")
    assert e.value.field == "t_end"
    assert not (tmp_path / "cache").exists()


RESET_QEMU = r'''#!/usr/bin/env python3
"""A fake qemu-system-arm that says HELLO and dies with the host's SAMPLE unread (as a QEMU
killed mid-run does): the host's read of the OUTPUT meets a reset link."""
import socket, struct, sys, time
path = next(a.split("path=")[1].split(",")[0] for a in sys.argv if a.startswith("socket,"))
s = socket.socket(socket.AF_UNIX); s.connect(path)
s.sendall(b"OSMC" + struct.pack("<BBBBI", 1, 1, 0, 0, 15))
time.sleep(0.5)
'''
SIZE = "#!/bin/sh\nprintf 'x  :\\nsection size addr\\n.text 2000 1024\\n.bss 8 536870912\\n'\n"


def test_a_qemu_killed_mid_run_is_a_simulation_error_not_a_raw_socket_error(tmp_path, monkeypatch) -> None:
    # It raised ConnectionResetError out of omnismc.pil (the contract: a SimulationError saying
    # what went wrong).
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name, text in (("qemu-system-arm", RESET_QEMU), ("arm-none-eabi-size", SIZE)):
        (bin_dir / name).write_text(text.replace("/usr/bin/env python3", sys.executable))
        (bin_dir / name).chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    elf = tmp_path / "image.elf"
    elf.write_bytes(b"\x7fELF")
    with pytest.raises(omnismc.SimulationError, match="the link (broke|closed) during the firmware's OUTPUT frame"):
        omnismc.pil(omnismc.paper_scenario("asmc_rbf"), elf=elf, t_end=0.01, frame_timeout=5.0)


def test_a_cache_folder_that_cannot_be_made_is_refused_naming_cache(tmp_path, monkeypatch) -> None:
    # Under a file, or from an XDG_CACHE_HOME that is a file: a raw NotADirectoryError.
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    sc = omnismc.paper_scenario("asmc_rbf")
    with pytest.raises(omnismc.ParameterError, match="cannot make the firmware cache folder") as e:
        omnismc.pil(sc, t_end=0.01, cache=blocker / "cache")
    assert e.value.field == "cache"
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    with pytest.raises(omnismc.ParameterError, match="XDG_CACHE_HOME") as e:
        omnismc.pil(sc, t_end=0.01)
    assert e.value.field == "cache"


def test_a_full_disk_during_the_firmware_build_is_a_simulation_error_naming_the_cache(tmp_path, monkeypatch) -> None:
    # The C build's first write on a full disk raised a raw OSError (ENOSPC).
    import omnismc._pil as pil_module

    def full(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "cache" / "scenarios" / "x.toml"))

    monkeypatch.setattr(pil_module, "check_tools", lambda *a: None)
    monkeypatch.setattr(pil_module, "build_image", full)
    with pytest.raises(omnismc.SimulationError, match=r"could not write .*x\.toml: No space left on device"):
        omnismc.pil(omnismc.paper_scenario("asmc_rbf"), t_end=0.01, cache=tmp_path / "cache")


@pytest.mark.parametrize("firmware", ["rust", "c"])
def test_two_pil_builds_sharing_a_cache_never_overlap_and_leave_whole_images(tmp_path, monkeypatch, firmware) -> None:
    # Two PIL runs at once with one cache: three C builds of one scenario failed one in three
    # (one build's arm-none-eabi-size read the image another's gcc was rewriting), and a Rust
    # run could copy out the image another run's cargo had just rebuilt with its settings.
    # The builds (a slow fake here) now take turns, and each image appears whole, at once.
    import threading

    import omnismc._pil_build as build

    monkeypatch.setenv("OMNISMC_FIRMWARE_DIR", str(ROOT / "firmware"))
    monkeypatch.setattr(build, "_tool", lambda name, install: name)
    inside = []
    overlaps = []

    def slow_build(cmd, env, cwd, what):
        inside.append(1)
        overlaps.append(len(inside))
        time.sleep(0.3)
        target = Path(cmd[4]) if firmware == "c" else None
        if target is None:
            triple = cmd[cmd.index("--target") + 1]
            target = Path(env["CARGO_TARGET_DIR"]) / triple / "firmware" / "omnismc-firmware"
            target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(Path(env.get("OMNISMC_SETTINGS", cmd[-1])).read_bytes())
        inside.pop()

    monkeypatch.setattr(build, "_run", slow_build)
    monkeypatch.setattr(build, "size_of", lambda elf: build.Image(elf=elf, flash_bytes=0, ram_bytes=0))
    scenarios = [omnismc.paper_scenario("asmc_rbf").replace(surface={"lambda": [5.0 + i] * 3}) for i in range(3)]
    images = [None] * 3

    def one(i):
        images[i] = build.build_image(scenarios[i], "cortex-m4f", firmware, "asmc_rbf", "firmware", tmp_path)

    threads = [threading.Thread(target=one, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert max(overlaps) == 1, overlaps
    # Each image holds its own scenario's build (here: its settings), not another run's.
    texts = [img.elf.read_bytes() for img in images]
    assert len(set(texts)) == 3 and all(texts)
