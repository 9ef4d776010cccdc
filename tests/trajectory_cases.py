"""Shared helpers of the planner tests: random knots and a segment's state from its coefficients."""

from __future__ import annotations

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import NDArray

from puma_upper.trajectory import Knots

FloatArray = NDArray[np.float64]
TOL = 1e-9


def random_knots(rng: np.random.Generator, n: int) -> Knots:
    q0, q1, q2, qf = rng.normal(size=(4, n))
    v0, a0, vf, af = rng.normal(size=(4, n))
    return Knots.of(q0, q1, q2, qf, initial_velocity=v0, initial_acceleration=a0,
                    final_velocity=vf, final_acceleration=af)


def state(coefficients: FloatArray, s: float) -> FloatArray:
    """(q, q̇, q̈) of one segment at local time s, straight from its coefficients, shape (3, n)."""
    return np.stack([npoly.polyval(s, npoly.polyder(coefficients, m)) for m in range(3)])
