"""ROS 2 launch file of the open arm, for full ROS Jazzy installs (``ros2 launch``).

The same graph as ``puma bringup`` (:func:`puma_bringup.arm.describe_arm`): the arm comes up,
holds where it is and waits for goals until Ctrl-C. Each node reads its installed
``config/*.yaml`` first (``share/<package>/config``), then the bringup's own values. launch and
launch_ros are not on PyPI: in the project's venv use ``puma bringup`` instead.

    ros2 launch puma_bringup puma_bringup.launch.py clock:=wall namespace:=arm2 record:=arm.mcap
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from launch import LaunchContext, LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from puma_bringup.arm import ArmOptions, describe_arm
from puma_bringup.graph import installed_parameter_files
from puma_bringup.options import CLOCKS
from puma_dsp.laws import law_names

#: name -> (default, description, choices or None), as ``ros2 launch … --show-args`` lists them
ARGUMENTS: dict[str, tuple[str, str, list[str] | None]] = {
    "clock": ("wall", "wall: real time; sim: lockstep simulated time", list(CLOCKS)),
    "rate": ("1.0", "sim: most simulated s per wall s (0 = as fast as the loop goes)", None),
    "law": ("pid", "the DSPs' control law", list(law_names())),
    "homing": ("false", "home every joint at start-up (else counters preset)",
               ["true", "false"]),
    "namespace": ("", "the arm's namespace (empty: the root)", None),
    "record": ("", "record every topic to this MCAP file (empty: no recording)", None),
}


def _nodes(context: LaunchContext) -> list[Any]:
    value = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    options = ArmOptions(
        clock=value["clock"], rate=float(value["rate"]), law=value["law"],
        homing=value["homing"].lower() == "true",
    )
    record = Path(value["record"]) if value["record"] else None
    return [
        Node(package=spec.package, executable=spec.executable, name=spec.name,
             namespace=spec.namespace, remappings=[("/clock", f"/{spec.namespace}/clock")]
             if spec.namespace else [],
             parameters=[*installed_parameter_files(spec), spec.parameters],
             output="screen")
        for spec in describe_arm(options, record, value["namespace"])
    ]


def generate_launch_description() -> LaunchDescription:
    """The launch description: the arguments above, then the arm's nodes."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text, choices=choices)
          for name, (default, text, choices) in ARGUMENTS.items()),
        OpaqueFunction(function=_nodes),
    ])
