"""Optional dependencies: each missing one is an ImportError that names the extra to install and
its pip command, through one helper; the [all] extra holds them all."""

import importlib
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc import _extras
from omnismc._extras import MissingExtraError

ROOT = Path(__file__).resolve().parents[2]
QUICK = dict(t_end=0.3, metrics={"steady_state_from": 0.1})


def _missing(monkeypatch: pytest.MonkeyPatch, *modules: str) -> None:
    """Makes ``modules`` unimportable (as if not installed): ``import m`` raises ImportError."""
    for m in modules:
        monkeypatch.setitem(sys.modules, m, None)


def _says(e: pytest.ExceptionInfo, extra: str, module: str) -> None:
    assert isinstance(e.value, ImportError) and isinstance(e.value, MissingExtraError)
    assert e.value.extra == extra and e.value.name == module
    package = _extras.PACKAGES.get(module, module)
    assert e.value.command == f"pip install {package}" and e.value.command in str(e.value)
    # omnismc is not on PyPI: the extra is installed from a source checkout, never as 'omnismc[...]'.
    assert e.value.checkout_command == f"pip install '.[{extra}]'" and e.value.checkout_command in str(e.value)
    assert module in str(e.value) and "omnismc[" not in str(e.value)


@pytest.fixture(scope="module")
def run() -> omnismc.SimResult:
    return omnismc.simulate(omnismc.paper_scenario("smc", **QUICK))


def test_the_helper() -> None:
    assert _extras.require("plot", "numpy") is sys.modules["numpy"]
    with pytest.raises(MissingExtraError) as e:
        _extras.require("plot", "no_such_module_xyz", "a feature")
    _says(e, "plot", "no_such_module_xyz")
    assert str(e.value).startswith("a feature needs no_such_module_xyz, which is not installed")
    assert isinstance(e.value.__cause__, ImportError)
    with pytest.raises(ValueError, match="unknown extra"):
        _extras.require("nope", "numpy")
    assert omnismc.MissingExtraError is MissingExtraError


def test_figures_and_animations_name_the_plot_extra(monkeypatch: pytest.MonkeyPatch, run: omnismc.SimResult) -> None:
    pytest.importorskip("matplotlib")
    from omnismc import drawing, plotting

    _missing(monkeypatch, "matplotlib")
    for call in (
        run.plot,
        lambda: plotting.compare([run, run]),
        run.animate,
        lambda: plotting.plot_path({"smc": run}),
        lambda: drawing.FrameRenderer(run.reference, 0.178, 0.0245),
    ):
        with pytest.raises(MissingExtraError) as e:
            call()
        _says(e, "plot", "matplotlib")


def test_tables_name_the_pandas_extra(monkeypatch: pytest.MonkeyPatch, run: omnismc.SimResult) -> None:
    mc = omnismc.monte_carlo(omnismc.paper_scenario("smc", **QUICK), 2, progress=False)
    tuned = omnismc.tuning.TuneResult(
        best=run.scenario, settings={}, train=0.0, test=0.0, baseline_train=0.0, baseline_test=0.0
    )
    one = {k: np.zeros(2) for k in ("steady_state_error", "settling_time", "chattering", "effort")}
    benchmark = omnismc.CompareResult(
        controllers=["smc"],
        scenarios=["nominal"],
        samples={"smc": {"nominal": {**one, "diverged": np.zeros(2, dtype=bool)}}},
        seconds_per_run={"smc": {"nominal": 1e-3}},
        tunings={"smc": tuned},
        kept_preset={"smc": False},
    )
    _missing(monkeypatch, "pandas")
    for call, feature in (
        (run.to_pandas, "SimResult.to_pandas()"),
        (mc.to_pandas, "MonteCarloResult.to_pandas()"),
        (tuned.to_pandas, "TuneResult.to_pandas()"),
        (benchmark.to_pandas, "CompareResult.to_pandas()"),
    ):
        with pytest.raises(MissingExtraError) as e:
            call()
        _says(e, "pandas", "pandas")
        assert str(e.value).startswith(feature)


@pytest.mark.parametrize("method, module", [("differential_evolution", "scipy"), ("cmaes", "cmaes")])
def test_tune_names_the_tune_extra_before_it_runs(monkeypatch: pytest.MonkeyPatch, method: str, module: str) -> None:
    _missing(monkeypatch, module)
    calls = []
    monkeypatch.setattr(omnismc.tuning, "_valid_draws", lambda *a: calls.append(a) or [])
    with pytest.raises(MissingExtraError) as e:
        omnismc.tune(
            omnismc.paper_scenario("smc", **QUICK), {"surface.lambda": (5, 100)}, method=method, progress=False
        )
    _says(e, "tune", module)
    assert calls == []  # said before any plant is drawn or run


def test_compare_names_the_tune_extra_before_it_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    import omnismc.benchmark as benchmark

    _missing(monkeypatch, "scipy")
    monkeypatch.setattr(benchmark, "_score", lambda *a: pytest.fail("a held-out batch ran"))
    with pytest.raises(MissingExtraError) as e:
        omnismc.compare(["smc"], budget=12, n_train=1, n_test=1, n_monte_carlo=0, t_end=2.5, progress=False)
    _says(e, "tune", "scipy")


def test_the_environment_names_the_gym_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    _missing(monkeypatch, "gymnasium")
    monkeypatch.delitem(sys.modules, "omnismc.envs", raising=False)
    with pytest.raises(MissingExtraError) as e:
        importlib.import_module("omnismc.envs")
    _says(e, "gym", "gymnasium")
    assert "omnismc.envs needs gymnasium" in str(e.value)


def test_interop_names_the_control_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from omnismc.interop import control_system

    _missing(monkeypatch, "control")
    with pytest.raises(MissingExtraError) as e:
        control_system()
    _says(e, "control", "control")


def test_a_progress_bar_without_tqdm_says_once_which_extra_brings_it(monkeypatch: pytest.MonkeyPatch) -> None:
    _missing(monkeypatch, "tqdm")
    monkeypatch.setattr(_extras, "_told", set())
    sc = omnismc.paper_scenario("smc", **QUICK)
    with pytest.warns(
        _extras.ExtraWarning, match=r"the progress bar skipped: .*pip install tqdm .*pip install '\.\[progress\]'"
    ) as w:
        mc = omnismc.monte_carlo(sc, 16, chunk_size=8, progress=True)  # two chunks: a bar, if it could
    assert len(w) == 1 and w[0].filename == __file__  # at the user's line
    assert not mc.diverged.any()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        omnismc.monte_carlo(sc, 16, chunk_size=8, progress=True)  # said once


def test_the_cli_says_which_extra_its_figures_need(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture, tmp_path: Path
) -> None:
    from omnismc.__main__ import main
    from omnismc._cli.common import _has_matplotlib

    _missing(monkeypatch, "matplotlib")
    assert not _has_matplotlib()
    out = capsys.readouterr().out
    assert "pip install matplotlib" in out and "pip install '.[plot]'" in out and "omnismc[" not in out
    f = tmp_path / "s.toml"
    f.write_text("controller = 'smc'\nt_end = 0.1\n")
    assert main(["run", str(f), "--animate", str(tmp_path / "a.gif"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --animate needs matplotlib") and "pip install matplotlib" in err


def test_the_all_extra_holds_every_other_extra() -> None:
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        tomllib = pytest.importorskip("tomli")
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    # Each extra the helper names is one of pyproject.toml's, and [all] holds every runtime one.
    assert set(_extras.EXTRAS) <= set(extras)
    runtime = set(extras) - {"all", "test", "bench", "docs"}
    assert {r for e in runtime for r in extras[e]} == set(extras["all"])


def test_bags_name_the_ros_extra(monkeypatch: pytest.MonkeyPatch, run: omnismc.SimResult, tmp_path: Path) -> None:
    from omnismc import logs

    _missing(monkeypatch, "rosbags", "rosbags.rosbag2", "rosbags.typesys")
    for call in (lambda: logs.read_rosbag(tmp_path / "bag"), lambda: logs.write_rosbag(run, tmp_path / "out")):
        with pytest.raises(MissingExtraError) as e:
            call()
        _says(e, "ros", "rosbags")
        assert str(e.value).startswith("reading or writing a ROS 2 bag needs rosbags")
    assert not (tmp_path / "out").exists()


def test_identify_names_the_tune_extra_before_it_reads_the_log(monkeypatch: pytest.MonkeyPatch) -> None:
    _missing(monkeypatch, "scipy", "scipy.optimize")
    with pytest.raises(MissingExtraError) as e:
        omnismc.identify(None, {})  # the missing scipy is said first, whatever the arguments
    _says(e, "tune", "scipy")
    assert str(e.value).startswith("omnismc.identify needs scipy")


def test_no_text_tells_users_to_pip_install_omnismc_with_an_extra() -> None:
    """omnismc is not on PyPI: the requirement 'omnismc[plot]' fails (or installs whatever someone registered under
    that name). The package's messages and docstrings, the examples, the notebook and the docs name the package
    itself or the extra from a source checkout (`pip install '.[plot]'`)."""
    wrong = re.compile(r"pip install ['\"]?omnismc\[")
    texts = [ROOT / "README.md"]
    for pattern in ("python/**/*.py", "examples/**/*.py", "examples/**/*.ipynb", "docs/**/*.md", "tests/**/*.py"):
        texts += ROOT.glob(pattern)
    found = [
        f"{p.relative_to(ROOT)}:{n}"
        for p in texts
        for n, line in enumerate(p.read_text().splitlines(), 1)
        if wrong.search(line)
    ]
    assert len(texts) > 50 and found == []
