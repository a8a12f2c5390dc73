"""Bags as Foxglove and RViz read them (issue 36): stamps from the log's real start or the given
one (never 1970), a /tf topic (odom -> base_link) equal to the odometry, zstd-compressed MCAP
chunks, and schemas and CDR channels in the file's summary, checked against the MCAP format
itself (and by the mcap package's reader when it is installed)."""

import importlib.util
import io
import struct
import time
from pathlib import Path

import numpy as np
import pytest

import omnismc
from omnismc.logs import Log, read_rosbag, write_rosbag

pytestmark = pytest.mark.skipif(importlib.util.find_spec("rosbags") is None, reason="pip install rosbags")

START = 1_700_000_000.25  # s since the epoch: 2023-11-14 22:13:20.25 UTC


@pytest.fixture(scope="module")
def run():
    return omnismc.simulate(omnismc.paper_scenario("smc", t_end=0.05, record_every=10))


def _log(t0=0.0, start_time=0.0):
    t = t0 + np.arange(20) * 0.01
    return Log(t, np.c_[np.sin(t - t0), np.cos(t - t0), t - t0], np.ones((20, 3)), start_time=start_time)


def messages(path: Path) -> dict:
    """topic -> [(receive time ns, message)] of a bag, decoded by rosbags."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    out: dict = {}
    with Reader(path) as r:
        for c, ns, raw in r.messages():
            out.setdefault(c.topic, []).append((ns, store.deserialize_cdr(raw, c.msgtype)))
    return out


def stamp_ns(msg) -> int:  # type: ignore[no-untyped-def]
    """A message's header stamp (a TFMessage's: its transform's), ns."""
    header = msg.transforms[0].header if hasattr(msg, "transforms") else msg.header
    return int(header.stamp.sec) * 10**9 + int(header.stamp.nanosec)


# ----- the MCAP format, read from its specification (mcap.dev/spec) -----------------------------

MAGIC = b"\x89MCAP0\r\n"


def _string(b: io.BytesIO) -> str:
    (n,) = struct.unpack("<I", b.read(4))
    return b.read(n).decode()


def records(path: Path) -> list:
    """The top-level records of an MCAP file: (opcode, fields) for schemas (0x03), channels
    (0x04), chunks (0x06) and chunk indexes (0x08); (opcode, None) for the others."""
    data = path.read_bytes()
    assert data[:8] == MAGIC and data[-8:] == MAGIC
    b = io.BytesIO(data[8:-8])
    out = []
    while True:
        head = b.read(9)
        if len(head) < 9:
            return out
        op, length = struct.unpack("<BQ", head)
        body = io.BytesIO(b.read(length))
        if op == 0x03:
            (sid,) = struct.unpack("<H", body.read(2))
            name, encoding = _string(body), _string(body)
            (n,) = struct.unpack("<I", body.read(4))
            out.append((op, dict(id=sid, name=name, encoding=encoding, data=body.read(n))))
        elif op == 0x04:
            cid, sid = struct.unpack("<HH", body.read(4))
            out.append((op, dict(id=cid, schema_id=sid, topic=_string(body), message_encoding=_string(body))))
        elif op == 0x06:
            body.read(8 + 8 + 8 + 4)
            out.append((op, dict(compression=_string(body))))
        elif op == 0x08:
            body.read(8 * 4)
            (n,) = struct.unpack("<I", body.read(4))
            body.read(n + 8)
            out.append((op, dict(compression=_string(body))))
        else:
            out.append((op, None))


# ----- stamps -----------------------------------------------------------------------------------


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_stamps_start_at_the_given_epoch(run, tmp_path, storage):
    bag = write_rosbag(run, tmp_path / "b", storage=storage, start_time=START)
    expected = int(round(START * 1e9)) + np.round(np.asarray(run.t) * 1e9).astype(np.int64)
    for topic, msgs in messages(bag).items():
        # Every message of every topic: the bag's receive time, and the header stamp of those with one.
        np.testing.assert_array_equal([ns for ns, _ in msgs], expected, err_msg=topic)
        if topic != "/sliding":  # Float64MultiArray has no header
            np.testing.assert_array_equal([stamp_ns(m) for _, m in msgs], expected, err_msg=topic)
    assert read_rosbag(bag).start_time == pytest.approx(START, abs=1e-6)


def test_without_a_start_time_a_run_is_stamped_when_written_not_in_1970(run, tmp_path):
    before = time.time_ns()
    bag = write_rosbag(run, tmp_path / "b")
    after = time.time_ns()
    first = min(ns for msgs in messages(bag).values() for ns, _ in msgs)
    assert before - 10**6 <= first <= after + 10**6
    log = read_rosbag(bag)
    np.testing.assert_allclose(log.t, run.t, rtol=0, atol=1e-9)


def test_a_logs_own_start_or_clock_times_are_kept_and_relative_times_start_now(tmp_path):
    own = read_rosbag(write_rosbag(_log(start_time=START), tmp_path / "own"))
    assert own.start_time == pytest.approx(START, abs=1e-6)
    # Times that are a clock's (from 2000 on), with no start time: kept as they are.
    clock = read_rosbag(write_rosbag(_log(t0=START), tmp_path / "clock"))
    assert clock.start_time == pytest.approx(START, abs=1e-6)
    # Relative times and no start time: the time of writing.
    before = time.time()
    now = read_rosbag(write_rosbag(_log(), tmp_path / "now"))
    assert before - 1e-3 <= now.start_time <= time.time() + 1e-3
    # An explicit 0 is the epoch, as asked.
    assert read_rosbag(write_rosbag(_log(), tmp_path / "zero", start_time=0.0)).start_time == 0.0


# ----- /tf --------------------------------------------------------------------------------------


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
@pytest.mark.parametrize("what", ["run", "log"])
def test_tf_holds_odom_to_base_link_equal_to_the_odometry(run, tmp_path, storage, what):
    source = run if what == "run" else _log(start_time=START)
    got = messages(write_rosbag(source, tmp_path / "b", storage=storage, start_time=START))
    tf, odom = got["/tf"], got["/odom"]
    assert len(tf) == len(odom) == len(source.t)
    for (tf_ns, m), (odom_ns, o) in zip(tf, odom):
        assert tf_ns == odom_ns and len(m.transforms) == 1
        (t,) = m.transforms
        assert (t.header.frame_id, t.child_frame_id) == ("odom", "base_link")
        assert (o.header.frame_id, o.child_frame_id) == ("odom", "base_link")
        assert stamp_ns(t) == stamp_ns(o) == tf_ns
        p, q = o.pose.pose.position, o.pose.pose.orientation
        tr, rot = t.transform.translation, t.transform.rotation
        assert (tr.x, tr.y, tr.z) == (p.x, p.y, p.z)
        assert (rot.x, rot.y, rot.z, rot.w) == (q.x, q.y, q.z, q.w)
    # The pose it carries is the source's.
    last = tf[-1][1].transforms[0].transform
    pose = np.asarray(run.state[-1, :3] if what == "run" else source.pose[-1])
    assert (last.translation.x, last.translation.y) == (pose[0], pose[1])
    assert 2 * np.arctan2(last.rotation.z, last.rotation.w) == pytest.approx(pose[2], abs=1e-12)


def test_tf_may_be_renamed_and_must_not_share_a_topic(run, tmp_path):
    got = messages(write_rosbag(run, tmp_path / "b", topics={"tf": "/robot/tf"}, start_time=START))
    assert "/robot/tf" in got and "/tf" not in got
    with pytest.raises(omnismc.ParameterError) as e:
        write_rosbag(run, tmp_path / "c", topics={"tf": "/odom"})
    assert e.value.field == "topics.tf" and not (tmp_path / "c").exists()


# ----- MCAP as Foxglove reads it ----------------------------------------------------------------


def test_mcap_chunks_are_zstd_and_the_summary_has_schemas_and_cdr_channels(run, tmp_path):
    bag = write_rosbag(run, tmp_path / "b", start_time=START)
    (mcap,) = bag.glob("*.mcap")  # one plain .mcap file, not rosbag2's .mcap.zstd
    recs = records(mcap)
    chunks = [f for op, f in recs if op == 0x06]
    indexes = [f for op, f in recs if op == 0x08]
    assert chunks and len(indexes) == len(chunks)
    assert {c["compression"] for c in chunks} == {c["compression"] for c in indexes} == {"zstd"}
    schemas = {f["id"]: f for op, f in recs if op == 0x03}
    channels = {f["topic"]: f for op, f in recs if op == 0x04}
    assert set(channels) == {"/odom", "/tf", "/reference", "/wheel_commands", "/sliding"}
    for topic, ch in channels.items():
        assert ch["message_encoding"] == "cdr", topic
        schema = schemas[ch["schema_id"]]
        assert schema["encoding"] == "ros2msg" and schema["data"], topic
    assert schemas[channels["/tf"]["schema_id"]]["name"] == "tf2_msgs/msg/TFMessage"
    # The rosbag2 metadata says no compression of its own: the .mcap opens as it is.
    from ruamel.yaml import YAML  # rosbags' own

    meta = YAML(typ="safe").load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["compression_mode"] in ("", None) and meta["compression_format"] in ("", None)
    assert meta["relative_file_paths"] == [mcap.name]


def test_the_mcap_package_reads_it_as_foxglove_would(run, tmp_path):
    pytest.importorskip("mcap", reason="the mcap package (pip install mcap) reads MCAP as Foxglove does")
    from mcap.reader import make_reader

    bag = write_rosbag(run, tmp_path / "b", start_time=START)
    (path,) = bag.glob("*.mcap")
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        by_topic = {c.topic: c for c in summary.channels.values()}
        assert {c.message_encoding for c in by_topic.values()} == {"cdr"}
        assert {summary.schemas[c.schema_id].encoding for c in by_topic.values()} == {"ros2msg"}
        assert summary.schemas[by_topic["/tf"].schema_id].name == "tf2_msgs/msg/TFMessage"
        times: dict = {}
        for _, channel, message in reader.iter_messages():
            times.setdefault(channel.topic, []).append(message.log_time)
    n = len(run.t)
    assert summary.statistics is not None and summary.statistics.message_count == 5 * n
    first = int(round(START * 1e9))
    for topic, ns in times.items():
        assert len(ns) == n and ns[0] == first, topic
