"""Inverse kinematics by the geometric method of thesis §3.1.2 (Fu, Gonzalez and Lee).

For a hand pose T = [n s a p; 0 0 0 1] (metres) the wrist centre p - d6 a fixes q1..q3
(:mod:`puma_upper.kinematics.arm`, eqs. 3.11-3.22) for each ARM and ELBOW choice; the wrist
then follows eqs. 3.23-3.29:

- joint 4 (eqs. 3.24-3.25): z4 = M (z3 × a)/|z3 × a|, so q4 = atan2(M a·y3, M a·x3);
- joint 5 (eqs. 3.26-3.27): sin q5 = a·x4, cos q5 = -a·y4 = a·z3;
- joint 6 (eqs. 3.28-3.29): sin q6 = n·y5, cos q6 = s·y5, with y5 = z4.

M = +1 is the ``n`` (no flip) wrist, q5 >= 0; M = -1, the ``f`` wrist, is (q4 + π, -q5,
q6 + π). See :mod:`puma_upper.kinematics.configuration` for the letters.

Degenerate wrist: when |sin q5| = |z3 × a| < :data:`DEGENERATE_SIN_Q5` the axes of joints 4
and 6 line up and only q4 + q6 matters. Then q4 is *kept at the current q4* (``q_current[3]``,
or 0 when no current configuration is given), q5 and q6 follow from eqs. 3.27 and 3.29 with
that q4, the ``n`` and ``f`` solutions are the same, and the solution says ``degenerate``.

Joint ranges: each angle comes out in [-π, π]; where that value is outside the joint's range
and the value ± 2π is inside, the latter is returned (joint 2's range is -225..45°, joint 3's
-45..225°). ``in_range`` says whether all six could be placed in range.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from numpy.typing import ArrayLike

from puma_description.kinematics import KinematicModel, PumaGeometry, default_model
from puma_upper.kinematics._validate import joint_vector, pose_rows
from puma_upper.kinematics.arm import TWO_PI, arm_plane, solve_primary
from puma_upper.kinematics.configuration import (
    ARM_LETTERS,
    CONFIGURATIONS,
    ELBOW_LETTERS,
    parse_configuration,
)
from puma_upper.kinematics.errors import JointRangeError

DEGENERATE_SIN_Q5 = 1e-9
RANGE_TOL = 1e-9  # rad of slack at the ends of a joint range (a pose solved at a limit)
_PI = math.pi
_ARM_ELBOW = tuple(
    (ARM_LETTERS[arm], ELBOW_LETTERS[elbow], arm + elbow) for arm in "lr" for elbow in "ud"
)

JointAngles = tuple[float, float, float, float, float, float]


@dataclass(frozen=True, slots=True)
class IkSolution:
    """One inverse-kinematics solution.

    ``config``: the configuration word (``"lun"`` …); ``q``: the six joint angles (rad);
    ``in_range``: all six within the joint ranges of Fig. 3.1; ``degenerate``: the wrist was
    degenerate (q5 ≈ 0, or ±π) and q4 was chosen (kept at the current q4, or 0).
    """

    config: str
    q: JointAngles
    in_range: bool
    degenerate: bool

    def to_dict(self) -> dict[str, object]:
        """The solution as a JSON-ready mapping (``q`` as a list, rad)."""
        return {
            "config": self.config, "q": list(self.q),
            "in_range": self.in_range, "degenerate": self.degenerate,
        }


def _into_range(q: list[float], g: PumaGeometry) -> tuple[JointAngles, bool]:
    """``q`` with each angle moved by ± 2π into its joint range where that helps."""
    inside = True
    for j in range(6):
        angle = q[j]
        low = g.lower[j] - RANGE_TOL
        high = g.upper[j] + RANGE_TOL
        if not low <= angle <= high:
            if low <= angle + TWO_PI <= high:
                q[j] = angle + TWO_PI
            elif low <= angle - TWO_PI <= high:
                q[j] = angle - TWO_PI
            else:
                inside = False
    return (q[0], q[1], q[2], q[3], q[4], q[5]), inside


def _wrist(
    rows: list[list[float]], q1: float, q23: float, q4_choice: float
) -> tuple[float, float, float, bool]:
    """q4, q5, q6 (rad) of the ``n`` wrist (M = +1) and whether it was degenerate."""
    (nx, sx, ax, _), (ny, sy, ay, _), (nz, sz, az, _) = rows
    c1, s1 = math.cos(q1), math.sin(q1)
    c23, s23 = math.cos(q23), math.sin(q23)
    # a in frame 3: x3 = (C1 C23, S1 C23, -S23), y3 = (-S1, C1, 0), z3 = (C1 S23, S1 S23, C23)
    ax3 = (ax * c1 + ay * s1) * c23 - az * s23
    ay3 = ay * c1 - ax * s1
    az3 = (ax * c1 + ay * s1) * s23 + az * c23
    sin5 = math.hypot(ax3, ay3)  # |z3 × a|
    degenerate = sin5 < DEGENERATE_SIN_Q5
    if degenerate:
        q4 = q4_choice
        c4, s4 = math.cos(q4), math.sin(q4)
    else:
        q4 = math.atan2(ay3, ax3)  # eq. 3.25 with M = +1
        c4, s4 = ax3 / sin5, ay3 / sin5
    q5 = math.atan2(c4 * ax3 + s4 * ay3, az3)  # eq. 3.27
    # z4 = y5 = -S4 x3 + C4 y3
    z4x = -s4 * c1 * c23 - c4 * s1
    z4y = c4 * c1 - s4 * s1 * c23
    z4z = s4 * s23
    q6 = math.atan2(nx * z4x + ny * z4y + nz * z4z, sx * z4x + sy * z4y + sz * z4z)  # eq. 3.29
    return q4, q5, q6, degenerate


def _flip(angle: float) -> float:
    """``angle`` + π wrapped into [-π, π]."""
    return angle + _PI if angle <= 0.0 else angle - _PI


def _solve(
    T: ArrayLike, words: Sequence[str], q_current: ArrayLike | None,
    model: KinematicModel | None,
) -> list[IkSolution]:
    rows = pose_rows(T)
    g = (model or default_model()).geometry
    q4_choice = 0.0 if q_current is None else joint_vector(q_current, name="q_current")[3]
    # eq. 3.11: the wrist centre p = p6 - d6 a
    px = rows[0][3] - g.d6 * rows[0][2]
    py = rows[1][3] - g.d6 * rows[1][2]
    pz = rows[2][3] - g.d6 * rows[2][2]
    r, cos_phi, sin_phi_abs = arm_plane(px, py, pz, g)
    solutions: list[IkSolution] = []
    for arm, elbow, prefix in _ARM_ELBOW:
        wanted = [w for w in words if w.startswith(prefix)]
        if not wanted:
            continue
        q1, q2, q3 = solve_primary(px, py, r, pz, cos_phi, sin_phi_abs, arm, elbow, g)
        q4, q5, q6, degenerate = _wrist(rows, q1, q2 + q3, q4_choice)
        for word in wanted:
            if word[2] == "n" or degenerate:
                q, inside = _into_range([q1, q2, q3, q4, q5, q6], g)
            else:
                q, inside = _into_range([q1, q2, q3, _flip(q4), -q5, _flip(q6)], g)
            solutions.append(IkSolution(word, q, inside, degenerate))
    return solutions


def inverse(
    T: ArrayLike, config: str = "lun", *, q_current: ArrayLike | None = None,
    model: KinematicModel | None = None,
) -> IkSolution:
    """The solution in one configuration for the hand pose ``T`` (4×4, metres).

    ``config``: three letters, see :mod:`puma_upper.kinematics.configuration`.
    ``q_current`` (rad): q4 is kept at ``q_current[3]`` if the wrist is degenerate.
    Raises :class:`UnreachableError` (distance and reach in the message),
    :class:`PoseError`, :class:`ConfigurationError`, :class:`JointVectorError`.
    """
    return _solve(T, (parse_configuration(config),), q_current, model)[0]


def inverse_all(
    T: ArrayLike, *, q_current: ArrayLike | None = None, model: KinematicModel | None = None,
    in_range_only: bool = False,
) -> list[IkSolution]:
    """All eight solutions for ``T`` (4×4, metres), in the order of :data:`CONFIGURATIONS`.

    With ``in_range_only`` the solutions outside the joint ranges are left out (the list may
    then be empty). Arguments and errors as for :func:`inverse`.
    """
    solutions = _solve(T, CONFIGURATIONS, q_current, model)
    if in_range_only:
        return [s for s in solutions if s.in_range]
    return solutions


def _closest_turn(angle: float, ref: float, low: float, high: float) -> tuple[float, bool]:
    """Of ``angle + 2πk``, the one nearest ``ref`` within [low, high], else nearest overall."""
    base = angle + TWO_PI * round((ref - angle) / TWO_PI)  # within π of ref
    if low <= base <= high:
        return base, True
    # the in-range turns all lie on one side of base, beyond ref: take the one nearest base
    if base > high:
        turn = base - TWO_PI * math.ceil((base - high) / TWO_PI)
        return (turn, True) if turn >= low else (base, False)
    turn = base + TWO_PI * math.ceil((low - base) / TWO_PI)
    return (turn, True) if turn <= high else (base, False)


def nearest(
    solutions: Sequence[IkSolution], q_ref: ArrayLike, *, model: KinematicModel | None = None,
    in_range_only: bool = True,
) -> IkSolution:
    """The solution nearest the joint vector ``q_ref`` (rad), angles wrapped sensibly.

    Each joint angle is first moved by a whole number of turns to the value nearest
    ``q_ref[j]`` inside the joint range (so joint 6, with ±266°, does not spin a full turn),
    then the solutions are compared by the Euclidean norm of ``q - q_ref``. The solution is
    returned with those angles. With ``in_range_only`` (default) solutions that cannot be
    placed in range are not considered; :class:`JointRangeError` if none is left.
    """
    ref = joint_vector(q_ref, name="q_ref")
    g = (model or default_model()).geometry
    best: IkSolution | None = None
    best_distance = math.inf
    for solution in solutions:
        q: list[float] = []
        inside = True
        for j, angle in enumerate(solution.q):
            low, high = g.lower[j] - RANGE_TOL, g.upper[j] + RANGE_TOL
            value, ok = _closest_turn(angle, ref[j], low, high)
            q.append(value)
            inside = inside and ok
        if in_range_only and not inside:
            continue
        distance = math.sqrt(sum((a - b) ** 2 for a, b in zip(q, ref, strict=True)))
        if distance < best_distance:
            best_distance = distance
            best = IkSolution(
                solution.config, (q[0], q[1], q[2], q[3], q[4], q[5]), inside,
                solution.degenerate,
            )
    if best is None:
        raise JointRangeError(
            f"no solution within the joint ranges among {len(solutions)} solutions"
        )
    return best


def inverse_nearest(
    T: ArrayLike, q_ref: ArrayLike, *, model: KinematicModel | None = None,
    in_range_only: bool = True,
) -> IkSolution:
    """The solution for ``T`` nearest ``q_ref`` (rad), which is also the degenerate q4 choice."""
    return nearest(
        inverse_all(T, q_current=q_ref, model=model), q_ref, model=model,
        in_range_only=in_range_only,
    )
