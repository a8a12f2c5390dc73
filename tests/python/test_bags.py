"""ROS 2 bags read strictly: unit quaternions, one frame and one message a stamp, wheel joints
named, nothing left out without a word; and written only when the bag will read back."""

import importlib.util
import math

import numpy as np
import pytest

import omnismc
from omnismc.logs import Log, read_rosbag, write_rosbag

pytestmark = [
    pytest.mark.skipif(importlib.util.find_spec("rosbags") is None, reason="pip install rosbags"),
    pytest.mark.filterwarnings("ignore::omnismc.ShortRunWarning"),
]

T0 = 1_700_000_000_000_000_000  # ns since the epoch
DT = 10_000_000  # ns between messages (100 Hz)
N = 40


def _yaw(k):
    return 0.8 + 0.01 * k  # rad


def _bag(
    path,
    *,
    scale=lambda k: 1.0,
    frame=lambda k: "odom",
    pose_ns=lambda k: T0 + k * DT,
    input_ns=lambda k: T0 + k * DT,
    n_inputs=N,
    effort=lambda k: [k, -k, 0.5 * k],
    velocity=lambda k: [0.1 * k, 0.2 * k, 0.3 * k],
    names=("wheel_1", "wheel_2", "wheel_3"),
    wheel_ns=None,
):
    """A bag: N PoseStamped on /pose (yaw :func:`_yaw`, the quaternion scaled by ``scale(k)``,
    in ``frame(k)``) and ``n_inputs`` JointState on /cmd; ``wheel_ns``: a JointState /wheels
    topic of velocities at those stamps."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types

    def header(ns, frame_id):
        stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        return T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)

    def joint_state(ns, eff, vel):
        return T["sensor_msgs/msg/JointState"](
            header=header(ns, "base_link"),
            name=list(names),
            position=np.zeros(0),
            velocity=np.asarray(vel, dtype=np.float64),
            effort=np.asarray(eff, dtype=np.float64),
        )

    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        pc = w.add_connection("/pose", "geometry_msgs/msg/PoseStamped", typestore=store)
        ic = w.add_connection("/cmd", "sensor_msgs/msg/JointState", typestore=store)
        for k in range(N):
            ns, s, phi = pose_ns(k), scale(k), _yaw(k)
            q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=s * math.sin(phi / 2), w=s * math.cos(phi / 2))
            pose = T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0), orientation=q
            )
            msg = T["geometry_msgs/msg/PoseStamped"](header=header(ns, frame(k)), pose=pose)
            w.write(pc, T0 + k * DT, store.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))
        for k in range(n_inputs):
            ns = input_ns(k)
            w.write(ic, T0 + k * DT, store.serialize_cdr(joint_state(ns, effort(k), velocity(k)), ic.msgtype))
        if wheel_ns is not None:
            wc = w.add_connection("/wheels", "sensor_msgs/msg/JointState", typestore=store)
            for k, ns in enumerate(wheel_ns):
                w.write(wc, T0 + k * DT, store.serialize_cdr(joint_state(ns, [], [k, k, k]), wc.msgtype))
    return path


def _read(path, **kw):
    return read_rosbag(path, pose_topic="/pose", input_topic="/cmd", **kw)


# ----- the quaternion ---------------------------------------------------------------------------


def test_a_unit_quaternion_gives_the_true_yaw(tmp_path):
    log = _read(_bag(tmp_path / "b"))
    np.testing.assert_allclose(log.heading, [_yaw(k) for k in range(N)], rtol=0, atol=1e-12)


def test_a_quaternion_within_tf2s_tolerance_is_normalised(tmp_path):
    # Scaled by 1.001 (squared norm 1.002): read 1.7 mrad off before; normalised, the true yaw.
    log = _read(_bag(tmp_path / "b", scale=lambda k: 1.001 if k % 2 else 0.999))
    np.testing.assert_allclose(log.heading, [_yaw(k) for k in range(N)], rtol=0, atol=1e-12)


@pytest.mark.parametrize("scale", [2.0, 1.006, 0.99, 0.0, math.nan, math.inf])
def test_a_quaternion_far_from_unit_is_refused(tmp_path, scale):
    path = _bag(tmp_path / "b", scale=lambda k: scale if k == 7 else 1.0)
    with pytest.raises(omnismc.ParameterError, match="message 7 of '/pose' \\(pose_topic\\)") as e:
        _read(path)
    text = str(e.value)
    assert "stamped 1700000000.070000000 s" in text and "expected a unit quaternion" in text
    assert f"of norm {math.hypot(scale * math.sin(_yaw(7) / 2), scale * math.cos(_yaw(7) / 2))!r}" in text
    assert e.value.field == "pose_topic" and len(e.value.value) == 4


# ----- frames, stamps and joints ----------------------------------------------------------------


def test_poses_in_two_frames_are_refused(tmp_path):
    path = _bag(tmp_path / "b", frame=lambda k: "map" if k >= 12 else "odom")
    with pytest.raises(omnismc.ParameterError, match="message 12 of '/pose'.*\\('map',\\).*\\('odom',\\)") as e:
        _read(path)
    assert e.value.field == "pose_topic"


def test_two_poses_with_one_stamp_are_refused(tmp_path):
    path = _bag(tmp_path / "b", pose_ns=lambda k: T0 + min(k, 20) * DT)
    with pytest.raises(omnismc.ParameterError, match="two messages stamped 1700000000.200000000 s") as e:
        _read(path)
    assert e.value.field == "pose_topic" and e.value.value == "/pose"
    assert "(messages 20 and 21); 19 repeated stamps in all" in str(e.value)


def test_two_wheel_speeds_with_one_stamp_are_refused(tmp_path):
    stamps = [T0 + k * DT for k in range(N)]
    stamps[5] = stamps[4]
    with pytest.raises(omnismc.ParameterError, match="'/wheels' \\(wheel_topic\\) has two messages") as e:
        _read(_bag(tmp_path / "b", wheel_ns=stamps), wheel_topic="/wheels")
    assert e.value.field == "wheel_topic"


def test_wheel_speeds_out_of_order_are_sorted_by_stamp(tmp_path):
    stamps = [T0 + k * DT for k in range(N)]
    stamps[3], stamps[4] = stamps[4], stamps[3]  # message 3 (speed 3) stamped after message 4
    log = _read(_bag(tmp_path / "b", wheel_ns=stamps), wheel_topic="/wheels")
    expected = np.arange(N, dtype=float)
    expected[[3, 4]] = [4.0, 3.0]
    np.testing.assert_allclose(log.wheel_speeds[:, 0], expected, atol=1e-9)


@pytest.mark.parametrize(
    "joints",
    ["wheel_1", ("wheel_1", "wheel_2"), ["wheel_1", "wheel_2", "wheel_2"], ["a", "b", "c", "d"], [1, 2, 3], b"xyz"],
)
def test_joints_are_three_distinct_names_checked_up_front(tmp_path, joints):
    # Up front: no bag at the path, and the refusal is still about joints.
    with pytest.raises(omnismc.ParameterError, match="a list of 3 distinct wheel joint names") as e:
        read_rosbag(tmp_path / "nothing", joints=joints)
    assert e.value.field == "joints"
    if isinstance(joints, str):
        assert "a str is one name" in str(e.value)


def test_joints_order_the_wheels_and_a_short_message_names_its_topic(tmp_path):
    log = _read(_bag(tmp_path / "b"), joints=["wheel_3", "wheel_1", "wheel_2"])
    np.testing.assert_array_equal(log.inputs[5], [2.5, 5.0, -5.0])
    np.testing.assert_allclose(log.wheel_speeds[5], [1.5, 0.5, 1.0])
    short = _bag(tmp_path / "s", effort=lambda k: [k, -k] if k == 9 else [k, -k, k])
    with pytest.raises(
        omnismc.ParameterError, match="message 9 of '/cmd' \\(input_topic\\).*3 joints but has 2 effort"
    ):
        _read(short, joints=["wheel_3", "wheel_1", "wheel_2"])
    with pytest.raises(omnismc.ParameterError, match="has 2 effort values: expected 3") as e:
        _read(short)
    assert e.value.field == "input_topic"
    with pytest.raises(omnismc.ParameterError, match="names the joints") as e:
        _read(_bag(tmp_path / "n"), joints=["left", "right", "back"])
    assert e.value.field == "joints"


# ----- nothing left out without a word ----------------------------------------------------------


def test_inputs_outside_the_poses_are_counted_in_a_warning(tmp_path):
    path = _bag(tmp_path / "b", n_inputs=N + 4, input_ns=lambda k: T0 + (k - 2) * DT)
    with pytest.warns(omnismc.DroppedMessagesWarning, match="4 of the 44 inputs of '/cmd' left out: 2 before") as w:
        log = _read(path)
    assert len(log) == N and "2 after the last (1700000000.390000000 s)" in str(w[0].message)


def test_inputs_outside_the_wheel_speeds_are_counted_in_a_warning(tmp_path):
    path = _bag(tmp_path / "b", wheel_ns=[T0 + k * DT for k in range(5, N)])
    with pytest.warns(omnismc.DroppedMessagesWarning, match="5 of the 40 inputs .* 5 outside the wheel speeds"):
        log = _read(path, wheel_topic="/wheels")
    assert len(log) == N - 5
    np.testing.assert_allclose(log.wheel_speeds[:, 0], np.arange(N - 5), atol=1e-9)


def test_wheel_speeds_some_messages_lack_are_left_out_with_a_warning(tmp_path):
    path = _bag(tmp_path / "b", velocity=lambda k: [] if k in (3, 8) else [k, k, k])
    with pytest.warns(omnismc.DroppedMessagesWarning, match="wheel speeds of '/cmd' .* 38 of its 40 messages"):
        log = _read(path)
    assert log.wheel_speeds is None and len(log) == N


def test_a_bag_that_aligns_reads_without_a_warning(tmp_path, recwarn):
    log = _read(_bag(tmp_path / "b"))
    assert len(log) == N and log.wheel_speeds is not None
    assert not [w for w in recwarn if issubclass(w.category, omnismc.DroppedMessagesWarning)]


@pytest.mark.parametrize("path", [3, b"bag", None, ""])
def test_a_path_that_is_not_a_path_is_refused(path):
    with pytest.raises(omnismc.ParameterError, match="expected a file path") as e:
        read_rosbag(path)
    assert e.value.field == "path"


def test_joints_for_a_topic_without_names_are_refused(tmp_path):
    with pytest.raises(omnismc.ParameterError, match="message 0 of '/cmd' .* names no joints") as e:
        _read(_bag(tmp_path / "b", names=()), joints=["wheel_1", "wheel_2", "wheel_3"])
    assert e.value.field == "joints"
    run = omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.05, record_every=10))
    path = omnismc.logs.write_rosbag(run, tmp_path / "run")
    with pytest.raises(omnismc.ParameterError, match="no topic read holds them") as e:
        read_rosbag(path, pose_topic="/odom", input_topic="/sliding", joints=["a", "b", "c"])
    assert e.value.field == "joints"


# ----- writing ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def run():
    return omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.05, record_every=10))


def _log(start_time=100.0):
    return Log(np.arange(5) * 0.1, np.zeros((5, 3)), np.ones((5, 3)), start_time=start_time)


@pytest.mark.parametrize(
    "topics",
    [
        {"odometry": "/x", "reference": "/x"},
        {"reference": "/odom"},  # the default odometry topic
        {"inputs": "/sliding"},
    ],
)
def test_two_message_types_on_one_topic_are_refused_up_front(run, tmp_path, topics):
    with pytest.raises(omnismc.ParameterError, match="a topic holds one message type") as e:
        write_rosbag(run, tmp_path / "b", topics=topics)
    assert e.value.field in {f"topics.{k}" for k in topics} and not (tmp_path / "b").exists()


def test_a_log_may_rename_a_topic_it_does_not_write(tmp_path):
    # A log writes no /reference nor /sliding: their names are free.
    path = write_rosbag(_log(), tmp_path / "b", topics={"inputs": "/reference"})
    assert read_rosbag(path).inputs.shape == (5, 3)


@pytest.mark.parametrize("name", ["odom", "/a//b", "/a/", "/1a", "/a/2b", "/a b", "/", "", "~/x", "/a-b", 3, None])
def test_an_invalid_topic_name_is_refused(run, tmp_path, name):
    with pytest.raises(omnismc.ParameterError, match="expected a fully qualified ROS 2 topic name") as e:
        write_rosbag(run, tmp_path / "b", topics={"odometry": name})
    assert e.value.field == "topics.odometry" and e.value.value == name


def test_valid_topic_names_are_written(run, tmp_path):
    topics = {"odometry": "/robot_1/odom", "inputs": "/_private/wheel_cmd2", "sliding": "/S", "reference": "/ref"}
    path = write_rosbag(run, tmp_path / "b", topics=topics)
    assert read_rosbag(path, pose_topic="/robot_1/odom", input_topic="/_private/wheel_cmd2").inputs.shape[1] == 3


def test_an_explicit_start_time_of_zero_is_kept(tmp_path):
    assert read_rosbag(write_rosbag(_log(100.0), tmp_path / "own")).start_time == pytest.approx(100.0)
    assert read_rosbag(write_rosbag(_log(100.0), tmp_path / "zero", start_time=0.0)).start_time == 0.0


@pytest.mark.parametrize(
    "start, says",
    [
        (math.nan, "a finite number"),
        (math.inf, "a finite number"),
        ("x", "a finite number"),
        (True, "a finite number"),
        (-0.05, "a time >= -t\\[0\\] = 0.0 s"),
        (1e10, "before 2\\*\\*31 s since the epoch"),
        (1e20, "before 2\\*\\*31 s since the epoch"),
        (2.0**31 - 0.4, "a time < 2\\*\\*31 - t\\[-1\\]"),
    ],
)
def test_a_start_time_a_stamp_cannot_hold_is_refused_up_front(tmp_path, start, says):
    with pytest.raises(omnismc.ParameterError, match=says) as e:
        write_rosbag(_log(), tmp_path / "b", start_time=start)
    assert e.value.field == "start_time" and not (tmp_path / "b").exists()


def test_the_last_second_a_stamp_holds_is_written(tmp_path):
    last = 2.0**31 - 1 - 0.4  # t[-1] = 0.4 s: the last stamp at 2**31 - 1 s
    back = read_rosbag(write_rosbag(_log(), tmp_path / "b", start_time=last))
    assert back.start_time == pytest.approx(last) and back.t[-1] == pytest.approx(0.4)


def test_a_run_without_its_trace_is_refused(tmp_path):
    (untraced,) = omnismc.simulate_batch([omnismc.paper_scenario("smc", t_end=0.05)], trace=False)
    with pytest.raises(omnismc.ParameterError, match="trace=True") as e:
        write_rosbag(untraced, tmp_path / "b")
    assert e.value.field == "run" and not (tmp_path / "b").exists()


@pytest.mark.parametrize("path", [3, b"bag", None, ""])
def test_a_write_path_that_is_not_a_path_is_refused(run, tmp_path, monkeypatch, path):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(omnismc.ParameterError, match="expected a file path") as e:
        write_rosbag(run, path)
    assert e.value.field == "path" and list(tmp_path.iterdir()) == []


def test_times_no_stamp_holds_are_named_as_the_runs_or_the_logs(tmp_path):
    # t up to 1e10 s wrapped past int64 nanoseconds, reported "before the epoch".
    long = Log(np.array([0.0, 1e10]), np.zeros((2, 3)), np.ones((2, 3)))
    with pytest.raises(omnismc.ParameterError, match="times spanning less than 2\\*\\*31 s") as e:
        write_rosbag(long, tmp_path / "long")
    assert e.value.field == "run"
    with pytest.raises(omnismc.ParameterError, match="the log's own: give start_time=") as e:
        write_rosbag(_log(start_time=3e9), tmp_path / "late")
    assert e.value.field == "start_time" and e.value.value == 3e9
    assert read_rosbag(write_rosbag(_log(start_time=3e9), tmp_path / "b", start_time=1e9)).start_time == 1e9
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]


def test_yaw_of_is_exact_for_any_scale_and_refuses_a_zero_quaternion() -> None:
    # Found by a hostile pass: the unit formula read 1.761 rad for a yaw of 0.7 scaled by 3, and
    # 0 for (0, 0, 0, 0).
    import math

    from omnismc import logs

    for scale in (1.0, 3.0, 1e-3, 1.001):
        yaw = logs.yaw_of(0.0, 0.0, scale * math.sin(0.35), scale * math.cos(0.35))
        assert abs(yaw - 0.7) < 1e-12, (scale, yaw)
    for bad in ((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, math.nan, 1.0), (0.0, 0.0, math.inf, 1.0)):
        with pytest.raises(omnismc.ParameterError, match="has no yaw") as e:
            logs.yaw_of(*bad)
        assert e.value.field == "quaternion"


def test_the_input_topic_found_by_type_is_never_the_wheel_topic(tmp_path):
    # Found by a hostile pass: with wheel_topic given and input_topic not, the wheel speeds' own
    # topic could be taken as the inputs (then "has 0 message(s)").
    path = _bag(tmp_path / "b", wheel_ns=[T0 + k * DT for k in range(N)])
    log = read_rosbag(path, pose_topic="/pose", wheel_topic="/wheels")
    assert log.columns["u1"].startswith("/cmd") and log.wheel_speeds is not None


@pytest.mark.parametrize("start_time", [1e300, -1e300, 1e20])
def test_a_start_time_beyond_any_stamp_is_a_parameter_error(tmp_path, start_time):
    # Found by a hostile pass: 1e300 s overflowed to inf nanoseconds (a bare OverflowError).
    log = Log(np.arange(5) * 0.01, np.zeros((5, 3)), np.zeros((5, 3)))
    with pytest.raises(omnismc.ParameterError) as e:
        write_rosbag(log, tmp_path / "bag", start_time=start_time)
    assert e.value.field == "start_time" and not (tmp_path / "bag").exists()


def test_times_closer_than_a_nanosecond_are_refused_as_the_logs(tmp_path):
    # Found by a hostile pass: times 1e-10 s apart were written as repeated stamps, a bag that
    # read_rosbag then refused ("two messages stamped ...").
    t = np.array([0.0, 1e-10, 2e-10, 1.0])
    close = Log(t, np.zeros((4, 3)), np.ones((4, 3)), start_time=1.7e9)
    with pytest.raises(omnismc.ParameterError, match="t\\[0\\] = 0.0 s and t\\[1\\] = 1e-10 s") as e:
        write_rosbag(close, tmp_path / "close")
    assert e.value.field == "run" and list(tmp_path.iterdir()) == []
    apart = Log(t * 10, np.zeros((4, 3)), np.ones((4, 3)), start_time=1.7e9)  # 1 ns apart: kept
    assert np.array_equal(read_rosbag(write_rosbag(apart, tmp_path / "b")).t, t * 10)
