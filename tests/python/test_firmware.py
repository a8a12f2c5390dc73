"""Software in the loop from Python: the scenario fields, their validation, lost samples held,
the firmware study's claims and its command line."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.studies import firmware_study

FIRMWARE = dict(control_period=1e-3, compute_delay=1e-3, encoder_resolution=4096, heading_wrap=True)


def test_fields_round_trip_and_default_to_the_ideal_loop() -> None:
    sc = omnismc.paper_scenario("smc", **FIRMWARE, sensor_dropout=0.05, input_limit=300.0, pwm_resolution=1000)
    d = sc.to_dict()
    for k in ("compute_delay", "encoder_resolution", "heading_wrap", "sensor_dropout", "pwm_resolution"):
        assert d[k] == {**FIRMWARE, "sensor_dropout": 0.05, "pwm_resolution": 1000}[k]
    assert omnismc.Scenario.from_dict(d) == sc
    assert omnismc.Scenario.from_toml(sc.to_toml()) == sc
    plain = omnismc.paper_scenario("smc").to_dict()
    assert plain["compute_delay"] is None and plain["heading_wrap"] is False


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(compute_delay=1.5e-4), "compute_delay"),
        (dict(control_period=1e-3, compute_delay=2e-3), "compute_delay"),
        (dict(pwm_resolution=100), "pwm_resolution"),
        (dict(sensor_dropout=1.0), "sensor_dropout"),
        (dict(encoder_resolution=0), "encoder_resolution"),
        (dict(encoder_resolution=4096.5), "encoder_resolution"),
        (dict(encoder_bandwidth=500.0), "encoder_bandwidth"),
        (dict(heading_wrap="yes"), "heading_wrap"),
    ],
)
def test_bad_values_name_their_field(kw: dict, field: str) -> None:
    with pytest.raises(omnismc.ParameterError) as e:
        omnismc.paper_scenario("smc", **kw)
    assert e.value.field == field, str(e.value)
    assert isinstance(e.value, ValueError)


def test_lost_samples_hold_the_output_and_never_give_nan() -> None:
    r = omnismc.simulate(
        omnismc.paper_scenario("asmc_rbf_normalized", **FIRMWARE, sensor_dropout=0.1, seed=7, record_every=1)
    )
    lost = np.isnan(r.measured[::10, 0])
    assert 0.05 < lost.mean() < 0.15
    assert np.isfinite(r.control).all() and np.isfinite(r.state).all()
    # A lost sample holds the previous output: with the 1 ms delay, the input applied from the
    # lost sample on stays in force for one more period.
    for k in np.flatnonzero(lost)[:20] * 10:
        assert (r.control[k + 10] == r.control[k]).all()
        assert (r.control[k + 9] == r.control[k]).all()
    assert r.metrics.steady_state_error < 2e-3


def test_firmware_study_claims_hold(tmp_path: Path) -> None:
    report = firmware_study(t_end=3.0, controllers=["smc", "asmc_rbf_normalized"])
    assert report.passed, report.table()
    # The observer's lag shows: a slow observer costs tracking, as a coarse encoder does.
    bw = next(s for s in report.sweeps if s.field == "encoder_bandwidth")
    assert bw.position["smc"][0] > 2 * bw.position["smc"][3]
    res = next(s for s in report.sweeps if s.field == "encoder_resolution")
    assert res.position["smc"][0] > 2 * res.position["smc"][2]
    pytest.importorskip("matplotlib")
    from omnismc.plotting import write_firmware_figure

    assert [p.name for p in write_firmware_figure(report, tmp_path, "svg")] == ["firmware_sil.svg"]


def test_cli_firmware(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "omnismc", "firmware", "--t-end", "2.5", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "[ok] smc at the firmware operating point" in out.stdout
