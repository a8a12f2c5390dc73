"""Processor in the loop: QEMU booted on a firmware image, and the link protocol spoken over its
UART0 (docs/firmware.md, "The link"). The host listens on a Unix socket that QEMU's UART connects
to; every read has a deadline, so a firmware that stops answering or sends what the protocol does
not is a [`SimulationError`][omnismc.errors.SimulationError] saying so, never a hang; QEMU is killed
on any way out (an error, Ctrl-C)."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, List, Optional, Sequence, Tuple

from .errors import SimulationError

#: QEMU's ``-icount`` shift: each instruction takes 2**6 = 64 ns of virtual time; SysTick counts
#: the boards' 25 MHz processor clock (40 ns), so an instruction is 1.6 ticks (the firmware
#: converts: instructions = round(ticks * 40 / 64), to ±1).
ICOUNT_SHIFT = 6
HELLO = struct.Struct("<4sBBBBI")
OUTPUT = struct.Struct("<3fiI")
BYE = struct.Struct("<II")
#: Seconds QEMU may take to connect and the firmware to say HELLO.
BOOT_TIMEOUT = 20.0
#: Seconds the firmware may take to answer one frame.
FRAME_TIMEOUT = 10.0
LANGUAGES = ("rust", "c")


@dataclass(frozen=True)
class Hello:
    """The target's HELLO: protocol version, controller kind byte, language, adaptation length."""

    version: int
    kind: int
    language: str
    adaptation_len: int


def qemu_command(elf: Path, board: str, cpu: str, socket_path: str, extra: Sequence[str] = ()) -> List[str]:
    """The QEMU command line of a PIL run (UART0 on the socket, semihosting for the exit);
    ``extra`` arguments go last (e.g. an exec trace's ``-d exec,nochain -singlestep -D FILE``)."""
    qemu = shutil.which("qemu-system-arm")
    if qemu is None:
        raise SimulationError(
            "qemu-system-arm is not on PATH: install QEMU's ARM system emulator (apt-get install qemu-system-arm)"
        )
    return [
        qemu,
        "-M",
        board,
        "-cpu",
        cpu,
        "-nographic",
        "-monitor",
        "none",
        "-semihosting-config",
        "enable=on,target=native",
        "-icount",
        f"shift={ICOUNT_SHIFT}",
        "-kernel",
        str(elf),
        "-chardev",
        f"socket,id=link,path={socket_path}",
        "-serial",
        "chardev:link",
        *extra,
    ]


class Link:
    """A booted target: ``with Link(elf, board, cpu) as link: link.hello() ...``."""

    def __init__(
        self, elf: Path, board: str, cpu: str, frame_timeout: float = FRAME_TIMEOUT, extra: Sequence[str] = ()
    ) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="omnismc-pil-")
        self._path = os.path.join(self._dir.name, "uart.sock")
        self._cmd = qemu_command(elf, board, cpu, self._path, extra)
        self._timeout = frame_timeout
        self._proc: Optional[subprocess.Popen[bytes]] = None
        self._conn: Optional[socket.socket] = None
        self._log = Path(self._dir.name) / "qemu.log"
        self.sent = 0

    def __enter__(self) -> Link:
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            server.bind(self._path)
            server.listen(1)
            with open(self._log, "wb") as log:
                self._proc = subprocess.Popen(
                    self._cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
                )
            deadline = time.monotonic() + BOOT_TIMEOUT
            server.settimeout(0.2)
            while self._conn is None:
                try:
                    self._conn, _ = server.accept()
                except socket.timeout:
                    if self._proc.poll() is not None:
                        raise SimulationError(f"QEMU exited before it connected: {self._qemu_said()}") from None
                    if time.monotonic() > deadline:
                        raise SimulationError(f"QEMU did not connect to the UART within {BOOT_TIMEOUT:g} s") from None
        except BaseException:
            server.close()
            self.close()
            raise
        server.close()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        """Kills QEMU (its whole process group) and removes the socket's folder."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._proc is not None and self._proc.poll() is None:
            try:
                os.killpg(self._proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self._proc.wait()
        self._dir.cleanup()

    def _qemu_said(self) -> str:
        try:
            text = self._log.read_text(errors="replace").strip()
        except OSError:
            text = ""
        code = None if self._proc is None else self._proc.poll()
        return f"exit status {code}" + (f", it said: {text[-400:]}" if text else "")

    def read(self, n: int, what: str, timeout: Optional[float] = None) -> bytes:
        """Exactly ``n`` bytes of the frame ``what``, within the deadline, or a SimulationError."""
        assert self._conn is not None
        deadline = time.monotonic() + (self._timeout if timeout is None else timeout)
        data = b""
        while len(data) < n:
            left = deadline - time.monotonic()
            if left <= 0:
                raise SimulationError(
                    f"the firmware stopped answering: {len(data)} of the {n} bytes of its {what} came within "
                    f"{self._timeout if timeout is None else timeout:g} s (after {self.sent} samples)"
                )
            self._conn.settimeout(left)
            try:
                chunk = self._conn.recv(n - len(data))
            except socket.timeout:
                continue
            except OSError as e:  # QEMU gone with our bytes unread (killed): the link reset
                raise SimulationError(
                    f"the link broke during the firmware's {what}: {e}; QEMU {self._qemu_said()}"
                ) from None
            if not chunk:
                raise SimulationError(f"the link closed during the firmware's {what}: QEMU {self._qemu_said()}")
            data += chunk
        return data

    def send(self, data: bytes) -> None:
        assert self._conn is not None
        try:
            self._conn.sendall(data)
        except OSError as e:
            raise SimulationError(f"the link to QEMU broke: {e}; QEMU {self._qemu_said()}") from None

    def hello(self) -> Hello:
        """Reads and checks the target's HELLO."""
        raw = self.read(HELLO.size, "HELLO frame", BOOT_TIMEOUT)
        magic, version, kind, language, _, adaptation = HELLO.unpack(raw)
        if magic != b"OSMC":
            raise SimulationError(f"garbage on the link: the firmware's first bytes are {raw!r}, not a HELLO (OSMC...)")
        if version != 1 or language >= len(LANGUAGES):
            raise SimulationError(f"the firmware speaks protocol {version}, language {language}: expected protocol 1")
        return Hello(version, kind, LANGUAGES[language], adaptation)

    def exchange(self, payload: bytes) -> Tuple[bytes, int, int]:
        """Sends one SAMPLE; returns its OUTPUT: ``(u as 12 bytes, status, instructions)``."""
        self.send(b"S" + payload)
        self.sent += 1
        tag = self.read(1, "OUTPUT frame")
        if tag != b"U":
            extra = self.read(1, "refusal") if tag == b"!" else b""
            raise SimulationError(f"garbage on the link: the firmware answered a SAMPLE with {tag + extra!r}, not 'U'")
        rest = self.read(OUTPUT.size, "OUTPUT frame")
        _, _, _, status, instructions = OUTPUT.unpack(rest)
        return rest[:12], status, instructions

    def bye(self) -> Tuple[int, int]:
        """Sends ``Q``; returns the BYE's ``(stack bytes used, updates done)`` and waits for
        QEMU's exit (killing it after a second)."""
        self.send(b"Q")
        tag = self.read(1, "BYE frame")
        if tag != b"E":
            raise SimulationError(f"garbage on the link: the firmware answered Q with {tag!r}, not 'E'")
        stack, updates = BYE.unpack(self.read(BYE.size, "BYE frame"))
        if self._proc is not None:
            try:
                self._proc.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                pass
        return stack, updates
