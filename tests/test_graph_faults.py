"""Faults and bad input in a running lockstep graph: refused or contained, never spread."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from graph_harness import composed_graph
from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions, plan_run
from puma_dsp.laws import law_names
from puma_msgs_py import topics
from puma_msgs_py.codecs.messages import make_duration, trajectory_to_msg
from puma_msgs_py.codecs.stamps import stamp_to_ns
from puma_runtime.node import publisher

pytestmark = pytest.mark.ros

H_NS = 5_000_000


def _step(msg: Any) -> int:
    return stamp_to_ns(msg.header.stamp) // H_NS


def test_a_silent_dsp_gets_zero_volts_and_the_brakes_within_three_periods() -> None:
    plan = plan_run(RunOptions(law="pid"))
    probe_topics = [topics.MOTOR_VOLTS, topics.PLANT_BRAKE_RELEASE, topics.command_topic(2)]
    with composed_graph(describe_graph(plan, None), probe_topics) as graph:
        volts = graph.probe.messages[topics.MOTOR_VOLTS]
        assert graph.spin_until(lambda: len(volts) > 100, timeout_s=30.0)
        graph.remove("dsp2")  # joint 2's DSP stops answering
        last = _step(graph.probe.messages[topics.command_topic(2)][-1])
        brake = graph.probe.messages[topics.PLANT_BRAKE_RELEASE]

        def zeroed() -> list[int]:
            return [_step(m) for m in volts if _step(m) > last and m.effort[1] == 0.0]

        assert graph.spin_until(lambda: bool(zeroed()), timeout_s=30.0), "joint 2 never got 0 V"
        assert graph.spin_until(lambda: bool(brake) and not brake[-1].data, timeout_s=5.0)
        # Steps last+1 and last+2 hold the last word; the third missed period, last+3, is 0 V.
        assert zeroed()[0] == last + 3
        assert all(m.effort[1] != 0.0 for m in volts if last < _step(m) < last + 3)
        plant = graph.nodes["plant"].plant
        assert graph.spin_until(lambda: bool(plant.brakes.all()), timeout_s=10.0)


def test_a_graph_that_cannot_start_times_out_naming_what_each_node_waits_for(
    tmp_path: Path,
) -> None:
    # No plant: nobody publishes /joint_states or /clock nor reads the card's outputs, so the
    # card and the recorder wait for discovery, the upper level holds the brakes for the
    # recorder, and the run times out. The reason names each node's wait, endpoint by endpoint
    # (/joint_states: 1 publisher expected, 0 matched; /plant/motor_volts: 2 subscribers,
    # plant and recorder, 1 matched).
    specs = [s for s in describe_graph(plan_run(RunOptions()), tmp_path / "r.mcap")
             if s.name != "plant"]
    result = run_composed(specs, timeout_s=6.0, sim=True)  # statuses come every 1 s
    assert result.outcome is Outcome.TIMEOUT
    head, *waits = result.reason.split("; ")
    assert head == "the run did not finish before the deadline"
    by_node = dict(w.split(": waiting for discovery: ") for w in waits)
    assert set(by_node) == {"board", "recorder"}, result.reason
    assert "/joint_states 0 of 1 publishers (no plant)" in by_node["board"].split(", ")
    assert "/plant/motor_volts 1 of 2 subscribers (no plant)" in by_node["board"].split(", ")
    assert set(by_node["recorder"].split(", ")) == {
        "/clock 0 of 1 publishers (no plant)", "/joint_states 0 of 1 publishers (no plant)"
    }


def _bad_tables() -> dict[str, Any]:
    """Setpoint downloads each DSP must refuse, by the fault they carry."""
    wrong_names = trajectory_to_msg(0, ("jointA", "jointB", "jointC"), [0.0, 0.005],
                                    [[0.0] * 3, [0.0] * 3])
    out_of_range = trajectory_to_msg(0, topics.JOINT_NAMES, [0.0, 0.005], [[0.0] * 3, [9.0] * 3])
    not_increasing = JointTrajectory(joint_names=list(topics.JOINT_NAMES), points=[
        JointTrajectoryPoint(positions=[0.0] * 3, time_from_start=make_duration(5_000_000)),
        JointTrajectoryPoint(positions=[0.1] * 3, time_from_start=make_duration(5_000_000)),
    ])
    nan = JointTrajectory(joint_names=list(topics.JOINT_NAMES), points=[
        JointTrajectoryPoint(positions=[0.0, math.nan, 0.0], time_from_start=make_duration(0)),
    ])
    return {
        "have no joint": wrong_names,
        "outside the joint range": out_of_range,
        "not strictly increasing": not_increasing,
        "not finite": nan,
    }


def test_bad_setpoint_tables_are_refused_with_a_sentence_and_the_motion_carries_on() -> None:
    options = RunOptions(law="pid")
    plan = plan_run(options)
    probe_topics = [topics.JOINT_STATES]
    with composed_graph(describe_graph(plan, None), probe_topics) as graph:
        states = graph.probe.messages[topics.JOINT_STATES]
        bad = publisher(graph.probe, topics.SETPOINTS)
        dsps = [graph.nodes[f"dsp{j}"] for j in topics.JOINTS]
        assert graph.spin_until(lambda: len(states) > 100, timeout_s=30.0)
        for fault, msg in _bad_tables().items():
            before = [dsp.rejected for dsp in dsps]
            bad.publish(msg)

            def refused(before: list[int] = before) -> bool:
                return all(d.rejected > n for d, n in zip(dsps, before, strict=True))

            assert graph.spin_until(refused, timeout_s=10.0), f"not refused: {fault}"
            for dsp in dsps:
                assert fault in dsp.last_rejection, dsp.last_rejection
        assert graph.spin_until(lambda: len(states) == plan.last_step + 1, timeout_s=60.0)
        q = np.array([list(m.position) for m in states])
    # The refused downloads changed nothing: the run equals the offline loop to the last step.
    np.testing.assert_allclose(q, run_offline(options).q, rtol=0.0, atol=1e-9)


def law_parameter(name: str, value: object) -> Any:
    """An rclpy Parameter (its constructor is unannotated)."""
    from rclpy.parameter import Parameter  # noqa: PLC0415

    make: Any = Parameter
    return make(name, value=value)


def test_an_unknown_law_is_refused_with_the_valid_names_and_the_law_stays() -> None:
    plan = plan_run(RunOptions(law="pd"))
    with composed_graph(describe_graph(plan, None), []) as graph:
        dsp = graph.nodes["dsp1"]
        (result,) = dsp.set_parameters([law_parameter("law", "lqr")])
        assert not result.successful
        valid = ", ".join(law_names())
        assert result.reason == f"unknown control law 'lqr'; the valid names are {valid}"
        assert dsp.controller.law.name == "pd"
        (result,) = dsp.set_parameters([law_parameter("gains.kp", -1.0)])
        assert not result.successful and "kp" in result.reason
        (result,) = dsp.set_parameters([law_parameter("law", "pid")])
        assert result.successful and dsp.controller.law.name == "pid"
