"""Pick-and-place knots (thesis §3.2, after Paul): initial, lift-off, set-down and final.

The hand leaves the initial pose by backing away from the object along its approach vector
(``-a``, i.e. -z6, "along the normal vector to the surface out from the initial position") and
arrives at the final pose the same way: the lift-off pose is the initial pose moved by
``departure`` metres along -a, the set-down pose the final pose moved by ``approach`` metres
along -a, orientations unchanged. Their joint knots are the inverse kinematics solutions in one
configuration (the same ARM, ELBOW and wrist letters for the whole move), each knot's angles
taken by whole turns nearest the previous knot, so that the planner that interpolates them
(4-3-4, 3-5-3, 5-cubic) never unwinds a joint by a full turn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.kinematics import KinematicModel, default_model
from puma_upper.kinematics._validate import finite_distance, joint_vector, pose_rows
from puma_upper.kinematics.configuration import parse_configuration
from puma_upper.kinematics.errors import JointRangeError
from puma_upper.kinematics.inverse import RANGE_TOL, IkSolution, inverse, nearest

KNOT_NAMES = ("initial", "lift-off", "set-down", "final")


@dataclass(frozen=True)
class PickPlaceKnots:
    """The four knots of a pick-and-place move.

    ``poses``: (4, 4, 4) hand poses (m) in :data:`KNOT_NAMES` order; ``q``: (4, 6) joint knots
    (rad); ``config``: the configuration word used for all four; ``degenerate``: per knot,
    whether the wrist was degenerate (q4 then kept from the previous knot).
    """

    poses: NDArray[np.float64]
    q: NDArray[np.float64]
    config: str
    degenerate: tuple[bool, bool, bool, bool]


def retreat_pose(T: ArrayLike, distance: float) -> NDArray[np.float64]:
    """The pose ``T`` (4×4, m) moved ``distance`` metres (>= 0) back along its approach -a.

    ``p' = p - distance · a`` with ``a`` the third column of T; the orientation is kept.
    This is the lift-off pose of an initial pose and the set-down pose of a final one.
    """
    rows = pose_rows(T)
    step = finite_distance(distance, "distance")
    out = np.array([*rows, [0.0, 0.0, 0.0, 1.0]])
    out[:3, 3] -= step * out[:3, 2]
    return out


def _range_fault(name: str, solution: IkSolution, model: KinematicModel) -> str:
    for j, (angle, bounds) in enumerate(zip(solution.q, model.ranges, strict=True)):
        if not bounds.contains(angle, RANGE_TOL):
            return (
                f"{name} knot (config {solution.config}): joint {j + 1} at "
                f"{math.degrees(angle):.1f}° is outside {math.degrees(bounds.lower):.0f}.."
                f"{math.degrees(bounds.upper):.0f}°"
            )
    return f"{name} knot (config {solution.config}) is outside the joint ranges"


def pick_place_knots(
    T_initial: ArrayLike, T_final: ArrayLike, departure: float, approach: float, *,
    config: str = "lun", q_current: ArrayLike | None = None,
    model: KinematicModel | None = None, require_in_range: bool = True,
) -> PickPlaceKnots:
    """The knots (initial, lift-off, set-down, final) from the initial and final hand poses.

    ``T_initial``, ``T_final``: 4×4 hand poses (m); ``departure``, ``approach``: distances (m,
    >= 0) from the initial pose to lift-off and from set-down to the final pose, along -a.
    ``config``: one configuration word for the whole move. ``q_current`` (rad): the arm's
    present joint vector; the initial knot's angles are then taken nearest it.
    Raises :class:`JointRangeError` naming the knot and joint when a knot is outside the
    joint ranges (unless ``require_in_range`` is False), and the errors of
    :func:`puma_upper.kinematics.inverse` (e.g. :class:`UnreachableError`).
    """
    the_model = model or default_model()
    word = parse_configuration(config)
    poses = [
        np.array([*pose_rows(T_initial, "T_initial"), [0.0, 0.0, 0.0, 1.0]]),
        retreat_pose(T_initial, finite_distance(departure, "departure")),
        retreat_pose(T_final, finite_distance(approach, "approach")),
        np.array([*pose_rows(T_final, "T_final"), [0.0, 0.0, 0.0, 1.0]]),
    ]
    previous = None if q_current is None else joint_vector(q_current, name="q_current")
    knots: list[IkSolution] = []
    for name, pose in zip(KNOT_NAMES, poses, strict=True):
        solution = inverse(pose, word, q_current=previous, model=the_model)
        if previous is not None:
            solution = nearest([solution], previous, model=the_model, in_range_only=False)
        if require_in_range and not solution.in_range:
            raise JointRangeError(_range_fault(name, solution, the_model))
        knots.append(solution)
        previous = list(solution.q)
    return PickPlaceKnots(
        poses=np.stack(poses),
        q=np.array([k.q for k in knots]),
        config=word,
        degenerate=(knots[0].degenerate, knots[1].degenerate, knots[2].degenerate,
                    knots[3].degenerate),
    )
