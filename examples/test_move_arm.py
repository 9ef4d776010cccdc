"""A user's integration test: the arm in this process, commanded from the test's own node.

Run with ``pytest examples`` (``make test`` does). ``running_arm`` brings the arm up composed
in simulated time; the test's node publishes a goal on /upper/goal and reads /upper/status,
as any ROS 2 node would.
"""

import numpy as np
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import DurabilityPolicy, QoSProfile
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from puma_bringup.harness import running_arm

TARGET = [0.4, -0.3, 0.6]  # rad, joints 1-3


def test_the_arm_reaches_a_goal_sent_from_my_node() -> None:
    with running_arm() as arm:
        node = arm.node("my_node")
        outcomes: list[str] = []
        node.create_subscription(
            DiagnosticStatus, "/upper/status",
            lambda s: outcomes.extend(kv.value for kv in s.values if kv.key == "outcome"),
            QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL),
        )
        goals = node.create_publisher(JointTrajectory, "/upper/goal", 10)
        assert arm.spin_until(lambda: goals.get_subscription_count() > 0)
        goals.publish(JointTrajectory(joint_names=["joint1", "joint2", "joint3"], points=[
            JointTrajectoryPoint(positions=arm.position.tolist(), time_from_start=Duration()),
            JointTrajectoryPoint(positions=TARGET, time_from_start=Duration(sec=2)),
        ]))
        assert arm.spin_until(lambda: "accepted" in outcomes)
        arm.advance(4.5)  # the 2 s move, its 2 s hold, and a margin
        assert "done" in outcomes
        np.testing.assert_allclose(arm.position, TARGET, atol=0.005)
