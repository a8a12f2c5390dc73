"""The checks `read_rosbag` makes on a ROS 2 bag's messages once decoded: the poses (a unit
quaternion each, normalised, one frame, one message a stamp), the inputs and the wheel speeds
(three values a message, ordered by the joint names when given)."""

from __future__ import annotations

import math
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ._bags import POSE_TYPES, yaw_of
from ._log import Array

#: A decoded message of a topic: its index on the topic (in the bag's order), its time (ns since
#: the epoch: the header stamp, the bag's receive time without one) and the message.
Message = Tuple[int, int, Any]

#: How far from 1 a pose's quaternion's squared norm may be (normalised then; refused beyond):
#: tf2's tolerance (``QUATERNION_NORMALIZATION_TOLERANCE`` = 10e-3 in tf2's buffer_core), so that
#: a bag reads here as tf2 takes its transforms. A norm in about [0.99499, 1.00499].
QUATERNION_TOLERANCE = 10e-3


def when(ns: int) -> str:
    """A stamp (ns since the epoch) as seconds, to the nanosecond: ``1700000000.000000001 s``."""
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return f"{sec}.{nsec:09d} s"


def _frames(kind: str, m: Any) -> Tuple[str, ...]:
    return (m.header.frame_id, m.child_frame_id) if kind == POSE_TYPES[0] else (m.header.frame_id,)


def poses(topic: str, kind: str, msgs: Sequence[Message]) -> Tuple[npt.NDArray[np.int64], Array]:
    """The stamps (ns, increasing) and the poses ``[x, y, yaw]`` (m, m, rad, the yaw unwrapped)
    of the pose topic's messages, sorted by stamp. Refused: an orientation that is not a unit
    quaternion (within `QUATERNION_TOLERANCE`; normalised within it), zero or not finite;
    messages in different frames; two messages with one stamp."""
    stamps, rows = [], []
    frames: Optional[Tuple[str, ...]] = None
    for k, ns, m in msgs:
        here = _frames(kind, m)
        if frames is None:
            frames = here
        elif here != frames:
            what = "frame_id, child_frame_id" if kind == POSE_TYPES[0] else "frame_id"
            raise ParameterError(
                f"message {k} of {topic!r} (pose_topic), stamped {when(ns)}, is in the frames ({what}) {here}: "
                f"the messages before it are in {frames}; a pose topic is read in one frame",
                field="pose_topic",
                value=topic,
                expected=f"poses all in the frames {frames}",
            )
        pp = m.pose.pose if kind == POSE_TYPES[0] else m.pose
        q = [float(pp.orientation.x), float(pp.orientation.y), float(pp.orientation.z), float(pp.orientation.w)]
        norm = math.hypot(*q)
        if not (math.isfinite(norm) and abs(norm * norm - 1.0) <= QUATERNION_TOLERANCE):
            raise ParameterError(
                f"message {k} of {topic!r} (pose_topic), stamped {when(ns)}, has the orientation (x, y, z, w) = "
                f"{tuple(q)} of norm {norm!r}: expected a unit quaternion (its squared norm within "
                f"{QUATERNION_TOLERANCE:g} of 1, as tf2 takes it; normalised then)",
                field="pose_topic",
                value=q,
                expected="a unit quaternion a message",
            )
        stamps.append(ns)
        rows.append((pp.position.x, pp.position.y, float(yaw_of(*(c / norm for c in q)))))
    order, t = by_stamp("pose_topic", topic, stamps, "pose")
    pv = np.asarray(rows, dtype=np.float64)[order]
    pv[:, 2] = np.unwrap(pv[:, 2])
    return t, pv


def by_stamp(arg: str, topic: str, stamps: Sequence[int], what: str) -> Tuple[Any, npt.NDArray[np.int64]]:
    """The order that sorts a topic's stamps (ns), and the stamps sorted; two messages with one
    stamp (``what`` a stamp: one of them would be lost to the interpolation) are refused."""
    t = np.asarray(stamps, dtype=np.int64)
    order = np.argsort(t, kind="stable")
    t = t[order]
    same = np.flatnonzero(np.diff(t) == 0)
    if same.size:
        i = int(same[0])
        a, b = sorted((int(order[i]), int(order[i + 1])))
        more = f"; {same.size} repeated stamps in all" if same.size > 1 else ""
        raise ParameterError(
            f"the topic {topic!r} ({arg}) has two messages stamped {when(int(t[i]))} (messages {a} and {b}){more}: "
            f"expected one {what} a stamp",
            field=arg,
            value=topic,
            expected=f"one {what} a stamp",
        )
    return order, t


def values(
    arg: str, topic: str, field: str, k: int, ns: int, m: Any, raw: Any, joints: Optional[Sequence[str]]
) -> Array:
    """A message's three wheel values (its ``field``: ``data``, ``effort`` or ``velocity``),
    ordered by ``joints`` (the message's ``name``) when given."""
    v = np.asarray(raw, dtype=np.float64)
    where = f"message {k} of {topic!r} ({arg}), stamped {when(ns)}"
    if joints is not None:
        names: List[str] = list(getattr(m, "name", None) or [])
        if not names:
            raise ParameterError(
                f"{where} names no joints: joints = {list(joints)} cannot order its {field}",
                field="joints",
                value=list(joints),
                expected=f"None for a topic whose messages name no joints ({topic!r})",
            )
        if any(j not in names for j in joints):
            raise ParameterError(
                f"{where} names the joints {names}: expected {list(joints)} among them",
                field="joints",
                value=list(joints),
                expected=f"joints of {names}",
            )
        if v.size != len(names):
            raise ParameterError(
                f"{where} names {len(names)} joints but has {v.size} {field} values: expected one a joint",
                field=arg,
                value=topic,
                expected=f"one {field} value a joint",
            )
        v = v[[names.index(j) for j in joints]]
    if v.shape != (3,):
        hint = " (name the three wheel joints with joints=[...])" if getattr(m, "name", None) else ""
        raise ParameterError(
            f"{where} has {v.size} {field} values: expected 3 (one per wheel){hint}",
            field=arg,
            value=topic,
            expected=f"3 {field} values a message",
        )
    return v


def joint_speeds(topic: str, msgs: Sequence[Message], joints: Optional[Sequence[str]]) -> Tuple[Optional[Array], str]:
    """The wheel speeds (rad/s, one row a message) of the input topic's JointState messages when
    every one has its ``velocity``; None when none has (and ``""``), or when only some have (and
    why, for the warning that they are left out)."""
    have = [len(m.velocity) > 0 for _, _, m in msgs]
    if not any(have):
        return None, ""
    if not all(have):
        return None, (
            f"the wheel speeds of {topic!r} (its velocity) left out: {sum(have)} of its {len(have)} messages have "
            "them (give wheel_topic= for speeds of their own)"
        )
    return np.asarray([values("input_topic", topic, "velocity", k, ns, m, m.velocity, joints) for k, ns, m in msgs]), ""


__all__ = ["Message", "QUATERNION_TOLERANCE", "when", "poses", "by_stamp", "values", "joint_speeds"]
