"""Recordings for the analysis tests, made with no node graph: the offline loop's messages
written in the recorder's layout (what a lockstep graph run records), serialised with rclpy.

:func:`record_offline` runs :func:`puma_bringup.offline.run_offline` (plant, board, three
DSP controllers, in the graph's order) and, observing each step, writes its loop messages with
log time = stamp = k·h, as the recorder does on simulated time; the setpoint table and the
brake line at t = 0, and the DSPs' final ``/diagnostics`` at the end. ``skip`` leaves chosen
messages out and ``delay_ns`` receives chosen ones later, so tests can make a loop with a known
number of missed, repeated or late answers. ``epoch_ns`` shifts every stamp and log time (a
wall-clock run's ROS time is Unix epoch ns); ``upper_status`` writes the upper level's
``/upper/status`` (the move downloaded at t = 0, done at its end, ``"start"`` its start).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool

from puma_bag import BagWriter
from puma_bringup.offline import StepTrace, run_offline
from puma_bringup.options import RunOptions, RunPlan, plan_run
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import OK, Status, diagnostics_to_msg, status_to_msg
from puma_msgs_py.codecs.messages import (
    command_to_msg,
    joint_state_to_msg,
    make_time,
    motor_volts_to_msg,
    sensors_to_msg,
    trajectory_to_cdr,
)
from puma_msgs_py.codecs.stamps import ns_to_exact_seconds, seconds_to_ns
from puma_msgs_py.qos import offered_qos_profiles_yaml

#: (topic, step k): one message of the loop.
Key = tuple[str, int]


@dataclass(frozen=True)
class OfflineRecording:
    """What :func:`record_offline` wrote: the plan, q (K, 3) rad, the DAC words (K, 3), the
    motor volts (K, 3) V, and the messages per topic."""

    path: Path
    plan: RunPlan
    q: npt.NDArray[np.float64]
    dac_words: npt.NDArray[np.int64]
    volts: npt.NDArray[np.float64]
    counts: dict[str, int]


def record_offline(
    path: Path,
    options: RunOptions | None = None,
    *,
    skip: Collection[Key] = (),
    delay_ns: Mapping[Key, int] | None = None,
    repeat: Collection[Key] = (),
    chunk_duration_ns: int = 1_000_000_000,
    epoch_ns: int = 0,
    upper_status: bool = False,
) -> OfflineRecording:
    """Run ``options`` offline and record it to ``path``; see the module docstring.

    ``repeat``: messages written twice (the second one h/2 later), as a wall-clock DSP
    answering the same sample twice would. ``chunk_duration_ns``: the writer's chunk span (the
    recorder's is 1 s).
    """
    plan = plan_run(options or RunOptions())
    h_ns = plan.h_ns
    delays = dict(delay_ns or {})
    samples = plan.last_step + 1
    words = np.zeros((samples, 3), dtype=np.int64)
    counts: dict[str, int] = dict.fromkeys(topics.TOPICS, 0)
    with BagWriter(path, chunk_duration_ns=chunk_duration_ns) as bag:
        for name, spec in topics.TOPICS.items():
            bag.add_topic(name, spec.type_name, offered_qos_profiles_yaml(spec.qos))

        def write(topic: str, k: int, msg: object, t_ns: int) -> None:
            if (topic, k) in skip:
                return
            log = t_ns + epoch_ns + delays.get((topic, k), 0)
            data = msg if isinstance(msg, bytes) else serialize_message(msg)
            bag.write(topic, data, log, log)
            counts[topic] += 1
            if (topic, k) in repeat:
                bag.write(topic, data, log + h_ns // 2, log + h_ns // 2)
                counts[topic] += 1

        def step(trace: StepTrace) -> None:
            k, now, state = trace.k, trace.now_ns, trace.state
            stamp = now + epoch_ns
            write(topics.CLOCK, k, Clock(clock=make_time(stamp)), now)
            write(topics.JOINT_STATES, k, joint_state_to_msg(
                stamp, topics.JOINT_NAMES, state[0:3], state[3:6], trace.torque
            ), now)
            for j, (sensed, command) in enumerate(
                zip(trace.sensors, trace.commands, strict=True), start=1
            ):
                read = sensed._replace(stamp_ns=sensed.stamp_ns + epoch_ns)
                write(topics.sensors_topic(j), k, sensors_to_msg(j, read), now)
                assert command is not None  # no injected faults: every sample is answered
                words[k, j - 1] = command.dac_word
                answer = command._replace(stamp_ns=command.stamp_ns + epoch_ns)
                write(topics.command_topic(j), k, command_to_msg(j, answer), now)
            write(topics.MOTOR_VOLTS, k, motor_volts_to_msg(stamp, trace.out.volts), now)

        table = plan.table
        start_ns = plan.start_ns + epoch_ns
        end_ns = start_ns + seconds_to_ns(float(table.t[-1]))

        def status(k: int, state: str, message: str) -> None:
            values = {"state": state, "move": "1", "start": ns_to_exact_seconds(start_ns),
                      "end": ns_to_exact_seconds(end_ns)}
            msg = status_to_msg(Status("upper", OK, message, values))
            write(topics.STATUS, k, msg, k * h_ns)

        if upper_status:
            status(0, "downloaded", "Move 1 downloaded")
        write(topics.SETPOINTS, 0, trajectory_to_cdr(
            start_ns, topics.JOINT_NAMES, table.t, table.q, table.qd, table.qdd
        ), 0)
        write(topics.BOARD_BRAKE_RELEASE, 0, Bool(data=True), 0)
        record = run_offline(plan.options, step)
        end = plan.last_step * h_ns
        statuses = [
            Status(f"dsp{j}", OK, "running pid", {
                "ticks": str(counts[topics.command_topic(j)]), "missed": "0",
                "jitter_p99_ms": "0.0000", "jitter_max_ms": "0.0000",
            })
            for j in topics.JOINTS
        ]
        write(topics.DIAGNOSTICS, plan.last_step, diagnostics_to_msg(end + epoch_ns, statuses),
              end)
        if upper_status:
            status(plan.last_step, "done", "Move 1 done")
    return OfflineRecording(path, plan, record.q, words, record.volts, counts)


__all__ = ["Key", "OfflineRecording", "record_offline"]
