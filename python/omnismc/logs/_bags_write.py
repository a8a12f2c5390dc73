"""Writing a run or a `Log` as a ROS 2 bag (`write_rosbag`): sqlite3 or MCAP storage,
through the ``rosbags`` library (``pip install rosbags``), no ROS installation needed."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from .. import _args
from ._bags import FRAMES, TOPICS, WHEEL_NAMES, _rosbags, _typestore
from ._log import Array, Log, wheel_speeds


def _write_bag(path: Path, storage: str, fill: Any) -> None:
    """Writes a bag at ``path`` whole or not at all: into a temporary folder beside it, renamed
    once complete; ``path`` must not exist (bags are not overwritten). ``storage``: ``"mcap"`` or
    ``"sqlite3"`` (checked by the caller)."""
    rb = _rosbags()
    plugins = {"mcap": rb.rosbag2.StoragePlugin.MCAP, "sqlite3": rb.rosbag2.StoragePlugin.SQLITE3}
    if os.path.lexists(path):
        raise _args.cannot(
            "path", path, "write the bag", "it exists (a bag is never overwritten)", "a path that does not exist yet"
        )
    folder = path.parent if str(path.parent) else Path(".")
    try:
        tmp = Path(tempfile.mkdtemp(dir=folder, prefix=f".{path.name}.", suffix=".partial"))
    except OSError as e:
        raise _args.cannot("path", path, "write the bag", e, "a folder that can be written") from None
    bag = tmp / path.name
    try:
        try:
            writer = rb.rosbag2.Writer(bag, version=9, storage_plugin=plugins[storage])
        except TypeError:  # rosbags before 0.10: no version argument
            writer = rb.rosbag2.Writer(bag, storage_plugin=plugins[storage])
        if storage == "mcap":
            # zstd inside the MCAP file, chunk by chunk (rosbags >= 0.10.9), the metadata saying no
            # compression: what Foxglove and ros2 bag read as they are. (rosbag2's file or message
            # compression, the other modes, makes files Foxglove cannot open.)
            rb2 = rb.rosbag2
            writer.set_compression(rb2.CompressionMode.STORAGE, rb2.CompressionFormat.ZSTD)
        with writer:
            fill(writer, _typestore())
        os.replace(bag, path)
    except OSError as e:
        raise _args.cannot("path", path, "write the bag", e, "a path that can be written") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _header(store: Any, ns: int, frame: str) -> Any:
    T = store.types
    return T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id=frame
    )


def _quaternion(store: Any, phi: float) -> Any:
    """The rotation by ``phi`` (rad) about z."""
    return store.types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(phi / 2.0), w=math.cos(phi / 2.0))


def _pose(store: Any, x: float, y: float, phi: float) -> Any:
    T = store.types
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0), orientation=_quaternion(store, phi)
    )


def _transform(store: Any, ns: int, x: float, y: float, phi: float) -> Any:
    """The tf2 transform odom → base_link at the stamp ``ns``: the robot at ``(x, y, phi)`` (m, m, rad)."""
    T = store.types
    return T["tf2_msgs/msg/TFMessage"](
        transforms=[
            T["geometry_msgs/msg/TransformStamped"](
                header=_header(store, ns, FRAMES[0]),
                child_frame_id=FRAMES[1],
                transform=T["geometry_msgs/msg/Transform"](
                    translation=T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=0.0),
                    rotation=_quaternion(store, phi),
                ),
            )
        ]
    )


#: The message type of each kind of topic `write_rosbag` writes.
TYPES = {
    "odometry": "nav_msgs/msg/Odometry",
    "reference": "geometry_msgs/msg/PoseStamped",
    "inputs": "sensor_msgs/msg/JointState",
    "sliding": "std_msgs/msg/Float64MultiArray",
    "tf": "tf2_msgs/msg/TFMessage",
}


#: The last second a ROS 2 stamp holds: builtin_interfaces/msg/Time's ``sec`` is an int32
#: (2038-01-19 03:14:07 UTC).
LAST_STAMP_SECOND = 2**31 - 1


#: The first time (s since the epoch) read as a real one: 2000-01-01 00:00:00 UTC. A log whose
#: ``start_time`` is 0 and whose times start before it has relative times, not a clock's.
REAL_TIME_FROM = 946_684_800.0


def _start(own: Optional[float], t0: float) -> Tuple[float, str]:
    """The bag's start time (s since the epoch) when none is given, and whose it is (for an error
    message): a log's own ``start_time`` (or its times themselves when they are a clock's: from
    `REAL_TIME_FROM` on); the time of writing for a run (``own`` None) or a log of relative
    times and no start time (``own`` 0)."""
    if own is not None and (own != 0.0 or t0 >= REAL_TIME_FROM):
        return own, "the log's own"
    return time.time(), "the time of writing"


def _stamps(t: Array, start_time: float, whose: str = "") -> npt.NDArray[np.int64]:
    """The stamps (ns since the epoch) ``start_time + t``; a first one before the epoch, or a last
    one past `LAST_STAMP_SECOND`, is refused as ``start_time``'s (``whose``: where it came from
    when not given), or as the run's when its times span more than a stamp holds or two of them
    round to the same nanosecond."""
    span = float(t[-1]) - float(t[0])
    if span >= 2.0**31:
        raise _args.refuse(
            "run",
            f"times t[0] = {float(t[0])!r} s to t[-1] = {float(t[-1])!r} s",
            "times spanning less than 2**31 s, what ROS 2 stamps hold (their sec is an int32)",
        )
    # Held within ±2**40 s before the product (1e300 s was inf ns: a bare OverflowError): the stamps'
    # checks below refuse anything that far, naming start_time as given.
    start_ns = int(round(min(max(start_time, -(2.0**40)), 2.0**40) * 1e9))
    first, last = int(round(float(t[0]) * 1e9)) + start_ns, int(round(float(t[-1]) * 1e9)) + start_ns
    whose = f" ({whose}: give start_time= to write it at another time)" if whose else ""
    if first < 0:
        raise _args.refuse(
            "start_time",
            start_time,
            f"a time >= -t[0] = {0.0 - float(t[0])!r} s: the stamps start_time + t are seconds since the epoch, and "
            f"the first may not be before it{whose}",
        )
    if last // 1_000_000_000 > LAST_STAMP_SECOND:
        raise _args.refuse(
            "start_time",
            start_time,
            f"a time < 2**31 - t[-1] = {2.0**31 - float(t[-1])!r} s: the last stamp, start_time + t[-1], must be "
            "before 2**31 s since the epoch (2038-01-19 03:14:08 UTC), the end of a ROS 2 stamp (its sec is an "
            f"int32){whose}",
        )
    relative = np.round(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64)
    same = np.flatnonzero(np.diff(relative) <= 0)
    if same.size:
        k = int(same[0])
        raise _args.refuse(
            "run",
            f"times t[{k}] = {float(t[k])!r} s and t[{k + 1}] = {float(t[k + 1])!r} s",
            "times at least 1 ns apart: a ROS 2 stamp counts nanoseconds, and a topic holds one message a stamp",
        )
    return relative + start_ns


def _topic_names(topics: Optional[Mapping[str, str]], written: Sequence[str]) -> Dict[str, str]:
    """The topic of each kind (`TOPICS`, renamed by ``topics``): fully qualified ROS 2
    names, and the ``written`` ones all different (a topic holds one message type)."""
    if topics is not None and not isinstance(topics, Mapping):
        raise _args.refuse("topics", topics, f"None or a dict of topic names by kind, kinds {list(TOPICS)}")
    names = dict(TOPICS)
    for key, topic in (topics or {}).items():
        if key not in TOPICS:
            raise _args.unknown(f"topics.{key}", topic, f"topic key {key!r}", TOPICS)
        names[key] = _args.ros_topic(f"topics.{key}", topic)
    seen: Dict[str, str] = {}
    for key in written:
        if names[key] in seen:
            other = seen[names[key]]
            renamed = key if key in (topics or {}) else other
            raise _args.refuse(
                f"topics.{renamed}",
                names[renamed],
                f"a topic of its own: {names[key]!r} is the topic of both {other} ({TYPES[other]}) and {key} "
                f"({TYPES[key]}), and a topic holds one message type",
            )
        seen[names[key]] = key
    return names


def _series(run: Any) -> Tuple[Dict[str, Any], Optional[float]]:
    """The arrays of a run or a `Log` to write (``t``, ``pose``, ``inputs``, ``wheel``,
    ``twist``, ``reference``, ``sliding``; None where it has none), and its own start time (s
    since the epoch: a log's; None for a run, which has none)."""
    if isinstance(run, Log):
        series = dict(t=run.t, pose=run.pose, inputs=run.inputs, wheel=run.wheel_speeds)
        return {**series, "twist": None, "reference": None, "sliding": None}, float(run.start_time)
    if not all(hasattr(run, a) for a in ("t", "state", "control", "reference", "sliding", "scenario")):
        expected = "an omnismc.SimResult or an omnismc.logs.Log"
        raise _args.refuse("run", repr(run)[:80], expected, shown=type(run).__name__)
    t, state = np.asarray(run.t), np.asarray(run.state)
    if len(t) == 0:
        raise _args.refuse(
            "run",
            run,
            "a run with its trace: this one has none (simulate_batch(..., trace=False) keeps only the metrics); "
            "simulate it with trace=True, the default, to write it as a bag",
        )
    c, s = np.cos(state[:, 2]), np.sin(state[:, 2])
    twist = np.column_stack([c * state[:, 3] + s * state[:, 4], -s * state[:, 3] + c * state[:, 4], state[:, 5]])
    series = dict(t=t, pose=state[:, :3], inputs=np.asarray(run.control), twist=twist)
    series.update(reference=np.asarray(run.reference), sliding=np.asarray(run.sliding))
    return {**series, "wheel": wheel_speeds(run.scenario.plant_params, state)}, None


def write_rosbag(
    run: Any,
    path: Union[str, Path],
    *,
    storage: str = "mcap",
    start_time: Optional[float] = None,
    topics: Optional[Mapping[str, str]] = None,
) -> Path:
    """Writes a run as a ROS 2 bag that ``ros2 bag play``, RViz and Foxglove show as it is.

    Topics (rename any with ``topics=``):

    - ``/odom`` ``nav_msgs/msg/Odometry`` in frame ``odom``, child ``base_link``: the pose (the
      heading as a quaternion about z) and, for a run, the twist in the body frame (REP 105);
    - ``/tf`` ``tf2_msgs/msg/TFMessage``: the transform odom → base_link, the same pose at the
      same stamps (what a 3D panel draws the robot with: choose ``odom`` as its fixed frame);
    - ``/reference`` ``geometry_msgs/msg/PoseStamped`` (a run): the reference pose;
    - ``/wheel_commands`` ``sensor_msgs/msg/JointState``, joints ``wheel_1..3``: ``effort`` the
      wheel inputs, ``velocity`` the wheel speeds (rad/s; a run's from its plant, a log's when it
      has them);
    - ``/sliding`` ``std_msgs/msg/Float64MultiArray`` (a run): the sliding variables.

    Messages are CDR with their ``ros2msg`` schemas; in MCAP storage its chunks are
    zstd-compressed inside the file (the bag's metadata says no rosbag2 compression, so the
    ``.mcap`` file opens as it is). The bag is written whole or not at all; ``read_rosbag``
    reads it back.

    Parameters
    ----------
    run : omnismc.SimResult or omnismc.logs.Log
        A simulated run with its trace, or a robot's log.
    path : str or pathlib.Path
        The bag's folder, which must not exist yet (a bag is never overwritten).
    storage : {"mcap", "sqlite3"}, default "mcap"
        The storage plugin (``"sqlite3"``: the older ``.db3``, uncompressed).
    start_time : float, optional
        The time of ``t = 0``, s since the epoch (UTC): the stamps are ``start_time + t``, in ns.
        Default: a log's own ``start_time`` (or its times as they are, when they are a clock's:
        from 2000-01-01 on); for a run, or a log of relative times with no start time, the time
        of writing, so that a bag never starts in 1970 (give it to write the same bytes twice).
        The stamps must lie from the epoch to 2038-01-19 03:14:07 UTC (a ROS 2 stamp's seconds
        are an int32).
    topics : dict of str, optional
        Topic names by kind, keys among ``"odometry"``, ``"tf"``, ``"reference"``, ``"inputs"``,
        ``"sliding"``: fully qualified ROS 2 names, one a kind.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    omnismc.ParameterError
        An argument out of its range (naming it), an existing ``path``, or stamps a ROS 2 stamp
        cannot hold: checked before anything is written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from omnismc.logs import Log, read_rosbag, write_rosbag
    >>> t = np.arange(5) * 0.1
    >>> log = Log(t, np.c_[t, 0 * t, 0 * t], np.ones((5, 3)), start_time=1.7e9)
    >>> bag = write_rosbag(log, pathlib.Path(tempfile.mkdtemp()) / "log")
    >>> read_rosbag(bag).start_time
    1700000000.0
    """
    p = _args.path("path", path)
    if storage not in ("mcap", "sqlite3"):
        raise _args.refuse("storage", storage, "'mcap' or 'sqlite3'")
    data, own_start = _series(run)
    written = ["odometry", "tf", "inputs"] + ([] if data["reference"] is None else ["reference", "sliding"])
    names = _topic_names(topics, written)
    if start_time is None:
        start, whose = _start(own_start, float(data["t"][0]))
    else:
        start, whose = _args.real("start_time", start_time), ""
    ns = _stamps(data["t"], start, whose)
    t, pose, inputs, wheel = data["t"], data["pose"], data["inputs"], data["wheel"]
    twist, reference, sliding = data["twist"], data["reference"], data["sliding"]

    def fill(writer: Any, store: Any) -> None:
        T = store.types
        odom = writer.add_connection(names["odometry"], "nav_msgs/msg/Odometry", typestore=store)
        tf = writer.add_connection(names["tf"], TYPES["tf"], typestore=store)
        cmd = writer.add_connection(names["inputs"], "sensor_msgs/msg/JointState", typestore=store)
        ref = (
            None
            if reference is None
            else writer.add_connection(names["reference"], "geometry_msgs/msg/PoseStamped", typestore=store)
        )
        sl = (
            None
            if sliding is None
            else writer.add_connection(names["sliding"], "std_msgs/msg/Float64MultiArray", typestore=store)
        )
        zeros36 = np.zeros(36)
        layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        empty = np.zeros(0)
        for k in range(len(t)):
            stamp = int(ns[k])
            tw = (0.0, 0.0, 0.0) if twist is None else twist[k]
            msg = T["nav_msgs/msg/Odometry"](
                header=_header(store, stamp, FRAMES[0]),
                child_frame_id=FRAMES[1],
                pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=_pose(store, *pose[k]), covariance=zeros36),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                    twist=T["geometry_msgs/msg/Twist"](
                        linear=T["geometry_msgs/msg/Vector3"](x=float(tw[0]), y=float(tw[1]), z=0.0),
                        angular=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=float(tw[2])),
                    ),
                    covariance=zeros36,
                ),
            )
            writer.write(odom, stamp, store.serialize_cdr(msg, "nav_msgs/msg/Odometry"))
            writer.write(tf, stamp, store.serialize_cdr(_transform(store, stamp, *pose[k]), TYPES["tf"]))
            js = T["sensor_msgs/msg/JointState"](
                header=_header(store, stamp, FRAMES[1]),
                name=list(WHEEL_NAMES),
                position=empty,
                velocity=empty if wheel is None else np.asarray(wheel[k], dtype=np.float64),
                effort=np.asarray(inputs[k], dtype=np.float64),
            )
            writer.write(cmd, stamp, store.serialize_cdr(js, "sensor_msgs/msg/JointState"))
            if ref is not None and reference is not None:
                ps = T["geometry_msgs/msg/PoseStamped"](
                    header=_header(store, stamp, FRAMES[0]), pose=_pose(store, *reference[k])
                )
                writer.write(ref, stamp, store.serialize_cdr(ps, "geometry_msgs/msg/PoseStamped"))
            if sl is not None and sliding is not None:
                arr = T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(sliding[k], dtype=np.float64))
                writer.write(sl, stamp, store.serialize_cdr(arr, "std_msgs/msg/Float64MultiArray"))

    _write_bag(p, storage, fill)
    return p
