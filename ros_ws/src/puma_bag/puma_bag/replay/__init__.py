"""Replay of recorded runs (``puma replay``, the ``player`` node) as a plain library.

No rclpy here: :mod:`.plan` chooses what to publish (topic filters, remapping, the QoS to
offer, the window of log time) and :mod:`.playback` when (the wall-time schedule, pause,
rate, seek, loop, lateness counts). The node :mod:`puma_bringup.nodes.player` wraps them.
"""

from .plan import (
    CLOCK_TOPIC,
    DEFAULT_QOS,
    PlannedTopic,
    ReplayError,
    ReplayOptions,
    ReplayPlan,
    check_rate,
    compile_patterns,
    parse_remap,
    plan_replay,
    playback_qos,
)
from .playback import LATE_NS, POLL_BUDGET_NS, Playback, ReplayStats, Scheduler

__all__ = [
    "CLOCK_TOPIC",
    "DEFAULT_QOS",
    "LATE_NS",
    "POLL_BUDGET_NS",
    "PlannedTopic",
    "Playback",
    "ReplayError",
    "ReplayOptions",
    "ReplayPlan",
    "ReplayStats",
    "Scheduler",
    "check_rate",
    "compile_patterns",
    "parse_remap",
    "plan_replay",
    "playback_qos",
]
