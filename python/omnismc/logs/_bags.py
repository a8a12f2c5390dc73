"""Logs in ROS 2 bags (see :mod:`omnismc.logs`), sqlite3 or MCAP storage: read
(:func:`read_rosbag`) and written (:func:`write_rosbag`) through the ``rosbags`` library
(``pip install 'omnismc[ros]'``), no ROS installation needed."""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ._log import Array, Log, wheel_speeds

#: Message types read as a pose, and as inputs.
POSE_TYPES = ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseStamped")
INPUT_TYPES = ("std_msgs/msg/Float64MultiArray", "sensor_msgs/msg/JointState")
#: The topics :func:`write_rosbag` writes.
TOPICS = {"odometry": "/odom", "reference": "/reference", "inputs": "/wheel_commands", "sliding": "/sliding"}
#: The frames :func:`write_rosbag` names.
FRAMES = ("odom", "base_link")
WHEEL_NAMES = ("wheel_1", "wheel_2", "wheel_3")


def _rosbags() -> Any:
    """The rosbags package with its rosbag2 and typesys modules, or MissingExtraError naming the ros extra."""
    from .._extras import require

    for module in ("rosbags.rosbag2", "rosbags.typesys"):
        require("ros", module, "reading or writing a ROS 2 bag")
    return require("ros", "rosbags", "reading or writing a ROS 2 bag")


def _typestore() -> Any:
    rb = _rosbags()
    return rb.typesys.get_typestore(rb.typesys.Stores.ROS2_HUMBLE)


def yaw_of(x: Any, y: Any, z: Any, w: Any) -> Any:
    """The yaw of the quaternion ``(x, y, z, w)``, rad in (−π, π] (about z, as ROS's REP 103)."""
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _stamp(msg: Any, fallback: int) -> int:
    header = getattr(msg, "header", None)
    if header is None:
        return fallback
    s = header.stamp
    ns = int(s.sec) * 1_000_000_000 + int(s.nanosec)
    return ns if ns > 0 else fallback


def _no_bag(path: Path) -> ParameterError:
    return ParameterError(
        f"cannot read the bag {str(path)!r}: no such bag (a folder with metadata.yaml, or a .mcap or .db3 file)",
        field="path",
        value=str(path),
        expected="a ROS 2 bag",
    )


def _corrupt(path: Path, e: BaseException) -> ParameterError:
    return ParameterError(
        f"cannot read the bag {str(path)!r}: it is truncated or corrupt ({type(e).__name__}: {e})",
        field="path",
        value=str(path),
        expected="a complete ROS 2 bag (sqlite3 or MCAP storage)",
    )


def _messages(
    path: Path, topics: Dict[str, str], allowed: Mapping[str, Sequence[str]]
) -> Tuple[Dict[str, str], Dict[str, List[Tuple[int, Any]]]]:
    """The messages of each named topic (argument → topic), decoded, with their times (ns):
    the header stamp where the message has one, the bag's receive time otherwise. Each topic's
    type is checked against ``allowed`` (argument → types) before any message is decoded, so
    that a type the typestore does not know (a robot's own message) is named as such, not
    taken for a corrupt file."""
    rb = _rosbags()
    store = _typestore()
    try:
        reader = rb.rosbag2.Reader(path)
    except FileNotFoundError:
        raise _no_bag(path) from None
    except Exception as e:  # rosbags' ReaderError: not a bag it knows
        raise _corrupt(path, e) from None
    out: Dict[str, List[Tuple[int, Any]]] = {}
    types: Dict[str, str] = {}
    try:
        with reader:
            available = {c.topic: c.msgtype for c in reader.connections}
            for arg, topic in topics.items():
                if topic not in available:
                    raise ParameterError(
                        f"the bag {str(path)!r} has no topic {topic!r} ({arg}); its topics: "
                        f"{dict(sorted(available.items()))}",
                        field=arg,
                        value=topic,
                        expected=f"one of the bag's topics: {sorted(available)}",
                    )
                types[arg] = available[topic]
                if types[arg] not in allowed[arg]:
                    raise ParameterError(
                        f"the topic {topic!r} ({arg}) holds {types[arg]}: expected {' or '.join(allowed[arg])}",
                        field=arg,
                        value=topic,
                        expected=f"a topic of type {' or '.join(allowed[arg])}",
                    )
            wanted = {topic: arg for arg, topic in topics.items()}
            connections = [c for c in reader.connections if c.topic in wanted]
            for arg in topics:
                out[arg] = []
            for connection, timestamp, raw in reader.messages(connections=connections):
                msg = store.deserialize_cdr(raw, connection.msgtype)
                out[wanted[connection.topic]].append((_stamp(msg, int(timestamp)), msg))
    except ParameterError:
        raise
    except Exception as e:  # a truncated or corrupt storage file, or a message that does not decode
        raise _corrupt(path, e) from None
    return types, out


def _pick(types: Mapping[str, str], kinds: Sequence[str]) -> Optional[str]:
    """The one topic of the first of ``kinds`` (in order of preference) the bag has; None when
    there is none, or several of that kind."""
    for kind in kinds:
        found = [t for t, k in types.items() if k == kind]
        if found:
            return found[0] if len(found) == 1 else None
    return None


def read_rosbag(
    path: Union[str, Path],
    pose_topic: Optional[str] = None,
    input_topic: Optional[str] = None,
    *,
    wheel_topic: Optional[str] = None,
    joints: Optional[Sequence[str]] = None,
) -> Log:
    """A :class:`Log` from a ROS 2 bag (a bag folder, or its ``.mcap`` or ``.db3`` file), read with
    the ``rosbags`` library: no ROS installation.

    ``pose_topic`` holds ``nav_msgs/msg/Odometry`` or ``geometry_msgs/msg/PoseStamped`` (the
    pose's x, y and the yaw of its quaternion, unwrapped); ``input_topic`` holds
    ``std_msgs/msg/Float64MultiArray`` (3 values, the wheel inputs) or
    ``sensor_msgs/msg/JointState`` (its ``effort``, 3 joints, ordered by ``joints`` names when
    given; its ``velocity``, when it has 3, gives the wheel speeds in rad/s). ``wheel_topic``: a
    ``JointState`` topic of its own for the wheel speeds. A topic left None is found by its type
    when the bag has exactly one of that type.

    Times are the messages' header stamps (the bag's receive time for a message without a
    header), relative to the first input's (``Log.start_time`` keeps the absolute one, s).
    Messages at different rates are aligned to the **input's** times: each input is held until
    the next (zero-order hold, as the drive applies it), and the pose (and wheel speeds) are
    interpolated linearly at the input times, the heading unwrapped first; inputs outside the
    pose's time span are dropped. A missing topic, a topic of another type (one of the robot's
    own types too: named before anything is decoded), a message of the wrong size or a
    truncated file raise :class:`omnismc.ParameterError`."""
    p = Path(path)
    rb = _rosbags()
    probe: Dict[str, str] = {}
    if pose_topic is None or input_topic is None:
        try:
            with rb.rosbag2.Reader(p) as r:
                probe = {c.topic: c.msgtype for c in r.connections}
        except FileNotFoundError:
            raise _no_bag(p) from None
        except Exception as e:
            raise _corrupt(p, e) from None
    preference = {
        "pose_topic": POSE_TYPES,
        "input_topic": ("sensor_msgs/msg/JointState", "std_msgs/msg/Float64MultiArray"),
    }
    chosen: Dict[str, str] = {}
    for arg, topic in (("pose_topic", pose_topic), ("input_topic", input_topic)):
        kinds = preference[arg]
        if topic is not None:
            chosen[arg] = topic
            continue
        found = _pick(probe, kinds) if probe else None
        if found is None:
            how = "several" if any(k in kinds for k in probe.values()) else "no"
            raise ParameterError(
                f"the bag {str(p)!r} has {how} topic(s) of type {' or '.join(kinds)}: name it with "
                f"{arg}=; its topics: {dict(sorted(probe.items()))}",
                field=arg,
                value=None,
                expected=f"a topic of type {' or '.join(kinds)}",
            )
        chosen[arg] = found
    pose_topic, input_topic = chosen["pose_topic"], chosen["input_topic"]
    topics = {"pose_topic": pose_topic, "input_topic": input_topic}
    if wheel_topic is not None:
        topics["wheel_topic"] = wheel_topic
    allowed = {"pose_topic": POSE_TYPES, "input_topic": INPUT_TYPES, "wheel_topic": ("sensor_msgs/msg/JointState",)}
    types, msgs = _messages(p, topics, allowed)
    for arg in topics:
        if len(msgs[arg]) < 2:
            raise ParameterError(
                f"the topic {topics[arg]!r} ({arg}) has {len(msgs[arg])} message(s): expected at least 2",
                field=arg,
                value=topics[arg],
                expected="a topic with at least 2 messages",
            )

    def ordered(arg: str, msg: Any, values: Any, k: int) -> Array:
        v = np.asarray(values, dtype=np.float64)
        if joints is not None and getattr(msg, "name", None):
            names = list(msg.name)
            try:
                v = v[[names.index(j) for j in joints]]
            except (ValueError, IndexError):
                raise ParameterError(
                    f"message {k} of {topics[arg]!r} names the joints {names}: expected {list(joints)}",
                    field="joints",
                    value=list(joints),
                    expected=f"joints of {names}",
                ) from None
        if v.shape != (3,):
            raise ParameterError(
                f"message {k} of {topics[arg]!r} ({arg}) has {v.size} values: expected 3 (one per wheel)",
                field=arg,
                value=topics[arg],
                expected="3 values a message",
            )
        return v

    # Pose.
    pose_t, pose = [], []
    for ns, m in msgs["pose_topic"]:
        pp = m.pose.pose if types["pose_topic"] == POSE_TYPES[0] else m.pose
        q = pp.orientation
        pose_t.append(ns)
        pose.append((pp.position.x, pp.position.y, float(yaw_of(q.x, q.y, q.z, q.w))))
    # Inputs (and wheel speeds from the same JointState, when it has them).
    in_t, inputs, speeds = [], [], []
    for k, (ns, m) in enumerate(msgs["input_topic"]):
        in_t.append(ns)
        if types["input_topic"] == INPUT_TYPES[0]:
            inputs.append(ordered("input_topic", m, m.data, k))
        else:
            inputs.append(ordered("input_topic", m, m.effort, k))
            if len(m.velocity) == 3:
                speeds.append(ordered("input_topic", m, m.velocity, k))
    wheel_t: List[int] = []
    if "wheel_topic" in msgs:
        speeds = []
        for k, (ns, m) in enumerate(msgs["wheel_topic"]):
            wheel_t.append(ns)
            speeds.append(ordered("wheel_topic", m, m.velocity, k))
    order = np.argsort(np.asarray(pose_t, dtype=np.int64), kind="stable")
    pt = np.asarray(pose_t, dtype=np.int64)[order]
    pv = np.asarray(pose, dtype=np.float64)[order]
    pv[:, 2] = np.unwrap(pv[:, 2])
    it = np.asarray(in_t, dtype=np.int64)
    iv = np.asarray(inputs, dtype=np.float64)
    inside = (it >= pt[0]) & (it <= pt[-1])
    if inside.sum() < 2:
        raise ParameterError(
            f"the inputs of {input_topic!r} and the poses of {pose_topic!r} overlap in "
            f"{int(inside.sum())} input time(s): expected at least 2",
            field="input_topic",
            value=input_topic,
            expected="inputs recorded while the pose was",
        )
    t0 = int(it[inside][0])

    def rel(ns: Any) -> Array:
        return np.asarray((np.asarray(ns, dtype=np.int64) - t0).astype(np.float64) * 1e-9, dtype=np.float64)

    t = rel(it[inside])
    aligned = np.column_stack([np.interp(t, rel(pt), pv[:, j]) for j in range(3)])
    wheel = None
    if speeds and (wheel_t or len(speeds) == len(in_t)):
        st = rel(wheel_t) if wheel_t else rel(it)
        sv = np.asarray(speeds, dtype=np.float64)
        wheel = sv[inside] if not wheel_t else np.column_stack([np.interp(t, st, sv[:, j]) for j in range(3)])
    names = {
        "t": f"{input_topic} stamp",
        "x": f"{pose_topic} x",
        "y": f"{pose_topic} y",
        "phi": f"{pose_topic} yaw",
        **{f"u{i + 1}": f"{input_topic}[{i}]" for i in range(3)},
        **{f"w{i + 1}": f"{wheel_topic or input_topic} velocity[{i}]" for i in range(3)},
    }
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise ParameterError(
            f"the input messages of {input_topic!r} are not in increasing time: message {i} "
            f"(t = {t[i]!r} s) is not after message {i - 1} (t = {t[i - 1]!r} s)",
            field=f"{names['t']}[{i}]",
            value=float(t[i]),
            expected="strictly increasing stamps",
        )
    return Log(t, aligned, iv[inside], wheel_speeds=wheel, columns=names, start_time=t0 * 1e-9, source=str(p))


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
