"""Forward and inverse kinematics of the PUMA 560 (thesis §3.1), no ROS.

Units: metres and radians throughout. The DH table and joint ranges (Fig. 3.1, Lee frames) are
read from ``puma_description/data/puma560_kinematics.yaml``; q = 0 has the upper arm horizontal and
the forearm pointing up, and a positive q2 lowers the arm, as in the dynamics.

- :func:`forward`, :func:`link_frames`: the arm matrix T and every link frame (eqs. 3.1-3.10);
  :func:`pose_xyz_rpy` builds a hand pose from a position and roll-pitch-yaw angles.
- :func:`inverse`, :func:`inverse_all`, :func:`nearest`, :func:`inverse_nearest`: the
  geometric inverse of §3.1.2 in a configuration (``"lun"`` …, see :data:`CONFIG_HELP`).
- :func:`wrist_position`, :func:`primary_inverse`: the three primary joints alone.
- :func:`pick_place_knots`: the initial, lift-off, set-down and final joint knots (§3.2).
"""

from puma_description.kinematics import (
    DHLink,
    JointRange,
    KinematicModel,
    KinematicsDataError,
    default_model,
    load_model,
    parse_model,
)
from puma_upper.kinematics.arm import primary_inverse, wrist_position
from puma_upper.kinematics.configuration import (
    CONFIG_HELP,
    CONFIGURATIONS,
    configuration_of,
    parse_configuration,
    wrist_indicator,
)
from puma_upper.kinematics.errors import (
    ConfigurationError,
    JointRangeError,
    JointVectorError,
    KinematicsError,
    PoseError,
    UnreachableError,
)
from puma_upper.kinematics.forward import forward, link_frames, pose_xyz_rpy
from puma_upper.kinematics.inverse import (
    DEGENERATE_SIN_Q5,
    IkSolution,
    inverse,
    inverse_all,
    inverse_nearest,
    nearest,
)
from puma_upper.kinematics.pick_place import (
    KNOT_NAMES,
    PickPlaceKnots,
    pick_place_knots,
    retreat_pose,
)

__all__ = [
    "CONFIGURATIONS",
    "CONFIG_HELP",
    "DEGENERATE_SIN_Q5",
    "KNOT_NAMES",
    "ConfigurationError",
    "DHLink",
    "IkSolution",
    "JointRange",
    "JointRangeError",
    "JointVectorError",
    "KinematicModel",
    "KinematicsDataError",
    "KinematicsError",
    "PickPlaceKnots",
    "PoseError",
    "UnreachableError",
    "configuration_of",
    "default_model",
    "forward",
    "inverse",
    "inverse_all",
    "inverse_nearest",
    "link_frames",
    "load_model",
    "nearest",
    "parse_configuration",
    "parse_model",
    "pick_place_knots",
    "pose_xyz_rpy",
    "primary_inverse",
    "retreat_pose",
    "wrist_indicator",
    "wrist_position",
]
