"""Processor in the loop (PIL): the scenario's controller as firmware on an emulated Cortex-M4F
or Cortex-M0+ (QEMU), the scenario's true plant on the host, one measured sample and one
output exchanged each control period over the target's UART (docs/firmware.md).

``pil(scenario, target="cortex-m4f", firmware="rust")`` builds (or finds in the cache) the
firmware for the scenario's controller, boots it, closes the loop through the scenario's
``Stepper`` (the true plant, the sensor, the delay and the actuator limits as in ``simulate``),
runs the host's own ``f32`` controller on exactly the inputs the target was sent, and reports
whether every output matched bit for bit, the tracking, the instructions each update took, and
the image's flash, RAM and stack."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Dict, Optional, Union

from . import _args
from ._core import Scenario
from ._pil_build import FIRMWARES, KINDS, PROFILES, TARGETS, build_image, cache_dir, check_tools, size_of
from ._pil_link import FRAME_TIMEOUT, Link
from .errors import ParameterError, SimulationError


@dataclass(frozen=True)
class PilResult:
    """What a PIL run ([`pil`][omnismc.pil]) measured.

    Attributes
    ----------
    target : str
        ``"cortex-m4f"`` or ``"cortex-m0plus"``.
    firmware : str
        ``"rust"`` or ``"c"``.
    controller : str
        ``"smc"``, ``"asmc_rbf"``, ``"asmc_rbf_normalized"`` or ``"sliding_mode"`` (a
        composition of the sliding-mode family).
    updates : int
        Control samples exchanged.
    sil_equal : bool
        Whether every output (and status) equalled the host's f32 run's, bit for bit.
    first_mismatch : int or None
        The first sample whose output differed (None when none did).
    steady_state_error : float
        ``max(|e_x|, |e_y|)`` of the true plant over the metrics' steady-state window, sampled
        each control period, m (NaN when the run ends before the window opens).
    refused : int
        Samples the controller refused (status 4, its output held).
    instructions_per_update : dict of str to float
        ``{"mean", "max"}``: QEMU counts instructions (``-icount``; SysTick read around each
        update), a lower bound on a real processor's cycles (wait states, pipeline refills and
        FPU latencies come on top).
    flash_bytes : int
        The image's code memory (vector table, code, read-only data), bytes.
    ram_bytes : int
        Its static RAM (.data and .bss), bytes.
    stack_bytes : int
        The stack's high-water mark (painted at reset), bytes.
    elf : str
        The image run.
    """

    target: str
    firmware: str
    controller: str
    updates: int
    sil_equal: bool
    first_mismatch: Optional[int]
    steady_state_error: float
    refused: int
    instructions_per_update: Dict[str, float]
    flash_bytes: int
    ram_bytes: int
    stack_bytes: int
    elf: str

    def table(self) -> str:
        """The result as the command line prints it.

        Returns
        -------
        str
            A line a figure.
        """
        ins = self.instructions_per_update
        same = "yes" if self.sil_equal else f"no: the first differs at sample {self.first_mismatch}"
        return "\n".join(
            [
                f"{self.controller} on {self.target} ({self.firmware} firmware, {self.elf})",
                f"  updates                   {self.updates} ({self.refused} refused)",
                f"  equal to the host's f32   {same}",
                "  steady-state error        "
                + (
                    "none (the run ends before the metrics' steady-state window)"
                    if math.isnan(self.steady_state_error)
                    else f"{self.steady_state_error:.3g} m"
                ),
                f"  instructions per update   {ins['mean']:.0f} mean, {ins['max']:.0f} max (a lower bound on cycles)",
                f"  flash, RAM, stack         {self.flash_bytes} B, {self.ram_bytes} B, {self.stack_bytes} B",
            ]
        )

    def to_dict(self) -> Dict[str, Any]:
        """The fields as a dict (NaN as None, for JSON)."""
        d = asdict(self)
        if isinstance(d["steady_state_error"], float) and math.isnan(d["steady_state_error"]):
            d["steady_state_error"] = None
        return d


def _loop(link: Link, host: Any, firmware: str, steps: int) -> Dict[str, Any]:
    hello = link.hello()
    expect_kind = host.kind
    if hello.language != firmware:
        raise SimulationError(f"the image says it is the {hello.language} firmware, not the {firmware} one")
    if hello.kind != expect_kind or hello.adaptation_len != host.adaptation_len:
        raise SimulationError(
            f"the firmware runs controller kind {hello.kind} with {hello.adaptation_len} adaptation values: "
            f"the scenario's is {KINDS[expect_kind]} ({expect_kind}) with {host.adaptation_len} (a stale image?)"
        )
    total = worst = refused = 0
    first_mismatch = None
    k = 0
    while k < steps and not host.done:
        payload = host.sample()
        u, status, instructions = link.exchange(payload)
        want_u, want_status = host.host_update(payload)
        if first_mismatch is None and (u != want_u or status != want_status):
            first_mismatch = k
        refused += status != 0
        total += instructions
        worst = max(worst, instructions)
        host.step(u)
        k += 1
    stack, updates = link.bye()
    if updates != k:
        raise SimulationError(f"the firmware counted {updates} updates, the host sent {k}")
    return {
        "updates": k,
        "sil_equal": first_mismatch is None,
        "first_mismatch": first_mismatch,
        "refused": refused,
        "instructions_per_update": {"mean": total / k if k else math.nan, "max": float(worst)},
        "stack_bytes": stack,
    }


def _make_cache(folder: Path, given: bool) -> None:
    """The cache folder made before any build, or refused at ``cache`` saying why (and, for
    the default folder, where it came from)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        doing = "make the firmware cache folder"
        if not given:
            doing += " ($XDG_CACHE_HOME/omnismc/firmware, else ~/.cache/omnismc/firmware; cache= names another)"
        raise _args.cannot("cache", folder, doing, e, "a folder that can be made") from None


def pil(
    scenario: Scenario,
    *,
    target: str = "cortex-m4f",
    firmware: str = "rust",
    t_end: Optional[float] = None,
    profile: str = "firmware",
    cache: Optional[Union[str, Path]] = None,
    frame_timeout: float = FRAME_TIMEOUT,
    elf: Optional[Union[str, Path]] = None,
) -> PilResult:
    """Runs ``scenario`` with its controller as firmware on ``target`` in QEMU, against its true
    plant on the host: processor in the loop.

    Images are built into ``cache``; Ctrl-C stops QEMU.

    Parameters
    ----------
    scenario : Scenario
        The scenario to run (e.g. ``omnismc.files.load_scenario(path)[0]``).
    target : str, default "cortex-m4f"
        ``"cortex-m4f"`` (QEMU's mps2-an386) or ``"cortex-m0plus"`` (the thumbv6m image on QEMU's
        mps2-an385).
    firmware : str, default "rust"
        ``"rust"`` (the crate ``firmware/``, built by cargo) or ``"c"`` (``firmware/c/build.sh``).
    t_end : float, optional
        Runs the scenario's first ``t_end`` s (at least one control period); None: all of it.
    profile : str, default "firmware"
        The Rust image's cargo profile: ``"firmware"`` (opt-level "s") or ``"firmware-o3"``.
    cache : str or os.PathLike, optional
        Where images are built (default ``~/.cache/omnismc/firmware``).
    frame_timeout : float, default 10.0
        Seconds the firmware has to answer a frame.
    elf : str or os.PathLike, optional
        An image built already (by cargo in ``firmware/``, ``firmware/c/build.sh`` or a build of
        your own) to boot instead of building one: it must speak the link protocol with the
        scenario's controller.

    Returns
    -------
    PilResult
        Whether the target's outputs equalled the host's f32 controller's, bit for bit, the
        tracking, and the image's instructions, flash, RAM and stack.

    Raises
    ------
    ParameterError
        An invalid argument, naming it, before anything is built.
    SimulationError
        A firmware that does not answer a frame within ``frame_timeout`` s, garbage on the link, or
        a missing QEMU, cargo target or arm toolchain, saying which.

    Examples
    --------
    A target the package does not build for is refused before any work:

    >>> import omnismc
    >>> omnismc.pil(omnismc.paper_scenario(), target="esp32")
    Traceback (most recent call last):
        ...
    omnismc.errors.ParameterError: invalid target = 'esp32': expected one of ['cortex-m4f', 'cortex-m0plus']
    """
    if not isinstance(scenario, Scenario):
        raise _args.refuse("scenario", scenario, "an omnismc.Scenario (e.g. omnismc.files.load_scenario(path)[0])")
    target = _args.one_of("target", target, tuple(TARGETS))
    firmware = _args.one_of("firmware", firmware, FIRMWARES)
    profile = _args.one_of("profile", profile, PROFILES)
    frame_timeout = _args.positive("frame_timeout", frame_timeout, 3600.0)
    # A shorter run is the scenario's first t_end seconds, not a scenario with another t_end: its
    # controller stays the scenario's (input scales "auto" follow the run's length) and so does
    # the image. At least one control period: a run of no sample would compare nothing and
    # call it equal.
    period = scenario.control_period
    horizon = scenario.t_end
    if t_end is not None:
        try:
            horizon = _args.real("t_end", t_end, period, scenario.t_end)
        except ParameterError:
            span = f"from the control period ({period:g}) to the scenario's t_end ({scenario.t_end:g})"
            raise _args.refuse("t_end", t_end, f"a finite number of seconds {span}") from None
    folder = cache_dir(None if cache is None else _args.directory("cache", cache))
    given = None if elf is None else _args.path("elf", elf)
    if given is not None and not given.is_file():
        raise _args.refuse("elf", str(given), "an ELF image that exists (or None: build one)")
    check_tools(None if given is not None else firmware, target)
    if given is None:
        _make_cache(folder, cache is not None)
    from ._core import _FirmwareLoop

    host = _FirmwareLoop(scenario)
    kind = KINDS[host.kind]
    if given is not None:
        image = size_of(given)
    else:
        try:
            image = build_image(scenario, target, firmware, kind, profile, folder)
        except OSError as e:  # e.g. a full disk
            raise SimulationError(
                f"the firmware build could not write {e.filename or folder}: {e.strerror or e} (the cache is {folder})"
            ) from None
    spec = TARGETS[target]
    steps = round(horizon / period)
    with Link(image.elf, spec["board"], spec["cpu"], frame_timeout) as link:
        run = _loop(link, host, firmware, steps)
    return PilResult(
        target=target,
        firmware=firmware,
        controller=kind,
        steady_state_error=host.steady_state_error,
        flash_bytes=image.flash_bytes,
        ram_bytes=image.ram_bytes,
        elf=str(image.elf),
        **run,
    )
