"""The wheels' input named as the paper's model defines it (issue 36): its eq. (12), ``I_w ẇ + c w
= k u − r D``, calls ``u`` the driving input torque (N·m) and ``k`` a gain factor; every table,
figure and file says N·m where it said "drive input", and files that said "drive input" still
read."""

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import omnismc
from omnismc.logs import UNITS, Log, read_csv

pytestmark = pytest.mark.filterwarnings("ignore::omnismc.ShortRunWarning")


@pytest.fixture(scope="module")
def run() -> omnismc.SimResult:
    return omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.2))


def test_the_input_is_a_torque_in_newton_metres(run: Any) -> None:
    assert [run.units[u] for u in ("u1", "u2", "u3")] == ["N·m"] * 3
    assert [UNITS[u] for u in ("u1", "u2", "u3")] == ["N·m"] * 3
    m = run.metrics.units
    assert (m["max_control"], m["control_energy"], m["chattering"]) == ("N·m", "N²·m²·s", "N·m/s")
    assert not any("drive input" in str(v) for v in [*run.units.values(), *m.values()])


def test_the_figures_label_it(run: Any) -> None:
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt

    fig = run.plot(["input"])
    assert fig.axes[0].get_ylabel() == "wheel input torque u (N·m)"
    plt.close("all")


def test_a_log_written_before_with_drive_input_still_reads(run: Any, tmp_path: Path) -> None:
    old = tmp_path / "old.csv"
    old.write_text(
        "# units: t [s], x [m], y [m], phi [rad], u1 [drive input], u2 [drive input], u3 [drive input]\n"
        "t,x,y,phi,u1,u2,u3\n0,0,0,0,1,2,3\n0.01,0,0,0,4,5,6\n"
    )
    log = read_csv(old)
    np.testing.assert_array_equal(log.inputs, [[1, 2, 3], [4, 5, 6]])
    new = tmp_path / "new.csv"
    Log.from_result(run).to_csv(new)
    assert "u1 [N·m]" in new.read_text().splitlines()[0]
    np.testing.assert_allclose(read_csv(new).inputs, Log.from_result(run).inputs)
