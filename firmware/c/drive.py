"""Boots the C firmware in QEMU and replays a scenario's samples through it, checking each output bit
for bit against the same firmware code run on the host (main.c with board_host.c, linked with the C
API's firmware archive built for the host: the same `libm` maths), and measuring its cost.

    python firmware/c/drive.py cortex-m4f asmc_rbf [--samples 400] [--scenario FILE] [--shift 3]
    python firmware/c/drive.py cortex-m0plus sliding_mode --preset eso_smc [--firmware rust]

prints one JSON object: whether every output was equal, the instructions per update (mean, max),
the image's flash and RAM, the stack used. The open-loop replay of a `simulate` run's trace
(measured state; the circle's reference) is enough for equality; closed-loop runs are the PIL
runner's (`python -m omnismc pil`). Needs qemu-system-arm, arm-none-eabi-gcc and a C compiler.

KIND sliding_mode runs a preset of the sliding-mode family (`--preset`, on the Table 1 robot) fed
the paper's SMC run as its samples; `--firmware rust` boots the Rust firmware (firmware/, built
with OMNISMC_PRESET) instead of the C one, at `-icount shift=6` (what its instruction count
assumes), checked against the same host reference (both run the crate's code with `libm`).

The reference must use the firmware's maths: the hosted C library (std, the system's libm) differs
from the `libm` crate's in a few samples' last bits (measured on 2000 samples of the paper scenario,
open loop: 7 outputs of the ASMC-RBF, 437 of the normalised one, 5 of the SMC).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import socket
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BUILD = HERE / "build.sh"
BOARDS = {"cortex-m4f": ("mps2-an386", "cortex-m4"), "cortex-m0plus": ("mps2-an385", "cortex-m3")}
KINDS = {"smc": 0, "asmc_rbf": 1, "asmc_rbf_normalized": 2, "sliding_mode": 3}
RUST_TRIPLES = {"cortex-m4f": "thumbv7em-none-eabihf", "cortex-m0plus": "thumbv6m-none-eabi"}
ADAPTATION = {"smc": 0, "asmc_rbf": 15, "asmc_rbf_normalized": 15}
STACK_RESERVE = 16 * 1024  # link/mps2-*.ld's STACK_SIZE, in .bss
OUTPUT = struct.Struct("<B3fiI")
# Bytes that start no frame: each is answered b"!" and itself.
GARBAGE = b"x\x00\xffUE!"
BYE = struct.Struct("<BII")


def build(target: str, kind: str, out: Path, scenario: Path | None = None, preset: str | None = None) -> None:
    """firmware/c/build.sh TARGET KIND OUT [SCENARIO | PRESET]; TARGET `host` builds the host reference."""
    last = preset if kind == "sliding_mode" else (str(scenario) if scenario else None)
    args = [str(BUILD), target, kind, str(out)] + ([last] if last else [])
    env = dict(os.environ, PYTHON=os.environ.get("PYTHON", sys.executable))
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=900)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed:\n{r.stderr}")


def build_rust(target: str, preset: str, out: Path) -> None:
    """The Rust firmware of a family preset (OMNISMC_PRESET), release profile, copied to `out`."""
    triple = RUST_TRIPLES[target]
    target_dir = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "rust-firmware"
    env = dict(os.environ, OMNISMC_PRESET=preset, CARGO_TARGET_DIR=str(target_dir))
    args = ["cargo", "build", "--release", "--target", triple]
    r = subprocess.run(args, capture_output=True, text=True, env=env, cwd=ROOT / "firmware", timeout=900)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed:\n{r.stderr}")
    out.write_bytes((target_dir / triple / "release" / "omnismc-firmware").read_bytes())


def image_size(elf: Path) -> dict:
    """text, data and bss of the image (arm-none-eabi-size), as flash and RAM bytes."""
    r = subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True, check=True)
    text, data, bss = (int(v) for v in r.stdout.splitlines()[1].split()[:3])
    return {"flash_bytes": text + data, "ram_bytes": data + bss - STACK_RESERVE, "stack_reserve_bytes": STACK_RESERVE}


def circle(t: float, radius=0.3, frequency=1.0, yaw_rate=-0.6283185307179586):
    """The paper's circle (31): position, velocity, acceleration at t s."""
    w = 2.0 * math.pi * frequency
    c, s = math.cos(w * t), math.sin(w * t)
    return (
        [radius * c, radius * s, yaw_rate * t],
        [-radius * w * s, radius * w * c, yaw_rate],
        [-radius * w * w * c, -radius * w * w * s, 0.0],
    )


def paper_samples(count: int, scenario: Path) -> list[bytes]:
    """SAMPLE frames of a `simulate` run of the scenario: its first `count` control periods."""
    import warnings

    import omnismc

    sc = omnismc.Scenario.from_toml(scenario.read_text())
    period = sc.to_dict()["control_period"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = omnismc.simulate(sc.replace(t_end=period * count, record_every=1))
    every = max(1, round(period / sc.dt))
    frames = []
    for k in range(count):
        i = k * every
        t = float(run["t"][i])
        state = [float(run[n][i]) for n in ("x_meas", "y_meas", "phi_meas", "vx", "vy", "omega")]
        pos, vel, acc = circle(t)
        frames.append(b"S" + struct.pack("<17f", t, *state, *pos, *vel, *acc, period))
    return frames


def hostile_samples(good: bytes) -> list[bytes]:
    """Samples the update refuses (NaN, infinite, a zero period), then a good one again."""
    v = list(struct.unpack("<17f", good[1:]))
    out = []
    for i, bad in ((1, math.nan), (4, math.inf), (16, 0.0), (16, -1e-3), (9, 1e30)):
        w = list(v)
        w[i] = bad
        out.append(b"S" + struct.pack("<17f", *w))
    return out + [good]


class Qemu:
    """qemu-system-arm with UART0 on a Unix socket (QEMU the server, waiting for us)."""

    def __init__(self, target: str, elf: Path, shift: int = 3, timeout: float = 20.0, extra=(), icount=True):
        board, cpu = BOARDS[target]
        self.dir = tempfile.TemporaryDirectory()
        path = os.path.join(self.dir.name, "uart0")
        cmd = [
            "qemu-system-arm", "-M", board, "-cpu", cpu, "-kernel", str(elf),
            "-nographic", "-monitor", "none", *(["-icount", f"shift={shift}"] if icount else []), *extra,
            "-semihosting-config", "enable=on,target=native",
            "-chardev", f"socket,id=u0,path={path},server=on,wait=on", "-serial", "chardev:u0",
        ]  # fmt: skip
        self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        deadline = time.monotonic() + timeout
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout)
        while True:  # the socket's file appears (bind) a moment before QEMU listens on it
            try:
                self.sock.connect(path)
                break
            except (FileNotFoundError, ConnectionRefusedError):
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    self.close()
                    raise RuntimeError(f"QEMU did not open its UART socket: {self.proc.stderr.read().decode()}")
                time.sleep(0.02)

    def read(self, n: int) -> bytes:
        buf = b""
        while len(buf) < n:
            chunk = self.sock.recv(n - len(buf))
            if not chunk:
                raise RuntimeError(f"the firmware closed the link after {len(buf)} of {n} bytes")
            buf += chunk
        return buf

    def send(self, frame: bytes) -> None:
        self.sock.sendall(frame)

    def close(self) -> int | None:
        if getattr(self, "sock", None):
            self.sock.close()
        try:
            return self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            return None
        finally:
            self.dir.cleanup()


def host_outputs(exe: Path, frames: list[bytes]) -> tuple[bytes, list[bytes]]:
    """The host reference's HELLO and its answer to each frame (the same main.c over stdio)."""
    r = subprocess.run([str(exe)], input=b"".join(frames), capture_output=True, timeout=60, check=True)
    hello, rest = r.stdout[:12], r.stdout[12:]
    return hello, [rest[i : i + OUTPUT.size] for i in range(0, len(rest), OUTPUT.size)]


def paper_scenario_file(kind: str, folder: Path) -> Path:
    """The paper's nominal scenario with the controller `kind` (its preset of that name), as a file."""
    import omnismc

    sc = omnismc.Scenario.from_toml((ROOT / "examples" / "scenarios" / "paper_nominal.toml").read_text())
    path = folder / f"paper_{kind}.toml"
    path.write_text((sc if kind == "asmc_rbf" else sc.replace(controller=kind)).to_toml())
    return path


def run(
    target: str,
    kind: str,
    samples: int = 400,
    scenario: Path | None = None,
    shift: int = 3,
    preset: str | None = None,
    firmware: str = "c",
) -> dict:
    """The firmware of `scenario` (default: the paper's with the controller `kind`; for
    sliding_mode, the preset `preset` fed the paper's SMC run) against the host's."""
    if (kind == "sliding_mode") != (preset is not None):
        raise ValueError("--preset goes with KIND sliding_mode, and only with it")
    if firmware == "rust" and kind != "sliding_mode":
        raise ValueError("--firmware rust runs a family preset (KIND sliding_mode) only")
    with tempfile.TemporaryDirectory() as tmp:
        scenario = scenario or paper_scenario_file("smc" if preset else kind, Path(tmp))
        elf, exe = Path(tmp) / "fw.elf", Path(tmp) / "host"
        if firmware == "rust":
            build_rust(target, preset, elf)
            shift = 6
        else:
            build(target, kind, elf, scenario, preset)
        build("host", kind, exe, scenario, preset)
        frames = paper_samples(samples, scenario)
        frames += hostile_samples(frames[-1])
        host_hello, expected = host_outputs(exe, frames)
        q = Qemu(target, elf, shift)
        try:
            hello = q.read(12)
            got = []
            for f in frames:
                q.send(f)
                got.append(q.read(OUTPUT.size))
            q.send(GARBAGE)
            unknown = q.read(2 * len(GARBAGE))
            q.send(b"Q")
            _, stack, updates = BYE.unpack(q.read(BYE.size))
        finally:
            code = q.close()
        size = image_size(elf)
        if firmware == "rust":  # cortex-m-rt's stack is the RAM past .bss, not a reserve in it
            size["ram_bytes"] += STACK_RESERVE
            size["stack_reserve_bytes"] = 0
    same = 13 if firmware == "rust" else 17
    counts = [OUTPUT.unpack(g)[5] for g in got[:samples]]
    # A family preset keeps 0, 3 or 6 values: the host reference's HELLO says how many.
    adaptation = ADAPTATION[kind] if kind in ADAPTATION else struct.unpack("<I", host_hello[8:12])[0]
    language = 0 if firmware == "rust" else 1
    return {
        "target": target,
        "kind": kind,
        "preset": preset,
        "firmware": firmware,
        "hello": list(hello),
        "hello_ok": hello == b"OSMC" + bytes([1, KINDS[kind], language, 0]) + struct.pack("<I", adaptation),
        "host_hello_equal": host_hello[:5] == hello[:5] and host_hello[8:] == hello[8:],
        "updates": updates,
        # The Rust firmware answers a refused period HELD_LAST (its controller's status), the C API
        # INVALID_PARAMETER: for it the outputs are compared, and the statuses of good samples.
        "sil_equal": all(g[:same] == e[:same] for g, e in zip(got, expected))
        and all(g[:17] == e[:17] for g, e in zip(got[:samples], expected))
        and len(expected) == len(got),
        "statuses": [OUTPUT.unpack(g)[4] for g in got[samples:]],
        "garbage_answered": unknown == b"".join(b"!" + bytes([c]) for c in GARBAGE),
        "distinct_outputs": len({g[1:13] for g in got[:samples]}),
        "exit_code": code,
        "instructions_per_update": {"mean": sum(counts) / len(counts), "max": max(counts), "min": min(counts)},
        "stack_bytes": stack,
        **size,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("target", choices=sorted(BOARDS))
    p.add_argument("kind", choices=sorted(KINDS))
    p.add_argument("--samples", type=int, default=400)
    p.add_argument("--scenario", type=Path, help="default: the paper's, with the controller KIND")
    p.add_argument("--shift", type=int, default=3, help="QEMU's -icount shift (2^N ns an instruction)")
    p.add_argument("--preset", help="KIND sliding_mode: the family's preset (e.g. super_twisting, eso_smc)")
    p.add_argument("--firmware", choices=("c", "rust"), default="c", help="the C firmware (default) or the Rust one")
    a = p.parse_args()
    print(json.dumps(run(a.target, a.kind, a.samples, a.scenario, a.shift, a.preset, a.firmware)))


if __name__ == "__main__":
    main()
