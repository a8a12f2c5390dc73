"""Trust at every border (issue 22), the hostile tester's second round: B6, P12, P13, P16–P24,
P30. Each test failed before its fix."""

import math
import re
import warnings
from pathlib import Path
from typing import Any, List

import numpy as np
import pytest

import omnismc
from omnismc.__main__ import main
from omnismc.files import load_scenario

SPACE = {"surface.lambda": (5, 50)}


def scenario(controller: str = "smc") -> omnismc.Scenario:
    return omnismc.paper_scenario(controller, t_end=0.4, metrics={"steady_state_from": 0.2})


def tune(**kw: Any) -> omnismc.TuneResult:
    sc = kw.pop("scenario", None) or scenario()
    args: dict = dict(space=SPACE, n_plants=2, max_evaluations=10, popsize=5, progress=False)
    args.update(kw)
    return omnismc.tune(sc, **args)


def run_cli(capsys: pytest.CaptureFixture, *args: str) -> Any:
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


# B6 (F23): an executor's map that returns no score is refused, naming executor.


class Returns:
    def __init__(self, value: Any) -> None:
        self.value = value

    def map(self, fn: Any, xs: Any) -> List[Any]:
        return [self.value for _ in xs]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan"), True, np.bool_(True), "x", None])
def test_b6_an_executor_returning_no_score_is_refused(bad: Any) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        tune(executor=Returns(bad))
    assert e.value.field == "executor" and "not a score" in str(e.value), str(e.value)


def test_b6_an_executor_returning_finite_scores_still_tunes() -> None:
    r = tune(executor=Returns(0.5))
    assert r.history and all(math.isfinite(v) for _, v in r.history)


# P12 (D27, F18, H52): one seed range, stated one way, everywhere.

SEED_TEXT = "a whole number in [0, 2**63)"


@pytest.mark.parametrize("seed", [-1, 2**63, 2**64, True])
def test_p12_monte_carlo_tune_and_the_scenario_state_one_seed_range(seed: Any) -> None:
    calls = [
        lambda: omnismc.monte_carlo(scenario(), 2, seed=seed, progress=False),
        lambda: tune(seed=seed),
        lambda: omnismc.paper_scenario(seed=seed),
    ]
    for call in calls:
        with pytest.raises(omnismc.ParameterError) as e:
            call()
        assert e.value.field == "seed" and e.value.expected == SEED_TEXT, str(e.value)
        # The range as 2**63, never as 19 or 20 digits (the value shown is the caller's own).
        assert str(e.value) == f"invalid seed = {seed!r}: expected {SEED_TEXT}", str(e.value)


def test_p12_tune_takes_every_seed_monte_carlo_takes_and_the_runs_seeds_stay_distinct() -> None:
    top = 2**63 - 1
    mc = omnismc.monte_carlo(scenario(), 3, seed=top, progress=False)
    assert len(set(mc.seeds.tolist())) == 3 and all(0 <= s < 2**63 for s in mc.seeds.tolist())
    assert tune(seed=top).seed == top


def test_p12_the_file_tables_name_their_seed(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    sweep = tmp_path / "sweep.toml"
    sweep.write_text("t_end = 0.4\nseed = 3\n[sweep]\nn = 2\nseed = -1\n")
    code, _, err = run_cli(capsys, "sweep", str(sweep), "--quiet")
    assert code == 2 and err.strip() == f"error: invalid sweep.seed = -1: expected {SEED_TEXT}", err
    tuning = tmp_path / "tune.toml"
    tuning.write_text('t_end = 0.4\n[tune]\nseed = -1\nn_plants = 2\n[tune.space]\n"surface.lambda" = [5, 50]\n')
    code, _, err = run_cli(capsys, "tune", str(tuning), "--quiet")
    assert code == 2 and err.strip() == f"error: invalid tune.seed = -1: expected {SEED_TEXT}", err


# P13 (D35): a chunk that comes back as no list says what it came back as.


def test_p13_a_chunk_that_is_not_a_list_says_what_it_was() -> None:
    with pytest.raises(omnismc.SweepError, match=r"chunk 0 came back as 5 \(int\), not a list of 8 results"):
        omnismc.monte_carlo(scenario(), 20, chunk_size=8, map=lambda f, it: [5 for _ in it], progress=False)


# P16 (F6): the objective's own exception comes out of the search unchanged.


@pytest.mark.parametrize("method", ["differential_evolution", "cmaes"])
def test_p16_an_objective_that_raises_during_the_search_is_the_users_error(method: str) -> None:
    calls = [0]

    def objective(m: Any) -> float:
        calls[0] += 1
        if calls[0] > 1:
            raise ValueError("my objective broke") from KeyError("inner")
        return 1.0

    with pytest.raises(ValueError, match="my objective broke") as e:
        tune(objective=objective, method=method)
    assert type(e.value) is ValueError and isinstance(e.value.__cause__, KeyError)


# P17 (F12, F13): bounds that are not low < high, both finite, say so, naming the path.


@pytest.mark.parametrize("path", ["surface.lambda", "control_period"])
@pytest.mark.parametrize("bounds", [(50, 5), (5, math.nan), (5, math.inf), (5, 5)])
def test_p17_bad_bounds_say_low_below_high_both_finite(path: str, bounds: Any) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        tune(space={path: bounds})
    assert e.value.field == f"space.{path}" and "low < high" in str(e.value) and "finite" in str(e.value), str(e.value)


def test_p17_a_bad_axis_is_named() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        tune(space={"surface.eta": [(5, 60), (60, 5), (5, 60)]})
    assert e.value.field == "space.surface.eta[1]" and "low < high" in str(e.value), str(e.value)


# P18 (F19): cmaes with any documented seed.


def test_p18_cmaes_takes_a_seed_beyond_32_bits() -> None:
    r = tune(method="cmaes", seed=2**40)
    assert r.seed == 2**40 and r.method == "cmaes" and math.isfinite(r.train)


# P19 (F25, F27): bools are not numbers in tune.


@pytest.mark.parametrize("flag", [True, np.bool_(True)])
def test_p19_bools_are_refused_as_weights_and_time_limits(flag: Any) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        tune(penalties={"chattering": flag})
    assert e.value.field == "penalties.chattering"
    with pytest.raises(omnismc.ParameterError) as e:
        tune(time_limit=flag)
    assert e.value.field == "time_limit"


# P20 (F38): an unknown path's hint names only paths the scenario has.


def test_p20_the_hint_names_only_paths_of_this_scenario() -> None:
    sc = scenario("smc")
    with pytest.raises(omnismc.ParameterError) as e:
        tune(scenario=sc, space={"controller.asmc_rbf.learning_rate": (1, 10)})
    text = str(e.value)
    assert e.value.field == "space.controller.asmc_rbf.learning_rate"
    hint = text.split(" in space: ", 1)[1]
    assert "asmc_rbf" not in hint.replace("not 'asmc_rbf'", ""), hint
    fields = sc.to_dict()
    named = re.findall(r"\b[a-z_]+(?:\.[a-z_]+)+\b", hint)
    assert "surface.lambda" in named
    for path in named:
        d: Any = fields
        for key in path.split("."):
            assert isinstance(d, dict) and key in d, (path, hint)
            d = d[key]
    # On an ASMC-RBF scenario the same list holds its learning rate.
    with pytest.raises(omnismc.ParameterError, match=r"controller\.asmc_rbf\.learning_rate"):
        tune(scenario=scenario("asmc_rbf"), space={"controller.asmc_rbf.learning_rat": (1, 10)})


# P21 (G13, G19): no numpy warning from the environment's own checks.


def test_p21_the_env_leaks_no_numpy_overflow_warning() -> None:
    envs = pytest.importorskip("omnismc.envs")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for bound in (1e39, np.float64(1e300), 3.5e38):
            with pytest.raises(omnismc.ParameterError) as e:
                envs.OmniTrackEnv(max_input=bound)
            assert e.value.field == "max_input"
        env = envs.OmniTrackEnv()
        env.reset(seed=0)
        for sign in (1, -1):
            action = np.array([sign * np.longdouble("1e4000"), 0, 0], dtype=np.longdouble)
            _, _, _, _, info = env.step(action)
            assert info["u"][0] == sign * 300.0  # clipped, as documented


# P22 (H5, H20, H43, H57, M6): only what is echoed from the file is cut, never the message.

ALL_KEYS = '"pwm_resolution", "sensor_dropout"'


@pytest.mark.parametrize(
    "text",
    [
        "t_ned = 1\n",
        "t_end = 1.0\n[plot]\nx = 1\n",
        "junk = [" + ", ".join(["1.0"] * 3000) + "]\n",
        "k" * 3000 + " = 1\n",
    ],
)
def test_p22_an_unknown_key_lists_every_valid_key(text: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    f = tmp_path / "s.toml"
    f.write_text(text)
    for read in (lambda: omnismc.Scenario.from_toml(text), lambda: load_scenario(f)):
        with pytest.raises(omnismc.ParameterError) as e:
            read()
        assert str(e.value).endswith(ALL_KEYS), str(e.value)
        assert len(str(e.value)) < 1000  # a long key is what is cut
    code, _, err = run_cli(capsys, "run", str(f), "--quiet")
    assert code == 2 and err.strip().endswith(ALL_KEYS), err


def test_p22_the_hint_for_a_sweep_table_is_whole() -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.Scenario.from_toml("t_end = 1.0\n[sweep]\nn = 3\n")
    assert str(e.value).endswith("reads a whole scenario file (taking out its [sweep] and [tune] tables)"), str(e.value)


def test_p22_a_long_value_from_the_file_is_still_cut(tmp_path: Path) -> None:
    text = "t_end = [" + ", ".join(["1.0"] * 30000) + "]\n"
    f = tmp_path / "s.toml"
    f.write_text(text)
    for read in (lambda: omnismc.Scenario.from_toml(text), lambda: load_scenario(f)):
        with pytest.raises(omnismc.ParameterError) as e:
            read()
        assert str(e.value).startswith("invalid t_end = [1, 1") and str(e.value).endswith(": expected a number")
        assert "more characters" in str(e.value) and len(str(e.value)) < 400
        assert len(e.value.value) == 30000  # the attribute keeps it all


# P23 (H31, H44): a sweep whose metric is inf in every run.


def test_p23_an_all_inf_metric_prints_inf_without_a_numpy_warning(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    f = tmp_path / "s.toml"
    f.write_text("t_end = 0.2\n[sweep]\nn = 3\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code, out, _ = run_cli(capsys, "sweep", str(f), "--quiet")
    assert code == 0
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)], [str(w.message) for w in caught]
    row = next(line for line in out.split("\n") if line.strip().startswith("settling_time"))
    assert row.split()[1:] == ["inf", "inf", "inf"], row


# P24 (H40): one --t-end message, in the option's name.


@pytest.mark.parametrize(
    "command,value,shown", [("paper", "nan", "nan"), ("robustness", "1", "1"), ("firmware", "2.0", "2")]
)
def test_p24_every_command_says_the_same_about_t_end(
    command: str, value: str, shown: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    code, _, err = run_cli(capsys, command, "--t-end", value, "--out", str(tmp_path))
    assert code == 2
    assert err.strip() == (
        f"error: invalid --t-end = {shown}: expected more than the steady-state window's start (2 s)"
    ), err


# P30 (N14): robustness_study checks n itself, as the CLI does.


@pytest.mark.parametrize("n", [-1, 1.5, True])
def test_p30_robustness_study_refuses_a_negative_n(n: Any, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from omnismc.studies.robustness import robustness_study

    with pytest.raises(omnismc.ParameterError) as e:
        robustness_study(n=n, t_end=2.5, progress=False)
    assert e.value.field == "n" and e.value.expected == "a whole number >= 0"
    assert str(e.value) == f"invalid n = {n!r}: expected a whole number >= 0"
    code, _, err = run_cli(capsys, "robustness", "--n", "-1", "--out", str(tmp_path))
    assert code == 2 and err.strip() == "error: invalid --n = -1: expected a whole number >= 0"
