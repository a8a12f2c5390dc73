"""Robot logs: what a hostile pass found wrong, refused before any work or read right (masked
arrays, counts beyond a float's or int64's range, duplicate columns, a BOM, '_' in numbers,
arguments of the wrong kind, wheel-speed shapes, files larger than the memory left)."""

import math
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import omnismc
from omnismc.logs import Log, read_csv, wheel_speeds

HEADER = "t,x,y,phi,u1,u2,u3\n"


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
    counts[6, 2] = 2.0**53  # the edge itself is what 2**53 + 1 rounds to: refused too
    with pytest.raises(omnismc.ParameterError, match=r"2\*\*53"):
        Log(t, pose, u, encoder_counts=counts, counts_per_rev=4096)
    counts[6, 2] = 2.0**53 - 1  # the largest float count that is exact
    assert Log(t, pose, u, encoder_counts=counts, counts_per_rev=4096).encoder_counts[6, 2] == 2**53 - 1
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

    with pytest.raises(omnismc.ParameterError, match=f"invalid {field} = a numpy masked array") as e:
        make(masked)
    assert e.value.field == field and "the first at index 4" in str(e.value).replace("(4", "4")
    # Nothing masked: refused too, as the core refuses every masked array (one rule); its values
    # are numpy.asarray's.
    masked.mask[:] = False
    masked.data[(4,) + (1,) * (masked.ndim - 1)] = arrays[field][(4,) + (1,) * (masked.ndim - 1)]
    with pytest.raises(omnismc.ParameterError, match=r"\(0 of its"):
        make(masked)
    log = make(np.asarray(masked))
    np.testing.assert_array_equal(
        {"t": log.t, "pose": log.pose, "inputs": log.inputs, "wheel_speeds": log.wheel_speeds}.get(
            field, log.encoder_counts
        ),
        np.asarray(masked),
    )


def test_a_log_keeps_copies_of_the_arrays_it_is_given_and_a_read_log_its_own(tmp_path):
    t, pose, u = _arrays()
    log = Log(t, pose, u, wheel_speeds=np.ones((10, 3)))
    pose[0, 0] = t[0] = 5.0  # after the checks: the log is not changed
    assert log.pose[0, 0] == 0.0 and log.t[0] == 0.0
    path = tmp_path / "log.csv"
    log.to_csv(path)
    back = read_csv(path)  # the reader's arrays, kept as they are: C-ordered, one per group
    for a in (back.t, back.pose, back.inputs, back.wheel_speeds):
        assert a.flags["C_CONTIGUOUS"] and a.dtype == np.float64
    assert not np.shares_memory(back.pose, back.inputs)
    np.testing.assert_array_equal(back.pose, log.pose)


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


# ----- read_csv: its arguments, its header ------------------------------------------------------


def test_read_csv_arguments_are_checked_before_the_file(tmp_path):
    missing = tmp_path / "missing.csv"  # each refusal is about the argument, not the file
    cases = [
        ({"columns": ["t", "x"]}, "columns"),
        ({"columns": "t"}, "columns"),
        ({"columns": {"t": 3}}, "columns.t"),
        ({"columns": {"t": ""}}, "columns.t"),
        ({"columns": {"time": "t"}}, "columns.time"),
        ({"units": ["ms"]}, "units"),
        ({"units": {"t": 1e-3}}, "units.t"),
        ({"units": {"x": "furlong"}}, "units.x"),
        ({"delimiter": ""}, "delimiter"),
        ({"delimiter": ",,"}, "delimiter"),
        ({"delimiter": 44}, "delimiter"),
        ({"delimiter": "\n"}, "delimiter"),
        ({"delimiter": "."}, "delimiter"),
        ({"counts_per_rev": 0}, "counts_per_rev"),
        ({"counts_per_rev": 2048.0}, "counts_per_rev"),
    ]
    for kwargs, field in cases:
        with pytest.raises(omnismc.ParameterError) as e:
            read_csv(missing, **kwargs)
        assert e.value.field == field, kwargs
    for path in (None, 3, ""):
        with pytest.raises(omnismc.ParameterError) as e:
            read_csv(path)
        assert e.value.field == "path"
    with pytest.raises(omnismc.ParameterError, match="a folder") as e:
        read_csv(tmp_path)
    assert e.value.field == "path"


@pytest.mark.parametrize(
    "header, name",
    [("t,x,y,phi,u1,u2,u3,x", "x"), ("t,x (m),y,phi,u1,u2,u3,x (mm)", "x"), ("t,x,y,phi,u1,u2,u3,note,note", "note")],
)
def test_a_column_named_twice_is_refused_with_the_file_and_line(tmp_path, header, name):
    path = tmp_path / "twice.csv"
    path.write_text(f"# a robot's log\n{header}\n" + "0,1,2,3,4,5,6,7,8\n0.1,1,2,3,4,5,6,7,8\n")
    with pytest.raises(omnismc.ParameterError, match=rf"line 2: the header names column '{name}' twice") as e:
        read_csv(path)
    assert e.value.field == name and str(path) in str(e.value)


def test_a_byte_order_mark_is_not_part_of_the_first_column(tmp_path):
    path = tmp_path / "bom.csv"
    path.write_text(HEADER + "0,1,2,3,4,5,6\n0.5,1,2,3,4,5,6\n", encoding="utf-8-sig")
    log = read_csv(path)
    np.testing.assert_array_equal(log.t, [0.0, 0.5])
    assert log.columns["t"] == "t"


@pytest.mark.parametrize("cell", ["1_000", "1_0.5", "١٢", "0x10", "1e5e", "--1"])
def test_a_cell_python_would_stretch_into_a_number_is_refused(tmp_path, cell):
    path = tmp_path / "odd.csv"
    path.write_text(HEADER + "0,1,2,3,4,5,6\n" + f"0.1,{cell},2,3,4,5,6\n", encoding="utf-8")
    with pytest.raises(omnismc.ParameterError, match=r"x at row 1 \(line 3\)") as e:
        read_csv(path)
    assert e.value.field == "x[1]" and str(path) in str(e.value)
    assert ("'_'" in str(e.value)) == ("_" in cell)


# ----- read_csv: its blocks -----------------------------------------------------------------------


def _cells(rng, n):
    """n rows of 7 cells in the forms a log writes numbers, the time increasing."""
    forms = [
        lambda v: repr(float(v)),
        lambda v: f"{v:.3f}",
        lambda v: f"{v:e}",
        lambda v: f"{v:E}",
        lambda v: str(int(v * 1000)),
        lambda v: f"+{abs(v):.2f}",
        lambda v: f"{v:.17g}",
        lambda v: f"{v * 1e-9:.6g}",
    ]
    rows = []
    for k in range(n):
        values = rng.standard_normal(6) * 10.0 ** rng.integers(-6, 7)
        cells = [forms[rng.integers(len(forms))](v) for v in values]
        rows.append([f"{k * 0.001:.3f}"] + cells)
    return rows


def _read_with(monkeypatch, path, mode):
    """read_csv with its plain blocks read by ``mode``: pandas, numpy, or none (careful)."""
    from omnismc.logs import _csv_parse

    parsed = []
    with monkeypatch.context() as m:
        if mode == "careful":
            m.setattr(_csv_parse.Cells, "_plain", lambda self, block: None)
        elif mode == "numpy":
            m.setattr(_csv_parse, "_pandas_numbers", lambda *a: None)
        else:
            pytest.importorskip("pandas")
            m.setattr(_csv_parse, "PANDAS_FROM", 0)
            m.setattr(_csv_parse, "PANDAS_LINES", 0)
            by_pandas = _csv_parse._pandas_numbers
            m.setattr(_csv_parse, "_pandas_numbers", lambda *a: parsed.append(by_pandas(*a)) or parsed[-1])
        log = read_csv(path)
    assert mode != "pandas" or any(p is not None for p in parsed)
    return log


def test_every_way_of_reading_gives_the_numbers_float_gives(tmp_path, monkeypatch):
    """Blocks of plain numbers (pandas, numpy) and the careful line-by-line reading agree with
    float() on each cell, across blocks, CRLF line ends, spaces, comments and blank lines."""
    monkeypatch.setattr("omnismc.logs._csv_parse.BLOCK", 1 << 14)  # many blocks
    rng = np.random.default_rng(7)
    rows = _cells(rng, 6000)
    lines = [",".join(r) for r in rows]
    lines[2500] = ", ".join(rows[2500])  # spaces around the cells
    lines[4000] = "# a comment in the data\n\n" + lines[4000]  # and a blank line
    path = tmp_path / "many.csv"
    path.write_bytes(("\r\n".join([HEADER.strip()] + lines[:3000]) + "\r\n" + "\n".join(lines[3000:])).encode())
    expected = np.array([[float(c) for c in r] for r in rows])
    for mode in ("careful", "numpy", "pandas"):
        log = _read_with(monkeypatch, path, mode)
        np.testing.assert_array_equal(log.t, expected[:, 0], err_msg=mode)
        np.testing.assert_array_equal(log.pose, expected[:, 1:4], err_msg=mode)
        np.testing.assert_array_equal(log.inputs, expected[:, 4:], err_msg=mode)


@pytest.mark.parametrize("mode", ["careful", "numpy", "pandas"])
def test_an_error_deep_in_a_big_file_names_its_row_and_line(tmp_path, monkeypatch, mode):
    monkeypatch.setattr("omnismc.logs._csv_parse.BLOCK", 1 << 12)
    body = [f"{k},0,0,0,0,0,0" for k in range(3000)]
    body[2222] = "2222,0,0,1_5,0,0,0"
    path = tmp_path / "deep.csv"
    path.write_text("# units: t [s]\n" + HEADER + "\n".join(body[:1000]) + "\n# note\n" + "\n".join(body[1000:]) + "\n")
    with pytest.raises(omnismc.ParameterError, match=r"phi at row 2222 \(line 2226\) is '1_5'") as e:
        _read_with(monkeypatch, path, mode)
    assert e.value.field == "phi[2222]"
    body[2222] = "2222,0,0,0,0,0"  # a cell short: NaN, refused by the log with its row
    path.write_text(HEADER + "\n".join(body) + "\n")
    with pytest.raises(omnismc.ParameterError, match=r"u3 at row 2222 .* is nan") as e:
        _read_with(monkeypatch, path, mode)
    assert e.value.field == "u3[2222]"


# ----- read_csv: a file larger than the memory left ---------------------------------------------

CHILD = textwrap.dedent(
    """
    import sys
    import omnismc
    from omnismc.logs import read_csv
    try:
        log = read_csv(sys.argv[1])
        print("read", len(log))
    except omnismc.ParameterError as e:
        print("refused", e.field, e)
    """
)


def _under_limit(path, limit):
    out = subprocess.run(
        ["prlimit", f"--as={limit}", sys.executable, "-c", CHILD, str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout


@pytest.mark.skipif(sys.platform != "linux" or shutil.which("prlimit") is None, reason="prlimit, /proc: Linux's")
def test_a_file_larger_than_the_address_space_left_is_refused_naming_its_size(tmp_path):
    limit = 800 * 10**6
    big = tmp_path / "big.csv"
    rows = 8 * 10**6  # 8e6 rows of 7 numbers: 0.9 GB read, 112 MB of text
    with open(big, "wb") as f:
        f.write(HEADER.encode())
        for _ in range(8):
            f.write(b"0,0,0,0,0,0,0\n" * (rows // 8))
    out = _under_limit(big, limit)
    assert out.startswith("refused path") and "112.0 MB" in out and str(big) in out, out
    # One that fits is read under the same limit.
    small = tmp_path / "small.csv"
    small.write_bytes(HEADER.encode() + b"".join(b"%d,1,2,3,4,5,6\n" % k for k in range(10**6)))
    assert _under_limit(small, limit).strip() == f"read {10**6}"


def test_the_memory_needed_is_estimated_from_the_lines(tmp_path, monkeypatch):
    from omnismc.logs import _csv_files

    path = tmp_path / "log.csv"
    path.write_text(HEADER + "".join(f"{k},0,0,0,0,0,0\n" for k in range(1000)))
    need = 1000 * 7 * _csv_files.BYTES_PER_VALUE + _csv_files.READING_BYTES
    monkeypatch.setattr(_csv_files, "_memory_room", lambda: need - 1)
    with pytest.raises(omnismc.ParameterError, match=r"1000 lines of 7 columns") as e:
        read_csv(path)
    assert e.value.field == "path"
    monkeypatch.setattr(_csv_files, "_memory_room", lambda: need + 8 * 7 * 16)
    assert len(read_csv(path)) == 1000
    assert math.isfinite(read_csv(path).duration)


@pytest.mark.parametrize("start, stop, field", [(5, 2, "stop"), (1.5, 3, "start"), (0, 11, "stop"), (-1, 3, "start")])
def test_a_slice_names_its_bound(start, stop, field):
    # Found by a hostile pass: (5, 2) blamed t ("0 row(s)"), 1.5 was a bare TypeError.
    log = Log(*_arrays())
    with pytest.raises(omnismc.ParameterError) as e:
        log.slice(start, stop)
    assert e.value.field == field
    assert len(log.slice(2, 4)) == 2


def test_from_result_names_what_is_not_a_run():
    with pytest.raises(omnismc.ParameterError) as e:
        Log.from_result("x")
    assert e.value.field == "result"
    r = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.01))
    with pytest.raises(omnismc.ParameterError) as e:
        Log.from_result(r, seed=-1)
    assert e.value.field == "seed"


@pytest.mark.parametrize("have", [("w1", "w2"), ("c1",)])
def test_a_wheel_group_given_in_part_is_refused(tmp_path, have):
    # Found by a hostile pass: w1, w2 without w3 were dropped without a word.
    f = tmp_path / "a.csv"
    rows = "".join(f"{i * 0.01},0,0,0,0,0,0" + ",1" * len(have) + "\n" for i in range(5))
    f.write_text("t,x,y,phi,u1,u2,u3," + ",".join(have) + "\n" + rows)
    with pytest.raises(omnismc.ParameterError, match="but not") as e:
        read_csv(f, counts_per_rev=10)
    assert e.value.field == "columns"


def test_a_line_with_a_cell_too_many_is_refused_and_a_trailing_delimiter_kept(tmp_path):
    # Found by a hostile pass: an extra cell mid-row shifted the columns after it without a word.
    rows = ["t,x,y,phi,u1,u2,u3"] + [f"{i / 100},0.3,0.1,0.2,1,2,3" for i in range(5)]
    bad = list(rows)
    bad[3] = "0.02,0.3,7,0.1,0.2,1,2,3"
    (tmp_path / "e.csv").write_text("\n".join(bad) + "\n")
    with pytest.raises(omnismc.ParameterError, match="line 4 has 8 cells, the header 7"):
        read_csv(tmp_path / "e.csv")
    (tmp_path / "ok.csv").write_text("\n".join([rows[0]] + [r + "," for r in rows[1:]]) + "\n")
    assert len(read_csv(tmp_path / "ok.csv")) == 5


def test_csv_counts_past_what_a_float_holds_are_refused(tmp_path):
    # Found by a hostile pass: 2**53 + 1 read back as 2**53.
    rows = ["t,x,y,phi,u1,u2,u3,c1,c2,c3"] + [f"{i / 100},0.3,0,0,1,1,1,{2**53 + 1},2,3" for i in range(5)]
    (tmp_path / "c.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(omnismc.ParameterError, match=r"2\*\*53"):
        read_csv(tmp_path / "c.csv", counts_per_rev=1024)
