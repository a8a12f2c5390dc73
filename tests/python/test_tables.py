"""Results as tables: to_pandas() of every result type, signals by name, and CSV files that read
back into pandas with the same names and values."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import omnismc

pd = pytest.importorskip("pandas")

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
QUICK = dict(t_end=0.6, metrics={"steady_state_from": 0.3})


def test_a_runs_columns_are_names_and_its_arrays_are_reached_by_name() -> None:
    r = omnismc.simulate(omnismc.paper_scenario("asmc_rbf", **QUICK))
    assert r.columns[:6] == r.state_labels and r.columns[-1] == "Z4" and len(r.columns) == 24 + 15
    df = r.to_pandas()
    assert tuple(df.columns) == r.columns and df.index.name == "t"
    for name in r.columns:
        np.testing.assert_array_equal(df[name].to_numpy(), r[name])
    np.testing.assert_array_equal(df.index.to_numpy(), r["t"])
    assert df.attrs["units"] == r.units


def test_a_sweep_to_pandas_has_a_row_per_run() -> None:
    mc = omnismc.monte_carlo(
        omnismc.paper_scenario("smc", **QUICK), 5, perturb={"mass": 0.2, "disturbance": 0.5}, seed=4, progress=False
    )
    df = mc.to_pandas()
    assert len(df) == 5 and df.index.name == "run" and list(df.index) == [0, 1, 2, 3, 4]
    assert list(df.columns[:5]) == ["seed", "diverged", "completed", "mass_factor", "offset_x"]
    assert list(df.columns) == list(mc.to_dict())
    np.testing.assert_array_equal(df["seed"].to_numpy(), mc.seeds)
    np.testing.assert_array_equal(df["mass_factor"].to_numpy(), mc.factors["mass"])
    np.testing.assert_array_equal(df["offset_phi"].to_numpy(), mc.disturbance[:, 2])
    np.testing.assert_array_equal(df["steady_state_error"].to_numpy(), mc.metrics["steady_state_error"])
    np.testing.assert_array_equal(df["iae_y"].to_numpy(), mc.metrics["iae"][:, 1])
    assert df["diverged"].dtype == bool and not df["diverged"].any() and df["completed"].all()
    # Every metric is a column (per-axis ones three), each with its unit.
    metrics = omnismc.Metrics.__dataclass_fields__
    per_axis = [k for k in metrics if mc.metrics[k].ndim == 2]
    assert len(df.columns) == 3 + 1 + 3 + len(metrics) + 2 * len(per_axis)
    units = df.attrs["units"]
    assert units["steady_state_error"] == "m" and units["iae_phi"] == "rad·s" and units["mass_factor"] == "1"
    assert set(df.columns) <= set(units)
    # Run 3 again from its row: the same metrics.
    row = df.loc[3]
    sc = omnismc.paper_scenario("smc", **QUICK).replace(
        plant_params={"mass": omnismc.paper_scenario().plant_params["mass"] * row["mass_factor"]},
        seed=int(row["seed"]),
        disturbance={"sinusoid": {"offset": [row["offset_x"], row["offset_y"], row["offset_phi"]]}},
    )
    assert omnismc.simulate_metrics(sc).steady_state_error == row["steady_state_error"]


def test_a_tuning_to_pandas_per_generation_is_its_search_history() -> None:
    r = omnismc.tune(
        omnismc.paper_scenario("smc", **QUICK),
        {"surface.lambda": (5, 100), "surface.eta": [(5, 60)] * 3},
        {"mass": 0.2},
        n_plants=2,
        max_evaluations=80,
        popsize=5,
        progress=False,
    )
    df = r.to_pandas(per="generation")  # the table to_pandas() gave before it went per candidate
    assert df.index.name == "generation" and list(df.index) == list(range(1, len(r.history) + 1))
    assert r.parameters == ["surface.lambda", "surface.eta[0]", "surface.eta[1]", "surface.eta[2]"]
    assert list(df.columns) == ["evaluations", "best", *r.parameters]
    assert [tuple(x) for x in df[["evaluations", "best"]].itertuples(index=False)] == r.history
    assert (np.diff(df["best"]) <= 0).all()  # the best so far
    # The last generation's best is the tuned scenario's.
    last = df.iloc[-1]
    assert [last["surface.lambda"]] * 3 == r.settings["surface.lambda"] and last["best"] == r.train
    assert [last[f"surface.eta[{i}]"] for i in range(3)] == r.settings["surface.eta"]


def test_the_run_csv_reads_back_into_pandas_with_the_same_names_and_values(tmp_path: Path) -> None:
    f = EXAMPLES / "smc_line_short.toml"
    out = tmp_path / "trace.csv"
    run = subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(f), "--csv", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    from omnismc.files import load_scenario

    want = omnismc.simulate(load_scenario(f)[0]).to_pandas()
    back = pd.read_csv(out, comment="#", index_col="t")
    pd.testing.assert_frame_equal(back, want, check_exact=True)
    units, header, first = out.read_text().split("\n")[:3]
    assert header == ",".join(["t", *want.columns])
    # The units line names each column with its unit; pandas skips it.
    named = {"t": "s", **{n: want.attrs["units"][n] for n in want.columns}}
    assert units == "# units: " + ", ".join(f"{n} [{u}]" for n, u in named.items())
    # Numbers in their shortest round-trip text (Python's repr), not %.18e.
    assert all(field == repr(float(field)) for field in first.split(","))
    import io

    old = io.StringIO()  # the former format
    np.savetxt(old, np.column_stack([want.index, want.to_numpy()]), delimiter=",")
    assert out.stat().st_size < 0.8 * len(old.getvalue())


def test_the_sweep_csv_reads_back_as_to_pandas(tmp_path: Path) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(
        "controller = 'smc'\nt_end = 0.6\n[metrics]\nsteady_state_from = 0.3\n"
        "[sweep]\nn = 4\nseed = 2\nperturb = { mass = 0.2, disturbance = 0.1 }\n"
    )
    out = tmp_path / "runs.csv"
    run = subprocess.run(
        [sys.executable, "-m", "omnismc", "sweep", str(f), "--csv", str(out), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    want = omnismc.monte_carlo(
        omnismc.paper_scenario("smc", **QUICK), 4, perturb={"mass": 0.2, "disturbance": 0.1}, seed=2, progress=False
    ).to_pandas()
    back = pd.read_csv(out, comment="#", index_col="run")
    assert list(back.columns) == list(want.columns)
    # The same values; the seeds read back as int64 (they are < 2**63), the counts as integers.
    pd.testing.assert_frame_equal(back, want, check_exact=True, check_dtype=False)
    assert back["diverged"].dtype == bool and back["seed"].dtype == np.int64


def test_short_runs_warn_at_the_users_line(tmp_path: Path) -> None:
    short = omnismc.paper_scenario("smc", t_end=0.1)  # the window starts at 2 s
    calls = [
        lambda: omnismc.simulate(short),
        lambda: omnismc.simulate_metrics(short),
        lambda: omnismc.simulate_batch(
            [omnismc.paper_scenario("smc", t_end=0.1, metrics={"steady_state_from": 0.0}), short]
        ),
        lambda: omnismc.monte_carlo(short, 2, perturb={"mass": 0.1}, progress=False),
    ]
    for call in calls:
        with pytest.warns(omnismc.ShortRunWarning) as caught:
            call()
        assert len(caught) == 1
        w = caught[0]
        assert w.filename == __file__ and w.lineno == call.__code__.co_firstlineno, (w.filename, w.lineno)
        assert "t_end = 0.1 s" in str(w.message) and "steady_state_from = 2 s" in str(w.message)
    with pytest.warns(omnismc.ShortRunWarning, match="1 of 2 scenarios \\(the first: scenario 1\\)"):
        calls[2]()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Reaching the window (its first instant included) does not warn.
        omnismc.simulate_metrics(omnismc.paper_scenario("smc", t_end=0.2, metrics={"steady_state_from": 0.2}))
        omnismc.monte_carlo(omnismc.paper_scenario("smc", **QUICK), 2, progress=False)
    f = tmp_path / "short.toml"
    f.write_text("controller = 'smc'\nt_end = 0.1\n")
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(f), "--quiet"], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0 and out.stderr == ""
    assert "note: t_end = 0.1 s ends before the steady-state window" in out.stdout
