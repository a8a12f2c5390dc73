"""Results a user can use: named columns with units, DataFrames, figures, the CLI's outputs."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import omnismc

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


@pytest.fixture(scope="module")
def run() -> omnismc.SimResult:
    return omnismc.simulate(omnismc.paper_scenario("asmc_rbf", "noise", t_end=2.5))


def test_columns_labels_and_units(run: omnismc.SimResult) -> None:
    cols = run.columns
    want = [
        "x",
        "y",
        "phi",
        "vx",
        "vy",
        "omega",
        "x_ref",
        "y_ref",
        "phi_ref",
        "e_x",
        "e_y",
        "e_phi",
        "u1",
        "u2",
        "u3",
        "s_x",
        "s_y",
        "s_phi",
    ]
    assert isinstance(cols, tuple) and all(isinstance(c, str) for c in cols)
    assert all(c in cols for c in want) and "W0" in cols and "Z4" in cols and "f1" in cols
    assert run.state_labels == ("x", "y", "phi", "vx", "vy", "omega") and run.input_labels == ("u1", "u2", "u3")
    assert set(run.units) == {"t", *cols} and run.units["omega"] == "rad/s" and run.units["e_x"] == "m"
    # Each signal by name: a view of its array.
    np.testing.assert_array_equal(run["e_y"], run.error[:, 1])
    assert run["t"] is run.t and run["W0"].shape == run.t.shape
    with pytest.raises(KeyError, match="no signal 'nope'"):
        run["nope"]
    # The measured pose is the true one plus the noise (σ = 0.1 m).
    assert 0.05 < np.std(run.measured[:, 0] - run.state[:, 0]) < 0.2
    smc = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.1))
    assert "W0" not in smc.columns


def test_to_pandas(run: omnismc.SimResult) -> None:
    pd = pytest.importorskip("pandas")
    df = run.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "t" and len(df) == len(run.t)
    assert list(df.columns[:6]) == list(run.state_labels)
    assert df.attrs["units"]["x"] == "m"
    assert df["u2"].iloc[-1] == run.control[-1, 1]


def test_plot_returns_a_figure_and_leaves_the_backend_alone(run: omnismc.SimResult) -> None:
    matplotlib = pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    before = matplotlib.get_backend()
    fig = run.plot()
    # The path, |e| in m and in rad (log), the inputs, S in m/s and in rad/s.
    assert isinstance(fig, Figure) and len(fig.axes) == 6
    assert fig.axes[1].get_yscale() == "log" and fig.axes[2].get_yscale() == "log"
    assert matplotlib.get_backend() == before
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_metrics_to_dict(run: omnismc.SimResult) -> None:
    d = run.metrics.to_dict()
    assert d["steady_state_error"] == run.metrics.steady_state_error and len(d["rmse"]) == 3


def test_cli_version_csv_and_formats(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "omnismc", "--version"], capture_output=True, text=True)
    assert out.stdout.strip() == f"omnismc {omnismc.__version__}"
    csv = tmp_path / "trace.csv"
    subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(EXAMPLES / "smc_line_short.toml"), "--csv", str(csv), "--quiet"],
        check=True,
        capture_output=True,
    )
    units, header = csv.read_text().split("\n")[:2]
    assert header.split(",") == ["t", *omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.01)).columns]
    assert units.startswith("# units: t [s], x [m]") and "omega [rad/s]" in units and "u1 [N·m]" in units
    sweep = tmp_path / "sweep.csv"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "omnismc",
            "sweep",
            str(EXAMPLES / "robustness_sweep.toml"),
            "--n",
            "3",
            "--quiet",
            "--csv",
            str(sweep),
        ],
        check=True,
        capture_output=True,
    )
    rows = np.genfromtxt(sweep, delimiter=",", names=True, skip_header=1)
    assert len(rows) == 3 and "mass_factor" in rows.dtype.names and "steady_state_error" in rows.dtype.names
    assert np.all(np.abs(rows["mass_factor"] - 1) <= 0.3)
    paper = subprocess.run(
        [sys.executable, "-m", "omnismc", "paper", "--out", str(tmp_path / "f"), "--format", "svg"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert paper.returncode == 0 and "smc_no_model" in paper.stdout
    pytest.importorskip("matplotlib")
    assert len(list((tmp_path / "f").glob("fig*.svg"))) == 6
