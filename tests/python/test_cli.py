"""The command line for a new user: every option with its help, every subcommand with examples,
metrics printed with their units and axes."""

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

from omnismc.__main__ import EPILOGS, _parser

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


def _subcommands() -> dict:
    parser = _parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def test_every_option_has_help_and_every_subcommand_examples() -> None:
    commands = _subcommands()
    names = {"paper", "robustness", "firmware", "run", "sweep", "tune", "compare", "export", "pil"}
    assert set(commands) == names == set(EPILOGS)
    for parser in [_parser(), *commands.values()]:
        for action in parser._actions:
            assert action.help and action.help != argparse.SUPPRESS, (parser.prog, action.dest)
    for name, parser in commands.items():
        assert parser.formatter_class is argparse.RawDescriptionHelpFormatter
        assert parser.epilog.startswith("examples:\n") and f"omnismc {name}" in parser.epilog
        # The examples keep their lines in --help (raw, not re-wrapped).
        text = parser.format_help()
        assert all(line in text for line in parser.epilog.splitlines())


def test_the_epilogs_examples_name_files_that_exist() -> None:
    for name, epilog in EPILOGS.items():
        for line in epilog.splitlines():
            for word in line.split():
                if word.startswith("examples/"):
                    assert (EXAMPLES.parent.parent / word).is_file(), (name, word)


def test_run_prints_metrics_with_units_and_axes() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(EXAMPLES / "smc_line_short.toml"), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    lines = {line.split()[0]: line for line in out.stdout.splitlines() if line.startswith("  ") and line.split()}
    assert lines["settling_time"].rstrip().endswith(" s")
    assert lines["steady_state_error"].rstrip().endswith(" m")
    assert lines["steady_state_yaw_error"].rstrip().endswith(" rad")
    assert lines["overshoot_percent"].rstrip().endswith(" %")
    assert lines["control_energy"].rstrip().endswith(" N²·m²·s") and lines["chattering"].rstrip().endswith(" N·m/s")
    iae = lines["iae"].split()
    # iae  x <value> m·s   y <value> m·s   φ <value> rad·s
    assert iae[1::3] == ["x", "y", "φ"] and iae[3::3] == ["m·s", "m·s", "rad·s"]
    for word in iae[2::3]:
        float(word)
    sliding = lines["sliding_max"].split()
    assert sliding[3::3] == ["m/s", "m/s", "rad/s"]
    assert "u: the wheels' input torque, N·m" in out.stdout


@pytest.mark.parametrize("command", ["paper", "robustness", "firmware", "run", "sweep", "tune", "compare", "export"])
def test_help_shows_the_examples(command: str) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", command, "--help"], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0 and "examples:\n  omnismc " + command in out.stdout
