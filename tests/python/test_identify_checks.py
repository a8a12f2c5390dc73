"""What identify checks of a log and of its own fit: gaps split, not integrated across; a fit
whose residuals are not the sensor's noise warned of (or refused with ``strict``), naming the
likely cause; and arguments refused for their own reason, naming the key."""

import importlib

import numpy as np
import pytest

import omnismc
from omnismc import _identify_checks, _identify_fit
from omnismc.identify import identify, simulate_experiment
from omnismc.logs import Log

pytest.importorskip("scipy")

# The robot of test_identify.py (a 12 kg platform), what is known of it and what is estimated.
from test_identify import KNOWN, PARAMS, ROBOT  # noqa: E402


@pytest.fixture(scope="module")
def clean():
    """15 s at 200 Hz without noise (noise added per test)."""
    return simulate_experiment(ROBOT, duration=15.0, rate=200.0, noise=0.0, seed=0)


def _noisy(log, noise=5e-4, seed=1, t=None, inputs=None):
    rng = np.random.default_rng(seed)
    pose = log.pose + rng.standard_normal(log.pose.shape) * np.array([noise, noise, noise / 0.2])
    return Log(log.t if t is None else t, pose, log.inputs if inputs is None else inputs)


# ----- gaps -------------------------------------------------------------------------------------


class _CountingPlant:
    """omnismc.Plant whose simulate_segments records the RK4 steps it is asked for (and stops a
    fit that asks for more than ``bound`` a sample interval, so that a regression fails fast)."""

    bound = 10
    asked: list = []

    def __init__(self, params):
        self._plant = omnismc.Plant(params)

    def simulate_segments(self, starts, inputs, times, first, lengths, substeps=None):
        steps = 1 if substeps is None else substeps
        _CountingPlant.asked.append(steps * int(np.sum(np.asarray(lengths) - 1)))
        assert steps <= self.bound, f"{steps} RK4 steps per sample interval"
        return self._plant.simulate_segments(starts, inputs, times, first, lengths, substeps)


@pytest.mark.parametrize("gap", [40.0, 100.0])
def test_a_gap_is_split_at_and_costs_nothing(monkeypatch, clean, gap):
    # Found by a hostile pass: a 30 s log whose samples after the 3000th were shifted by 40 s ran
    # for more than 450 s (the longest interval set the RK4 steps of every interval: 8001), and a
    # 100 s gap was refused as "invalid substeps = 20001", an argument the user never gave.
    monkeypatch.setattr(_identify_fit, "Plant", _CountingPlant)
    monkeypatch.setattr(_identify_checks, "Plant", _CountingPlant)
    log = _noisy(clean)
    _CountingPlant.asked = []
    whole = identify(log, KNOWN)
    cost = sum(_CountingPlant.asked)
    t = log.t.copy()
    t[1000:] += gap
    _CountingPlant.asked = []
    split = identify(Log(t, log.pose, log.inputs), KNOWN)
    assert split.substeps == whole.substeps == 1
    assert sum(_CountingPlant.asked) < 1.5 * cost, (sum(_CountingPlant.asked), cost)
    assert split.gaps == (pytest.approx((t[999], gap + t[1] - t[0])),)
    assert whole.gaps == ()
    for n in PARAMS:
        # One segment's worth of samples fewer: the same estimate within a fraction of its spread.
        assert abs(split.estimate[n] - whole.estimate[n]) < 0.5 * whole.std[n], (n, split.table(ROBOT))
    assert all(v > 99.0 for v in split.fit.values()), split.fit


def test_gaps_that_leave_too_few_segments_are_refused_naming_them(clean):
    log = _noisy(clean)
    t = log.t.copy()
    for k in (80, 160, 240, 320):  # runs of 80 samples, shorter than a 0.5 s segment (101)
        t[k:] += 3.0
    t[400:] += 7.0  # the longest: after it, a run too short for three segments
    short = Log(t[:580], log.pose[:580], log.inputs[:580])
    with pytest.raises(omnismc.ParameterError, match=r"a 7\.005 s gap at t = 13\.995 s, a 3\.005 s gap") as e:
        identify(short, KNOWN, validation=0.0)
    assert e.value.field == "log"
    assert "1 segment(s) of 101 samples" in str(e.value)


# ----- arguments refused for their own reason -------------------------------------------------------


def _spy_no_work(monkeypatch):
    """Stops the test at the first simulation: a refusal must come before any work."""

    def refuse_work(*a, **k):
        raise AssertionError("identify simulated the log before refusing")

    monkeypatch.setattr(_identify_fit, "Plant", refuse_work)
    monkeypatch.setattr(importlib.import_module("omnismc.identify"), "_equation_error", refuse_work)


@pytest.mark.parametrize(
    "known, field",
    [
        ({"wheel_friction": 1e300}, "known.wheel_friction"),  # was: "mass is not identifiable from this log"
        ({"mass": float("nan")}, "known.mass"),
        ({"mass": 1e6}, "known.mass"),
        ({"wheel_distance": 200.0}, "known.wheel_distance"),
        ({"wheel_radius": -0.03}, "known.wheel_radius"),
        ({"drive_gain": "0.5"}, "known.drive_gain"),
        ({"wheel_inertia": True}, "known.wheel_inertia"),
    ],
)
def test_known_values_outside_a_robots_range_are_refused_naming_the_key(monkeypatch, clean, known, field):
    _spy_no_work(monkeypatch)
    with pytest.raises(omnismc.ParameterError) as e:
        identify(_noisy(clean), {**KNOWN, **known})
    assert e.value.field == field
    assert field in str(e.value) and "a mobile robot's" in e.value.expected


@pytest.mark.parametrize(
    "initial, field",
    [
        ({"mass": 0.0}, "initial.mass"),
        ({"mass": float("inf")}, "initial.mass"),
        ({"weight": 3.0}, "initial.weight"),
        ([12.0, 0.9, 0.3], "initial"),  # four parameters are estimated
        ([12.0, 0.9, -0.3, 0.015], "initial[2] (wheel_friction)"),
        ("12", "initial"),
    ],
)
def test_an_initial_guess_is_checked_naming_the_entry(monkeypatch, clean, initial, field):
    _spy_no_work(monkeypatch)
    with pytest.raises(omnismc.ParameterError) as e:
        identify(_noisy(clean), KNOWN, initial=initial)
    assert e.value.field == field, e.value


def test_an_initial_guess_as_a_list_is_the_estimated_parameters_in_order(clean):
    log = _noisy(clean)
    as_list = identify(log, {**KNOWN, "mass": ROBOT.mass}, initial=[1.0, 0.5, 0.02], validation=0.0)
    as_dict = identify(
        log,
        {**KNOWN, "mass": ROBOT.mass},
        initial={"body_inertia": 1.0, "wheel_friction": 0.5, "wheel_inertia": 0.02},
        validation=0.0,
    )
    for n in as_list.names:
        assert as_list.estimate[n] == pytest.approx(as_dict.estimate[n], rel=1e-9)


def test_noise_that_hides_the_motion_is_told_apart_from_a_robot_at_rest(clean):
    # Found by a hostile pass: 0.5 m of pose noise was reported as "the robot never moves".
    with pytest.raises(omnismc.ParameterError, match=r"noise dominates the motion \(SNR [0-9.]+") as e:
        identify(_noisy(clean, noise=0.5), KNOWN)
    assert "never moves" not in str(e.value)
    still = Log(clean.t, np.tile(clean.pose[0], (len(clean), 1)), clean.inputs)
    with pytest.raises(omnismc.ParameterError, match="never moves") as e:
        identify(_noisy(still, noise=1e-4), KNOWN)
    assert "noise dominates" not in str(e.value)


# ----- the fit's own check ----------------------------------------------------------------------


def _fit_warnings(log, known, **kw):
    """identify's result and the FitWarnings it gave."""
    import warnings

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        ident = identify(log, known, **kw)
    return ident, [w for w in seen if issubclass(w.category, omnismc.FitWarning)]


def _excludes_truth(ident):
    return [n for n in ident.names if not ident.interval[n][0] <= getattr(ROBOT, n) <= ident.interval[n][1]]


def _clipped_drive(log, limit):
    """The log's pose had the drive clipped its commands at ±limit (the log keeps them unclipped)."""
    plant = omnismc.Plant(ROBOT)
    start = np.concatenate([log.pose[0, :2], [log.heading[0]], np.zeros(3)])
    x = plant.simulate_segments(start[None, :], np.clip(log.inputs, -limit, limit), log.t, [0], [len(log)])
    return Log(log.t, x[:, :3], log.inputs)


def test_a_correct_noisy_log_passes_the_residual_test_over_seeds(clean):
    """No FitWarning on correct logs (three noise seeds, with and without a known mass), and the
    test's numbers are there to read: residuals at the noise, autocorrelation inside its band."""
    for seed in range(3):
        ident, warned = _fit_warnings(_noisy(clean, seed=10 + seed), {**KNOWN, "mass": ROBOT.mass} if seed else KNOWN)
        assert not warned, [str(w.message) for w in warned]
        check = ident.check
        assert check["passed"] and check["causes"] == ()
        assert all(0.8 < r < 1.25 for r in check["residual_ratio"]), check["residual_ratio"]
        assert check["whiteness"].shape == (3, 5) and np.all(check["whiteness"] < check["band"])
        if seed:
            assert check["freed"]["mass"][0] < 25.0  # χ² of one degree of freedom
    # The equation-error yardstick is biased by design: its numbers are reported, not warned of.
    ident, warned = _fit_warnings(_noisy(clean, noise=5e-5), KNOWN, method="equation_error")
    assert not warned and not ident.check["passed"]


def test_a_wrong_wheel_distance_is_warned_of_and_named(clean):
    # Found by a hostile pass: a wheel distance 10 % off gave narrow intervals that exclude the
    # truth (the body inertia's), and no warning, although the heading's residuals were 2.4 times
    # its noise and strongly correlated.
    log, known = _noisy(clean), {**KNOWN, "wheel_distance": 0.22}
    ident, warned = _fit_warnings(log, known)
    assert _excludes_truth(ident), ident.table(ROBOT)  # what the warning is for
    assert len(warned) == 1
    message = str(warned[0].message)
    assert "does not explain the log" in message and "the known wheel_distance = 0.22 disagrees" in message
    assert ident.check["freed"]["wheel_distance"][1] == pytest.approx(0.2, rel=0.01)
    assert not ident.check["passed"] and ident.check["residual_ratio"][2] > 1.25
    with pytest.raises(omnismc.ParameterError, match="wheel_distance = 0.22 disagrees") as e:
        identify(log, known, strict=True)
    assert e.value.field == "known.wheel_distance"


def test_a_wrong_known_mass_is_named_though_the_residuals_look_white(clean):
    log, known = _noisy(clean), {**KNOWN, "mass": 15.0}
    ident, warned = _fit_warnings(log, known)
    assert _excludes_truth(ident), ident.table(ROBOT)
    assert len(warned) == 1 and "the known mass = 15 disagrees with the log" in str(warned[0].message)
    drop, value = ident.check["freed"]["mass"]
    assert drop > 25.0 and value == pytest.approx(ROBOT.mass, rel=0.05)
    with pytest.raises(omnismc.ParameterError, match="known mass") as e:
        identify(log, known, strict=True)
    assert e.value.field == "known.mass"


def test_commands_the_drive_clipped_are_warned_of_as_saturated(clean):
    limit = float(np.percentile(np.abs(clean.inputs), 80))
    log = _noisy(_clipped_drive(clean, limit))
    ident, warned = _fit_warnings(log, KNOWN)
    assert _excludes_truth(ident), ident.table(ROBOT)
    assert len(warned) == 1 and "saturated commands" in str(warned[0].message)
    with pytest.raises(omnismc.ParameterError, match="saturated commands") as e:
        identify(log, KNOWN, strict=True)
    assert e.value.field == "log.inputs"
    # Logged as the drive clipped them, the same commands are what the model expects: no warning.
    ident, warned = _fit_warnings(Log(log.t, log.pose, np.clip(log.inputs, -limit, limit)), KNOWN)
    assert not warned and not _excludes_truth(ident), ident.table(ROBOT)


def test_commands_logged_at_their_limit_are_named_on_a_failed_fit():
    from omnismc._identify_checks import _saturation

    u = np.zeros((400, 3))
    u[:, 0] = np.sin(np.arange(400) / 10.0)
    assert _saturation(u) is None
    u[:, 1] = np.clip(2 * np.sin(np.arange(400) / 10.0), -1.5, 1.5)
    assert "wheel 2's input sits at 1.5" in _saturation(u)


def test_a_noise_free_log_says_so_and_never_reports_a_zero_width_interval(clean):
    # Found by a hostile pass: a noise-free log gave intervals of a few 1e-8 that exclude the
    # truth (the mass's), with no warning.
    ident, warned = _fit_warnings(clean, KNOWN)
    assert len(warned) == 1 and "the log looks noise-free" in str(warned[0].message)
    assert ident.check["noise_free"]
    assert all(hi > lo for lo, hi in ident.interval.values())
    with pytest.raises(omnismc.ParameterError, match="noise-free") as e:
        identify(clean, KNOWN, strict=True)
    assert e.value.field == "log"
    # The integrator's own steps on the log's times: residuals of 1e-15 and intervals of zero
    # width at rounding level (0 or a few 1e-14 as numpy, scipy and the CPU round), refused
    # whatever strict says.
    plant = omnismc.Plant(ROBOT)
    start = np.concatenate([clean.pose[0, :2], [clean.heading[0]], np.zeros(3)])
    exact = plant.simulate_segments(start[None, :], clean.inputs, clean.t, [0], [len(clean)])
    with pytest.raises(omnismc.ParameterError, match="noise-free.*intervals of mass.* zero width") as e:
        identify(Log(clean.t, exact[:, :3], clean.inputs), KNOWN)
    assert e.value.field == "log"
    # On the deviations, not the intervals: a narrow level does not make the clean log's
    # deviations of ~3e-8 "zero width" (z·sd would be ~4e-13).
    with pytest.warns(omnismc.FitWarning, match="noise-free"):
        narrow = identify(clean, KNOWN, level=1e-5)
    assert all(hi > lo for lo, hi in narrow.interval.values())


def test_strict_is_checked():
    with pytest.raises(omnismc.ParameterError) as e:
        identify(Log(np.arange(100) * 0.005, np.zeros((100, 3)), np.ones((100, 3))), KNOWN, strict="yes")
    assert e.value.field == "strict"
