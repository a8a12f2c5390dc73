"""What a second hostile pass (one who did not write the code, 710 fresh attempts) found, each
refused up front naming the argument: a known value that makes the fit absurd, bounds a field
cannot take, a half-built output file's noise, odd plotting arguments and file tables."""

import gc
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.errors import ParameterError
from omnismc.logs import Log

SC = omnismc.paper_scenario("smc", t_end=0.05)


def test_identify_refuses_an_estimate_no_robot_has_and_names_the_known_values() -> None:
    # A known drive gain of 1e-20 returned a mass of 1.8e-19 kg, its residuals white (1e-20 is now
    # refused up front; 1e-5, within a drive's range, still makes the mass absurd).
    pytest.importorskip("scipy")
    from omnismc.identify import simulate_experiment

    log = simulate_experiment(omnismc.RobotParams(), duration=6.0, rate=100.0)
    known = {"wheel_distance": 0.178, "wheel_radius": 0.0245}
    with pytest.raises(ParameterError, match="outside a mobile robot's range") as e:
        omnismc.identify(log, {**known, "drive_gain": 1e-5}, max_evaluations=150)
    assert e.value.field == "known" and "drive_gain = 1e-05" in str(e.value)
    with pytest.raises(ParameterError) as e:  # a first guess for a known value was ignored
        omnismc.identify(log, {**known, "drive_gain": 0.448, "mass": 9.4}, initial={"mass": 9.0})
    assert e.value.field == "initial.mass"
    with pytest.raises(ParameterError) as e:  # a masked first guess was read unmasked
        omnismc.identify(log, {**known, "drive_gain": 0.448}, initial=np.ma.masked_array([9.0, 11.0, 0.2, 0.02]))
    assert e.value.field == "initial"


@pytest.mark.parametrize(
    "space, field",
    [
        ({"surface.lambda": (-10.0, 10.0)}, "space.surface.lambda[0]"),
        ({"params.mass": (-1.0, 5.0)}, "space.params.mass"),
    ],
)
def test_tune_refuses_bounds_the_field_cannot_take(space, field) -> None:
    # Every candidate at the low end scored FAILURE, without a word on why.
    with pytest.raises(ParameterError, match="at the low ends of its bounds") as e:
        omnismc.tune(SC, space, n_plants=1, max_evaluations=10, progress=False)
    assert e.value.field == field


def test_an_output_file_refused_at_its_path_leaves_no_noise_behind() -> None:
    # OutputFile(7) refused, then its __del__ printed "AttributeError: ... no attribute '_tmp'".
    code = (
        "import gc, numpy as np\n"
        "from omnismc.logs import Log\n"
        "try:\n    Log(np.arange(5.0), np.zeros((5, 3)), np.zeros((5, 3))).to_csv(7)\n"
        "except Exception as e:\n    print(type(e).__name__, e.field)\n"
        "gc.collect()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "ParameterError path" and "Exception ignored" not in out.stderr, out.stderr
    gc.collect()


def test_a_log_source_is_text_and_load_scenario_tables_a_tuple(tmp_path: Path) -> None:
    with pytest.raises(ParameterError) as e:
        Log(np.arange(5.0), np.zeros((5, 3)), np.zeros((5, 3)), source=5)
    assert e.value.field == "source"
    from omnismc.files import load_scenario, scenario_to_toml

    f = tmp_path / "s.toml"
    f.write_text(scenario_to_toml(SC))
    with pytest.raises(ParameterError) as e:  # a str was iterated: "invalid mine"
        load_scenario(f, tables="mine")
    assert e.value.field == "tables"
    assert load_scenario(f, tables=("mine",))[1] == {}


def test_plotting_refuses_one_run_for_many_and_odd_drawings() -> None:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from omnismc.drawing import RobotDrawing
    from omnismc.plotting import compare

    r = omnismc.simulate(SC)
    with pytest.raises(ParameterError) as e:  # a bare KeyError: "no signal 0"
        compare(r)
    assert e.value.field == "runs"
    fig, ax = plt.subplots()
    try:
        for kw, field in (
            ({"path": np.arange(40.0).reshape(10, 4)}, "path"),  # drew columns 0 and 1
            ({"limits": (np.nan, 1.0, 0.0, 1.0)}, "limits"),  # matplotlib's bare ValueError
            ({"limits": (1.0, 0.0, 0.0, 1.0)}, "limits"),
            ({"input_scale": 0.0}, "input_scale"),
        ):
            args = {"path": np.zeros((10, 2)), **kw}
            with pytest.raises(ParameterError) as e:
                RobotDrawing(ax, args.pop("path"), 0.178, 0.0245, **args)
            assert e.value.field == field
    finally:
        plt.close(fig)


def test_the_figures_tool_names_an_unknown_source() -> None:
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(
        [sys.executable, str(root / "docs" / "figures"), "--only", "bogus"], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 2 and "no figure source named 'bogus'" in out.stderr and "Traceback" not in out.stderr


def test_read_csv_refuses_two_roles_from_one_column(tmp_path: Path) -> None:
    from omnismc.logs import read_csv

    f = tmp_path / "a.csv"
    f.write_text("t,x,y,phi,u1,u2,u3\n" + "".join(f"{i / 100},1,2,3,0,0,0\n" for i in range(5)))
    with pytest.raises(ParameterError, match="from one column") as e:  # the file's own x was ignored
        read_csv(f, columns={"x": "y"})
    assert e.value.field.startswith("columns.")


def test_files_name_the_file_of_a_toml_error_and_run_refuses_a_sweep_typo(tmp_path: Path) -> None:
    from omnismc.files import load_scenario, scenario_to_toml

    f = tmp_path / "s.toml"
    f.write_text(scenario_to_toml(SC) + "\nbroken = = 1\n")
    with pytest.raises(ParameterError, match=str(f)):
        load_scenario(f)
    f.write_text(scenario_to_toml(SC) + "\n[sweep]\nnn = 3\n")
    out = subprocess.run([sys.executable, "-m", "omnismc", "run", str(f), "--quiet"], capture_output=True, text=True)
    assert out.returncode == 2 and "['nn']" in out.stderr, out.stderr


def test_from_result_names_a_run_without_its_trace_and_batches_a_none_precision() -> None:
    (r,) = omnismc.simulate_batch([SC], trace=False)
    with pytest.raises(ParameterError, match="without its trace") as e:
        Log.from_result(r)
    assert e.value.field == "result"
    with pytest.raises(ParameterError) as e:  # None ran as the default
        omnismc.simulate_batch([SC], precision=None)
    assert e.value.field == "precision"


def test_identify_refuses_a_known_drive_gain_no_drive_has_up_front() -> None:
    # 5e-324 was taken, and the fit then blamed the log ("mass is not identifiable").
    pytest.importorskip("scipy")
    from omnismc.identify import simulate_experiment

    log = simulate_experiment(omnismc.RobotParams(), duration=2.0, rate=100.0)
    with pytest.raises(ParameterError) as e:
        omnismc.identify(log, {"wheel_distance": 0.178, "wheel_radius": 0.0245, "drive_gain": 5e-324})
    assert e.value.field == "known.drive_gain"
