"""``puma run``'s monitor: what it makes of the graph's ``/diagnostics``."""

from __future__ import annotations

import pytest

from graph_harness import node_set
from puma_bringup.monitor import RunMonitor
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import OK, Status, diagnostics_to_msg
from puma_runtime.node import publisher

pytestmark = pytest.mark.ros


def test_waiting_names_each_node_not_ready_with_its_message_then_the_silent_ones() -> None:
    # plant and recorder say ready False, the board True, dsp1 and dsp2 nothing at all: the
    # two waits in the order of the names given, then the two silent nodes.
    statuses = [
        Status("plant", OK, "waiting for the brake release", {"ready": "False"}),
        Status("board", OK, "ready", {"ready": "True"}),
        Status("recorder", OK, "waiting for discovery: /clock 0 of 1 publishers",
               {"ready": "False"}),
    ]
    with node_set() as nodes:
        monitor = nodes.add(RunMonitor)
        operator = nodes.operator()
        diagnostics = publisher(operator, topics.DIAGNOSTICS)
        nodes.link(diagnostics, monitor)
        diagnostics.publish(diagnostics_to_msg(0, statuses))
        assert nodes.spin(5.0, lambda: len(monitor.latest) == 3)
        assert monitor.waiting(["plant", "board", "dsp1", "dsp2", "recorder"]) == (
            "plant: waiting for the brake release; "
            "recorder: waiting for discovery: /clock 0 of 1 publishers; "
            "no status heard from dsp1, dsp2"
        )
        assert monitor.waiting(["board"]) == ""
