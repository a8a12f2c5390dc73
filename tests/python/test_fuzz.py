"""Property tests over the public API: odd input gets ParameterError (a ValueError) or, for a
run that blows up, DivergenceError; never a crash, a hang or another exception type.

A few hundred cases by default; the opt-in long run:
``OMNISMC_FUZZ_EXAMPLES=10000 python -m pytest tests/python/test_fuzz.py``.
"""

import math
import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import omnismc

EXAMPLES = int(os.environ.get("OMNISMC_FUZZ_EXAMPLES", "150"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))

ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
ODD = st.one_of(
    ANY_FLOAT,
    st.integers(min_value=-(2**70), max_value=2**70),
    st.text(max_size=5),
    st.none(),
    st.booleans(),
    st.lists(ANY_FLOAT, max_size=8),
    st.lists(st.lists(ANY_FLOAT, max_size=4), max_size=4),
    st.builds(lambda n: np.zeros(n), st.integers(0, 7)),
    st.builds(lambda a, b: np.ones((a, b)), st.integers(0, 4), st.integers(0, 7)),
    st.dictionaries(st.text(max_size=3), ANY_FLOAT, max_size=2),
)
ALLOWED = (omnismc.ParameterError,)


def call(fn, *args, **kwargs):  # type: ignore[no-untyped-def]
    """Calls fn; returns its result or the ParameterError; anything else fails the test."""
    try:
        return fn(*args, **kwargs)
    except ALLOWED as e:
        assert str(e), "an error must say what is wrong"
        return e


PARAM_NAMES = [
    "mass",
    "body_inertia",
    "wheel_distance",
    "drive_gain",
    "wheel_friction",
    "wheel_inertia",
    "wheel_radius",
]


@SETTINGS
@given(st.dictionaries(st.sampled_from(PARAM_NAMES), st.one_of(ANY_FLOAT, ODD), max_size=4))
def test_robot_params(kwargs) -> None:  # type: ignore[no-untyped-def]
    p = call(omnismc.RobotParams, **kwargs)
    if isinstance(p, omnismc.RobotParams):
        values = [getattr(p, n) for n in PARAM_NAMES]
        assert all(math.isfinite(v) for v in values)
        assert p.mass > 0 and p.wheel_radius > 0 and p.wheel_friction >= 0
        assert all(math.isfinite(v) for v in p.coefficients().values())
    else:
        # A single value names its field; a combination whose coefficients overflow says so.
        assert any(n in str(p) for n in PARAM_NAMES + ["parameters"])


@SETTINGS
@given(state=ODD, u=ODD, d=st.one_of(st.none(), ODD), dt=ODD, steps=ODD)
def test_plant_methods(state, u, d, dt, steps) -> None:  # type: ignore[no-untyped-def]
    plant = omnismc.Plant()
    out = call(plant.derivative, state, u, d)
    if isinstance(out, np.ndarray):
        assert out.shape == (6,)
    call(plant.matrices, state)
    call(plant.wheel_speeds, state)
    call(plant.kinetic_energy, state)
    if isinstance(steps, int) and not isinstance(steps, bool) and steps > 2000:
        steps = 2000
    traj = call(plant.integrate, state, u, dt, steps, d)
    if isinstance(traj, np.ndarray):
        assert traj.ndim == 2 and traj.shape[1] == 6


FIELDS = list(omnismc.Scenario().to_dict())


@SETTINGS
@given(
    st.dictionaries(st.sampled_from(FIELDS), ODD, max_size=3),
    st.sampled_from(["asmc_rbf", "smc", "smc_no_model", "pid", ""]),
    st.sampled_from(["nominal", "disturbance", "varying", "noise", "x"]),
)
def test_scenario_overrides(overrides, controller, name) -> None:  # type: ignore[no-untyped-def]
    base = call(omnismc.Scenario.paper, name, controller)
    if not isinstance(base, omnismc.Scenario):
        assert controller not in omnismc.controller_names() or name not in omnismc.scenario_names()
        return
    sc = call(base.replace, **overrides)
    if isinstance(sc, omnismc.Scenario):
        assert sc == omnismc.Scenario.paper().replace(**sc.to_dict())


@SETTINGS
@given(
    t_end=st.floats(1e-4, 0.05),
    dt=st.sampled_from([1e-4, 2e-4, 5e-4, 1e-3]),
    every=st.integers(1, 5),
    eta=st.lists(st.floats(-10, 1e4), min_size=3, max_size=3),
    lam=st.lists(st.floats(-10, 1e4), min_size=3, max_size=3),
    mass=st.floats(1e-3, 1e3),
    friction=st.floats(0, 100),
    x0=st.lists(st.floats(-1e3, 1e3), min_size=6, max_size=6),
    noise=st.floats(0, 10),
    seed=st.integers(0, 2**63 - 1),
    controller=st.sampled_from(["asmc_rbf", "smc", "smc_no_model"]),
    bound=st.floats(1e-3, 1e9),
)
def test_runs_end_cleanly(t_end, dt, every, eta, lam, mass, friction, x0, noise, seed, controller, bound) -> None:  # type: ignore[no-untyped-def]
    plant = call(omnismc.RobotParams, mass=mass, wheel_friction=friction)
    sc = call(
        omnismc.paper_scenario,
        controller,
        t_end=t_end,
        dt=dt,
        control_period=dt * every,
        surface={"eta": eta, "lambda": lam},
        plant_params=plant,
        initial_state=x0,
        noise={"power": noise},
        seed=seed,
        state_bound=bound,
    )
    if not isinstance(sc, omnismc.Scenario):
        return
    try:
        r = omnismc.simulate(sc)
    except omnismc.DivergenceError as e:
        assert e.result is not None and math.isfinite(e.time) and len(e.state) == 6
        assert len(e.result.t) >= 1
        return
    assert np.isfinite(r.state).all() and np.abs(r.state).max() <= bound
    m = r.metrics
    assert m.samples == math.floor(t_end / dt + 0.5) + 1


@SETTINGS
@given(st.lists(st.sampled_from(["ok", "bad", "diverge"]), max_size=5), st.one_of(st.none(), st.integers(-2, 4)))
def test_batches(kinds, threads) -> None:  # type: ignore[no-untyped-def]
    ok = omnismc.paper_scenario("smc", t_end=0.01)
    diverge = ok.replace(params=omnismc.RobotParams(drive_gain=1e-3), t_end=0.5)
    scs = [ok if k == "ok" else diverge if k == "diverge" else "not a scenario" for k in kinds]
    try:
        out = omnismc.simulate_batch(scs, threads=threads)
    except (omnismc.ParameterError, omnismc.DivergenceError):
        return
    assert len(out) == len(scs)
