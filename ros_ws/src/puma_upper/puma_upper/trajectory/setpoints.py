"""The setpoint table: a trajectory sampled every h seconds, what the DSP laws consume.

Sample k is at t_k = t_0 + k·h (computed as a product, not a running sum, so there is no drift),
k = 0..K−1 with K = ⌊(until − t_0) / h⌋ + 1: both ends of the run are included, so a 6 s run at
h = 5 ms has 1201 rows. Past the trajectory's last knot the table holds the final position with
zero velocity and acceleration, which is only continuous if the trajectory ends at rest; a hold
after a moving end is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puma_upper.trajectory.errors import KnotError, NonFiniteError, SamplingError
from puma_upper.trajectory.knots import Trajectory
from puma_upper.trajectory.polynomials import (
    FloatArray,
    PiecewisePolynomial,
    all_finite,
    readonly,
)

# Relative tolerance on the sample spacing, and absolute (rad/s, rad/s²) on "ends at rest".
_SPACING_TOLERANCE = 1e-9
_REST_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class SetpointTable:
    """Setpoints at a fixed step; read-only arrays, validated on construction.

    Attributes
    ----------
    t:  sample times in s, shape (K,), t[k] = t[0] + k·h.
    q:  joint positions in rad, shape (K, n).
    qd: joint velocities in rad/s, shape (K, n).
    qdd: joint accelerations in rad/s², shape (K, n).
    h:  the sampling step in s (thesis: 5 ms, 200 Hz).
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    h: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.h) and self.h > 0.0):
            raise SamplingError(f"The sampling step h is {self.h} s; it must be positive")
        t = readonly(self.t)
        if t.ndim != 1 or t.size < 1:
            raise KnotError(f"t must have shape (K,) with K >= 1, got {t.shape}")
        q = readonly(self.q)
        if q.ndim != 2 or q.shape[0] != t.size or q.shape[1] < 1:
            raise KnotError(f"q must have shape (K, n) with K = {t.size}, n >= 1, got {q.shape}")
        for name in ("q", "qd", "qdd"):
            array = readonly(getattr(self, name))
            if array.shape != q.shape:
                raise KnotError(f"{name} must have shape {q.shape} like q, got {array.shape}")
            if not all_finite(array):
                row = int(np.argmax(~np.all(np.isfinite(array), axis=1)))
                raise NonFiniteError(f"{name} at t = {t[row]:.6f} s is not finite")
            object.__setattr__(self, name, array)
        if not all_finite(t):
            raise NonFiniteError("sample times are not finite")
        spacing = t - (t[0] + self.h * np.arange(t.size))
        if np.any(np.abs(spacing) > _SPACING_TOLERANCE * max(1.0, float(np.abs(t).max()))):
            k = int(np.argmax(np.abs(spacing)))
            raise SamplingError(
                f"Sample {k} is at t = {t[k]:.9f} s, not t[0] + {k}·h = "
                f"{t[0] + k * self.h:.9f} s"
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "h", float(self.h))

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return int(self.q.shape[1])


def sample(
    reference: Trajectory | PiecewisePolynomial, h: float, *, until: float | None = None
) -> SetpointTable:
    """Sample ``reference`` every ``h`` s from its start to ``until`` (default: its end).

    Vectorised (one evaluation of all K samples). ``until`` past the last knot extends the table
    by holding the final position (velocity and acceleration zero); that needs the trajectory to
    end at rest, else :class:`SamplingError`. ``until`` before the end truncates the move.
    """
    path = reference.path if isinstance(reference, Trajectory) else reference
    if not (math.isfinite(h) and h > 0.0):
        raise SamplingError(f"The sampling step h is {h} s; it must be positive")
    end = path.end if until is None else float(until)
    if not math.isfinite(end) or end < path.start:
        raise SamplingError(
            f"Cannot sample until t = {end} s: the trajectory starts at {path.start} s"
        )
    count = math.floor((end - path.start) / h + 1e-9) + 1
    t: FloatArray = path.start + h * np.arange(count, dtype=np.float64)
    values = path.evaluate_stacked(np.minimum(t, path.end))  # (3, K, n), ours alone
    first_hold = int(np.searchsorted(t, path.end, side="right"))
    if end > path.end and first_hold < t.size:
        # Samples past the end were evaluated at the end: their rates are the final rates.
        final_qd, final_qdd = values[1, first_hold], values[2, first_hold]
        if max(np.abs(final_qd).max(), np.abs(final_qdd).max()) > _REST_TOLERANCE:
            raise SamplingError(
                f"Cannot hold the final position after t = {path.end:.6f} s: the trajectory does "
                f"not end at rest (final velocity {final_qd.tolist()} rad/s, acceleration "
                f"{final_qdd.tolist()} rad/s²)"
            )
        values[1:, first_hold:] = 0.0
    values.setflags(write=False)  # nobody else holds it, so the table need not copy
    t.setflags(write=False)
    return SetpointTable(t, values[0], values[1], values[2], h)
