"""The one argument checker (omnismc._args) and the yes/no switches of the public functions: a
string, a number or None given for a flag is refused naming it, before any work (``"no"`` used
to read as true)."""

import math
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc import _args
from omnismc.errors import ParameterError

NOT_FLAGS = ["no", "yes", 1, 0, None, 1.0, [True]]


@pytest.mark.parametrize("v", NOT_FLAGS)
def test_flag_refuses_what_is_not_a_bool(v) -> None:
    with pytest.raises(ParameterError, match="invalid trace = .*expected True or False") as e:
        _args.flag("trace", v)
    assert e.value.field == "trace"


def test_flag_takes_python_and_numpy_bools() -> None:
    assert _args.flag("f", True) is True and _args.flag("f", np.bool_(False)) is False


@pytest.mark.parametrize("v", [3, b"out.c", None, "", "  ", "a\0b", 1.5])
def test_path_refuses_what_is_not_a_path(v) -> None:
    with pytest.raises(ParameterError, match="expected a file path") as e:
        _args.path("path", v)
    assert e.value.field == "path"


def test_path_takes_str_and_pathlike(tmp_path) -> None:
    assert _args.path("path", str(tmp_path)) == tmp_path and _args.path("path", tmp_path / "a") == tmp_path / "a"
    assert isinstance(_args.path("path", "x.gif"), Path)


@pytest.mark.parametrize("v", [math.nan, math.inf, -math.inf, "1", True, 1j, None, 0.0, -1e-300])
def test_positive_refuses(v) -> None:
    with pytest.raises(ParameterError, match="expected a finite number > 0"):
        _args.positive("fps", v)


def test_real_bounds_are_in_the_message() -> None:
    with pytest.raises(ParameterError, match=r"expected a finite number >= 0 and <= 1"):
        _args.real("spread", 2.0, 0.0, 1.0)
    assert _args.real("spread", np.float32(0.5), 0.0, 1.0) == 0.5


@pytest.mark.parametrize("v", [2.0, True, "2", -1, 2**64])
def test_whole_refuses_floats_bools_and_out_of_range(v) -> None:
    with pytest.raises(ParameterError, match=r"expected a whole number in \[0, 2\*\*63\)"):
        _args.whole("seed", v, 0, 2**63)


SC = omnismc.paper_scenario("smc", t_end=0.01)


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda v: omnismc.simulate(SC, progress=v), "progress"),
        (lambda v: omnismc.simulate_metrics(SC, progress=v), "progress"),
        (lambda v: omnismc.simulate_batch([SC], trace=v), "trace"),
        (lambda v: omnismc.simulate_batch([SC], raise_on_divergence=v), "raise_on_divergence"),
        (lambda v: omnismc.monte_carlo(SC, 2, progress=v), "progress"),
        (lambda v: omnismc.monte_carlo(SC, 2, trajectories=v), "trajectories"),
    ],
)
@pytest.mark.parametrize("v", ["no", 1, None])
def test_public_flags_refuse_non_bools(call, field, v) -> None:
    with pytest.raises(ParameterError) as e:
        call(v)
    assert e.value.field == field and repr(v) in str(e.value)


def test_tune_progress_is_a_flag() -> None:
    pytest.importorskip("scipy")
    with pytest.raises(ParameterError) as e:
        omnismc.tune(SC, {"surface.lambda": (5.0, 50.0)}, n_plants=1, max_evaluations=2, progress="no")
    assert e.value.field == "progress"


def test_control_system_flags_and_name() -> None:
    pytest.importorskip("control")
    from omnismc import interop

    with pytest.raises(ParameterError) as e:
        interop.control_system(disturbance="yes")
    assert e.value.field == "disturbance"
    with pytest.raises(ParameterError) as e:
        interop.control_system(name=5)
    assert e.value.field == "name"


def test_a_sweep_table_with_a_typo_is_refused_by_load_scenario(tmp_path) -> None:
    from omnismc.files import load_scenario, scenario_to_toml

    f = tmp_path / "s.toml"
    f.write_text(scenario_to_toml(SC) + "\n[sweep]\nnn = 3\n")
    with pytest.raises(ParameterError, match=r"unknown \[sweep\] key\(s\) \['nn'\]") as e:
        load_scenario(f)
    assert e.value.field == "sweep.nn"
    f.write_text(scenario_to_toml(SC, {"n": 3, "seed": 1}))
    assert load_scenario(f)[1] == {"n": 3, "seed": 1}


@pytest.mark.parametrize("v", [0, None, b"s.toml"])
def test_load_scenario_refuses_a_path_that_is_not_one(v) -> None:
    from omnismc.files import load_scenario

    with pytest.raises(ParameterError) as e:
        load_scenario(v)
    assert e.value.field == "path"


def test_an_output_file_given_an_int_writes_nothing(tmp_path, monkeypatch) -> None:
    from omnismc.files import OutputFile

    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError) as e:
        OutputFile(3, "csv")
    assert e.value.field == "csv" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "path", ["t_end", "dt", "metrics.steady_state_from", "plant_params.mass", "reference.circle.radius"]
)
def test_tune_refuses_fields_that_game_the_objective(path) -> None:
    pytest.importorskip("scipy")
    with pytest.raises(ParameterError, match="cannot be tuned") as e:
        omnismc.tune(SC, {path: (0.01, 0.05)}, n_plants=1, max_evaluations=2)
    assert e.value.field == f"space.{path}"


@pytest.mark.parametrize("export", ["export_c", "export_rust"])
def test_export_reference_is_a_flag(export) -> None:
    from omnismc import export as ex

    with pytest.raises(ParameterError) as e:
        getattr(ex, export)(omnismc.paper_scenario("smc"), reference="no")  # "no" included the reference
    assert e.value.field == "reference"


def test_refuse_builds_the_message_from_its_parts() -> None:
    e = _args.refuse("n", -1, "a whole number >= 0")
    assert (str(e), e.field, e.value, e.expected) == (
        "invalid n = -1: expected a whole number >= 0",
        "n",
        -1,
        "a whole number >= 0",
    )
    # The value as the message writes it, what is wrong with it, the option's own name.
    e = _args.refuse("t_end", 1.0, "a number > 2", shown="1", option="--t-end", why="too short")
    assert (str(e), e.field, e.value, e.expected) == ("invalid --t-end = 1: too short", "t_end", 1.0, "a number > 2")
    assert str(_args.refuse("sweep", [1], "a table", shown="")) == "invalid sweep: expected a table"


def test_unknown_cannot_and_one_of() -> None:
    e = _args.unknown("perturb.weight", 0.1, "perturb key 'weight'", ("mass", "disturbance"))
    assert str(e) == "unknown perturb key 'weight': expected one of ['mass', 'disturbance']"
    assert (e.field, e.value, e.expected) == ("perturb.weight", 0.1, "one of ['mass', 'disturbance']")
    e = _args.cannot("path", Path("/x/y.gif"), "write the file", FileNotFoundError(2, "No such file or directory"), "w")
    assert (str(e), e.value) == ("cannot write the file '/x/y.gif': No such file or directory", "/x/y.gif")
    assert _args.one_of("method", "cmaes", ("cmaes", "de")) == "cmaes"
    for v in ("newton", ["cmaes"], {"a": 1}, np.zeros(2)):  # unhashable and array values refused, not raised on
        with pytest.raises(ParameterError, match=r"expected one of \['cmaes', 'de'\]") as info:
            _args.one_of("method", v, ("cmaes", "de"))
        assert info.value.field == "method"


def test_positive_or_never_and_positive_f32() -> None:
    assert _args.positive_or_never("lost", math.inf) == math.inf and _args.positive_or_never("lost", 0.5) == 0.5
    for v in (0.0, -math.inf, math.nan, "inf", True):
        with pytest.raises(ParameterError, match=r"expected a number > 0 \(inf: never\)"):
            _args.positive_or_never("lost", v)
    assert _args.positive_f32("max_input", 300) == 300.0
    for v in (1e39, 1e-50):  # beyond float32, and one that float32 holds as 0
        with pytest.raises(ParameterError, match="that float32 holds") as info:
            _args.positive_f32("max_input", v)
        assert info.value.field == "max_input"
