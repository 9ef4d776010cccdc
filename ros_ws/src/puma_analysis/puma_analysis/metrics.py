"""Tracking metrics of one run, per joint (the scenario file's and thesis ch. 7's figures).

For e(k) = r(k) − q(k) over the measured move, k = 0 … K−1, sampled every h:

* peak |e| = max |e(k)|;
* static |e| = |e(K−1)|, the error at the end of the run (the move has settled by then);
* RMS e = sqrt(mean e(k)²);
* total error e_total = Σ|e(k)|·h (rad·s, thesis ch. 7).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True, slots=True)
class JointMetrics:
    """One joint's figures: rad, and rad·s for the total."""

    joint: int
    peak_error_rad: float
    static_error_rad: float
    rms_error_rad: float
    total_error_rad_s: float

    def as_dict(self) -> dict[str, Any]:
        """The JSON form printed by ``puma run --json``."""
        return asdict(self)


def tracking_metrics(
    reference: npt.ArrayLike, measured: npt.ArrayLike, h: float
) -> list[JointMetrics]:
    """Metrics of every joint from reference and measured angles, shape (K, n) rad, step h s."""
    r = np.asarray(reference, dtype=np.float64)
    q = np.asarray(measured, dtype=np.float64)
    if r.shape != q.shape or r.ndim != 2 or r.shape[0] == 0:
        raise ValueError(
            f"reference {r.shape} and measured {q.shape} must both be (K, n) with K >= 1"
        )
    e = r - q
    peak = np.max(np.abs(e), axis=0)
    rms = np.sqrt(np.mean(e**2, axis=0))
    total = np.sum(np.abs(e), axis=0) * h
    return [
        JointMetrics(j + 1, float(peak[j]), float(abs(e[-1, j])), float(rms[j]), float(total[j]))
        for j in range(e.shape[1])
    ]


__all__ = ["JointMetrics", "tracking_metrics"]
