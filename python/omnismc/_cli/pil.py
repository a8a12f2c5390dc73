"""``omnismc pil``: processor in the loop, the controller as firmware in QEMU."""

from __future__ import annotations

import argparse

from .common import Command, _note_tables


def _pil(args: argparse.Namespace) -> int:
    import json

    from .._pil import pil
    from ..files import KNOWN_TABLES, load_scenario

    scenario, present = load_scenario(args.file, tables=tuple(KNOWN_TABLES))
    _note_tables(args.file, present, "pil")
    r = pil(scenario, target=args.target, firmware=args.firmware, t_end=args.t_end, profile=args.profile)
    print(json.dumps(r.to_dict()) if args.json else r.table())
    return 0 if r.sil_equal else 1


EPILOGS = {
    "pil": """examples:
  omnismc pil examples/scenarios/paper_nominal.toml --target cortex-m4f
  omnismc pil examples/scenarios/paper_nominal.toml --target cortex-m0plus --t-end 0.5 --json
  omnismc pil examples/scenarios/firmware_export.toml --firmware c

the controller as firmware in QEMU (qemu-system-arm), the plant on the host; the Rust
firmware is built by cargo into ~/.cache/omnismc/firmware (docs/firmware.md). Exit status 1
when an output differs from the host's f32 run of the same controller.""",
}


def add(command: Command) -> None:
    pl = command("pil", "processor in the loop: the controller as firmware in QEMU, the plant on the host")
    pl.add_argument("file", help="the scenario file (TOML; its [sweep] and [tune] tables are ignored)")
    pl.add_argument("--target", choices=("cortex-m4f", "cortex-m0plus"), default="cortex-m4f", help="the processor")
    pl.add_argument("--firmware", choices=("rust", "c"), default="rust", help="the firmware (default: rust)")
    pl.add_argument("--t-end", type=float, help="run length, s (default: the scenario's)")
    pl.add_argument(
        "--profile",
        choices=("firmware", "firmware-o3"),
        default="firmware",
        help="the Rust firmware's build profile: opt-level s (default) or 3",
    )
    pl.add_argument("--json", action="store_true", help="print one JSON object")
    pl.set_defaults(func=_pil)
