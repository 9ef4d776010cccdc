"""The tracking error of measured joint states against a downloaded move, as it happens.

e = r − q (rad) per joint, r the move's setpoint as the DSPs take it (:class:`puma_dsp.setpoints.
JointTable`): the nearest sample, the first point before the move and the last after it. For
a live view; the recording's metrics (:mod:`puma_analysis.metrics`) are computed from whole
runs.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from puma_msgs_py.codecs.messages import TrajectoryArrays


class TrackingError:
    """r and e = r − q of each measured state against the latest move (None before a move)."""

    def __init__(self) -> None:
        self._move: TrajectoryArrays | None = None

    def set_move(self, move: TrajectoryArrays | None) -> None:
        """Take a downloaded move (its start and time grid on the run's clock); None: none."""
        self._move = move

    def reference(self, stamp_ns: int) -> tuple[float, ...] | None:
        """r (rad) per joint at ``stamp_ns`` (ns, the run's clock); None with no move."""
        move = self._move
        if move is None:
            return None
        offset = stamp_ns - move.start_ns
        k = int(np.searchsorted(move.t_ns, offset))
        if k == len(move.t_ns) or (k > 0 and offset - move.t_ns[k - 1] < move.t_ns[k] - offset):
            k -= 1  # the nearer of the samples either side (a tie: the later, as the DSPs)
        return tuple(float(r) for r in move.q[k])

    def at(self, stamp_ns: int, q: Sequence[float]) -> tuple[float, ...] | None:
        """e (rad) per joint of the state ``q`` (rad) stamped ``stamp_ns``; None with no move."""
        reference = self.reference(stamp_ns)
        if reference is None:
            return None
        return tuple(r - qj for r, qj in zip(reference, q, strict=True))


__all__ = ["TrackingError"]
