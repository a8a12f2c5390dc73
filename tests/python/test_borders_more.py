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


# P12 (D27, F18, H52): one seed range, stated one way, everywhere.

SEED_TEXT = "a whole number in [0, 2**63)"


@pytest.mark.parametrize("seed", [-1, 2**63, 2**64, True])
def test_p12_monte_carlo_tune_and_the_scenario_state_one_seed_range(seed: Any) -> None:
    calls = [lambda: omnismc.monte_carlo(scenario(), 2, seed=seed, progress=False), lambda: tune(seed=seed),
             lambda: omnismc.paper_scenario(seed=seed)]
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


# P18 (F19): cmaes with any documented seed.

def test_p18_cmaes_takes_a_seed_beyond_32_bits() -> None:
    r = tune(method="cmaes", seed=2**40)
    assert r.seed == 2**40 and r.method == "cmaes" and math.isfinite(r.train)
