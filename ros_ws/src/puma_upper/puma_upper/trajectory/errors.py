"""The trajectory package's errors: one small hierarchy, every class a ``ValueError``.

Each message is one sentence naming the fault and the offending value, in the manner of
joint_trajectory_controller ("Time between points 3 and 4 is not strictly increasing, …"), so
an upper-level node can pass ``str(error)`` straight back to whoever sent the goal.
"""

from __future__ import annotations


class TrajectoryError(ValueError):
    """Base class: a trajectory, its knots or its samples cannot be accepted."""


class KnotError(TrajectoryError):
    """Knots or points are malformed (wrong shape, wrong number of joints, not finite)."""


class JointCountError(KnotError):
    """A point or a limit carries a different number of joints than expected."""


class NonFiniteError(KnotError):
    """A position, velocity, acceleration, time or limit is NaN or infinite."""


class JointNameError(KnotError):
    """An incoming joint name is not one of the controller's joints (or is repeated)."""


class SegmentTimeError(TrajectoryError):
    """A segment time is not a positive finite number of seconds (4-3-4 system 3.77 refused)."""


class TimeOrderError(TrajectoryError):
    """The times of successive points are not strictly increasing."""


class JointRangeError(TrajectoryError):
    """A knot or a trajectory extremum lies outside a joint's range."""


class LimitError(TrajectoryError):
    """A velocity or acceleration limit is exceeded."""


class TimingError(TrajectoryError):
    """Segment times cannot be derived from the velocity and acceleration limits."""


class SamplingError(TrajectoryError):
    """A trajectory cannot be sampled as asked (bad step, times outside it, hold refused)."""


class UnknownScenarioError(TrajectoryError):
    """No scenario has the requested name."""


class ScenarioFileError(TrajectoryError):
    """A scenario file cannot be read, or a key of it is unknown, missing, mistyped or out of
    range (the message names the key and the file)."""
