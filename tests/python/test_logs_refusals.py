"""Robot logs: what a hostile pass found wrong, refused before any work or read right (masked
arrays, counts beyond a float's or int64's range, duplicate columns, a BOM, '_' in numbers,
arguments of the wrong kind, wheel-speed shapes, files larger than the memory left)."""

import numpy as np
import pytest

import omnismc
from omnismc.logs import Log, wheel_speeds


def _arrays(n=10):
    t = np.arange(n) * 0.1
    return t, np.zeros((n, 3)), np.zeros((n, 3))


# ----- Log(...) ---------------------------------------------------------------------------------


def test_counts_beyond_a_floats_or_int64s_range_are_refused_with_their_row():
    t, pose, u = _arrays()
    counts = np.zeros((10, 3))
    counts[6, 2] = 2e19  # was stored as -9223372036854775808 with numpy's cast warning only
    with pytest.raises(omnismc.ParameterError, match=r"c3 at row 6 .* is 2e\+19") as e:
        Log(t, pose, u, encoder_counts=counts, counts_per_rev=4096)
    assert e.value.field == "c3[6]"
    counts[6, 2] = 2.0**53 + 2  # whole, but past what a float holds exactly
    with pytest.raises(omnismc.ParameterError, match=r"2\*\*53") as e:
        Log(t, pose, u, encoder_counts=counts, counts_per_rev=4096)
    assert e.value.field == "c3[6]"
    counts[6, 2] = 2.0**53  # the edge itself is exact
    assert Log(t, pose, u, encoder_counts=counts, counts_per_rev=4096).encoder_counts[6, 2] == 2**53
    counts[3, 1] = np.nan
    with pytest.raises(omnismc.ParameterError, match="finite") as e:
        Log(t, pose, u, encoder_counts=counts, counts_per_rev=4096)
    assert e.value.field == "c2[3]"
    # Integers are kept exact (they went through a float: 2**62 + 1 became 2**62).
    exact = np.zeros((10, 3), dtype=np.int64)
    exact[4, 0] = 2**62 + 1
    assert Log(t, pose, u, encoder_counts=exact, counts_per_rev=4096).encoder_counts[4, 0] == 2**62 + 1
    big = np.zeros((10, 3), dtype=np.uint64)
    big[8, 1] = 2**63
    with pytest.raises(omnismc.ParameterError, match="int64") as e:
        Log(t, pose, u, encoder_counts=big, counts_per_rev=4096)
    assert e.value.field == "c2[8]"


@pytest.mark.parametrize("field", ["t", "pose", "inputs", "wheel_speeds", "encoder_counts"])
def test_a_masked_value_is_refused_naming_the_field(field):
    t, pose, u = _arrays()
    arrays = {"t": t, "pose": pose, "inputs": u, "wheel_speeds": np.ones((10, 3)), "encoder_counts": np.ones((10, 3))}
    masked = np.ma.masked_array(arrays[field], mask=np.zeros(arrays[field].shape, bool), copy=True)
    masked.data[(4,) + (1,) * (masked.ndim - 1)] = 1e9  # what the masked value hides
    masked.mask[(4,) + (1,) * (masked.ndim - 1)] = True

    def make(value):
        given = dict(arrays, **{field: value})
        return Log(
            given["t"],
            given["pose"],
            given["inputs"],
            wheel_speeds=given["wheel_speeds"],
            encoder_counts=given["encoder_counts"],
            counts_per_rev=10,
        )

    with pytest.raises(omnismc.ParameterError, match=f"invalid {field}: a masked array") as e:
        make(masked)
    assert e.value.field == field and "4" in str(e.value)
    # Nothing masked: the values as they are.
    masked.mask[:] = False
    masked.data[(4,) + (1,) * (masked.ndim - 1)] = arrays[field][(4,) + (1,) * (masked.ndim - 1)]
    log = make(masked)
    got = {"t": log.t, "pose": log.pose, "inputs": log.inputs, "wheel_speeds": log.wheel_speeds}
    np.testing.assert_array_equal(got.get(field, log.encoder_counts), arrays[field])


def test_log_columns_must_be_a_mapping_of_names():
    t, pose, u = _arrays()
    with pytest.raises(omnismc.ParameterError, match="a mapping") as e:
        Log(t, pose, u, columns=["t", "x"])
    assert e.value.field == "columns"
    with pytest.raises(omnismc.ParameterError) as e:
        Log(t, pose, u, columns={"x": 3})
    assert e.value.field == "columns.x"


# ----- wheel_speeds -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "state, given",
    [(np.zeros(6), "(6,)"), (np.zeros((4, 5)), "(4, 5)"), (np.zeros((4, 6, 1)), "(4, 6, 1)"), (np.zeros(()), "()")],
)
def test_wheel_speeds_name_the_shape_expected_and_given(state, given):
    p = omnismc.RobotParams()
    with pytest.raises(
        omnismc.ParameterError, match=rf"invalid state: shape {re_escape(given)}: expected \(N, 6\)"
    ) as e:
        wheel_speeds(p, state)
    assert e.value.field == "state"


def re_escape(text):
    import re

    return re.escape(text)


def test_wheel_speeds_refuse_odd_states_and_params():
    p = omnismc.RobotParams()
    for state, match in (([[0.0] * 6, [0.0] * 5], "state"), (np.full((2, 6), "a"), "dtype")):
        with pytest.raises(omnismc.ParameterError, match=match) as e:
            wheel_speeds(p, state)
        assert e.value.field == "state"
    with pytest.raises(omnismc.ParameterError) as e:
        wheel_speeds({"wheel_distance": 0.2}, np.zeros((3, 6)))
    assert e.value.field == "params.wheel_radius"
    with pytest.raises(omnismc.ParameterError) as e:
        wheel_speeds({"wheel_distance": 0.2, "wheel_radius": -0.03}, np.zeros((3, 6)))
    assert e.value.field == "params.wheel_radius"
    with pytest.raises(omnismc.ParameterError) as e:
        wheel_speeds(0.03, np.zeros((3, 6)))
    assert e.value.field == "params"
    # A list of states is fine, and agrees with the array's.
    states = np.linspace(0, 1, 12).reshape(2, 6)
    np.testing.assert_array_equal(wheel_speeds(p, states.tolist()), wheel_speeds(p, states))
    assert wheel_speeds(p, np.zeros((0, 6))).shape == (0, 3)
