"""A run's recording read back: ground truth per step and the downloaded move, and metrics.

The ground truth is ``/joint_states`` (stamped with the step in lockstep runs, with the ROS
time in wall runs); the reference is the last move on ``/upper/setpoints``. Plain library: the
bag reader and the message decoders, no node.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from puma_msgs_py import topics
from puma_msgs_py.bag import BagReader, deserialize
from puma_msgs_py.codecs.messages import TrajectoryArrays, trajectory_from_msg
from puma_upper.analysis.metrics import JointMetrics, tracking_metrics


class RecordingError(ValueError):
    """A recording that lacks what the analysis needs; the message says what."""


@dataclass(frozen=True)
class RecordedRun:
    """``stamp_ns`` (K,) and ``q`` (K, 3) rad of every ``/joint_states``; the last move."""

    stamp_ns: npt.NDArray[np.int64]
    q: npt.NDArray[np.float64]
    move: TrajectoryArrays

    def move_samples(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(reference, measured), both (n, 3): each state during the move against its setpoint."""
        move = self.move
        h_ns = int(move.t_ns[1] - move.t_ns[0]) if len(move.t_ns) > 1 else 1
        end_ns = move.start_ns + int(move.t_ns[-1])
        inside = (self.stamp_ns >= move.start_ns) & (self.stamp_ns <= end_ns)
        k = np.rint((self.stamp_ns[inside] - move.start_ns) / h_ns).astype(np.int64)
        return move.q[np.clip(k, 0, len(move.t_ns) - 1)], self.q[inside]

    def metrics(self) -> list[JointMetrics]:
        """Per-joint tracking metrics of the recorded move."""
        reference, measured = self.move_samples()
        if len(measured) == 0:
            raise RecordingError("the recording has no joint state during the move")
        h = float(self.move.t[1] - self.move.t[0]) if len(self.move.t) > 1 else 0.0
        return tracking_metrics(reference, measured, h)


def read_run(path: str | Path) -> RecordedRun:
    """Read the ground truth and the move of the recording at ``path``."""
    stamps: list[int] = []
    positions: list[list[float]] = []
    move: TrajectoryArrays | None = None
    with BagReader(path) as bag:
        for message in bag.messages([topics.JOINT_STATES, topics.SETPOINTS]):
            msg = deserialize(message.data, message.type)
            if message.topic == topics.SETPOINTS:
                move = trajectory_from_msg(msg)
            else:
                stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
                positions.append(list(msg.position))
    if move is None:
        raise RecordingError(f"{path} has no message on {topics.SETPOINTS}")
    if not stamps:
        raise RecordingError(f"{path} has no message on {topics.JOINT_STATES}")
    order = np.argsort(np.asarray(stamps), kind="stable")
    return RecordedRun(
        np.asarray(stamps, dtype=np.int64)[order], np.asarray(positions)[order], move
    )


__all__ = ["RecordedRun", "RecordingError", "read_run"]
