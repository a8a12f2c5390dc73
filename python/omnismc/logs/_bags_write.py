"""Writing a run or a :class:`Log` as a ROS 2 bag (:func:`write_rosbag`): sqlite3 or MCAP storage,
through the ``rosbags`` library (``pip install 'omnismc[ros]'``), no ROS installation needed."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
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


def _pose(store: Any, x: float, y: float, phi: float) -> Any:
    T = store.types
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(phi / 2.0), w=math.cos(phi / 2.0)),
    )


#: The message type of each kind of topic :func:`write_rosbag` writes.
TYPES = {
    "odometry": "nav_msgs/msg/Odometry",
    "reference": "geometry_msgs/msg/PoseStamped",
    "inputs": "sensor_msgs/msg/JointState",
    "sliding": "std_msgs/msg/Float64MultiArray",
}


#: The last second a ROS 2 stamp holds: builtin_interfaces/msg/Time's ``sec`` is an int32
#: (2038-01-19 03:14:07 UTC).
LAST_STAMP_SECOND = 2**31 - 1


def _stamps(t: Array, start_time: float, own: bool) -> npt.NDArray[np.int64]:
    """The stamps (ns since the epoch) ``start_time + t``; a first one before the epoch, or a last
    one past :data:`LAST_STAMP_SECOND`, is refused as ``start_time``'s (``own``: the log's own,
    not given), or as the run's when its times span more than a stamp holds."""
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
    whose = " (the log's own: give start_time= to write it at another time)" if own else ""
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
    return np.round(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64) + start_ns


def _topic_names(topics: Optional[Mapping[str, str]], written: Sequence[str]) -> Dict[str, str]:
    """The topic of each kind (:data:`TOPICS`, renamed by ``topics``): fully qualified ROS 2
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


def _series(run: Any) -> Tuple[Dict[str, Any], float]:
    """The arrays of a run or a :class:`Log` to write (``t``, ``pose``, ``inputs``, ``wheel``,
    ``twist``, ``reference``, ``sliding``; None where it has none), and its own start time (s
    since the epoch: a log's, 0 for a run)."""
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
    return {**series, "wheel": wheel_speeds(run.scenario.plant_params, state)}, 0.0


def write_rosbag(
    run: Any,
    path: Union[str, Path],
    *,
    storage: str = "mcap",
    start_time: Optional[float] = None,
    topics: Optional[Mapping[str, str]] = None,
) -> Path:
    """A run as a ROS 2 bag at ``path`` (a new folder), in MCAP storage (``storage="sqlite3"`` for
    the older one), so that ``ros2 bag play``, RViz and Foxglove show simulation and robot side by
    side; :func:`read_rosbag` reads it back.

    ``run`` is an :class:`omnismc.SimResult` with its trace or a :class:`Log`. Topics (rename any
    with ``topics={"odometry": ..., "reference": ..., "inputs": ..., "sliding": ...}``: fully
    qualified ROS 2 names, one a kind):

    - ``/odom`` ``nav_msgs/msg/Odometry`` in frame ``odom``, child ``base_link``: the pose (the
      heading as a quaternion about z) and, for a run, the twist in the body frame (REP 105);
    - ``/reference`` ``geometry_msgs/msg/PoseStamped`` (a run): the reference pose;
    - ``/wheel_commands`` ``sensor_msgs/msg/JointState``, joints ``wheel_1..3``: ``effort`` the
      wheel inputs, ``velocity`` the wheel speeds (rad/s; a run's from its plant, a log's when it
      has them);
    - ``/sliding`` ``std_msgs/msg/Float64MultiArray`` (a run): the sliding variables.

    Stamps are ``start_time + t`` in ns (``start_time`` s since the epoch; default: a log's own
    ``start_time``, 0 for a run), from the epoch to 2038-01-19 03:14:07 UTC (a ROS 2 stamp's
    seconds are an int32). The bag is written whole or not at all, and an existing ``path`` is
    refused. Every argument is checked before anything is written. Returns ``path``."""
    p = _args.path("path", path)
    if storage not in ("mcap", "sqlite3"):
        raise _args.refuse("storage", storage, "'mcap' or 'sqlite3'")
    data, own_start = _series(run)
    written = ["odometry", "inputs"] + ([] if data["reference"] is None else ["reference", "sliding"])
    names = _topic_names(topics, written)
    start = own_start if start_time is None else _args.real("start_time", start_time)
    ns = _stamps(data["t"], start, own=start_time is None and isinstance(run, Log))
    t, pose, inputs, wheel = data["t"], data["pose"], data["inputs"], data["wheel"]
    twist, reference, sliding = data["twist"], data["reference"], data["sliding"]

    def fill(writer: Any, store: Any) -> None:
        T = store.types
        odom = writer.add_connection(names["odometry"], "nav_msgs/msg/Odometry", typestore=store)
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
