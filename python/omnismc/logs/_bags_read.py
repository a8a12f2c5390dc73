"""Reading a ROS 2 bag into a `Log` (`read_rosbag`): sqlite3 or MCAP storage, through
the ``rosbags`` library (``pip install rosbags``), no ROS installation needed. The checks
on the messages themselves are in `._bags_messages`."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .. import _args
from ..errors import DroppedMessagesWarning, ParameterError, user_stacklevel
from ._bags import INPUT_TYPES, POSE_TYPES, _rosbags, _typestore
from ._bags_messages import Message, by_stamp, joint_speeds, poses, values, when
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
) -> Tuple[Dict[str, str], Dict[str, List[Message]]]:
    """The messages of each named topic (argument → topic), decoded, with their index on the
    topic and their times (ns): the header stamp where the message has one, the bag's receive
    time otherwise. Each topic's type is checked against ``allowed`` (argument → types) before
    any message is decoded, so that a type the typestore does not know (a robot's own message)
    is named as such, not taken for a corrupt file; a topic with messages of several types is
    refused."""
    rb = _rosbags()
    store = _typestore()
    try:
        reader = rb.rosbag2.Reader(path)
    except FileNotFoundError:
        raise _no_bag(path) from None
    except Exception as e:  # rosbags' ReaderError: not a bag it knows
        raise _corrupt(path, e) from None
    out: Dict[str, List[Message]] = {}
    types: Dict[str, str] = {}
    try:
        with reader:
            available: Dict[str, List[str]] = {}
            for c in reader.connections:
                if c.msgtype not in available.setdefault(c.topic, []):
                    available[c.topic].append(c.msgtype)
            listing = {topic: " and ".join(kinds) for topic, kinds in sorted(available.items())}
            for arg, topic in topics.items():
                if topic not in available:
                    raise ParameterError(
                        f"the bag {str(path)!r} has no topic {topic!r} ({arg}); its topics: {listing}",
                        field=arg,
                        value=topic,
                        expected=f"one of the bag's topics: {sorted(available)}",
                    )
                if len(available[topic]) > 1:
                    raise ParameterError(
                        f"the topic {topic!r} ({arg}) holds messages of several types, {listing[topic]}: "
                        "expected one type a topic",
                        field=arg,
                        value=topic,
                        expected="a topic of one message type",
                    )
                types[arg] = available[topic][0]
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
                box = out[wanted[connection.topic]]
                box.append((len(box), _stamp(msg, int(timestamp)), msg))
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


def _choose(
    p: Path, pose_topic: Optional[str], input_topic: Optional[str], wheel_topic: Optional[str] = None
) -> Tuple[str, str]:
    """The pose and the input topics: as given, or found by their types in the bag (never the
    ``wheel_topic``, which holds the wheel speeds, not the inputs)."""
    probe: Dict[str, str] = {}
    if pose_topic is None or input_topic is None:
        try:
            with _rosbags().rosbag2.Reader(p) as r:
                probe = {c.topic: c.msgtype for c in r.connections if c.topic != wheel_topic}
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
    return chosen["pose_topic"], chosen["input_topic"]


def _inside(topics: Mapping[str, str], it: Any, pt: Any, wt: Any) -> Tuple[Any, str]:
    """Which inputs (stamps ``it``, ns) lie inside the poses' span (stamps ``pt``) and the wheel
    speeds' (``wt``, empty without a wheel topic): a mask, and why the others are left out (for
    the warning; empty when none is)."""
    spans = [
        (it < pt[0], f"before the first pose of {topics['pose_topic']!r} ({when(int(pt[0]))})"),
        (it > pt[-1], f"after the last ({when(int(pt[-1]))})"),
    ]
    if len(wt):
        spans.append(
            (
                (it < wt[0]) | (it > wt[-1]),
                f"outside the wheel speeds of {topics['wheel_topic']!r} ({when(int(wt[0]))} to {when(int(wt[-1]))})",
            )
        )
    out = np.zeros(len(it), dtype=bool)
    reasons = []
    for mask, why in spans:
        if np.any(mask & ~out):
            reasons.append(f"{int(np.sum(mask & ~out))} {why}")
        out |= mask
    if not reasons:
        return ~out, ""
    return ~out, f"{int(out.sum())} of the {len(it)} inputs of {topics['input_topic']!r} left out: {', '.join(reasons)}"


def read_rosbag(
    path: Union[str, Path],
    pose_topic: Optional[str] = None,
    input_topic: Optional[str] = None,
    *,
    wheel_topic: Optional[str] = None,
    joints: Optional[Sequence[str]] = None,
) -> Log:
    """Reads a robot's log from a ROS 2 bag, with the ``rosbags`` library: no ROS installation.

    Times are the messages' header stamps (the bag's receive time for a message without a
    header), relative to the first input's (``Log.start_time`` keeps the absolute one, s).
    Messages at different rates are aligned to the **input's** times: each input is held until
    the next (zero-order hold, as the drive applies it), and the pose (and wheel speeds) are
    interpolated linearly at the input times, the heading unwrapped first (poses and wheel
    speeds sorted by stamp). Inputs outside the span of the poses (or of the wheel speeds) are
    left out, and so are the input topic's wheel speeds when only some of its messages have
    them: both with an ``omnismc.DroppedMessagesWarning`` that counts them. A bag that
    ``write_rosbag`` wrote reads back as its run (its ``/tf`` is left: the odometry holds the
    same pose).

    Parameters
    ----------
    path : str or pathlib.Path
        A bag folder (with its ``metadata.yaml``), or its ``.mcap`` or ``.db3`` file.
    pose_topic : str, optional
        A ``nav_msgs/msg/Odometry`` or ``geometry_msgs/msg/PoseStamped`` topic: the pose's x, y
        (m) and the yaw (rad) of its quaternion, normalised, unwrapped. Default: the bag's one
        topic of those types.
    input_topic : str, optional
        A ``std_msgs/msg/Float64MultiArray`` (3 values, the wheel inputs) or
        ``sensor_msgs/msg/JointState`` topic (its ``effort``, 3 joints; its ``velocity``, when
        every message has it, gives the wheel speeds in rad/s). Default: the bag's one topic of
        those types (never ``wheel_topic``).
    wheel_topic : str, optional
        A ``JointState`` topic of its own for the wheel speeds (rad/s, its ``velocity``).
    joints : list of str, optional
        The three wheel joints' names, ordering a ``JointState``'s values.

    Returns
    -------
    omnismc.logs.Log
        The log at the input times, its columns named by topic and field.

    Raises
    ------
    omnismc.ParameterError
        A missing topic, a topic of another type (one of the robot's own types too: named
        before anything is decoded) or of several types, a message of the wrong size, a pose
        whose quaternion's squared norm is more than 0.01 from 1 (tf2's tolerance; normalised
        within it), zero or not finite, poses in several frames, two poses (or wheel speeds)
        with one stamp, and a truncated file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from omnismc.logs import Log, read_rosbag, write_rosbag
    >>> t = np.arange(5) * 0.1
    >>> bag = write_rosbag(Log(t, np.c_[t, 0 * t, 0 * t], np.ones((5, 3))), pathlib.Path(tempfile.mkdtemp()) / "b")
    >>> log = read_rosbag(bag)
    >>> np.round(log.t, 9).tolist(), log.pose[-1].tolist()
    ([0.0, 0.1, 0.2, 0.3, 0.4], [0.4, 0.0, 0.0])
    """
    p = _args.path("path", path)
    wheels = None if joints is None else _args.distinct_names("joints", joints, 3, "wheel joint")
    for arg, topic in (("pose_topic", pose_topic), ("input_topic", input_topic), ("wheel_topic", wheel_topic)):
        if topic is not None and not (isinstance(topic, str) and topic):
            raise _args.refuse(arg, topic, "a topic name of the bag, or None (found by its type)")
    _rosbags()
    pose_topic, input_topic = _choose(p, pose_topic, input_topic, wheel_topic)
    topics = {"pose_topic": pose_topic, "input_topic": input_topic}
    if wheel_topic is not None:
        topics["wheel_topic"] = wheel_topic
    allowed = {"pose_topic": POSE_TYPES, "input_topic": INPUT_TYPES, "wheel_topic": ("sensor_msgs/msg/JointState",)}
    types, msgs = _messages(p, topics, allowed)
    if wheels is not None and "sensor_msgs/msg/JointState" not in (types["input_topic"], types.get("wheel_topic")):
        raise ParameterError(
            f"joints = {list(wheels)} names joints, but no topic read holds them: {input_topic!r} (input_topic) "
            f"holds {types['input_topic']}",
            field="joints",
            value=list(wheels),
            expected="None, or a JointState input_topic or wheel_topic",
        )
    for arg in topics:
        if len(msgs[arg]) < 2:
            raise ParameterError(
                f"the topic {topics[arg]!r} ({arg}) has {len(msgs[arg])} message(s): expected at least 2",
                field=arg,
                value=topics[arg],
                expected="a topic with at least 2 messages",
            )
    pt, pv = poses(pose_topic, types["pose_topic"], msgs["pose_topic"])
    field = "data" if types["input_topic"] == INPUT_TYPES[0] else "effort"
    it = np.asarray([ns for _, ns, _ in msgs["input_topic"]], dtype=np.int64)
    iv = np.asarray(
        [
            values("input_topic", input_topic, field, k, ns, m, getattr(m, field), wheels)
            for k, ns, m in msgs["input_topic"]
        ]
    )
    notes: List[str] = []
    speeds: Optional[Array] = None
    wt = np.zeros(0, dtype=np.int64)
    if "wheel_topic" in msgs:
        stamps = [ns for _, ns, _ in msgs["wheel_topic"]]
        order, wt = by_stamp("wheel_topic", wheel_topic or "", stamps, "wheel speed")
        rows = [
            values("wheel_topic", wheel_topic or "", "velocity", k, ns, m, m.velocity, wheels)
            for k, ns, m in msgs["wheel_topic"]
        ]
        speeds = np.asarray(rows, dtype=np.float64)[order]
    elif field == "effort":
        speeds, note = joint_speeds(input_topic, msgs["input_topic"], wheels)
        notes += [note] if note else []
    return _aligned(p, topics, (pt, pv), (it, iv), (wt, speeds), notes)


def _aligned(
    p: Path,
    topics: Mapping[str, str],
    pose: Tuple[Any, Array],
    inputs: Tuple[Any, Array],
    wheels: Tuple[Any, Optional[Array]],
    notes: List[str],
) -> Log:
    """The log at the input times inside the spans of the poses (and of the wheel speeds of a
    wheel topic): the pose and wheel speeds interpolated there. Each of (stamps in ns, values)."""
    (pt, pv), (it, iv), (wt, speeds) = pose, inputs, wheels
    pose_topic, input_topic = topics["pose_topic"], topics["input_topic"]
    inside, note = _inside(topics, it, pt, wt)
    if inside.sum() < 2:
        raise ParameterError(
            f"the inputs of {input_topic!r} and the poses of {pose_topic!r}"
            + (f" and the wheel speeds of {topics['wheel_topic']!r}" if len(wt) else "")
            + f" overlap in {int(inside.sum())} input time(s): expected at least 2",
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
    if speeds is not None:
        wheel = (
            speeds[inside] if not len(wt) else np.column_stack([np.interp(t, rel(wt), speeds[:, j]) for j in range(3)])
        )
    wheel_topic = topics.get("wheel_topic")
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
    log = Log(t, aligned, iv[inside], wheel_speeds=wheel, columns=names, start_time=t0 / 1_000_000_000, source=str(p))
    for text in [note, *notes]:
        if text:
            warnings.warn(f"read_rosbag({str(p)!r}): {text}", DroppedMessagesWarning, stacklevel=user_stacklevel())
    return log
