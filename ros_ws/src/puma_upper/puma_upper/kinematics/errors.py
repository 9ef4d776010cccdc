"""Errors of the kinematics package: one small hierarchy, every class a :class:`ValueError`.

Callers may catch :class:`KinematicsError` (or plain ``ValueError``, as the ``puma`` command
line does); each message names the offending value.
"""

from __future__ import annotations


class KinematicsError(ValueError):
    """Base class of every error raised by :mod:`puma_upper.kinematics`."""


class JointVectorError(KinematicsError):
    """A joint vector has the wrong length or a non-finite element."""


class PoseError(KinematicsError):
    """A hand pose is not a finite 4×4 homogeneous transform with a rotation in it."""


class ConfigurationError(KinematicsError):
    """An arm configuration string is not one of the eight ``[lr][ud][nf]`` words."""


class UnreachableError(KinematicsError):
    """The wrist centre of the requested pose lies outside the arm's workspace.

    ``distance`` and ``reach`` (metres) are the quantities compared: the wrist centre's distance
    from the shoulder in the arm plane against the arm's reach, or its distance from the waist
    axis against the shoulder offset d2.
    """

    def __init__(self, message: str, distance: float, reach: float) -> None:
        super().__init__(message)
        self.distance = distance
        self.reach = reach


class JointRangeError(KinematicsError):
    """No solution within the joint ranges where one is required."""
