"""Input checks shared by the kinematics functions: fast on floats, messages name the value."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from puma_upper.kinematics.errors import JointVectorError, PoseError

ORTHONORMAL_TOL = 1e-6


def joint_vector(
    q: ArrayLike, n: int = 6, name: str = "q", what: str = "joint angles"
) -> list[float]:
    """``q`` as a list of ``n`` finite floats; :class:`JointVectorError` naming ``name``."""
    if isinstance(q, np.ndarray):
        if q.shape != (n,):
            raise JointVectorError(f"{name} must have {n} {what}, got shape {q.shape}")
        values = q.tolist()
    elif isinstance(q, Sequence) and not isinstance(q, str):
        if len(q) != n:
            raise JointVectorError(f"{name} must have {n} {what}, got {len(q)}")
        values = list(q)
    else:
        raise JointVectorError(f"{name} must be a sequence of {n} {what}, got {q!r}")
    out: list[float] = []
    for i, value in enumerate(values):
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise JointVectorError(f"{name}[{i}] is not a number: {value!r}") from None
        if not math.isfinite(number):
            raise JointVectorError(f"{name}[{i}] is not finite: {number}")
        out.append(number)
    return out


def pose_rows(T: ArrayLike, name: str = "T") -> list[list[float]]:
    """The top three rows of the homogeneous transform ``T`` as float lists.

    ``T`` must be 4×4, finite, with bottom row (0, 0, 0, 1) and a right-handed orthonormal
    rotation part (to :data:`ORTHONORMAL_TOL`); :class:`PoseError` otherwise.
    """
    try:
        array = np.asarray(T, dtype=float)
    except (TypeError, ValueError):
        raise PoseError(f"{name} must be a 4×4 array of numbers, got {T!r}") from None
    if array.shape != (4, 4):
        raise PoseError(f"{name} must be a 4×4 homogeneous transform, got shape {array.shape}")
    rows: list[list[float]] = array.tolist()
    for i, row in enumerate(rows):
        for j, value in enumerate(row):
            if not math.isfinite(value):
                raise PoseError(f"{name}[{i}][{j}] is not finite: {value}")
    if rows[3] != [0.0, 0.0, 0.0, 1.0]:
        raise PoseError(f"{name}'s bottom row must be [0, 0, 0, 1], got {rows[3]}")
    (nx, sx, ax, _), (ny, sy, ay, _), (nz, sz, az, _) = rows[0], rows[1], rows[2]
    error = max(
        abs(nx * nx + ny * ny + nz * nz - 1.0),
        abs(sx * sx + sy * sy + sz * sz - 1.0),
        abs(nx * sx + ny * sy + nz * sz),
        abs(ny * sz - nz * sy - ax),
        abs(nz * sx - nx * sz - ay),
        abs(nx * sy - ny * sx - az),
    )
    if error > ORTHONORMAL_TOL:
        raise PoseError(
            f"{name}'s rotation part is not right-handed orthonormal "
            f"(error {error:.3g} > {ORTHONORMAL_TOL:g})"
        )
    return rows[:3]


def finite_distance(value: float, name: str) -> float:
    """``value`` as a finite float ≥ 0 (metres); :class:`PoseError` otherwise."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise PoseError(f"{name} must be a distance in m, got {value!r}") from None
    if not math.isfinite(number) or number < 0.0:
        raise PoseError(f"{name} must be a finite distance >= 0 m, got {number}")
    return number
