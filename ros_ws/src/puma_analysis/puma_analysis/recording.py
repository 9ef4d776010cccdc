"""A run's recording read back: ground truth per step and the downloaded move, and metrics.

The ground truth is ``/joint_states`` (stamped with the step in lockstep runs, with the ROS
time in wall runs); the reference is the last move on ``/upper/setpoints``. Plain library: the
bag reader and its decoder (:func:`puma_bag.deserialize`, rosbags' type store), no rclpy, no
node.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np
import numpy.typing as npt

from puma_analysis.metrics import JointMetrics, tracking_metrics
from puma_bag import BagMessage, BagReader, deserialize, header_stamp_ns
from puma_msgs_py import topics
from puma_msgs_py.codecs import stamp_to_ns
from puma_msgs_py.codecs.messages import TrajectoryArrays, trajectory_from_msg


class RecordingError(ValueError):
    """A recording that lacks what the analysis needs; the message says what."""


@dataclass(frozen=True)
class RecordedRun:
    """``stamp_ns`` (K,) and ``q`` (K, 3) rad of every ``/joint_states``; the last move;
    ``volts_stamp_ns``, the stamps of every ``/plant/motor_volts``."""

    stamp_ns: npt.NDArray[np.int64]
    q: npt.NDArray[np.float64]
    move: TrajectoryArrays
    volts_stamp_ns: npt.NDArray[np.int64]

    def move_samples(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(reference, measured), both (n, 3): each state during the move against its setpoint."""
        move = self.move
        h_ns = int(move.t_ns[1] - move.t_ns[0]) if len(move.t_ns) > 1 else 1
        end_ns = move.start_ns + int(move.t_ns[-1])
        inside = (self.stamp_ns >= move.start_ns) & (self.stamp_ns <= end_ns)
        k = np.rint((self.stamp_ns[inside] - move.start_ns) / h_ns).astype(np.int64)
        return move.q[np.clip(k, 0, len(move.t_ns) - 1)], self.q[inside]

    def missing_steps(self, h_ns: int, last_step: int) -> dict[str, list[int]]:
        """Lockstep runs: per topic of the loop that carries every step (``/joint_states``,
        the plant's; ``/plant/motor_volts``, the card's), the steps k = 0 … ``last_step``
        (stamps k·h, ``h_ns`` ns) the recording lacks, ascending; empty lists for a complete
        one. A missing step was lost to the recorder: it matched late, or fell behind by
        more than its queue."""
        steps = np.arange(last_step + 1, dtype=np.int64)
        return {
            topic: [int(k) for k in np.setdiff1d(steps, stamps // h_ns)]
            for topic, stamps in ((topics.JOINT_STATES, self.stamp_ns),
                                  (topics.MOTOR_VOLTS, self.volts_stamp_ns))
        }

    def metrics(self) -> list[JointMetrics]:
        """Per-joint tracking metrics of the recorded move."""
        reference, measured = self.move_samples()
        if len(measured) == 0:
            raise RecordingError("the recording has no joint state during the move")
        h = float(self.move.t[1] - self.move.t[0]) if len(self.move.t) > 1 else 0.0
        return tracking_metrics(reference, measured, h)


class RunCollector:
    """Builds a :class:`RecordedRun` from the messages of :data:`TOPICS`, fed in log-time order.

    ``stamp_ns`` and ``q`` are the ``/joint_states`` seen so far (stamps in ns, positions in
    rad), in arrival order; ``move`` is the last setpoint table, or ``None``;
    ``volts_stamp_ns`` the stamps of the ``/plant/motor_volts`` seen so far.
    """

    #: The topics a recorded run is built from.
    TOPICS: Final = (topics.JOINT_STATES, topics.SETPOINTS, topics.MOTOR_VOLTS)

    def __init__(self) -> None:
        self.stamp_ns: list[int] = []
        self.q: list[list[float]] = []
        self.move: TrajectoryArrays | None = None
        self.volts_stamp_ns: list[int] = []

    def add(self, message: BagMessage) -> None:
        """Take one recorded message of :data:`TOPICS` (others are ignored)."""
        if message.topic == topics.JOINT_STATES:
            msg = deserialize(message.data, message.type)
            self.stamp_ns.append(stamp_to_ns(msg.header.stamp))
            self.q.append(msg.position.tolist())
        elif message.topic == topics.MOTOR_VOLTS:
            self.volts_stamp_ns.append(header_stamp_ns(message.data, message.type))
        elif message.topic == topics.SETPOINTS:
            msg = deserialize(message.data, message.type)
            if msg.points:  # an empty trajectory is a "stop and hold"
                self.move = trajectory_from_msg(msg)

    def run(self, name: str) -> RecordedRun:
        """The recorded run; :class:`RecordingError` naming ``name`` if a topic had nothing."""
        if self.move is None:
            raise RecordingError(f"{name} has no message on {topics.SETPOINTS}")
        if not self.stamp_ns:
            raise RecordingError(f"{name} has no message on {topics.JOINT_STATES}")
        order = np.argsort(np.asarray(self.stamp_ns), kind="stable")
        return RecordedRun(
            np.asarray(self.stamp_ns, dtype=np.int64)[order], np.asarray(self.q)[order], self.move,
            np.asarray(self.volts_stamp_ns, dtype=np.int64),
        )


def read_run(path: str | Path) -> RecordedRun:
    """Read the ground truth and the move of the recording at ``path``."""
    collector = RunCollector()
    with BagReader(path) as bag:
        for message in bag.messages(RunCollector.TOPICS):
            collector.add(message)
    return collector.run(str(path))


__all__ = ["RecordedRun", "RecordingError", "RunCollector", "read_run"]
