"""Robot logs: validation naming the column and the row, CSV, and ROS 2 bags (both storages)."""

import math
import subprocess
import sys

import numpy as np
import pytest

import omnismc
from omnismc.logs import Log, read_csv, read_rosbag, wheel_speeds, write_rosbag, yaw_of


def _log(n=50, **kw):
    t = np.arange(n) * 0.01
    pose = np.column_stack([np.sin(t), np.cos(t), 0.1 * t])
    u = np.column_stack([t, -t, 2 * t])
    return Log(t, pose, u, **kw)


@pytest.fixture(scope="module")
def run():
    return omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.3, record_every=10))


# ----- validation -------------------------------------------------------------------------------


def test_a_valid_log_keeps_its_columns():
    log = _log()
    assert len(log) == 50 and log.pose.shape == (50, 3) and log.inputs.shape == (50, 3)
    assert log.rate == pytest.approx(100.0) and log.duration == pytest.approx(0.49)
    assert "50 rows" in repr(log)
    assert log.units == {
        "t": "s",
        "x": "m",
        "y": "m",
        "phi": "rad",
        "u1": "N·m",
        "u2": "N·m",
        "u3": "N·m",
    }
    assert _log(wheel_speeds=np.zeros((50, 3))).units["w2"] == "rad/s"


def test_a_nan_names_the_column_and_the_row():
    t = np.arange(20) * 0.01
    pose = np.zeros((20, 3))
    pose[12, 1] = np.nan
    with pytest.raises(omnismc.ParameterError, match=r"y at row 12 \(t = 0.12 s\) is nan") as e:
        Log(t, pose, np.zeros((20, 3)))
    assert e.value.field == "y[12]"
    u = np.zeros((20, 3))
    u[3, 2] = np.inf
    with pytest.raises(omnismc.ParameterError) as e:
        Log(t, np.zeros((20, 3)), u)
    assert e.value.field == "u3[3]"


def test_time_must_increase_strictly():
    t = np.arange(10) * 0.1
    t[5] = t[4]
    with pytest.raises(omnismc.ParameterError, match="t at row 5 .* not after row 4") as e:
        Log(t, np.zeros((10, 3)), np.zeros((10, 3)))
    assert e.value.field == "t[5]"
    t = np.arange(10) * 0.1
    t[7] = np.nan
    with pytest.raises(omnismc.ParameterError) as e:
        Log(t, np.zeros((10, 3)), np.zeros((10, 3)))
    assert e.value.field == "t[7]"


def test_mismatched_lengths_and_shapes_are_named():
    t = np.arange(10) * 0.1
    with pytest.raises(omnismc.ParameterError, match=r"9 rows against the 10 of t") as e:
        Log(t, np.zeros((9, 3)), np.zeros((10, 3)))
    assert e.value.field == "pose"
    with pytest.raises(omnismc.ParameterError, match="columns u1, u2, u3") as e:
        Log(t, np.zeros((10, 3)), np.zeros((10, 2)))
    assert e.value.field == "inputs"
    with pytest.raises(omnismc.ParameterError, match="real numbers"):
        Log(t, np.full((10, 3), "a"), np.zeros((10, 3)))
    with pytest.raises(omnismc.ParameterError, match="at least 2"):
        Log([0.0], [[0, 0, 0]], [[0, 0, 0]])


def test_encoder_counts_are_whole_and_need_a_resolution():
    t = np.arange(10) * 0.1
    counts = np.tile(np.arange(10)[:, None], (1, 3))
    log = Log(t, np.zeros((10, 3)), np.zeros((10, 3)), encoder_counts=counts, counts_per_rev=4096)
    assert log.encoder_counts is not None and log.encoder_counts.dtype == np.int64
    with pytest.raises(omnismc.ParameterError, match="counts_per_rev"):
        Log(t, np.zeros((10, 3)), np.zeros((10, 3)), encoder_counts=counts)
    bad = counts.astype(float)
    bad[4, 1] = 2.5
    with pytest.raises(omnismc.ParameterError, match="whole number of counts") as e:
        Log(t, np.zeros((10, 3)), np.zeros((10, 3)), encoder_counts=bad, counts_per_rev=10)
    assert e.value.field == "c2[4]"
    with pytest.raises(omnismc.ParameterError, match="counts_per_rev"):
        Log(t, np.zeros((10, 3)), np.zeros((10, 3)), encoder_counts=counts, counts_per_rev=0)


def test_the_heading_unwraps():
    t = np.arange(100) * 0.01
    phi = 5.0 * t
    log = Log(t, np.column_stack([t, t, np.remainder(phi + math.pi, 2 * math.pi) - math.pi]), np.zeros((100, 3)))
    np.testing.assert_allclose(log.heading - log.heading[0], phi - phi[0], atol=1e-12)


def test_from_result_adds_seeded_noise(run):
    a = Log.from_result(run, noise=1e-3, seed=3)
    b = Log.from_result(run, noise=1e-3, seed=3)
    np.testing.assert_array_equal(a.pose, b.pose)
    d = a.pose - run.state[:, :3]
    assert 0.5e-3 < np.std(d[:, 0]) < 2e-3 and 2.5e-3 < np.std(d[:, 2]) < 1e-2
    np.testing.assert_array_equal(a.inputs, run.control)


# ----- CSV --------------------------------------------------------------------------------------


def test_csv_from_to_pandas_reads_with_the_default_columns(run, tmp_path):
    pytest.importorskip("pandas")
    path = tmp_path / "run.csv"
    run.to_pandas().to_csv(path)
    log = read_csv(path)
    np.testing.assert_array_equal(log.t, run.t)
    np.testing.assert_array_equal(log.pose, run.state[:, :3])
    np.testing.assert_array_equal(log.inputs, run.control)


def test_csv_of_omnismc_run_reads_its_units(tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text('controller = "smc"\nt_end = 0.1\n')
    out = tmp_path / "trace.csv"
    subprocess.run(
        [sys.executable, "-m", "omnismc", "run", str(scenario), "--csv", str(out), "--quiet"],
        check=True,
        capture_output=True,
    )
    log = read_csv(out)
    r = omnismc.simulate(omnismc.Scenario.from_toml(scenario.read_text()))
    np.testing.assert_allclose(log.pose, r.state[:, :3], rtol=1e-15, atol=0)
    np.testing.assert_allclose(log.inputs, r.control, rtol=1e-15, atol=0)


def test_csv_round_trip_and_conversions(tmp_path):
    log = _log(wheel_speeds=np.ones((50, 3)))
    path = tmp_path / "log.csv"
    log.to_csv(path)
    back = read_csv(path)
    np.testing.assert_array_equal(back.t, log.t)
    np.testing.assert_array_equal(back.pose, log.pose)
    np.testing.assert_array_equal(back.wheel_speeds, log.wheel_speeds)
    # The user's names and units: ms, mm, degrees.
    text = "time_ms,px (mm),py (mm),yaw (deg),a,b,c\n0,1000,0,180,1,2,3\n10,2000,0,90,1,2,3\n"
    mine = tmp_path / "mine.csv"
    mine.write_text(text)
    log = read_csv(
        mine,
        columns={"t": "time_ms", "x": "px", "y": "py", "phi": "yaw", "u1": "a", "u2": "b", "u3": "c"},
        units={"t": "ms"},
    )
    np.testing.assert_allclose(log.t, [0.0, 0.01])
    np.testing.assert_allclose(log.pose, [[1.0, 0.0, math.pi], [2.0, 0.0, math.pi / 2]])
    # The units in a '# units:' comment before the header (as omnismc run --csv writes them),
    # other comments skipped; a unit given to read_csv wins over the file's.
    mine.write_text(
        "# a robot's log\n# units: t [ms], x [mm], y [cm], phi [deg], u1, u2, u3\nt,x,y,phi,u1,u2,u3\n"
        "# calibrated\n0,1000,100,180,1,2,3\n10,2000,0,90,1,2,3\n"
    )
    log = read_csv(mine)
    np.testing.assert_allclose(log.t, [0.0, 0.01])
    np.testing.assert_allclose(log.pose, [[1.0, 1.0, math.pi], [2.0, 0.0, math.pi / 2]])
    np.testing.assert_allclose(read_csv(mine, units={"x": "m"}).pose[:, 0], [1000.0, 2000.0])
    # Log.to_csv writes the same comment: pandas reads the file with comment="#".
    assert path.read_text().startswith("# units: t [s], x [m], y [m], phi [rad], u1 [N·m]")


def test_csv_errors_name_the_column_and_the_row(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("t,x,y,phi,u1,u2,u3\n0,0,0,0,0,0,0\n0.1,0,oops,0,0,0,0\n")
    with pytest.raises(omnismc.ParameterError, match=r"y at row 1 \(line 3\) is 'oops'") as e:
        read_csv(path)
    assert e.value.field == "y[1]"
    path.write_text("t,x,y,phi,u1,u2,u3\n0,0,0,0,0,0,0\n0.1,0,,0,0,0,0\n")
    with pytest.raises(omnismc.ParameterError, match="y at row 1 .* is nan") as e:
        read_csv(path)
    # Rows are data rows, lines the file's own, comments and blank lines counted.
    path.write_text("# units: t [s]\nt,x,y,phi,u1,u2,u3\n\n0,0,0,0,0,0,0\n# note\n0.1,0,oops,0,0,0,0\n")
    with pytest.raises(omnismc.ParameterError, match=r"y at row 1 \(line 6\) is 'oops'"):
        read_csv(path)
    path.write_text("# units: t [s], x [furlong]\nt,x,y,phi,u1,u2,u3\n0,0,0,0,0,0,0\n")
    with pytest.raises(omnismc.ParameterError, match="invalid unit 'furlong' for column 'x'"):
        read_csv(path)
    path.write_text("t,x,y,heading,u1,u2,u3\n0,0,0,0,0,0,0\n")
    with pytest.raises(omnismc.ParameterError, match="no column 'phi'") as e:
        read_csv(path)
    assert e.value.field == "columns.phi"
    path.write_text("t,x,y,phi,u1,u2,u3\n0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n")
    with pytest.raises(omnismc.ParameterError, match="invalid unit 'furlong'"):
        read_csv(path, units={"x": "furlong"})
    with pytest.raises(omnismc.ParameterError, match="log file"):
        read_csv(tmp_path / "missing.csv")
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(omnismc.ParameterError, match="empty"):
        read_csv(empty)


# ----- ROS 2 bags -------------------------------------------------------------------------------

import importlib.util

#: The bag tests need the `ros` extra (part of `test`).
needs_rosbags = pytest.mark.skipif(importlib.util.find_spec("rosbags") is None, reason="pip install rosbags")


@needs_rosbags
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_run_round_trips_through_a_bag(run, tmp_path, storage):
    path = write_rosbag(run, tmp_path / "run", storage=storage)
    files = sorted(p.name for p in path.iterdir())
    assert files == ["metadata.yaml", "run.mcap" if storage == "mcap" else "run.db3"]
    log = read_rosbag(path)
    # Stamps are whole nanoseconds, the heading a quaternion: the same numbers to that precision.
    np.testing.assert_allclose(log.t, run.t, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(log.pose[:, :2], run.state[:, :2])
    np.testing.assert_allclose(log.pose[:, 2], run.state[:, 2], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(log.inputs, run.control)
    expected = np.array([omnismc.Plant(run.scenario.plant_params).wheel_speeds(x) for x in run.state])
    np.testing.assert_allclose(log.wheel_speeds, expected, rtol=1e-13, atol=1e-12)
    # The other topics are there too, with the run's numbers.
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(path) as r:
        topics = {c.topic: c.msgtype for c in r.connections}
        assert topics == {
            "/odom": "nav_msgs/msg/Odometry",
            "/tf": "tf2_msgs/msg/TFMessage",
            "/reference": "geometry_msgs/msg/PoseStamped",
            "/wheel_commands": "sensor_msgs/msg/JointState",
            "/sliding": "std_msgs/msg/Float64MultiArray",
        }
        sliding = [store.deserialize_cdr(raw, c.msgtype).data for c, _, raw in r.messages() if c.topic == "/sliding"]
        refs = [
            store.deserialize_cdr(raw, c.msgtype).pose.position.x
            for c, _, raw in r.messages()
            if c.topic == "/reference"
        ]
        twist = [
            store.deserialize_cdr(raw, c.msgtype).twist.twist.angular.z
            for c, _, raw in r.messages()
            if c.topic == "/odom"
        ]
    np.testing.assert_array_equal(np.array(sliding), run.sliding)
    np.testing.assert_array_equal(np.array(refs), run.reference[:, 0])
    np.testing.assert_array_equal(np.array(twist), run.state[:, 5])


@needs_rosbags
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_log_round_trips_through_a_bag(tmp_path, storage):
    log = _log(wheel_speeds=np.arange(150.0).reshape(50, 3))
    path = write_rosbag(log, tmp_path / "log", storage=storage, start_time=1.7e9)
    back = read_rosbag(path)
    np.testing.assert_allclose(back.t, log.t, atol=1e-9)
    assert back.start_time == pytest.approx(1.7e9)
    np.testing.assert_array_equal(back.pose[:, :2], log.pose[:, :2])
    np.testing.assert_allclose(back.pose[:, 2], log.pose[:, 2], atol=1e-12)
    np.testing.assert_array_equal(back.inputs, log.inputs)
    np.testing.assert_array_equal(back.wheel_speeds, log.wheel_speeds)
    # The storage file alone reads too.
    single = next(p for p in path.iterdir() if p.suffix in (".mcap", ".db3"))
    np.testing.assert_array_equal(read_rosbag(single).inputs, log.inputs)


def _custom_bag(
    path,
    pose_rate,
    input_rate,
    duration,
    pose_type="geometry_msgs/msg/PoseStamped",
    input_type="std_msgs/msg/Float64MultiArray",
    extra=(),
    storage="mcap",
    register=None,
):
    """A bag of PoseStamped and Float64MultiArray messages at their rates, and ``extra``
    (topic, type, message) entries; ``register``: message type → definition (.msg text) of
    types of the robot's own, for ``extra``."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    for name, text in (register or {}).items():
        store.register(get_types_from_msg(text, name))
    T = store.types
    plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}[storage]
    with Writer(path, version=9, storage_plugin=plugin) as w:
        pc = w.add_connection("/pose", pose_type, typestore=store)
        ic = w.add_connection("/cmd", input_type, typestore=store)
        for topic, kind, msg in extra:
            c = w.add_connection(topic, kind, typestore=store)
            w.write(c, 1, store.serialize_cdr(msg, kind))
        t0 = 5_000_000_000
        for k in range(int(duration * pose_rate) + 1):
            ns = t0 + int(round(k * 1e9 / pose_rate))
            t = k / pose_rate
            phi = 3.0 * t  # crosses ±π: unwrapped when read
            stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            pose = T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=t, y=2 * t, z=0.0),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(phi / 2), w=math.cos(phi / 2)),
            )
            msg = T["geometry_msgs/msg/PoseStamped"](
                header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="map"), pose=pose
            )
            w.write(pc, ns, store.serialize_cdr(msg, pose_type))
        for k in range(int(duration * input_rate) + 1):
            ns = t0 + int(round(k * 1e9 / input_rate)) + 1000
            msg = T["std_msgs/msg/Float64MultiArray"](
                layout=T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0),
                data=np.array([k, -k, 0.5 * k], dtype=np.float64),
            )
            w.write(ic, ns, store.serialize_cdr(msg, input_type))
    return path


@needs_rosbags
def test_different_rates_are_aligned_to_the_input_times(tmp_path):
    path = _custom_bag(tmp_path / "rates", pose_rate=250.0, input_rate=100.0, duration=2.0)
    log = read_rosbag(path, pose_topic="/pose", input_topic="/cmd")
    # Inputs kept as given (100 Hz, bag receive times); the pose interpolated at their times.
    np.testing.assert_allclose(np.diff(log.t), 0.01, atol=1e-9)
    np.testing.assert_array_equal(log.inputs[:, 0], np.arange(len(log)))
    t_abs = log.t + (log.start_time - 5.0)
    np.testing.assert_allclose(log.pose[:, 0], t_abs, atol=1e-9)
    np.testing.assert_allclose(log.pose[:, 1], 2 * t_abs, atol=1e-9)
    np.testing.assert_allclose(log.heading, 3.0 * t_abs, atol=1e-6)  # unwrapped through ±π
    assert log.heading[-1] > 5.0


@needs_rosbags
def test_a_missing_topic_or_an_unknown_type_is_named(tmp_path, run):
    path = write_rosbag(run, tmp_path / "run")
    with pytest.raises(omnismc.ParameterError, match="no topic '/pose'") as e:
        read_rosbag(path, pose_topic="/pose")
    assert e.value.field == "pose_topic" and "/odom" in e.value.expected
    with pytest.raises(omnismc.ParameterError, match="holds std_msgs/msg/Float64MultiArray") as e:
        read_rosbag(path, pose_topic="/sliding", input_topic="/wheel_commands")
    assert e.value.field == "pose_topic"
    from rosbags.typesys import Stores, get_typestore

    T = get_typestore(Stores.ROS2_HUMBLE).types
    odd = _custom_bag(
        tmp_path / "odd", 50.0, 50.0, 0.2, extra=[("/chat", "std_msgs/msg/String", T["std_msgs/msg/String"](data="hi"))]
    )
    with pytest.raises(omnismc.ParameterError, match="holds std_msgs/msg/String") as e:
        read_rosbag(odd, pose_topic="/pose", input_topic="/chat")
    assert e.value.field == "input_topic"
    with pytest.raises(omnismc.ParameterError, match="no such bag"):
        read_rosbag(tmp_path / "nothing")


@needs_rosbags
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_message_type_of_the_robots_own_is_named_not_taken_for_corruption(tmp_path, storage):
    """A type the typestore does not know: named as the topic's type when the topic is asked
    for (it was 'truncated or corrupt (KeyError)'), and no obstacle on a topic not read."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    kind, definition = "my_robot/msg/WheelCommand", "float64[3] command\n"
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(definition, kind))
    message = store.types[kind](command=np.array([1.0, 2.0, 3.0]))
    path = _custom_bag(
        tmp_path / "own",
        50.0,
        50.0,
        0.2,
        storage=storage,
        register={kind: definition},
        extra=[("/wheel_command", kind, message)],
    )
    with pytest.raises(omnismc.ParameterError, match=f"'/wheel_command' \\(input_topic\\) holds {kind}: expected") as e:
        read_rosbag(path, pose_topic="/pose", input_topic="/wheel_command")
    assert e.value.field == "input_topic" and "corrupt" not in str(e.value)
    with pytest.raises(omnismc.ParameterError, match=f"holds {kind}") as e:
        read_rosbag(path, pose_topic="/wheel_command", input_topic="/cmd")
    assert e.value.field == "pose_topic"
    # Found by their types, the robot's own topic left alone: the inputs (each 1 µs after its
    # pose) inside the poses' span.
    log = read_rosbag(path)
    assert len(log.t) == 10 and log.source == str(path)


@needs_rosbags
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_truncated_bag_is_refused_clearly(run, tmp_path, storage):
    path = write_rosbag(run, tmp_path / "run", storage=storage)
    data = next(p for p in path.iterdir() if p.suffix in (".mcap", ".db3"))
    raw = data.read_bytes()
    data.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(omnismc.ParameterError, match="truncated or corrupt") as e:
        read_rosbag(path)
    assert e.value.field == "path"


@needs_rosbags
def test_writing_is_whole_or_nothing(run, tmp_path):
    path = write_rosbag(run, tmp_path / "run")
    with pytest.raises(omnismc.ParameterError, match="exists"):
        write_rosbag(run, path)
    with pytest.raises(omnismc.ParameterError, match="storage"):
        write_rosbag(run, tmp_path / "x", storage="rosbag1")
    with pytest.raises(omnismc.ParameterError, match="SimResult or"):
        write_rosbag("not a run", tmp_path / "y")
    with pytest.raises(omnismc.ParameterError, match="topics.odometry"):
        write_rosbag(run, tmp_path / "z", topics={"odometry": "odom"})
    # Nothing left behind by the refusals, no temporary folder by the success.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@needs_rosbags
def test_wheel_speeds_match_the_plant(run):
    p = omnismc.RobotParams(wheel_radius=0.03, wheel_distance=0.2)
    states = run.state[::7]
    expected = np.array([omnismc.Plant(p).wheel_speeds(x) for x in states])
    np.testing.assert_allclose(wheel_speeds(p, states), expected, rtol=1e-13, atol=1e-12)
    assert yaw_of(0.0, 0.0, math.sin(1.0), math.cos(1.0)) == pytest.approx(2.0)
