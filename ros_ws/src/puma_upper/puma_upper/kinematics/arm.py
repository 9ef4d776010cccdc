"""The three primary joints alone: wrist centre p from q1..q3 and back (thesis eqs. 3.11-3.22).

The wrist centre is the origin of frame 4, where the last three joint axes meet:
``p = p6 - d6 a`` (eq. 3.11). Everything here is in metres and radians, on floats.
"""

from __future__ import annotations

import math

from numpy.typing import ArrayLike

from puma_description.kinematics import KinematicModel, PumaGeometry, default_model
from puma_upper.kinematics._validate import joint_vector
from puma_upper.kinematics.configuration import ARM_LETTERS, ELBOW_LETTERS, parse_configuration
from puma_upper.kinematics.errors import UnreachableError

# Rounding slack on the workspace bounds: a pose computed by forward kinematics at a boundary
# (arm stretched, wrist on the shoulder cylinder) must still solve.
REACH_TOL = 1e-12
TWO_PI = 2.0 * math.pi


def wrap(angle: float) -> float:
    """``angle`` (rad) wrapped into [-π, π]."""
    if angle > math.pi:
        return angle - TWO_PI
    if angle < -math.pi:
        return angle + TWO_PI
    return angle


def wrist_position(
    q123: ArrayLike, model: KinematicModel | None = None
) -> tuple[float, float, float]:
    """The wrist centre p = (px, py, pz) in metres for the joint angles q1..q3 (rad), eq. 3.12.

    ``px = C1 (a2 C2 + a3 C23 + d4 S23) - d2 S1``, ``py = S1 (…) + d2 C1``,
    ``pz = d4 C23 - a3 S23 - a2 S2``.
    """
    q1, q2, q3 = joint_vector(q123, 3, "q123")
    g = (model or default_model()).geometry
    c1, s1 = math.cos(q1), math.sin(q1)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    u = g.a2 * math.cos(q2) + g.a3 * c23 + g.d4 * s23
    return (c1 * u - g.d2 * s1, s1 * u + g.d2 * c1, g.d4 * c23 - g.a3 * s23 - g.a2 * math.sin(q2))


def arm_plane(px: float, py: float, pz: float, g: PumaGeometry) -> tuple[float, float, float]:
    """(r, cos φ, |sin φ|) for the wrist centre (m): the planar two-link problem of §3.1.2.

    ``r = sqrt(px² + py² - d2²)`` (eq. 3.13) is the wrist's horizontal reach in the arm plane;
    ``R² = r² + pz²`` (eq. 3.16) and the law of cosines ``R² = a2² + L² + 2 a2 L cos φ`` give the
    elbow angle φ = θ3 - gamma (eq. 3.19 writes Φ = π - φ). Raises :class:`UnreachableError`
    when the wrist centre lies inside the shoulder cylinder or outside the reach.
    """
    rho2 = px * px + py * py
    r2 = rho2 - g.d2 * g.d2
    if r2 < 0.0:
        if r2 < -REACH_TOL:
            rho = math.sqrt(rho2)
            raise UnreachableError(
                f"wrist centre ({px:.4f}, {py:.4f}, {pz:.4f}) m is {rho:.4f} m from the waist "
                f"axis, inside the shoulder offset d2 = {abs(g.d2):.4f} m",
                distance=rho, reach=abs(g.d2),
            )
        r2 = 0.0
    big_r2 = r2 + pz * pz
    forearm = g.forearm
    cos_phi = (big_r2 - g.a2 * g.a2 - forearm * forearm) / (2.0 * g.a2 * forearm)
    if abs(cos_phi) > 1.0:
        distance = math.sqrt(big_r2)
        if cos_phi > 1.0 + REACH_TOL:
            raise UnreachableError(
                f"wrist centre ({px:.4f}, {py:.4f}, {pz:.4f}) m is {distance:.4f} m from the "
                f"shoulder, beyond the reach {g.reach:.4f} m",
                distance=distance, reach=g.reach,
            )
        if cos_phi < -1.0 - REACH_TOL:
            raise UnreachableError(
                f"wrist centre ({px:.4f}, {py:.4f}, {pz:.4f}) m is {distance:.4f} m from the "
                f"shoulder, inside the minimum reach {g.min_reach:.4f} m",
                distance=distance, reach=g.min_reach,
            )
        cos_phi = math.copysign(1.0, cos_phi)
    return math.sqrt(r2), cos_phi, math.sqrt(1.0 - cos_phi * cos_phi)


def solve_primary(
    px: float, py: float, r: float, pz: float, cos_phi: float, sin_phi_abs: float,
    arm: int, elbow: int, g: PumaGeometry,
) -> tuple[float, float, float]:
    """θ1, θ2, θ3 (rad, θ1, θ2 in [-π, π], θ3 in [-π, π]) for one ARM, ELBOW pair (±1).

    θ1 (eq. 3.14): the horizontal reach along x1 is u = -ARM r, and (px, py) = Rot(θ1) (u, d2).
    θ2 (eqs. 3.15-3.18): in frame 1 the wrist is at (u, -pz); θ2 = atan2(-pz, u) - atan2(L sφ,
    a2 + L cφ), with sin φ = -ARM · ELBOW |sin φ|. θ3 (eqs. 3.19-3.22): θ3 = φ + gamma.
    """
    u = -arm * r
    theta1 = math.atan2(py * u - px * g.d2, px * u + py * g.d2)
    sin_phi = -arm * elbow * sin_phi_abs
    forearm = g.forearm
    theta2 = wrap(
        math.atan2(-pz, u) - math.atan2(forearm * sin_phi, g.a2 + forearm * cos_phi)
    )
    theta3 = wrap(math.atan2(sin_phi, cos_phi) + g.gamma)
    return theta1, theta2, theta3


def primary_inverse(
    p: ArrayLike, config: str = "lu", model: KinematicModel | None = None
) -> tuple[float, float, float]:
    """q1..q3 (rad, each in [-π, π]) that put the wrist centre at ``p`` (m), eqs. 3.13-3.22.

    ``config`` holds the arm and elbow letters (``"lu"``, ``"rd"`` …; a wrist letter is
    allowed and ignored). Raises :class:`UnreachableError` when ``p`` is out of reach.
    The joint ranges are not applied here; see :func:`puma_upper.kinematics.inverse`.
    """
    px, py, pz = joint_vector(p, 3, "p", "coordinates")
    if isinstance(config, str) and len(config) == 3:
        word = parse_configuration(config)[:2]
    else:
        word = parse_configuration(config, wrist=False)
    g = (model or default_model()).geometry
    r, cos_phi, sin_phi_abs = arm_plane(px, py, pz, g)
    return solve_primary(
        px, py, r, pz, cos_phi, sin_phi_abs, ARM_LETTERS[word[0]], ELBOW_LETTERS[word[1]], g
    )
