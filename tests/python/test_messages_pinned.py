# ruff: noqa: E501  (the messages pinned are long lines, written whole)
"""The messages users get when an argument is refused, pinned word for word (field and text)
across the Python layer: the checks are written once (``omnismc._args``), and the rewrite that
put them there must not change what a user reads. A representative refusal of each kind in each
module; the core's own refusals are pinned in test_refusals_msg.py."""

from __future__ import annotations

import concurrent.futures
import sys
from typing import Any, Callable

import numpy as np
import pytest

import omnismc
from omnismc import ParameterError, Plant, files, identify, monte_carlo, paper_scenario, tune
from omnismc.logs import Log, write_rosbag, yaw_of
from omnismc.plotting import compare

#: A short run (its steady-state metrics NaN, which no refusal here is about).
pytestmark = pytest.mark.filterwarnings("ignore::omnismc.ShortRunWarning")
SCENARIO = paper_scenario("smc", t_end=0.05)
KNOWN = {"wheel_distance": 0.178, "wheel_radius": 0.0245, "drive_gain": 0.5}
SPACE = {"surface.lambda": (1.0, 20.0)}


def _word(metrics: Any) -> str:
    """An objective that returns no number."""
    return "good"


class _Short:
    """An executor whose map loses results."""

    def map(self, fn: Any, items: Any) -> Any:
        return []

    def __repr__(self) -> str:
        return "<short>"


class _Opaque:
    """An object that is no executor, with a repr that does not change from run to run."""

    def __repr__(self) -> str:
        return "<opaque>"


def _log() -> Log:
    t = np.arange(200) * 0.005
    return Log(t, np.c_[np.sin(t), np.cos(t), t], np.c_[np.sin(3 * t), np.cos(2 * t), np.sin(t)])


def _run() -> Any:
    return omnismc.simulate(SCENARIO)


def _plot_in(rows: int, cols: int) -> Any:
    """``SimResult.plot`` into the array of ``plt.subplots(rows, cols)``."""
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    return _run().plot(ax=Figure().subplots(rows, cols))


def _env(**kw: Any) -> Any:
    pytest.importorskip("gymnasium")
    from omnismc.envs import OmniTrackEnv

    return OmniTrackEnv(**kw)


def _plot(**kw: Any) -> Any:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    return _run().plot(**kw)


def _cli(*argv: str) -> Any:
    from omnismc.__main__ import _parser

    args = _parser().parse_args(list(argv))
    return args.func(args)


def _segments(**kw: Any) -> Any:
    t = np.arange(10) * 0.01
    args = dict(starts=np.zeros((2, 6)), inputs=np.ones((10, 3)), times=t, first=[0, 4], lengths=[10, 6])
    args.update(kw)
    return Plant().simulate_segments(**args)


PINNED = [
    pytest.param(
        lambda: _cli("run", "--quiet"),
        "file",
        "invalid file: expected a scenario file (TOML), or --controller NAME (one of omnismc.controller_names()) to run the paper's nominal scenario with that preset",
        id="cli_run_no_file",
    ),
    pytest.param(
        lambda: paper_scenario(
            {"sliding_mode": {"surface": {"terminal": {"beta": [1, 1, 1], "power": 1.5, "region": 1e-3}}}}
        ),
        "controller.sliding_mode.surface.terminal.power",
        "invalid controller.sliding_mode.surface.terminal.power = 1.5: expected a number in (0, 1)",
        id="family_terminal_power",
    ),
    pytest.param(
        lambda: paper_scenario("eso_smc", control_period=1e-2, dt=1e-3),
        "controller.sliding_mode.estimator.eso.bandwidth[0]",
        "invalid controller.sliding_mode.estimator.eso.bandwidth[0] = 200: expected a bandwidth below 1/control_period (the observer's Euler step alternates in sign at and beyond it, and diverges from 2/control_period)",
        id="family_eso_period",
    ),
    pytest.param(
        lambda: paper_scenario("super_twisting", surface={"eta": [30, 20, 20]}),
        "surface.eta[0]",
        "invalid surface.eta[0] = 30: expected Table 2's value, 20 (the default): the sliding_mode controller's surface and reaching law are controller.sliding_mode.surface and .reaching",
        id="family_scenario_surface",
    ),
    pytest.param(
        lambda: _env(scenario=3), "scenario", "invalid scenario = 3: expected an omnismc.Scenario", id="env_scenario"
    ),
    pytest.param(
        lambda: _env(render_mode="human"),
        "render_mode",
        "invalid render_mode = 'human': expected None or one of ['rgb_array']",
        id="env_render_mode",
    ),
    pytest.param(
        lambda: _env(residual_limit=-1.0),
        "residual_limit",
        "invalid residual_limit = -1.0: expected a finite number > 0",
        id="env_residual_limit",
    ),
    pytest.param(
        lambda: _env(lost=float("nan")), "lost", "invalid lost = nan: expected a number > 0 (inf: never)", id="env_lost"
    ),
    pytest.param(
        lambda: _env(lost="never"),
        "lost",
        "invalid lost = 'never': expected a number > 0 (inf: never)",
        id="env_lost_str",
    ),
    pytest.param(
        lambda: _env(max_input=1e39),
        "max_input",
        "invalid max_input = 1e+39: expected a number in (0, 3.40282e+38] that float32 holds (the action space's type)",
        id="env_max_input_f32",
    ),
    pytest.param(
        lambda: _env(residual="yes"),
        "residual",
        "invalid residual = 'yes': expected True or False",
        id="env_residual_flag",
    ),
    pytest.param(
        lambda: (lambda e: (e.reset(seed=0), e.step("abc")))(_env()),
        "action",
        "invalid action = an array of <U3 of shape (): expected 3 real numbers (the action space Box(-1.0, 1.0, (3,), float32))",
        id="env_action",
    ),
    pytest.param(
        lambda: (lambda e: (e.reset(seed=0), e.step("abc")))(_env(legacy=True)),
        "action",
        "invalid action = an array of <U3 of shape (): expected 3 real numbers (the action space Box(-300.0, 300.0, (3,), float32))",
        id="env_action_legacy",
    ),
    pytest.param(
        lambda: (lambda e: (e.reset(seed=0), e.step(np.array([np.nan, 0.5, 0.0]))))(_env()),
        "action",
        "invalid action = array([nan, 0.5, 0. ]): expected 3 numbers, not NaN (outside the action space they are clipped to it)",
        id="env_action_nan",
    ),
    pytest.param(
        lambda: identify(3, KNOWN),
        "log",
        "invalid log = int: expected an omnismc.logs.Log (read_csv, read_rosbag or Log(...))",
        id="identify_log",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, method="least_squares"),
        "method",
        "invalid method = 'least_squares': expected one of ['output_error', 'equation_error']",
        id="identify_method",
    ),
    pytest.param(
        lambda: identify(_log(), [1, 2]),
        "known",
        "invalid known = [1, 2]: expected a dict of known parameters",
        id="identify_known_type",
    ),
    pytest.param(
        lambda: identify(_log(), {**KNOWN, "weight": 1.0}),
        "known.weight",
        "unknown parameter 'weight' in known: expected one of ['mass', 'body_inertia', 'wheel_distance', 'drive_gain', 'wheel_friction', 'wheel_inertia', 'wheel_radius']",
        id="identify_known_unknown",
    ),
    pytest.param(
        lambda: identify(_log(), {"wheel_distance": 0.178}),
        "known.wheel_radius",
        "known needs ['wheel_radius', 'drive_gain']: the geometry and the drive gain must be known (scaling every inertia, the friction and the gain together leaves the motion unchanged)",
        id="identify_known_missing",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, validation=0.95),
        "validation",
        "invalid validation = 0.95: expected a fraction in [0, 0.9)",
        id="identify_validation",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, level=1.5),
        "level",
        "invalid level = 1.5: expected a probability in (0, 1), e.g. 0.95",
        id="identify_level",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, max_evaluations=5),
        "max_evaluations",
        "invalid max_evaluations = 5: expected a whole number >= 10",
        id="identify_max_evaluations",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, initial={"weight": 1.0}),
        "initial.weight",
        "unknown parameter 'weight' in initial: expected one of ['mass', 'body_inertia', 'wheel_friction', 'wheel_inertia']",
        id="identify_initial_unknown",
    ),
    pytest.param(
        lambda: identify(_log(), {**KNOWN, "mass": 1.9}, initial={"mass": 1.0}),
        "initial.mass",
        "initial.mass: mass is known (given in known), not estimated: no first guess is used; expected one of the estimated ['body_inertia', 'wheel_friction', 'wheel_inertia']",
        id="identify_initial_known",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, segment=0.01),
        "segment",
        "invalid segment = 0.01 s: 2 sample interval(s) at this log's 200 Hz; expected at least 3",
        id="identify_segment",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, strict="yes"),
        "strict",
        "invalid strict = 'yes': expected True or False",
        id="identify_strict",
    ),
    pytest.param(
        lambda: identify(_log(), KNOWN, horizon=0),
        "horizon",
        "invalid horizon = 0: expected a finite number > 0",
        id="identify_horizon",
    ),
    pytest.param(
        lambda: monte_carlo(3, 2), "scenario", "invalid scenario = 3: expected an omnismc.Scenario", id="mc_scenario"
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, executor=concurrent.futures.ThreadPoolExecutor(1), map=map),
        "map",
        "give executor or map, not both",
        id="mc_executor_and_map",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, executor=_Opaque()),
        "executor",
        "invalid executor = <opaque>: expected a concurrent.futures.Executor (with submit)",
        id="mc_executor",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, map=3),
        "map",
        "invalid map = 3: expected a callable map(fn, iterable)",
        id="mc_map",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, perturb=[0.1]),
        "perturb",
        "invalid perturb = [0.1]: expected a dict of spreads",
        id="mc_perturb_type",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, precision="fp16"),
        "precision",
        "invalid precision = 'fp16': expected one of ['exact', 'fast', 'f32', 'one_by_one']",
        id="mc_precision",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, perturb={"weight": 0.1}),
        "perturb.weight",
        "unknown perturb key 'weight': expected one of ['mass', 'body_inertia', 'wheel_distance', 'drive_gain', 'wheel_friction', 'wheel_inertia', 'wheel_radius', 'disturbance']",
        id="mc_perturb_key",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, perturb={"mass": 1.5}),
        "perturb.mass",
        "invalid perturb.mass = 1.5: a relative spread must be < 1",
        id="mc_perturb_spread",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, perturb={"mass": -0.1}),
        "perturb.mass",
        "invalid perturb.mass = -0.1: expected a finite number >= 0",
        id="mc_perturb_negative",
    ),
    pytest.param(
        lambda: monte_carlo(SCENARIO, 2, progress="no"),
        "progress",
        "invalid progress = 'no': expected True or False",
        id="mc_progress",
    ),
    pytest.param(
        lambda: tune(3, SPACE), "scenario", "invalid scenario = 3: expected an omnismc.Scenario", id="tune_scenario"
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, objective="fastest"),
        "objective",
        "invalid objective = 'fastest': expected one of ['p95_steady_state_error', 'max_steady_state_error', 'mean_iae'] or a callable",
        id="tune_objective",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, method="newton"),
        "method",
        "invalid method = 'newton': expected 'differential_evolution' or 'cmaes'",
        id="tune_method",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, time_limit=-1),
        "time_limit",
        "invalid time_limit = -1: expected seconds > 0",
        id="tune_time_limit",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, executor=_Opaque()),
        "executor",
        "invalid executor = <opaque>: expected a concurrent.futures.Executor",
        id="tune_executor",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, penalties={"speed": 1.0}),
        "penalties.speed",
        "invalid penalties['speed'] = 1.0: expected a metric name and a weight >= 0",
        id="tune_penalties",
    ),
    pytest.param(
        lambda: tune(SCENARIO, []),
        "space",
        "invalid space = []: expected a dict of field paths to (low, high)",
        id="tune_space_type",
    ),
    pytest.param(
        lambda: tune(SCENARIO, {"record_every": (1.0, 2.0)}),
        "space.record_every",
        "field 'record_every' sets the robot, the task or how the run is simulated or measured, not the controller: it cannot be tuned (fix it in the scenario)",
        id="tune_space_whole",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, progress=1),
        "progress",
        "invalid progress = 1: expected True or False",
        id="tune_progress",
    ),
    pytest.param(
        lambda: compare(_run()),
        "runs",
        "invalid runs: one SimResult: expected a sequence of them (compare([run]), or run.plot() for one)",
        id="compare_one",
    ),
    pytest.param(
        lambda: compare([]), "runs", "invalid runs: expected one or more omnismc.SimResult", id="compare_empty"
    ),
    pytest.param(
        lambda: (lambda r: compare([r, r], labels=["a"]))(_run()),
        "labels",
        "invalid labels: 1 labels for 2 runs",
        id="compare_labels",
    ),
    pytest.param(
        lambda: _plot(signals=["speed"]),
        "signals",
        "invalid signals entry 'speed': expected 'path', a group (pose, velocity, reference, measured, error, input, sliding, estimate, weights for an adaptive controller) or a column of SimResult.columns",
        id="plot_signals_entry",
    ),
    pytest.param(
        lambda: _plot(signals=[]),
        "signals",
        "signals is empty: expected 'path', groups or column names",
        id="plot_signals_empty",
    ),
    pytest.param(
        lambda: _run().animate("run.txt"),
        "path",
        "invalid path = 'run.txt': expected a .gif or .mp4 file",
        id="animate_suffix",
    ),
    pytest.param(
        lambda: omnismc.export_c(3),
        "scenario",
        "invalid scenario = 3: expected an omnismc.Scenario",
        id="export_scenario",
    ),
    pytest.param(
        lambda: omnismc.export.num(float("inf")), "", "cannot export inf: not a finite number", id="export_num"
    ),
    pytest.param(
        lambda: files.read_text("/nonexistent/scenario.toml"),
        "",
        "cannot read scenario file '/nonexistent/scenario.toml': No such file or directory",
        id="files_missing",
    ),
    pytest.param(
        lambda: files.read_text("/"),
        "",
        "cannot read scenario file '/': it is a folder, not a regular file",
        id="files_folder",
    ),
    pytest.param(lambda: files.check_sweep([1]), "sweep", "invalid sweep: expected a table", id="files_sweep"),
    pytest.param(
        lambda: files.known_keys("sweep", {"n": 1, "colour": 2}, ("n", "seed")),
        "sweep.colour",
        "unknown [sweep] key(s) ['colour']: expected ['n', 'seed']",
        id="files_known_keys",
    ),
    pytest.param(
        lambda: write_rosbag(3, "/tmp/pinned-bag"),
        "run",
        "invalid run = int: expected an omnismc.SimResult or an omnismc.logs.Log",
        id="bag_run",
    ),
    pytest.param(
        lambda: write_rosbag(_run(), "/"),
        "path",
        "cannot write the bag '/': it exists (a bag is never overwritten)",
        id="bag_exists",
    ),
    pytest.param(
        lambda: write_rosbag(_run(), "/tmp/pinned-bag-none", topics={"imu": "/imu"}),
        "topics.imu",
        "unknown topic key 'imu': expected one of ['odometry', 'reference', 'inputs', 'sliding', 'tf']",
        id="bag_topics",
    ),
    pytest.param(
        lambda: yaw_of(0.0, 0.0, 0.0, 0.0),
        "quaternion",
        "invalid quaternion: a zero or non-finite quaternion has no yaw",
        id="yaw_zero",
    ),
    pytest.param(
        lambda: omnismc.validate_paper(t_end=1.0),
        "t_end",
        "invalid t_end = 1.0: expected a run longer than the steady-state window's start (2 s), or no claim can be checked",
        id="paper_t_end",
    ),
    pytest.param(
        lambda: _cli("paper", "--t-end", "1"),
        "t_end",
        "invalid --t-end = 1: expected more than the steady-state window's start (2 s)",
        id="cli_t_end",
    ),
    pytest.param(
        lambda: _cli("robustness", "--n", "-1", "--t-end", "3"),
        "n",
        "invalid --n = -1: expected a whole number >= 0",
        id="cli_n",
    ),
    pytest.param(
        lambda: _segments(times=[0.0, 0.01, 0.01, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09]),
        "times[2]",
        "invalid times[2] = 0.01: expected a time after times[1] = 0.01 (strictly increasing)",
        id="segments_times",
    ),
    pytest.param(
        lambda: _segments(inputs=np.ones((9, 3))),
        "inputs",
        "invalid inputs = an array of shape [9, 3]: expected an array of shape (10, 3): one input per time",
        id="segments_inputs_shape",
    ),
    pytest.param(
        lambda: _segments(starts=np.array([[0.0] * 6, [0.0, 1.0, np.inf, 0.0, 0.0, 0.0]])),
        "starts[1][2]",
        "invalid starts[1][2] = inf: expected a finite number",
        id="segments_starts_finite",
    ),
    pytest.param(
        lambda: _segments(first=[0, 10]),
        "first[1]",
        "invalid first[1] = 10: expected a sample index in [0, 10)",
        id="segments_first",
    ),
    pytest.param(
        lambda: _segments(lengths=[10, 7]),
        "lengths[1]",
        "invalid lengths[1] = 7: expected a whole number in [1, 6] (the segment must end within the 10 samples)",
        id="segments_lengths",
    ),
    pytest.param(
        lambda: _segments(substeps=0),
        "substeps",
        "invalid substeps = 0: expected a whole number in [1, 10000]",
        id="segments_substeps",
    ),
    pytest.param(
        lambda: _segments(substeps=2.0),
        "substeps",
        "invalid substeps = 2.0: expected a whole number in [1, 10000], an integer, not a float",
        id="segments_substeps_float",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, objective=_word, n_plants=1, max_evaluations=10, progress=False),
        "objective",
        "invalid objective = _word: it returned 'good' (str), expected one real number (a score, lower is better)",
        id="tune_objective_returns",
    ),
    pytest.param(
        lambda: tune(
            SCENARIO, SPACE, executor=_Short(), objective=lambda m: 0.0, n_plants=1, max_evaluations=10, progress=False
        ),
        "executor",
        "invalid executor = <short>: its map returned 0 results for 10 candidates",
        id="tune_executor_count",
    ),
    pytest.param(
        lambda: tune(SCENARIO, SPACE, popsize=10**6),
        "popsize",
        "invalid popsize = 1000000: a generation of 1000000 candidates (1 parameters), more than 100000",
        id="tune_popsize",
    ),
    pytest.param(
        lambda: tune(SCENARIO, {"surface.lambda": (2.0, 1.0)}),
        "space.surface.lambda",
        "invalid space['surface.lambda'] = (2.0, 1.0): expected (low, high) with low < high, both finite, or 3 of them (one per axis)",
        id="tune_space_bounds",
    ),
    pytest.param(
        lambda: tune(SCENARIO, {"surface.lambda": (-10.0, 10.0)}),
        "space.surface.lambda[0]",
        "invalid space: at the low ends of its bounds the scenario is refused: invalid surface.lambda[0] = -10: expected a finite number > 0",
        id="tune_space_ends",
    ),
    pytest.param(
        lambda: _run().animate(speed=1e-6),
        "speed",
        "invalid speed = 1e-06: about 1.5e+06 frames at 30 frames/s, more than 20000; raise speed or lower fps",
        id="animate_frames",
    ),
    pytest.param(
        lambda: _cli("run", "s.toml", "--csv", "s.toml"),
        "csv",
        "invalid --csv = 's.toml': it is the scenario file itself, which it would overwrite",
        id="cli_output_is_input",
    ),
    pytest.param(
        lambda: _cli("run", "s.toml", "--csv", "o.gif", "--animate", "o.gif"),
        "animate",
        "invalid --animate = 'o.gif': --csv writes there too, and one would be lost",
        id="cli_two_outputs",
    ),
    pytest.param(
        lambda: _cli("run", "s.toml", "--speed", "2"),
        "speed",
        "--speed is the animation's: give --animate FILE.gif too",
        id="cli_speed_alone",
    ),
    pytest.param(
        lambda: _plot_in(2, 2),
        "ax",
        "invalid ax = 4 Axes (2 × 2): expected 6 Axes, one per panel (path, error in m, error in rad, input, sliding in m/s, sliding in rad/s); or one Axes, whose place they share",
        id="plot_axes_count",
    ),
    pytest.param(
        lambda: write_rosbag(_run(), "/nonexistent/folder/bag"),
        "path",
        "cannot write the bag '/nonexistent/folder/bag': No such file or directory",
        id="bag_no_folder",
    ),
    pytest.param(
        lambda: omnismc.compare(["smc", "pid"]),
        "controllers",
        "invalid controllers = ['smc', 'pid']: 'pid' is no controller preset: expected one of ['asmc_rbf', 'smc', 'smc_no_model', 'asmc_rbf_normalized', 'super_twisting', 'integral_smc', 'terminal_smc', 'nonsingular_terminal_smc', 'fast_terminal_smc', 'exponential_reaching_smc', 'power_rate_smc', 'eso_smc', 'adaptive_gain_smc']",
        id="compare_unknown_controller",
    ),
    pytest.param(
        lambda: omnismc.compare(["smc"], budget=0),
        "budget",
        "invalid budget = 0: expected a whole number in [1, 500001)",
        id="compare_budget_zero",
    ),
    pytest.param(
        lambda: omnismc.compare(["smc"], budget=10**9),
        "budget",
        "invalid budget = 1000000000: expected a whole number in [1, 500001)",
        id="compare_budget_beyond_a_generation_of_tune",
    ),
    pytest.param(
        lambda: omnismc.compare(["smc", "super_twisting"], budget=20),
        "budget",
        "invalid budget = 20: a generation of super_twisting is 24 candidates (2 a gain, 12 gains): expected a whole number >= 24",
        id="compare_budget_below_a_generation",
    ),
    pytest.param(
        lambda: omnismc.compare(["smc"], test_seed=0),
        "test_seed",
        "invalid test_seed = 0: it is seed's: the held-out plants would be the training plants",
        id="compare_test_seed_is_seed",
    ),
    pytest.param(
        lambda: _cli("compare", "--controllers", "smc,,eso_smc"),
        "controllers",
        "invalid controllers = ['smc', '', 'eso_smc']: '' is no controller preset: expected one of ['asmc_rbf', 'smc', 'smc_no_model', 'asmc_rbf_normalized', 'super_twisting', 'integral_smc', 'terminal_smc', 'nonsingular_terminal_smc', 'fast_terminal_smc', 'exponential_reaching_smc', 'power_rate_smc', 'eso_smc', 'adaptive_gain_smc']",
        id="cli_compare_unknown_controller",
    ),
]


@pytest.mark.parametrize("call, field, message", PINNED)
def test_the_message_is_the_one_users_get(call: Callable[[], Any], field: str, message: str) -> None:
    with pytest.raises(ParameterError) as e:
        call()
    assert (e.value.field, str(e.value)) == (field, message)


def test_enough_refusals_are_pinned() -> None:
    assert len(PINNED) >= 40


@pytest.mark.parametrize(
    "call, value",
    [
        (lambda: identify(3, KNOWN), "3"),
        (lambda: identify(_log(), [1, 2]), "[1, 2]"),
        (lambda: omnismc.export_c(3), "3"),
        (lambda: write_rosbag(3, "/tmp/pinned-bag"), "3"),
    ],
)
def test_an_object_of_the_wrong_type_is_kept_as_its_repr(call: Callable[[], Any], value: str) -> None:
    """The error's value is the object's repr (cut at 80 characters), not the object: the error
    pickles whatever was passed."""
    with pytest.raises(ParameterError) as e:
        call()
    assert e.value.value == value


#: What a missing optional dependency says (omnismc._extras): the package's own pip command, and the extra as a
#: source checkout installs it. omnismc is not on PyPI, so never the requirement 'omnismc[...]'.
MISSING_EXTRA_PINNED = [
    pytest.param(
        ("matplotlib",),
        lambda: _run().plot(),
        "SimResult.plot() needs matplotlib, which is not installed: pip install matplotlib (or, in a source checkout of omnismc, pip install '.[plot]')",
        id="plot",
    ),
    pytest.param(
        ("pandas",),
        lambda: _run().to_pandas(),
        "SimResult.to_pandas() needs pandas, which is not installed: pip install pandas (or, in a source checkout of omnismc, pip install '.[pandas]')",
        id="pandas",
    ),
    pytest.param(
        ("cmaes",),
        lambda: tune(SCENARIO, SPACE, method="cmaes", max_evaluations=2),
        "tune(method='cmaes') (cmaes) needs cmaes, which is not installed: pip install cmaes (or, in a source checkout of omnismc, pip install '.[tune]')",
        id="tune",
    ),
    pytest.param(
        ("rosbags", "rosbags.rosbag2", "rosbags.typesys"),
        lambda: write_rosbag(_run(), "/tmp/pinned-missing-bag"),
        "reading or writing a ROS 2 bag needs rosbags, which is not installed: pip install rosbags (or, in a source checkout of omnismc, pip install '.[ros]')",
        id="ros",
    ),
]


@pytest.mark.parametrize("modules, call, message", MISSING_EXTRA_PINNED)
def test_a_missing_extra_names_the_pip_commands_that_work(
    monkeypatch: pytest.MonkeyPatch, modules: Any, call: Callable[[], Any], message: str
) -> None:
    for m in modules:
        monkeypatch.setitem(sys.modules, m, None)  # as if not installed
    with pytest.raises(omnismc.MissingExtraError) as e:
        call()
    assert str(e.value) == message
