"""Trust at the borders where Python meets the core: a user's reference or controller that
returns something that is not three finite numbers stops the run naming it; a user's object
whose conversion raises is reported (Ctrl-C and MemoryError pass through unchanged); errors
speak the user's words; a long data reference is built without turning it into Python objects
and is summarised, not listed."""

from __future__ import annotations

import collections.abc
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Optional

import numpy as np
import pytest

import omnismc


def circle(t: float):  # type: ignore[no-untyped-def]
    w = 2 * np.pi
    return (
        (0.3 * np.cos(w * t), 0.3 * np.sin(w * t), 0.0),
        (-0.3 * w * np.sin(w * t), 0.3 * w * np.cos(w * t), 0.0),
        (-0.3 * w * w * np.cos(w * t), -0.3 * w * w * np.sin(w * t), 0.0),
    )


SHORT = omnismc.paper_scenario("smc", t_end=0.5)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
@pytest.mark.parametrize("part", [0, 1, 2])
def test_a_reference_that_turns_non_finite_stops_the_run_naming_it(part: int, bad: float) -> None:
    def reference(t: float):  # type: ignore[no-untyped-def]
        p, v, a = (list(x) for x in circle(t))
        if t >= 0.3:
            [p, v, a][part][0] = bad
        return p, v, a

    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=reference)
    name = ("position", "velocity", "acceleration")[part]
    assert e.value.field == f"reference {name}[0]", str(e.value)
    assert "t = 0.3" in str(e.value), str(e.value)
    result = e.value.result  # type: ignore[attr-defined]
    assert 0.29 < result.t[-1] < 0.31 and np.isfinite(result.state).all()


def test_a_reference_infinite_from_the_start_is_refused_before_any_step() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=lambda t: ((np.inf, 0, 0), (0, 0, 0), (0, 0, 0)))
    assert e.value.field == "reference position[0]" and "t = 0" in str(e.value)


@pytest.mark.parametrize("bad", [(np.nan, 0, 0), (0, np.inf, 0), [0.0, 0.0, -np.inf]])
def test_a_non_finite_controller_output_is_named_as_such(bad: object) -> None:
    calls = []

    def controller(t, state, reference):  # type: ignore[no-untyped-def]
        calls.append(t)
        return bad if t >= 0.2 else (0.0, 0.0, 0.0)

    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, controller=controller)
    assert e.value.field.startswith("controller output["), str(e.value)
    assert "t = 0.2" in str(e.value) and "not finite" not in str(e.value)
    assert e.value.result.t[-1] < 0.21  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "bad", [(1j, 0, 0), b"abc", (True, False, True), np.array([1, 2, 3], dtype=complex), "abc", (1, 2), None]
)
def test_a_controller_returning_what_plant_refuses_is_refused(bad: object) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, controller=lambda t, x, r: bad)
    assert e.value.field.startswith("controller output"), str(e.value)
    with pytest.raises(omnismc.ParameterError):
        omnismc.Plant().derivative([0.0] * 6, bad)


def test_a_python_controller_holds_on_a_lost_sample_as_the_built_in_ones_do() -> None:
    seen = []

    def controller(t, state, reference):  # type: ignore[no-untyped-def]
        seen.append(np.isfinite(state).all())
        return (0.5, -0.5, 0.1)

    sc = omnismc.paper_scenario("smc", t_end=0.5, control_period=1e-3, sensor_dropout=0.3, seed=3)
    r = omnismc.simulate(sc, controller=controller, record_every=1)
    lost = int(np.isnan(r.measured[::10, 0]).sum())
    assert all(seen) and lost > 50
    assert len(seen) + lost == 501
    assert np.all(r.control == r.control[-1])


def test_feasibility_warns_for_a_python_controller_at_the_users_line() -> None:
    tight = omnismc.paper_scenario("smc", t_end=0.2, input_limit=50.0)
    for kwargs in ({}, {"controller": lambda t, x, r: (0, 0, 0)}, {"reference": circle}):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            omnismc.simulate(tight, **kwargs)  # the user's line
        ours = [w for w in caught if issubclass(w.category, omnismc.FeasibilityWarning)]
        assert len(ours) == 1, (kwargs, [str(w.message) for w in caught])
        assert ours[0].filename == __file__, (kwargs, ours[0].filename)


class Interrupting:
    def __float__(self) -> float:
        raise KeyboardInterrupt


class OutOfMemory:
    def __float__(self) -> float:
        raise MemoryError("no room")


class Broken:
    def __float__(self) -> float:
        raise ValueError("boom")


class BadIndex:
    def __index__(self) -> int:
        raise ZeroDivisionError("index")


class Sequence3(collections.abc.Sequence):  # type: ignore[type-arg]
    """A user's sequence of three numbers whose item access may raise."""

    def __init__(self, raises: Optional[BaseException] = None) -> None:
        self.raises = raises

    def __len__(self) -> int:
        return 3

    def __getitem__(self, i):  # type: ignore[no-untyped-def]
        if self.raises is not None:
            raise self.raises
        if not 0 <= i < 3:
            raise IndexError(i)
        return 20.0 + i


def test_a_users_sequence_is_read_item_by_item_and_its_exceptions_kept() -> None:
    assert SHORT.replace(surface={"eta": Sequence3()}).surface["eta"] == [20.0, 21.0, 22.0]
    assert SHORT.replace(surface={"eta": range(20, 23)}).surface["eta"] == [20.0, 21.0, 22.0]
    with pytest.raises(KeyboardInterrupt):
        SHORT.replace(surface={"eta": Sequence3(KeyboardInterrupt())})
    with pytest.raises(MemoryError):
        omnismc.Plant().derivative([0.0] * 6, Sequence3(MemoryError()))
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(surface={"eta": Sequence3(RuntimeError("flaky"))})
    assert e.value.field == "surface.eta" and isinstance(e.value.__cause__, RuntimeError)
    with pytest.raises(KeyboardInterrupt):
        omnismc.simulate(SHORT, controller=lambda t, x, r: Sequence3(KeyboardInterrupt()))


class LengthOutOfMemory:
    """A controller's output whose ``__len__`` (and iteration) runs out of memory."""

    def __len__(self) -> int:
        raise MemoryError("no room for a length")

    def __iter__(self):  # type: ignore[no-untyped-def]
        raise MemoryError("no room to iterate")


def test_a_memory_error_from_an_outputs_len_passes_through() -> None:
    # Found by a hostile pass: it became "expected a sequence of 3 numbers", its cause lost.
    with pytest.raises(MemoryError, match="no room for a length"):
        omnismc.simulate(SHORT, controller=lambda t, x, r: LengthOutOfMemory())


@pytest.mark.parametrize("returned", [None, 3.0, object()])
def test_a_reference_returning_what_is_not_three_parts_is_refused_naming_it(returned: object) -> None:
    # None was a bare TypeError ("'NoneType' object is not iterable").
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=lambda t: returned)
    assert e.value.field == "reference" and "(position, velocity, acceleration)" in str(e.value), str(e.value)


def test_base_exceptions_of_a_users_conversion_pass_through_unchanged() -> None:
    with pytest.raises(KeyboardInterrupt):
        SHORT.replace(t_end=Interrupting())
    with pytest.raises(MemoryError, match="no room"):
        omnismc.RobotParams(mass=OutOfMemory())
    with pytest.raises(KeyboardInterrupt):
        omnismc.Plant().derivative([0.0] * 6, [Interrupting(), 0, 0])
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(surface={"eta": [Broken(), 20, 20]})
    assert e.value.field == "surface.eta[0]" and isinstance(e.value.__cause__, ValueError)
    assert "boom" in str(e.value)
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(seed=BadIndex())
    assert e.value.field == "seed" and isinstance(e.value.__cause__, ZeroDivisionError)


def test_no_serde_vocabulary_reaches_a_user() -> None:
    cases = [
        ({"surface": {"switching": "saturation"}}, '{"saturation": 0.05}'),
        ({"surface": {"switching": 3}}, '"sign"'),
        ({"controller": 3}, "smc_no_model"),
        ({"reference": "circle"}, "figure_eight"),
        ({"params": 3}, "wheel_radius"),
        ({"initial_state": [1, 2]}, "6 numbers"),
        ({"disturbance": "x"}, "sinusoid"),
    ]
    for overrides, says in cases:
        with pytest.raises(omnismc.ParameterError) as e:
            SHORT.replace(**overrides)
        text = str(e.value)
        assert says in text, text
        for word in ("newtype", "variant", "struct ", "map with a single key", "string or map", "f64", "`"):
            assert word not in text, text


def test_a_derived_quantity_names_the_parameter_given_in_g_style() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.RobotParams(wheel_distance=1e300)
    assert e.value.field == "wheel_distance" and "1e+300" in str(e.value), str(e.value)
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(plant_params={"wheel_distance": 1e300})
    assert e.value.field == "plant_params.wheel_distance", str(e.value)
    assert max(len(w) for w in str(e.value).split()) < 40


@pytest.mark.parametrize(
    "field, value, says",
    [
        ("seed", -1, "[0, 2**63)"),
        ("seed", 2**63, "[0, 2**63)"),
        ("seed", 2**70, "[0, 2**63)"),
        ("record_every", 0, "[1, 2**63)"),
        ("encoder_resolution", 0, "[1, 2**32)"),
        ("encoder_resolution", 2**32, "[1, 2**32)"),
    ],
)
def test_one_range_per_integer_field(field: str, value: int, says: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(**{field: value})
    assert e.value.field == field and e.value.expected == f"a whole number in {says}", str(e.value)


@pytest.mark.parametrize(
    "reference",
    [
        {"line": {"start": [0, 0, 0], "velocity": [1e300, 0, 0]}},
        {"samples": {"times": [0, 1e-15, 1], "values": [[0, 0, 0], [1e-3, 0, 0], [0, 0, 0]]}},
        {"waypoints": {"times": [0, 1], "points": [[0, 0, 0], [1e300, 0, 0]]}},
        {"samples": {"times": [0, 1, 2], "values": [[0, 0, 0], [1e300, 0, 0], [0, 0, 0]]}},
    ],
)
@pytest.mark.parametrize("controller", ["smc", "asmc_rbf_normalized"])
def test_degenerate_references_are_refused_when_built(reference: dict, controller: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario(controller, reference=reference)
    assert e.value.field == "reference." + next(iter(reference)), str(e.value)


def test_a_long_data_reference_is_kept_exactly_and_summarised() -> None:
    n = 200_000
    t = np.linspace(0.0, 5.0, n)
    values = np.column_stack([0.3 * np.cos(2 * np.pi * t), 0.3 * np.sin(2 * np.pi * t), -0.2 * np.pi * t])
    sc = omnismc.paper_scenario("smc", reference={"samples": {"times": t, "values": values}})
    assert repr(sc).endswith("reference={samples: 200000 points})"), repr(sc)
    kept = sc.replace(t_end=1.0).reference["samples"]
    assert np.array_equal(np.asarray(kept["times"]), t) and np.array_equal(np.asarray(kept["values"]), values)
    # A NaN in it is named at its index.
    values[1234, 2] = np.nan
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario("smc", reference={"samples": {"times": t, "values": values}})
    assert e.value.field == "reference.samples.values[1234][2]", str(e.value)


# The hostile pass's findings at these borders (each failed before).


def test_a_lazy_sequence_is_refused_by_its_length_not_read() -> None:
    import itertools

    with pytest.raises(omnismc.ParameterError, match="1e\\+09"):
        SHORT.replace(initial_state=range(10**12))
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, controller=lambda t, x, r: range(10**12))
    assert e.value.field == "controller output"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=lambda t: itertools.count())
    assert e.value.field == "reference"


def test_deep_nesting_is_refused_not_a_crash() -> None:
    v: object = 1.0
    for _ in range(10_000):
        v = [v]
    with pytest.raises(omnismc.ParameterError, match="nested at most 64"):
        SHORT.replace(surface={"eta": v})
    d: dict = {}
    for _ in range(100_000):
        d = {"a": d}
    with pytest.raises(omnismc.ParameterError):
        SHORT.replace(surface=d)


def test_a_sweep_under_a_memory_limit_does_not_abort() -> None:
    import subprocess
    import sys

    code = (
        "import omnismc\n"
        "mc = omnismc.monte_carlo(omnismc.paper_scenario('smc', t_end=0.01), 50000, progress=False)\n"
        "print(len(mc.seeds))\n"
    )
    out = subprocess.run(
        ["prlimit", "--as=1500000000", sys.executable, "-c", code], capture_output=True, text=True, timeout=600
    )
    assert out.returncode in (0, 1), out.stderr[-2000:]
    assert "memory allocation" not in out.stderr and "panicked" not in out.stderr, out.stderr[-2000:]
    assert out.stdout.strip() == "50000" or "MemoryError" in out.stderr, out.stdout + out.stderr[-2000:]


def test_a_large_sampled_reference_under_a_memory_limit_is_a_memory_error_not_an_abort(tmp_path: Path) -> None:
    # Found by a hostile pass: building one aborted the process (SIGABRT, "memory allocation of
    # 24000000 bytes failed"), in Python and in the CLI's TOML reader.
    code = (
        "import numpy as np, omnismc\n"
        "n = 10**6\n"
        "try:\n"
        "    omnismc.Scenario(reference={'samples': {'times': np.linspace(0, 10, n), 'values': np.zeros((n, 3))}})\n"
        "    print('built')\n"
        "except MemoryError as e:\n"
        "    print('MemoryError', e)\n"
    )
    # At 300 MB it aborted while the arrays were read, before any check: a long list is checked
    # for room before it is read.
    for limit in ("300000000", "450000000"):
        out = subprocess.run(
            ["prlimit", f"--as={limit}", sys.executable, "-c", code], capture_output=True, text=True, timeout=600
        )
        assert out.returncode == 0 and "memory allocation" not in out.stderr, (limit, out.stderr[-2000:])
        assert out.stdout.startswith(("built", "MemoryError not enough memory")), (limit, out.stdout)
    n = 10**6
    big = tmp_path / "big.toml"
    with open(big, "w") as f:
        f.write("t_end = 1.0\n[reference.samples]\ntimes = [")
        f.write(", ".join(f"{i * 1e-5:.6f}" for i in range(n)))
        f.write("]\nvalues = [" + ", ".join(["[0.1, 0.2, 0.3]"] * n) + "]\n")
    cli = [sys.executable, "-m", "omnismc", "run", str(big), "--quiet"]
    out = subprocess.run(["prlimit", "--as=700000000", *cli], capture_output=True, text=True, timeout=600)
    assert out.returncode == 2 and out.stderr.startswith("error: out of memory"), out.stderr[-2000:]


@pytest.mark.parametrize(
    "overrides, says",
    [
        ({"t_end": 1 + 2j}, "expected a number"),
        ({"t_end": b"5"}, "expected a number"),
        ({"surface": {1: 2}}, "lambda, eta, switching"),
        ({"name": 1j}, "expected a string"),
        ({"seed": 10**400}, "401 digits"),
        ({"surface": {"eta": [1, 2]}}, "3 numbers"),
        ({"initial_state": [0] * 7}, "6 numbers"),
        ({"controller": {"asmc_rbf": {"momentum": 2}}}, "momentum factor in [0, 1)"),
        ({"controller": {"asmc_rbf": {"e_modification": 1e308}}}, "a rate in [0, 1e+06] per s"),
        ({"controller": {"asmc_rbf": {"learning_rate": [1e100, 1, 1]}}}, "learning rate in [0, 1e+06]"),
        ({"state_bound": 1e9}, "at most 1e+06"),
    ],
)
def test_every_refusal_says_what_the_field_takes(overrides: dict, says: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(**overrides)
    text = str(e.value)
    assert says in text and len(text) < 400, text


def test_the_field_named_is_the_one_the_user_gave() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(noise={"power": 1e308})
    assert e.value.field == "noise.power"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=lambda t: ((1e300, 0, 0), (0, 0, 0), (0, 0, 0)))
    assert e.value.field == "reference position[0]"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Plant({"mass": -1})
    assert e.value.field == "params.mass"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.RobotParams().scaled(mass=0)
    assert e.value.field == "mass"
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(controller={"asmc_rbf": {"input_scale": [[1] * 5, [1] * 5, [1, 1, 1, 1, -1]]}})
    assert e.value.field == "controller.asmc_rbf.input_scale[2][4]"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=5)
    assert e.value.field == "reference"
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, controller=lambda t, x, r: (np.nan, 0, 0) if t > 0.2 else (0, 0, 0))
    assert "t = 0.2001 s" in str(e.value), str(e.value)


def test_a_toml_integer_beyond_64_bits_is_said_so() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.from_toml("seed = 99999999999999999999")
    assert "64 bits" in str(e.value) and "i128" not in str(e.value)
    # Between 2**63 and 2**64 the toml crate said "u64 value was too large".
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.from_toml("seed = 18446744073709551615")
    assert "TOML's range, ±(2**63 − 1)" in str(e.value) and "u64" not in str(e.value), str(e.value)


def test_the_plant_refuses_what_it_cannot_evaluate() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Plant().derivative([0, 0, 0, 1e308, 1e308, 1e308], [0, 0, 0])
    assert e.value.field == "state"
    with pytest.raises(omnismc.DivergenceError) as d:
        omnismc.Plant().integrate(np.zeros(6), [1e300, 0, 0], 1e-3, 10)
    assert "not finite" in str(d.value) and "(1000000)" not in str(d.value)


def test_pickles_of_every_protocol_and_copies() -> None:
    import copy
    import pickle

    params = omnismc.RobotParams(mass=3.0)
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        assert pickle.loads(pickle.dumps(SHORT, protocol)) == SHORT
        assert pickle.loads(pickle.dumps(params, protocol)) == params
        assert pickle.loads(pickle.dumps(omnismc.Plant(params), protocol)).params == params
    assert copy.deepcopy(omnismc.Plant(params)).params == params


def test_a_steppers_seed_and_toml_bytes_are_read_as_elsewhere() -> None:
    stepper = omnismc._core.Stepper(SHORT)
    for bad in (2**64, -1, 1.5):
        with pytest.raises(omnismc.ParameterError) as e:
            stepper.reset(bad)
        assert e.value.field == "seed"
    assert omnismc.Scenario.from_toml(b"t_end = 1.0").t_end == 1.0
    with pytest.raises(omnismc.ParameterError):
        omnismc.Scenario.from_toml(b"\xff\xfe")


def test_a_run_without_a_trace_is_refused_by_the_figures() -> None:
    pytest.importorskip("matplotlib")
    r = omnismc.simulate_batch([SHORT], trace=False)[0]
    for draw in (r.plot, lambda: omnismc.plotting.compare([r, r])):
        with pytest.raises(omnismc.ParameterError, match="no trace"):
            draw()


@pytest.mark.parametrize("field", ["surface", "plant_params", "params", "metrics"])
def test_a_list_where_a_table_goes_is_refused_as_a_list(field: str) -> None:
    # Found by a hostile pass: surface=[{"eta": 1}] said "expected a list of the field's length".
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(**{field: [{"eta": 1}]})
    assert e.value.field == field and "a table (a dict of named fields), not a list" in str(e.value), str(e.value)
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.from_toml(f"[[{field}]]\neta = 1\n")
    assert e.value.field == field and "not a list" in str(e.value), str(e.value)


@pytest.mark.parametrize("part", [0, 1, 2])
def test_a_python_reference_beyond_the_plausible_range_is_refused_naming_it(part: int) -> None:
    # Found by a hostile pass: a velocity of 1e7 m/s ran to the end with the output held at 0
    # (every sample refused as a glitch) and metrics of a perfect run.
    values = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    values[part][1] = -2e6
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.simulate(SHORT, reference=lambda t: values)
    name = ("position", "velocity", "acceleration")[part]
    assert e.value.field == f"reference {name}[1]" and "±1e+06" in str(e.value), str(e.value)


def test_a_noise_whose_deviation_every_controller_would_refuse_is_refused() -> None:
    # noise.power = 1e14 (σ = 3e7 m) held the output at 0 for the whole run, without a word.
    with pytest.raises(omnismc.ParameterError) as e:
        SHORT.replace(noise={"power": 1e14})
    assert e.value.field == "noise.power" and "at most 1e+05" in str(e.value), str(e.value)
    assert SHORT.replace(noise={"power": 1e-3}).noise is not None


def test_a_scale_factor_that_overflows_is_named_with_the_factor_given() -> None:
    # It said "mass = inf", a value the user never gave.
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.RobotParams().scaled(mass=1e308)
    assert e.value.field == "mass" and e.value.value == 1e308, str(e.value)
