"""ROS 2 launch file of the standard run, for full ROS Jazzy installs (``ros2 launch``).

Builds one ``launch_ros`` Node per entry of the same graph description ``puma run`` uses
(:func:`puma_bringup.graph.describe_graph`), so the two start identical graphs; each node reads
its installed ``config/*.yaml`` first (``share/<package>/config``), then the run's values. The
plant ends its process 1 s after the run has finished (``exit_when_finished``), and the launch
ends with it: every other node is stopped (SIGINT), the recorder closing its file. launch and
launch_ros are not on PyPI: in the project's venv use ``puma run`` instead.

    ros2 launch puma_bringup puma_run.launch.py law:=pid homing:=true clock:=sim record:=run.mcap

``scenario`` is a built-in name or a scenario file's path, as ``puma run --scenario``;
``clock_hz`` (Hz) is the lockstep ``/clock`` rate, as ``puma run --clock-hz``;
``lockstep_priority`` the loop processes' SCHED_FIFO priority, as ``puma run --lockstep-priority``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from launch import LaunchContext, LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from puma_bringup.graph import describe_graph, installed_parameter_files
from puma_bringup.options import CLOCKS, RunOptions, plan_run
from puma_dsp.laws import law_names
from puma_msgs_py.topics import CLOCK_HZ

#: name -> (default, description, choices or None), as ``ros2 launch … --show-args`` lists them
ARGUMENTS: dict[str, tuple[str, str, list[str] | None]] = {
    "scenario": ("standard", "a built-in scenario or a scenario file's path", None),
    "law": ("pid", "the DSPs' control law", list(law_names())),
    "clock": ("sim", "sim: lockstep simulated time; wall: real time", list(CLOCKS)),
    "clock_hz": (f"{CLOCK_HZ:g}", "sim: /clock messages per simulated s (200/n)", None),
    "homing": ("false", "home every joint at start-up (else counters preset)",
               ["true", "false"]),
    "lockstep_priority": ("0", "sim: SCHED_FIFO priority of the loop processes (0 = off)", None),
    "record": ("", "record every topic to this MCAP file (empty: no recording)", None),
}


def _nodes(context: LaunchContext) -> list[Any]:
    value = {name: LaunchConfiguration(name).perform(context) for name in ARGUMENTS}
    options = RunOptions(
        scenario=value["scenario"], law=value["law"], clock=value["clock"],
        clock_hz=float(value["clock_hz"]), homing=value["homing"].lower() == "true",
        lockstep_priority=int(value["lockstep_priority"]),
    )
    record = Path(value["record"]) if value["record"] else None
    nodes = {
        spec.name: Node(
            package=spec.package, executable=spec.executable, name=spec.name,
            parameters=[*installed_parameter_files(spec), spec.parameters,
                        *([{"exit_when_finished": True}] if spec.name == "plant" else [])],
            output="screen",
        )
        for spec in describe_graph(plan_run(options), record)
    }
    end = RegisterEventHandler(OnProcessExit(
        target_action=nodes["plant"],
        on_exit=[EmitEvent(event=Shutdown(reason="the run finished"))],
    ))
    return [*nodes.values(), end]


def generate_launch_description() -> LaunchDescription:
    """The launch description: the arguments above, then the graph's nodes."""
    return LaunchDescription([
        *(DeclareLaunchArgument(name, default_value=default, description=text, choices=choices)
          for name, (default, text, choices) in ARGUMENTS.items()),
        OpaqueFunction(function=_nodes),
    ])
