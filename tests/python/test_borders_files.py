"""Trust at every border (issue 22): files and the command line. One loader for scenario files,
outputs written whole or not at all, non-regular inputs refused at once, echoed lines cut."""

import errno
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import omnismc
from omnismc import files
from omnismc.__main__ import main
from omnismc.files import load_scenario

#: What an error message's line may be: 200 characters of the file's, and the marks around them.
MAX_LINE = 200

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


def cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "omnismc", *args], capture_output=True, text=True, timeout=timeout)


def test_the_shipped_tuning_file_runs_and_the_cli_says_what_it_ignores() -> None:
    out = cli("run", str(EXAMPLES / "tune_asmc_rbf.toml"), "--quiet")
    assert out.returncode == 0, out.stderr
    assert "steady_state_error" in out.stdout
    assert "[tune] table is ignored by omnismc run" in out.stderr, out.stderr
    out = cli("run", str(EXAMPLES / "robustness_sweep.toml"), "--quiet")
    assert out.returncode == 0, out.stderr
    assert "[sweep] table is ignored" in out.stderr


def test_one_loader_for_files_with_tables_and_from_toml_points_to_it(tmp_path: Path) -> None:
    text = (EXAMPLES / "tune_asmc_rbf.toml").read_text()
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.from_toml(text)
    assert e.value.field == "tune"
    assert "omnismc.files.load_scenario" in str(e.value) and "omnismc tune" in str(e.value)
    with pytest.raises(omnismc.ParameterError, match="load_scenario") as e:
        omnismc.Scenario.from_toml("t_end = 1.0\n[sweep]\nn = 3\n")
    assert e.value.field == "sweep"
    sc, sweep = load_scenario(EXAMPLES / "tune_asmc_rbf.toml")
    assert sweep is None and sc == omnismc.Scenario.from_toml('controller = "asmc_rbf"\nt_end = 3.0\n')
    sc, tables = load_scenario(EXAMPLES / "tune_asmc_rbf.toml", tables=("tune",))
    assert tables["tune"]["n_plants"] == 16


def test_a_run_that_fails_leaves_no_output_file(tmp_path: Path) -> None:
    f = tmp_path / "diverges.toml"
    f.write_text("controller = 'smc'\nt_end = 1.0\n[params]\ndrive_gain = 0.001\n")
    csv = tmp_path / "trace.csv"
    out = cli("run", str(f), "--csv", str(csv), "--quiet")
    assert out.returncode == 2 and out.stderr.startswith("error:") and "diverged" in out.stderr, out.stderr
    assert sorted(os.listdir(tmp_path)) == ["diverges.toml"]


@pytest.mark.parametrize("command", ["run", "sweep", "tune"])
def test_writing_to_a_full_device_is_one_error_line(tmp_path: Path, command: str) -> None:
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    f = tmp_path / "s.toml"
    f.write_text(
        "controller = 'smc'\nt_end = 0.3\n[metrics]\nsteady_state_from = 0.2\n[sweep]\nn = 3\n"
        "[tune]\nn_plants = 2\nmax_evaluations = 10\n[tune.space]\n'surface.lambda' = [5.0, 100.0]\n"
    )
    option = "--out" if command == "tune" else "--csv"
    out = cli(command, str(f), option, "/dev/full", "--quiet")
    assert out.returncode == 2, out.stdout + out.stderr
    errors = [line for line in out.stderr.strip().split("\n") if not line.startswith("note:")]
    assert len(errors) == 1 and errors[0].startswith("error:") and "No space left" in errors[0], out.stderr


def test_a_full_disk_leaves_the_old_file_and_no_partial_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "s.toml"
    f.write_text("controller = 'smc'\nt_end = 0.05\n")
    target = tmp_path / "trace.csv"
    target.write_text("the old trace\n")
    import omnismc._cli.scenarios as cli  # the run subcommand's module

    def rows(fh, *args, **kwargs):  # type: ignore[no-untyped-def]
        fh.write("t,x\n0,0\n")  # a part, then the disk is full
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(cli, "_csv_rows", rows)
    assert main(["run", str(f), "--csv", str(target), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 1 and err[0].startswith("error: cannot write the file") and "No space left" in err[0]
    assert target.read_text() == "the old trace\n"
    assert sorted(os.listdir(tmp_path)) == ["s.toml", "trace.csv"]


def test_an_output_file_is_whole_or_absent(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    with files.OutputFile(target, "out") as out:
        out.write(lambda fh: fh.write("all of it\n"))
    assert target.read_text() == "all of it\n"
    assert os.listdir(tmp_path) == ["out.txt"]
    with files.OutputFile(target, "out"):
        pass  # not written: discarded
    assert target.read_text() == "all of it\n" and os.listdir(tmp_path) == ["out.txt"]
    with pytest.raises(omnismc.ParameterError) as e:
        files.OutputFile(tmp_path, "csv")
    assert e.value.field == "csv" and "directory" in str(e.value)


def test_non_regular_inputs_are_refused_at_once(tmp_path: Path) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo), str(tmp_path)):
        # Under a memory limit, so that a reader that does not stop cannot take the machine.
        code = textwrap.dedent(f"""
            import resource, sys
            resource.setrlimit(resource.RLIMIT_AS, (1 << 31, 1 << 31))
            from omnismc.__main__ import main
            sys.exit(main(["run", {path!r}, "--quiet"]))
        """)
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        assert out.returncode == 2, out.stderr
        lines = out.stderr.strip().split("\n")
        assert len(lines) == 1 and lines[0].startswith("error:") and "not a regular file" in lines[0], out.stderr
    with pytest.raises(omnismc.ParameterError, match="FIFO"):
        load_scenario(fifo)


def test_an_echoed_file_line_is_cut(tmp_path: Path) -> None:
    f = tmp_path / "long.toml"
    f.write_text("t_end = 1.0\nname = [" + "x" * 5000 + "\n")
    with pytest.raises(omnismc.ParameterError) as e:
        load_scenario(f)
    lines = str(e.value).split("\n")
    assert max(map(len, lines)) <= MAX_LINE + 40, [len(line) for line in lines]
    assert "^" in str(e.value)  # the caret still points into the window shown
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.from_toml(f.read_text())
    assert max(map(len, str(e.value).split("\n"))) <= MAX_LINE + 40
    out = cli("run", str(f))
    assert out.returncode == 2 and max(map(len, out.stderr.split("\n"))) <= MAX_LINE + 40


@pytest.mark.parametrize(
    "command, option, says",
    [
        ("run", "--csv", "it is the scenario file itself"),
        ("sweep", "--csv", "it is the scenario file itself"),
        ("tune", "--out", "it is the scenario file itself"),
    ],
)
def test_an_output_on_the_scenario_file_is_refused_before_any_work(
    tmp_path: Path, command: str, option: str, says: str
) -> None:
    # Found by a hostile pass: `omnismc run s.toml --csv s.toml` replaced the scenario with its trace.
    f = tmp_path / "s.toml"
    text = "controller = 'smc'\nt_end = 60.0\n[sweep]\nn = 2\n"
    text += "[tune]\nn_plants = 2\n[tune.space]\n'surface.eta' = [5, 60]\n"
    f.write_text(text)
    for path in (str(f), str(tmp_path / "." / "s.toml")):
        assert main([command, str(f), option, path, "--quiet"]) == 2
        assert f.read_text() == text
    assert sorted(os.listdir(tmp_path)) == ["s.toml"]


def test_two_outputs_on_one_path_and_a_bad_animation_suffix_are_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "s.toml"
    f.write_text("controller = 'smc'\nt_end = 600.0\n")  # minutes if it ran
    gif = str(tmp_path / "x.gif")
    assert main(["run", str(f), "--csv", gif, "--animate", gif, "--quiet"]) == 2
    assert "--csv writes there too" in capsys.readouterr().err
    assert main(["run", str(f), "--animate", str(tmp_path / "out.txt"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "invalid animate = " in err and ".gif or .mp4" in err, err
    assert sorted(os.listdir(tmp_path)) == ["s.toml"]


def test_an_empty_output_path_is_refused_and_a_closed_pipe_ends_quietly(tmp_path: Path) -> None:
    f = tmp_path / "s.toml"
    f.write_text("controller = 'smc'\nt_end = 0.5\n")
    # `--csv ""` wrote nothing and said nothing, with exit 0.
    assert main(["run", str(f), "--csv", "", "--quiet"]) == 2
    # `omnismc run ... | head -n 1`: no BrokenPipeError traceback.
    run = subprocess.Popen(
        [sys.executable, "-m", "omnismc", "run", str(f), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert run.stdout is not None and run.stderr is not None
    run.stdout.close()
    err = run.stderr.read().decode()
    assert run.wait(timeout=300) in (0, 141) and "Traceback" not in err and "BrokenPipe" not in err, err


def test_export_onto_the_scenario_file_is_refused(tmp_path: Path) -> None:
    # Found by a hostile pass: `omnismc export c keep.toml --out keep.toml` replaced it.
    f = tmp_path / "keep.toml"
    f.write_text("t_end = 0.2\n")
    for path in (str(f), str(tmp_path / "." / "keep.toml")):
        assert main(["export", "c", str(f), "--out", path]) == 2
        assert f.read_text() == "t_end = 0.2\n"
