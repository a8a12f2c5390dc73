"""ROS 2 bags (see `omnismc.logs`), sqlite3 or MCAP storage, through the ``rosbags`` library
(``pip install rosbags``), no ROS installation needed: what the reader
(`._bags_read`, `read_rosbag`) and the writer (`._bags_write`,
`write_rosbag`) share: the message types, topics and frames, and the library itself."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._args import refuse

#: Message types read as a pose, and as inputs.
POSE_TYPES = ("nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseStamped")
INPUT_TYPES = ("std_msgs/msg/Float64MultiArray", "sensor_msgs/msg/JointState")
#: The topics `write_rosbag` writes (``"tf"``: the odom → base_link transform, for RViz's and
#: Foxglove's 3D views).
TOPICS = {
    "odometry": "/odom",
    "reference": "/reference",
    "inputs": "/wheel_commands",
    "sliding": "/sliding",
    "tf": "/tf",
}
#: The frames `write_rosbag` names: the fixed frame, and the robot's (REP 105).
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
    """The yaw of a quaternion, about z as ROS's REP 103 has it.

    ``atan2(2(wz + xy), w² + x² − y² − z²)``: the unit formula ``1 − 2(y² + z²)`` for the
    denominator on a unit quaternion, and exact for any scale (a quaternion scaled by 2 gave
    1.645 rad for a yaw of 0.8 with the unit formula). (``read_rosbag`` also refuses a
    quaternion far from unit.)

    Parameters
    ----------
    x, y, z, w : float or array_like
        The quaternion's components (numbers, or arrays of one shape).

    Returns
    -------
    float or numpy.ndarray
        The yaw, rad in (−π, π].

    Raises
    ------
    omnismc.ParameterError
        A zero or non-finite quaternion, which has no yaw (naming ``quaternion``).

    Examples
    --------
    >>> import math
    >>> from omnismc.logs import yaw_of
    >>> round(float(yaw_of(0.0, 0.0, math.sin(0.4), math.cos(0.4))), 12)
    0.8
    """
    x, y, z, w = (np.asarray(c, dtype=np.float64) for c in (x, y, z, w))
    norm2 = x * x + y * y + z * z + w * w
    bad = ~np.isfinite(norm2) | (norm2 == 0.0)
    if np.any(bad):
        at = "" if np.ndim(bad) == 0 else f" at index {int(np.argmax(bad))}"
        raise refuse(
            "quaternion",
            [float(np.ravel(c)[int(np.argmax(np.ravel(bad)))]) for c in (x, y, z, w)],
            "a finite quaternion (x, y, z, w), not zero",
            option=f"quaternion{at}",
            shown="",
            why="a zero or non-finite quaternion has no yaw",
        )
    return np.arctan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)
