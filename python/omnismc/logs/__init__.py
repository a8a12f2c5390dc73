"""Robot logs: what a real robot recorded, read from CSV or ROS 2 bags and checked on the way in.

A [`Log`][omnismc.logs.Log] is the time, the measured pose ``[x, y, φ]`` (N, 3) and the wheel
inputs ``[u1, u2, u3]`` (N, 3) the robot applied, optionally its wheel speeds (rad/s) or raw
encoder counts; SI units inside (the readers convert). The input ``inputs[i]`` is taken as held
from ``t[i]`` until ``t[i+1]`` (a zero-order hold, what a motor driver does with its commands):
the identification ([`omnismc.identify`][omnismc.identify]) simulates the plant with the inputs
held so.

- [`read_csv`][omnismc.logs.read_csv]: a CSV file whose columns default to
  ``SimResult.to_pandas()``'s names (``t, x, y, phi, u1, u2, u3``; ``w1, w2, w3`` for wheel
  speeds when present), as ``omnismc run --csv`` writes them too; units from its ``# units:``
  line or the header (``x (m)``), converted. Read in blocks into one array sized before the
  reading (by pandas' parser when it is installed, numpy's otherwise, line by line where a
  block is not plain numbers): a file larger than the memory left is refused before it is read.
- [`read_rosbag`][omnismc.logs.read_rosbag] and [`write_rosbag`][omnismc.logs.write_rosbag]:
  ROS 2 bags, sqlite3 or MCAP storage, through the ``rosbags`` library (``pip install
  rosbags``), no ROS installation needed. Read strictly (unit quaternions, one frame, one pose a
  stamp; what is left out counted in an
  [`DroppedMessagesWarning`][omnismc.errors.DroppedMessagesWarning]), written only when the bag
  will read back (ROS 2 topic names, one type a topic, stamps a ROS 2 stamp holds).

Every column is validated when the log is made: monotonic time, finite values, matching lengths,
no masked values, whole encoder counts a float or int64 holds exactly; an error is a
[`omnismc.ParameterError`][omnismc.errors.ParameterError] naming the column and the row.
"""

# The Log type in ._log, its readers and writers in ._csv_files and ._bags (shared), ._bags_read
# and ._bags_write; every name this module defined before it was split is importable here still
# (``X as X``: not in __all__).
from ._bags import FRAMES as FRAMES
from ._bags import INPUT_TYPES, POSE_TYPES, TOPICS, yaw_of
from ._bags import WHEEL_NAMES as WHEEL_NAMES
from ._bags_read import read_rosbag
from ._bags_write import write_rosbag
from ._csv_files import read_csv
from ._log import CONVERSIONS as CONVERSIONS
from ._log import COUNTS as COUNTS
from ._log import INPUTS as INPUTS
from ._log import POSE as POSE
from ._log import UNITS as UNITS
from ._log import UNITS_COMMENT as UNITS_COMMENT
from ._log import WHEELS as WHEELS
from ._log import Array as Array
from ._log import Log, wheel_speeds

__all__ = [
    "Log",
    "read_csv",
    "read_rosbag",
    "write_rosbag",
    "wheel_speeds",
    "yaw_of",
    "TOPICS",
    "POSE_TYPES",
    "INPUT_TYPES",
]
