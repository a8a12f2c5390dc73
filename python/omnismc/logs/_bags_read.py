"""Reading a ROS 2 bag into a :class:`Log` (:func:`read_rosbag`): sqlite3 or MCAP storage, through
the ``rosbags`` library (``pip install 'omnismc[ros]'``), no ROS installation needed."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..errors import ParameterError
from ._bags import INPUT_TYPES, POSE_TYPES, _rosbags, _typestore, yaw_of
from ._log import Array, Log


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
