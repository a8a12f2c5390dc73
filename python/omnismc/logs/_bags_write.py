"""Writing a run or a :class:`Log` as a ROS 2 bag (:func:`write_rosbag`): sqlite3 or MCAP storage,
through the ``rosbags`` library (``pip install 'omnismc[ros]'``), no ROS installation needed."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Mapping, Optional, Union

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ._bags import FRAMES, TOPICS, WHEEL_NAMES, _rosbags, _typestore
from ._log import Array, Log, wheel_speeds


def _write_bag(path: Path, storage: str, fill: Any) -> None:
    """Writes a bag at ``path`` whole or not at all: into a temporary folder beside it, renamed
    once complete; ``path`` must not exist (bags are not overwritten)."""
    rb = _rosbags()
    plugins = {"mcap": rb.rosbag2.StoragePlugin.MCAP, "sqlite3": rb.rosbag2.StoragePlugin.SQLITE3}
    if storage not in plugins:
        raise ParameterError(
            f"invalid storage = {storage!r}: expected 'mcap' or 'sqlite3'",
            field="storage",
            value=storage,
            expected="'mcap' or 'sqlite3'",
        )
    if os.path.lexists(path):
        raise ParameterError(
            f"cannot write the bag {str(path)!r}: it exists (a bag is never overwritten)",
            field="path",
            value=str(path),
            expected="a path that does not exist yet",
        )
    folder = path.parent if str(path.parent) else Path(".")
    try:
        tmp = Path(tempfile.mkdtemp(dir=folder, prefix=f".{path.name}.", suffix=".partial"))
    except OSError as e:
        raise ParameterError(
            f"cannot write the bag {str(path)!r}: {e.strerror or e}",
            field="path",
            value=str(path),
            expected="a folder that can be written",
        ) from None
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
        raise ParameterError(
            f"cannot write the bag {str(path)!r}: {e.strerror or e}",
            field="path",
            value=str(path),
            expected="a path that can be written",
        ) from None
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


def _stamps(t: Array, start_time: float) -> npt.NDArray[np.int64]:
    ns = np.round(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64) + int(round(start_time * 1e9))
    if np.any(ns < 0):
        raise ParameterError(
            "cannot write a bag with times before the epoch: give start_time >= -t[0]",
            field="start_time",
            value=start_time,
            expected="times at or after 0 since the epoch",
        )
    return ns


def write_rosbag(
    run: Any,
    path: Union[str, Path],
    *,
    storage: str = "mcap",
    start_time: float = 0.0,
    topics: Optional[Mapping[str, str]] = None,
) -> Path:
    """A run as a ROS 2 bag at ``path`` (a new folder), in MCAP storage (``storage="sqlite3"`` for
    the older one), so that ``ros2 bag play``, RViz and Foxglove show simulation and robot side by
    side; :func:`read_rosbag` reads it back.

    ``run`` is an :class:`omnismc.SimResult` or a :class:`Log`. Topics (rename any with
    ``topics={"odometry": ..., "reference": ..., "inputs": ..., "sliding": ...}``):

    - ``/odom`` ``nav_msgs/msg/Odometry`` in frame ``odom``, child ``base_link``: the pose (the
      heading as a quaternion about z) and, for a run, the twist in the body frame (REP 105);
    - ``/reference`` ``geometry_msgs/msg/PoseStamped`` (a run): the reference pose;
    - ``/wheel_commands`` ``sensor_msgs/msg/JointState``, joints ``wheel_1..3``: ``effort`` the
      wheel inputs, ``velocity`` the wheel speeds (rad/s; a run's from its plant, a log's when it
      has them);
    - ``/sliding`` ``std_msgs/msg/Float64MultiArray`` (a run): the sliding variables.

    Stamps are ``start_time + t`` in ns (``start_time`` s since the epoch, default 0). The bag is
    written whole or not at all, and an existing ``path`` is refused. Returns ``path``."""
    p = Path(path)
    names = dict(TOPICS)
    for key, topic in (topics or {}).items():
        if key not in TOPICS:
            raise ParameterError(
                f"unknown topic key {key!r}: expected one of {list(TOPICS)}",
                field=f"topics.{key}",
                value=topic,
                expected=f"one of {list(TOPICS)}",
            )
        if not (isinstance(topic, str) and topic.startswith("/")):
            raise ParameterError(
                f"invalid topics.{key} = {topic!r}: expected a topic name such as '/odom'",
                field=f"topics.{key}",
                value=topic,
                expected="a topic name starting with '/'",
            )
        names[key] = topic
    if isinstance(run, Log):
        t, pose, inputs, wheel = run.t, run.pose, run.inputs, run.wheel_speeds
        twist = reference = sliding = None
        start = start_time or run.start_time
    elif all(hasattr(run, a) for a in ("t", "state", "control", "reference", "sliding", "scenario")):
        t, pose, inputs = np.asarray(run.t), np.asarray(run.state)[:, :3], np.asarray(run.control)
        state = np.asarray(run.state)
        c, s = np.cos(state[:, 2]), np.sin(state[:, 2])
        twist = np.column_stack([c * state[:, 3] + s * state[:, 4], -s * state[:, 3] + c * state[:, 4], state[:, 5]])
        reference, sliding = np.asarray(run.reference), np.asarray(run.sliding)
        wheel = wheel_speeds(run.scenario.plant_params, state)
        start = start_time
    else:
        raise ParameterError(
            f"invalid run = {type(run).__name__}: expected an omnismc.SimResult or an omnismc.logs.Log",
            field="run",
            value=repr(run)[:80],
            expected="an omnismc.SimResult or Log",
        )
    ns = _stamps(t, start)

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
