"""The binding's error contract: every ``omnismc.errors`` class the extension makes
(``src/py/errors.rs``) comes out of Rust carrying every attribute its docs promise
(``python/omnismc/errors.py``, docs/getting-started.md's "Errors"), of the promised type, and
pickles with them."""

from __future__ import annotations

import math
import pickle
import warnings
from typing import Any, Callable, Dict, List

import numpy as np
import pytest

import omnismc
import omnismc._core as core
from omnismc import errors

# The short runs here end before the metrics' steady-state window: no matter.
pytestmark = pytest.mark.filterwarnings("ignore::omnismc.ShortRunWarning")

STATE_NAMES = ("x", "y", "phi", "xdot", "ydot", "phidot")

#: The attributes each class promises, with a check of each value made by Rust.
PROMISED: Dict[str, Dict[str, Callable[[Any], bool]]] = {
    "ParameterError": {
        "field": lambda v: isinstance(v, str),
        "value": lambda v: True,  # whatever the input held; None when there was nothing
        "expected": lambda v: isinstance(v, str) and v != "",
    },
    "DivergenceError": {
        "time": lambda v: isinstance(v, float) and math.isfinite(v) and v >= 0,
        "step": lambda v: isinstance(v, int) and v >= 0,
        "state": lambda v: isinstance(v, list) and len(v) == 6 and all(isinstance(x, float) for x in v),
        "component": lambda v: v in STATE_NAMES,
        "bound": lambda v: isinstance(v, float) and v > 0,
        "result": lambda v: v is None or isinstance(v, (omnismc.SimResult, dict)),
        # Set by the Python layer for a batch (the failed scenario's index, every result).
        "index": lambda v: v is None,
        "results": lambda v: v is None,
    },
    "SimulationError": {},
    "FeasibilityWarning": {},
}

#: The bases each class promises.
BASES = {
    "ParameterError": (errors.OmnismcError, ValueError),
    "DivergenceError": (errors.SimulationError, errors.OmnismcError, RuntimeError),
    "SimulationError": (errors.OmnismcError, RuntimeError),
    "FeasibilityWarning": (UserWarning,),
}


def carries_its_promise(e: BaseException) -> None:
    name = type(e).__name__
    assert type(e) is getattr(errors, name), f"{type(e)!r} is not omnismc.errors.{name}"
    assert isinstance(e, BASES[name]), name
    assert len(e.args) == 1 and isinstance(e.args[0], str) and e.args[0], e.args
    for attr, ok in PROMISED[name].items():
        assert hasattr(e, attr), f"{name} lacks .{attr}"
        assert ok(getattr(e, attr)), f"{name}.{attr} = {getattr(e, attr)!r}"
    # Pickles and copies with every attribute (a result is left out: it holds the run).
    e.__dict__.pop("result", None)
    twin = pickle.loads(pickle.dumps(e))
    assert type(twin) is type(e) and twin.args == e.args
    for attr in PROMISED[name]:
        if attr != "result":
            assert repr(getattr(twin, attr)) == repr(getattr(e, attr)), attr


def test_the_test_knows_every_class_the_extension_makes() -> None:
    assert sorted(core._ERRORS) == sorted(PROMISED)
    for name in core._ERRORS:
        assert getattr(omnismc, name) is getattr(errors, name)


@pytest.mark.parametrize("name", sorted(PROMISED))
def test_each_class_from_its_rust_constructor(name: str) -> None:
    e = core._sample_error(name)
    carries_its_promise(e)
    # The sample values of src/py/errors.rs's `_sample_error`, every one passed through.
    sample: Dict[str, Any] = {
        "ParameterError": {"field": "mass", "value": -1.0, "expected": "a finite number > 0"},
        "DivergenceError": {
            "time": 3e-4,
            "step": 3,
            "state": [1.0, 2.0, 3.0, 4.0, math.inf, 6.0],
            "component": "ydot",
            "bound": 1e6,
        },
    }.get(name, {})
    for attr, value in sample.items():
        assert getattr(e, attr) == value, attr


def raised(f: Callable[[], Any], cls: type) -> BaseException:
    with pytest.raises(cls) as info:
        f()
    return info.value


def test_parameter_errors_through_the_api() -> None:
    cases: List[tuple] = [
        # A scenario field (a core error placed under its path).
        (lambda: omnismc.Scenario(dt=-1), "dt", -1.0),
        (lambda: omnismc.paper_scenario().replace(surface={"eta": [1, -2, 1]}), "surface.eta[1]", -2.0),
        # A key nobody knows: no value.
        (lambda: omnismc.Scenario(dtt=1), "dtt", None),
        # The robot's parameters, and a core error of theirs.
        (lambda: omnismc.RobotParams(mass=-1), "mass", -1.0),
        (lambda: omnismc.RobotParams().scaled(mass=-2), "mass", -2.0),
        # An argument the binding checks itself.
        (lambda: omnismc.simulate_batch([omnismc.paper_scenario(t_end=0.01)], threads=0), "threads", 0),
    ]
    for make, field, value in cases:
        e = raised(make, omnismc.ParameterError)
        carries_its_promise(e)
        assert e.field == field and e.value == value, (e.field, e.value)
        assert type(e.value) is type(value), (field, e.value)
        assert e.expected in str(e)


def test_divergence_errors_through_the_api() -> None:
    bad = omnismc.paper_scenario("smc", t_end=1.0).replace(params=omnismc.RobotParams(drive_gain=1e-3))
    # Raised by a run, with the run up to the bad state.
    e = raised(lambda: omnismc.simulate(bad), omnismc.DivergenceError)
    assert isinstance(e, errors.DivergenceError) and isinstance(e.result, omnismc.SimResult)
    assert e.time > 0 and e.bound == 1e6
    carries_its_promise(e)
    # A batch's failure, not raised; the extension gives it the raw result.
    raw = core.simulate(bad)
    assert raw["failure"].result is raw
    carries_its_promise(raw["failure"])
    (r,) = omnismc.simulate_batch([bad], raise_on_divergence=False)
    assert r.failure is not None and r.failure.result is r
    carries_its_promise(r.failure)
    # The plant's own integration: no run, no result.
    e = raised(lambda: omnismc.Plant().integrate(np.zeros(6), [1e300, 0, 0], 1e-3, 10), omnismc.DivergenceError)
    assert e.result is None and math.isinf(e.bound)
    # An infinite bound (the plant has none) is still a float > 0.
    carries_its_promise(e)


def test_the_feasibility_warning_through_the_api() -> None:
    sc = omnismc.paper_scenario("smc", t_end=0.05)
    need = omnismc.feasibility(sc)["peak_input"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        omnismc.simulate(sc.replace(input_limit=1.1 * need))
    ours = [w for w in caught if issubclass(w.category, omnismc.FeasibilityWarning)]
    assert len(ours) == 1 and ours[0].filename == __file__, [(w.category, w.filename) for w in caught]
    carries_its_promise(ours[0].message)  # type: ignore[arg-type]
