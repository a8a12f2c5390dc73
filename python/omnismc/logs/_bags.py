"""ROS 2 bags (see :mod:`omnismc.logs`), sqlite3 or MCAP storage, through the ``rosbags`` library
(``pip install 'omnismc[ros]'``), no ROS installation needed: what the reader
(:mod:`._bags_read`, :func:`read_rosbag`) and the writer (:mod:`._bags_write`,
:func:`write_rosbag`) share: the message types, topics and frames, and the library itself."""

from __future__ import annotations

from typing import Any

import numpy as np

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
    """The yaw of the unit quaternion ``(x, y, z, w)``, rad in (−π, π] (about z, as ROS's REP
    103). Normalise a quaternion first (:func:`read_rosbag` does): this formula is exact only on
    unit ones (scaled by 2, a yaw of 0.8 rad reads 1.645)."""
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
