"""Identification from logs: known plants recovered at several noise levels and rates, intervals that
cover the truth at their level, under-exciting logs refused, and the segment simulator it runs on."""

import math

import numpy as np
import pytest

import omnismc
from omnismc.identify import coefficients_of, identify, params_of_coefficients, simulate_experiment
from omnismc.logs import Log

pytest.importorskip("scipy")

#: A robot unlike Table 1 (a 12 kg platform with a realistic body inertia, larger wheels).
ROBOT = omnismc.RobotParams(
    mass=12.0,
    body_inertia=0.9,
    wheel_distance=0.2,
    drive_gain=0.5,
    wheel_friction=0.3,
    wheel_inertia=0.015,
    wheel_radius=0.03,
)
KNOWN = {k: getattr(ROBOT, k) for k in ("wheel_distance", "wheel_radius", "drive_gain")}
PARAMS = ("mass", "body_inertia", "wheel_friction", "wheel_inertia")


def _error(ident, truth, name):
    return abs(ident.estimate[name] / getattr(truth, name) - 1)


def _coefficient_errors(ident, truth):
    c = coefficients_of(truth.to_dict())
    return {k: abs(ident.coefficients[k] / c[k] - 1) for k in c}


# ----- the segment simulator --------------------------------------------------------------------


def test_segments_match_the_plants_own_integration():
    plant = omnismc.Plant(ROBOT)
    u = np.array([3.0, -1.0, 2.0])
    x0 = np.array([0.1, -0.2, 0.3, 0.4, -0.1, 0.5])
    dt, n = 2e-3, 50
    times = np.arange(n + 1) * dt
    inputs = np.tile(u, (n + 1, 1))
    ref = plant.integrate(x0, u, dt, n)
    out = plant.simulate_segments(x0[None, :], inputs, times, [0], [n + 1])
    # The same RK4; each interval is times[i+1] − times[i], which differs from dt by rounding.
    np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-15)
    # Two segments from their own starts; two RK4 steps per sample interval equal steps of dt/2.
    starts = np.vstack([x0, ref[20]])
    out = plant.simulate_segments(starts, inputs, times, [0, 20], [11, 31], substeps=2)
    fine = plant.integrate(x0, u, dt / 2, 20)
    np.testing.assert_allclose(out[:11], fine[::2], rtol=1e-14, atol=1e-15)
    assert out.shape == (42, 6)
    np.testing.assert_array_equal(out[11], ref[20])
    exact = np.array([0.0, 0.25, 0.5, 0.75])  # intervals exact in binary: bit for bit
    out = plant.simulate_segments(x0[None, :], np.tile(u, (4, 1)), exact, [0], [4])
    np.testing.assert_array_equal(out, plant.integrate(x0, u, 0.25, 3))


def test_segments_hold_each_input_until_the_next_sample():
    plant = omnismc.Plant()
    times = np.array([0.0, 0.25, 0.75])  # intervals exact in binary
    inputs = np.array([[1.0, 0.0, 0.0], [0.0, 5.0, 0.0], [9e9, 9e9, 9e9]])  # the last is never used
    x0 = np.zeros(6)
    out = plant.simulate_segments(x0[None, :], inputs, times, [0], [3])
    a = plant.integrate(x0, inputs[0], 0.25, 1)[-1]
    b = plant.integrate(a, inputs[1], 0.5, 1)[-1]
    np.testing.assert_array_equal(out[1], a)
    np.testing.assert_array_equal(out[2], b)


def test_segment_arguments_are_checked_naming_the_entry():
    plant = omnismc.Plant()
    times, inputs, starts = np.arange(10) * 0.01, np.zeros((10, 3)), np.zeros((2, 6))

    def call(**kw):
        args = {"starts": starts, "inputs": inputs, "times": times, "first": [0, 5], "lengths": [5, 5], **kw}
        return plant.simulate_segments(**args)

    assert call().shape == (10, 6)
    bad = starts.copy()
    bad[1, 3] = np.nan
    cases = [
        ({"starts": bad}, "starts[1][3]"),
        ({"times": np.r_[times[:3], times[2], times[4:]]}, "times[3]"),
        ({"inputs": np.zeros((9, 3))}, "inputs"),
        ({"starts": np.zeros((2, 5))}, "starts"),
        ({"first": [0, 10]}, "first[1]"),
        ({"lengths": [5, 6]}, "lengths[1]"),
        ({"lengths": [0, 5]}, "lengths[0]"),
        ({"first": [0.0, 5.0]}, "first"),
        ({"first": [0]}, "first"),
        ({"substeps": 0}, "substeps"),
        ({"substeps": True}, "substeps"),
        ({"inputs": np.full((10, 3), "x")}, "inputs"),
        ({"starts": np.zeros((2, 6), dtype=bool)}, "starts"),
    ]
    for kw, field in cases:
        with pytest.raises(omnismc.ParameterError) as e:
            call(**kw)
        assert e.value.field == field, (kw, e.value)


# ----- accuracy ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def clean():
    """The experiment without noise, at 200 Hz and at 100 Hz (noise added per test)."""
    return {rate: simulate_experiment(ROBOT, duration=30.0, rate=rate, noise=0.0, seed=0) for rate in (100.0, 200.0)}


def _noisy(log, noise, seed):
    rng = np.random.default_rng(seed)
    pose = log.pose + rng.standard_normal(log.pose.shape) * np.array([noise, noise, noise / 0.2])
    return Log(log.t, pose, log.inputs)


def test_the_issues_accuracy_at_half_a_millimetre(clean):
    """200 Hz, 0.5 mm: friction, wheel and body inertia within 3 %, the coefficients within 2 %,
    the mass within 10 % and inside its interval; the held-out fit above 99 %."""
    ident = identify(_noisy(clean[200.0], 5e-4, 1), KNOWN)
    for name in ("wheel_friction", "wheel_inertia", "body_inertia"):
        assert _error(ident, ROBOT, name) < 0.03, (name, ident.table(ROBOT))
    assert max(_coefficient_errors(ident, ROBOT).values()) < 0.02, ident.table(ROBOT)
    assert _error(ident, ROBOT, "mass") < 0.10
    lo, hi = ident.interval["mass"]
    assert lo <= ROBOT.mass <= hi
    assert all(v > 99.0 for v in ident.fit.values()), ident.fit
    # What is left is the sensor's noise: residuals at the noise, nearly uncorrelated.
    np.testing.assert_allclose(ident.residual_rms, [5e-4, 5e-4, 2.5e-3], rtol=0.1)
    assert np.all(np.abs(ident.whiteness) < 0.1)
    assert ident.params.wheel_distance == ROBOT.wheel_distance and ident.params.drive_gain == ROBOT.drive_gain


@pytest.mark.parametrize("rate", [100.0, 200.0])
def test_every_parameter_within_one_percent_at_five_hundredths_of_a_millimetre(clean, rate):
    """0.05 mm: every parameter within 1 % (with the default 0.5 s segments); 0.2 s segments,
    whose many free start states take more of the log, leave larger standard deviations."""
    log = _noisy(clean[rate], 5e-5, 2)
    ident = identify(log, KNOWN)
    for name in PARAMS:
        assert _error(ident, ROBOT, name) < 0.01, (rate, name, ident.table(ROBOT))
    short = identify(log, KNOWN, segment=0.2)
    for name in PARAMS:
        assert short.std[name] > ident.std[name]
        assert abs(short.estimate[name] - getattr(ROBOT, name)) < 3 * short.std[name], (name, short.table(ROBOT))


def test_another_plant_and_a_coarser_rate(clean):
    """Table 1's robot, 100 Hz, 0.5 mm: friction and wheel inertia within 3 %; its body inertia
    (11.25 kg·m²: a heading time constant of 0.5 s) and mass are known less well, and each
    estimate lies within three of its standard deviations of the truth."""
    table1 = omnismc.RobotParams()
    log = simulate_experiment(table1, duration=30.0, rate=100.0, noise=5e-4, seed=4)
    known = {k: getattr(table1, k) for k in KNOWN}
    ident = identify(log, known)
    for name in ("wheel_friction", "wheel_inertia"):
        assert _error(ident, table1, name) < 0.03, (name, ident.table(table1))
    for name in PARAMS:
        assert abs(ident.estimate[name] - getattr(table1, name)) < 3 * ident.std[name], (name, ident.table(table1))


def test_equation_error_is_the_biased_yardstick(clean):
    """Savitzky–Golay derivatives bias the equation error by several percent whatever the noise;
    the output-error fit of the same log does not."""
    log = _noisy(clean[200.0], 5e-5, 3)
    eq = identify(log, KNOWN, method="equation_error")
    oe = identify(log, KNOWN)
    worst_eq = max(_coefficient_errors(eq, ROBOT).values())
    worst_oe = max(_coefficient_errors(oe, ROBOT).values())
    assert worst_eq > 0.03 and worst_oe < 0.005, (worst_eq, worst_oe)


def test_intervals_cover_the_truth_at_their_level(clean):
    """95 % intervals over 30 noise seeds (10 s logs, 0.5 and 0.2 s segments): each parameter's
    covers the truth at least
    24 times (a correct 95 % interval misses more than 6 of 30 with probability 1e-3), all of
    them together at least 106 of 120; and they are not wider than they must be: each stated
    standard deviation within a factor 2 of the spread of the estimates over the seeds."""
    base = clean[200.0].slice(0, 2001)
    for segment in (0.5, 0.2):
        hits = {n: 0 for n in PARAMS}
        est = {n: [] for n in PARAMS}
        stated = {n: [] for n in PARAMS}
        for seed in range(30):
            ident = identify(_noisy(base, 5e-4, 100 + seed), KNOWN, validation=0.0, segment=segment)
            for n in PARAMS:
                lo, hi = ident.interval[n]
                hits[n] += lo <= getattr(ROBOT, n) <= hi
                est[n].append(ident.estimate[n])
                stated[n].append(ident.std[n])
        for n in PARAMS:
            assert hits[n] >= 24, (segment, n, hits)
            ratio = np.median(stated[n]) / np.std(est[n])
            assert 0.5 < ratio < 2.0, (segment, n, ratio)
        assert sum(hits.values()) >= 106, (segment, hits)


# ----- refusals ---------------------------------------------------------------------------------


def test_a_straight_line_is_refused_saying_what_is_missing():
    log = simulate_experiment(
        ROBOT,
        duration=10.0,
        rate=200.0,
        noise=5e-4,
        seed=5,
        reference={"line": {"start": [0.0, 0.0, 0.0], "velocity": [0.3, 0.1, 0.0]}},
        excitation=0.0,
    )
    with pytest.raises(omnismc.ParameterError, match="the heading never changes") as e:
        identify(log, KNOWN)
    assert "body inertia is not identifiable" in str(e.value)
    assert e.value.field == "log"


def test_a_robot_at_rest_or_spinning_in_place_is_refused():
    t = np.arange(2000) * 0.005
    rng = np.random.default_rng(0)
    still = Log(t, rng.normal(0, 5e-4, (2000, 3)), np.zeros((2000, 3)))
    with pytest.raises(omnismc.ParameterError, match="inputs are zero"):
        identify(still, KNOWN)
    spin = simulate_experiment(
        ROBOT,
        duration=10.0,
        rate=200.0,
        noise=5e-4,
        seed=6,
        excitation=0.0,
        reference={"line": {"start": [0.0, 0.0, 0.0], "velocity": [0.0, 0.0, 1.0]}},
    )
    with pytest.raises(omnismc.ParameterError, match="the robot never moves"):
        identify(spin, KNOWN)


def test_arguments_are_checked():
    log = _log_ok()
    with pytest.raises(omnismc.ParameterError, match="known needs") as e:
        identify(log, {"wheel_radius": 0.03})
    assert e.value.field == "known.wheel_distance"
    with pytest.raises(omnismc.ParameterError) as e:
        identify(log, {**KNOWN, "weight": 3})
    assert e.value.field == "known.weight"
    with pytest.raises(omnismc.ParameterError) as e:
        identify(log, {**KNOWN, "drive_gain": -1})
    assert e.value.field == "known.drive_gain"
    for kw, field in [
        ({"validation": 0.95}, "validation"),
        ({"level": 1.0}, "level"),
        ({"method": "magic"}, "method"),
        ({"segment": 0.005}, "segment"),
        ({"substeps": 0}, "substeps"),
    ]:
        with pytest.raises(omnismc.ParameterError) as e:
            identify(log, KNOWN, **kw)
        assert e.value.field == field
    with pytest.raises(omnismc.ParameterError) as e:
        identify(np.zeros((10, 7)), KNOWN)
    assert e.value.field == "log"


def _log_ok():
    t = np.arange(100) * 0.005
    return Log(t, np.zeros((100, 3)), np.ones((100, 3)))


# ----- using what was identified ------------------------------------------------------------------


def test_perturb_and_scenario_feed_monte_carlo(clean):
    ident = identify(_noisy(clean[200.0], 5e-4, 7), KNOWN)
    spread = ident.perturb()
    assert set(spread) == set(PARAMS)
    for n in PARAMS:
        assert spread[n] == pytest.approx(1.959963984540054 * ident.std[n] / ident.estimate[n])
        lo, hi = ident.interval[n]
        assert (hi - lo) / ident.estimate[n] == pytest.approx(2 * spread[n], rel=0.05)
    assert ident.perturb(0.5)["mass"] < spread["mass"]
    base = omnismc.paper_scenario("smc", t_end=0.5)
    sc = ident.scenario(base)
    assert sc.params == ident.params.to_dict() and sc.plant_params == ident.params.to_dict()
    assert ident.scenario(base, plant=False).plant_params == base.plant_params
    mc = omnismc.monte_carlo(sc, 8, perturb=spread, progress=False)
    factors = np.column_stack([mc.factors[n] for n in PARAMS])
    assert np.all(np.abs(factors - 1) <= np.array([spread[n] for n in PARAMS]))
    assert "mass" in ident.table(ROBOT) and "held-out fit" in ident.table()
    with pytest.raises(omnismc.ParameterError):
        ident.scenario("nominal")


def test_known_parameters_are_held():
    log = simulate_experiment(ROBOT, duration=15.0, rate=200.0, noise=2e-4, seed=8)
    ident = identify(log, {**KNOWN, "mass": ROBOT.mass})
    assert ident.names == ("body_inertia", "wheel_friction", "wheel_inertia")
    assert ident.params.mass == ROBOT.mass
    assert _error(ident, ROBOT, "wheel_inertia") < 0.02


def test_coefficients_and_parameters_invert_each_other():
    p = ROBOT.to_dict()
    back = params_of_coefficients(coefficients_of(p), KNOWN)
    for n in PARAMS:
        assert back[n] == pytest.approx(p[n], rel=1e-12)
    c = ROBOT.coefficients()
    for k, v in coefficients_of(p).items():
        assert v == pytest.approx(c[k], rel=1e-15)
    assert math.isclose(c["a2_body"], 1 - c["a2"])


def _blas_threads(threadpoolctl):
    return {p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"}


def test_the_fit_runs_on_one_blas_thread(monkeypatch, clean):
    """LSMR's vector norms are the fit's BLAS work: threads only slow them down (8 times beside a
    busy core), so identify holds BLAS to one thread while it runs, and gives the rest back."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    import scipy.optimize

    before = _blas_threads(threadpoolctl)
    if before == {1}:
        pytest.skip("BLAS runs on one thread here already")
    seen = []
    real = scipy.optimize.least_squares

    def spy(*args, **kwargs):
        seen.append(_blas_threads(threadpoolctl))
        return real(*args, **kwargs)

    monkeypatch.setattr(scipy.optimize, "least_squares", spy)
    identify(_noisy(clean[200.0].slice(0, 2001), 5e-4, 9), KNOWN)
    assert seen and all(s == {1} for s in seen), seen
    assert _blas_threads(threadpoolctl) == before


def test_without_threadpoolctl_the_fit_runs_and_says_once_what_it_skipped(monkeypatch, clean):
    from omnismc import _extras

    monkeypatch.setitem(__import__("sys").modules, "threadpoolctl", None)
    monkeypatch.setattr(_extras, "_told", set())
    log = _noisy(clean[200.0].slice(0, 2001), 5e-4, 9)
    with pytest.warns(_extras.ExtraWarning, match=r"one BLAS thread .* skipped: .*pip install threadpoolctl"):
        ident = identify(log, KNOWN)
    assert _error(ident, ROBOT, "wheel_friction") < 0.01


def test_a_parameter_the_fit_never_moved_is_refused_not_reported_with_zero_spread():
    # Found by a hostile pass: a 1 rad heading step halfway through the log of the paper's robot
    # gave body_inertia 4.6e11 ± 0 and wheel_inertia 0 ± 0, with no refusal (a deviation of 0
    # passed the 50 % test).
    p = omnismc.RobotParams()
    known = {"wheel_distance": p.wheel_distance, "wheel_radius": p.wheel_radius, "drive_gain": p.drive_gain}
    log = simulate_experiment(p, duration=10.0)
    pose = log.pose.copy()
    pose[len(pose) // 2 :, 2] += 1.0
    with pytest.raises(omnismc.ParameterError, match="not identifiable"):
        identify(Log(log.t, pose, log.inputs), known)
