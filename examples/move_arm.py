"""A user's node: send the arm a few goals and print how close it came to each.

Bring the arm up first (``puma bringup``), then run ``python examples/move_arm.py``.
Only rclpy and standard messages: any ROS 2 node can command the arm this way.
"""

import sys
import time

import rclpy
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

GOALS = [(0.5, -0.5, 0.5), (1.0, -1.0, 1.0), (0.0, 0.0, 0.0)]  # rad, joints 1-3
MOVE_S = 3  # s per move; the upper level then holds the end 2 s before it says "done"
FINAL = ("rejected", "preempted", "done", "aborted")


def main() -> int:
    rclpy.init()
    node = rclpy.create_node("move_arm")
    arm, statuses = {}, []  # the arm's position (rad); the upper level's statuses
    node.create_subscription(JointState, "/joint_states",
                             lambda m: arm.update(zip(m.name, m.position, strict=True)), 10)
    node.create_subscription(DiagnosticStatus, "/upper/status", lambda s: statuses.append(
        {kv.key: kv.value for kv in s.values} | {"message": s.message}),
        QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    goals = node.create_publisher(JointTrajectory, "/upper/goal", 10)
    while len(arm) < 3 or goals.get_subscription_count() == 0:  # the arm is up
        rclpy.spin_once(node, timeout_sec=0.1)
    for target in GOALS:
        seen = len(statuses)
        goals.publish(JointTrajectory(joint_names=["joint1", "joint2", "joint3"], points=[
            JointTrajectoryPoint(positions=[arm[f"joint{j}"] for j in (1, 2, 3)],
                                 time_from_start=Duration()),
            JointTrajectoryPoint(positions=list(target), time_from_start=Duration(sec=MOVE_S)),
        ]))
        deadline = time.monotonic() + MOVE_S + 10.0
        while not (ends := [s for s in statuses[seen:] if s["outcome"] in FINAL]):
            if time.monotonic() > deadline:
                print(f"no outcome for the goal to {target}: is the arm up?")
                return 1
            rclpy.spin_once(node, timeout_sec=0.1)
        end = ends[0]
        error = max(abs(arm[f"joint{j}"] - q) for j, q in enumerate(target, start=1))
        print(f"goal {end['goal']} to {target}: {end['outcome']}, largest error {error:.4f} rad"
              + ("" if end["outcome"] == "done" else f" ({end['message']})"))
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
