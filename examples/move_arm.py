"""A user's node: send the arm a few goals and print how close it came to each.

Bring the arm up first (``puma bringup``), then run ``python examples/move_arm.py``.
Only rclpy and standard messages: any ROS 2 node can command the arm this way.
"""

import rclpy
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

GOALS = [(0.5, -0.5, 0.5), (1.0, -1.0, 1.0), (0.0, 0.0, 0.0)]  # rad, joints 1-3
MOVE_S = 3  # s per move


def main() -> None:
    rclpy.init()
    node = rclpy.create_node("move_arm")
    arm, outcomes = {}, []  # the arm's position (rad); the upper level's goal outcomes
    node.create_subscription(JointState, "/joint_states",
                             lambda m: arm.update(zip(m.name, m.position)), 10)
    latched = QoSProfile(depth=100, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(DiagnosticStatus, "/upper/status", lambda s: outcomes.append(
        {kv.key: kv.value for kv in s.values} | {"message": s.message}), latched)
    goals = node.create_publisher(JointTrajectory, "/upper/goal", 10)
    while len(arm) < 3 or goals.get_subscription_count() == 0:  # the arm is up
        rclpy.spin_once(node, timeout_sec=0.1)
    for target in GOALS:
        here = [arm["joint1"], arm["joint2"], arm["joint3"]]
        seen = len(outcomes)
        goals.publish(JointTrajectory(joint_names=["joint1", "joint2", "joint3"], points=[
            JointTrajectoryPoint(positions=here, time_from_start=Duration()),
            JointTrajectoryPoint(positions=list(target), time_from_start=Duration(sec=MOVE_S)),
        ]))
        while not any(o["outcome"] in ("done", "rejected", "aborted") for o in outcomes[seen:]):
            rclpy.spin_once(node, timeout_sec=0.1)
        last = next(o for o in outcomes[seen:] if o["outcome"] in ("done", "rejected", "aborted"))
        error = max(abs(arm[f"joint{j}"] - q) for j, q in enumerate(target, start=1))
        print(f"goal {last['goal']} to {target}: {last['outcome']}, largest error {error:.4f} rad"
              + ("" if last["outcome"] == "done" else f" ({last['message']})"))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
