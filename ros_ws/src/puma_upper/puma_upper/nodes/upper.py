"""The upper-level node: goals in, whole setpoint tables out (thesis §3.2 planning, §8.3 download).

A thin adapter around :mod:`puma_upper.goals` (which holds the goal formats): message → arrays →
library call → message. A valid goal on ``/upper/goal`` or ``/upper/goal_pose`` is planned and
its table published on ``/upper/setpoints`` (latched; ``header.stamp`` = the start on this
node's clock); a new goal preempts the move before it, a rejected one publishes nothing. A goal
is refused, naming the missing nodes, while a DSP (or the recorder) the run expects does not
listen on ``/upper/setpoints``. With ``scenario`` set (a built-in name or the path of a scenario
file, read at construction: a bad file refuses to start), that scenario is downloaded at start-up.

After the first download (``release_brakes``), once the recorder (if the run has one) reports
``ready``, the node publishes true on ``/board/brake_release``. Its state goes out on
``/upper/status`` and ``/diagnostics`` (idle | downloaded | running | done | rejected |
aborted), advanced by a 10 Hz timer on the node's clock. An ERROR from the plant, the board or
a DSP aborts the move; a serious fault event applies ``abort_action`` (``hold``: an empty
trajectory, every DSP holds where it is; ``brake``), and one of ``BRAKING_KINDS`` brakes.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Bool
from trajectory_msgs.msg import JointTrajectory

from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import (
    ERROR,
    OK,
    WARN,
    Status,
    diagnostics_from_msg,
    diagnostics_to_msg,
    status_to_msg,
)
from puma_msgs_py.codecs.messages import trajectory_from_msg, trajectory_to_cdr
from puma_msgs_py.codecs.stamps import NS_PER_S
from puma_msgs_py.errors import ContractError
from puma_msgs_py.faults import fault_from_status
from puma_msgs_py.topics import topic_spec
from puma_runtime.node import (
    Matched,
    declare,
    once_when,
    publisher,
    run_node,
    subscription,
)
from puma_upper.goals import (
    DEFAULT_HOLD_TIME,
    GOAL_POSE,
    GOAL_POSE_SPEC,
    GoalOptions,
    Move,
    joint_goal_move,
    pose_goal_from_msg,
    pose_goal_move,
    scenario_move,
)
from puma_upper.kinematics import KinematicsError
from puma_upper.trajectory import (
    METHODS,
    SCENARIO_NAMES,
    Scenario,
    TrajectoryError,
    resolve_scenario,
)

NAME: Final = "upper"
STATUS_PERIOD: Final = 0.1
"""s between status updates on the node's clock (10 Hz)."""
GOAL_ERRORS: Final = (TrajectoryError, KinematicsError, ContractError)
"""What a bad goal raises; each message is the one sentence the status reports."""
_LOWER_LEVEL: Final = re.compile(r"plant|board|dsp\d*")


@dataclass(frozen=True)
class _Parameter:
    default: Any
    description: str
    read_only: bool = False


PARAMETERS: Final = {
    "scenario": _Parameter(
        "", f"scenario planned and downloaded at startup: a built-in name "
        f"({', '.join(SCENARIO_NAMES)}) or the path of a scenario file (*.yaml); empty = wait "
        "for goals", read_only=True,
    ),
    "method": _Parameter("5cubic", f"planner of goals: {', '.join(METHODS)}"),
    "h": _Parameter(0.005, "sampling step of the setpoint table, s (> 0, a whole number of ns)"),
    "start_delay": _Parameter(
        0.0, "s (>= 0) from the node clock's now to the start of a goal stamped 0 or of the "
        "scenario",
    ),
    "hold_time": _Parameter(
        DEFAULT_HOLD_TIME, "s (>= 0) the table holds the final knot after a goal's move "
        "(a scenario uses its run length)",
    ),
    "run_length": _Parameter(
        0.0, "s of the scenario's table (>= the move's end); 0 = the scenario's own run length",
        read_only=True,
    ),
    "release_brakes": _Parameter(
        True, "publish true on /board/brake_release (latched) after the first download"
    ),
    "max_velocity": _Parameter(
        Parameter.Type.DOUBLE_ARRAY, "per-joint velocity limits, rad/s (> 0, one per joint); "
        "unset or empty = no check",
    ),
    "max_acceleration": _Parameter(
        Parameter.Type.DOUBLE_ARRAY, "per-joint acceleration limits, rad/s² (> 0, one per "
        "joint); unset or empty = no check",
    ),
    "abort_action": _Parameter(
        "hold", "what a serious fault of the plant, board or a DSP does to the arm: hold "
        "(every joint holds where it is) or brake (the brakes are applied)",
    ),
    "roles": _Parameter(
        list(topics.GRAPH_ROLES), "roles taking part in the run: the brakes are released once "
        "the setpoints have matched every subscriber they expect", read_only=True,
    ),
}


@dataclass
class _Current:
    """The move last downloaded, and where it is in its life."""

    number: int
    move: Move
    state: str  # downloaded | running | done | aborted
    preempted: int | None


class UpperNode(Node):
    """The upper level (the thesis's PC); see the module docstring."""

    def __init__(self, node_name: str = NAME, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        values = {
            name: declare(self, name, p.default, p.description, read_only=p.read_only)
            for name, p in PARAMETERS.items()
        }
        self._options = options_of(values)  # a bad value refuses to start (ValueError)
        name = str(values["scenario"])
        chosen = resolve_scenario(name) if name else None  # a bad file refuses to start too
        _check_abort_action(values["abort_action"])
        self.add_on_set_parameters_callback(self._check_parameters)
        self._current: _Current | None = None
        self._count = 0
        self._shown = "idle"
        self._brakes_released = False
        #: the brakes wait for the recorder's ``ready`` status when the run records
        self._recorder_ready = "recorder" not in self.get_parameter("roles").value

        self._setpoints_pub = publisher(self, topics.SETPOINTS)
        #: the download has matched every subscriber the run's roles expect (DSPs, recorder)
        self._setpoints_matched = Matched(
            [(self._setpoints_pub, topics.SETPOINTS)], list(self.get_parameter("roles").value)
        )
        self._status_pub = publisher(self, topics.STATUS)
        self._brake_pub = publisher(self, topics.BOARD_BRAKE_RELEASE)
        self._diag_pub = publisher(self, topics.DIAGNOSTICS)
        subscription(self, topics.GOAL, self._on_goal)
        self.create_subscription(
            GOAL_POSE_SPEC.msg_class(), GOAL_POSE, self._on_pose_goal,
            GOAL_POSE_SPEC.qos.to_rclpy(),
        )
        subscription(self, topics.DIAGNOSTICS, self._on_diagnostics)
        self.create_timer(STATUS_PERIOD, self._on_timer)

        if chosen is not None:
            length = float(values["run_length"]) or None
            once_when(
                self, self._setpoints_matched,
                lambda: self._download_scenario(chosen, length), 0.02,
            )
        else:
            self._publish(OK, "idle", f"Waiting for a goal on {topics.GOAL} or {GOAL_POSE}")

    def _download_scenario(self, chosen: Scenario, run_length: float | None) -> None:
        """Plan and download the scenario (once the DSPs are listening, so that its start,
        now + start_delay, leaves them the whole lead in wall time)."""
        self._download(
            lambda now: scenario_move(chosen, self._options, now_ns=now, run_length=run_length)
        )

    # -- parameters ---------------------------------------------------------------------
    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """Refuse a bad value with the reason; take the new options when all are valid."""
        values = {name: self.get_parameter_or(name).value for name in PARAMETERS}
        values.update({p.name: p.value for p in parameters if p.name in PARAMETERS})
        try:
            options = options_of(values)
            _check_abort_action(values["abort_action"])
        except TrajectoryError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self._options = options
        return SetParametersResult(successful=True)

    # -- goals --------------------------------------------------------------------------
    def _missing_listeners(self) -> list[str]:
        """The roles of the run that should, but do not, subscribe to ``/upper/setpoints``."""
        roles = list(self.get_parameter("roles").value)
        expected = [r for r in topic_spec(topics.SETPOINTS).subscribers if r in roles]
        present = {info.node_name for info in self.get_subscriptions_info_by_topic(
            topics.SETPOINTS)}
        return [role for role in expected if role not in present]

    def _refuse_partial_arm(self) -> bool:
        """Reject the goal (True) if a node the move needs is not listening."""
        missing = self._missing_listeners()
        if not missing:
            return False
        sentence = (
            f"goal refused: {', '.join(missing)} not listening on {topics.SETPOINTS}; "
            "no move starts without every DSP"
        )
        self.get_logger().error(sentence)
        self._publish(ERROR, "rejected", sentence)
        return True

    def _on_goal(self, msg: Any) -> None:
        if self._refuse_partial_arm():
            return
        self._download(
            lambda now: joint_goal_move(trajectory_from_msg(msg), self._options, now_ns=now)
        )

    def _on_pose_goal(self, msg: Any) -> None:
        if self._refuse_partial_arm():
            return
        self._download(
            lambda now: pose_goal_move(pose_goal_from_msg(msg), self._options, now_ns=now)
        )

    def _download(self, build: Callable[[int], Move]) -> None:
        """Plan with ``build(now_ns)``, then publish the table, or reject with the sentence."""
        try:
            move = build(self._now_ns())
            table = move.table
            data = trajectory_to_cdr(
                move.start_ns, topics.JOINT_NAMES, table.t, table.q, table.qd, table.qdd
            )
        except GOAL_ERRORS as error:
            self.get_logger().warning(f"goal rejected: {error}")
            self._publish(ERROR, "rejected", str(error))
            return
        previous = self._current
        active = previous is not None and previous.state in ("downloaded", "running")
        self._count += 1
        self._current = _Current(
            self._count, move, "downloaded", previous.number if previous and active else None
        )
        self._setpoints_pub.publish(data)
        self.get_logger().info(self._move_message())
        self._publish_move()
        if not self._brakes_released and bool(self.get_parameter("release_brakes").value):
            self._brakes_released = True
            once_when(
                self, lambda: self._setpoints_matched() and self._recorder_ready,
                lambda: self._brake_pub.publish(Bool(data=True)), 0.02,
            )

    # -- the move's life ----------------------------------------------------------------
    def _on_timer(self) -> None:
        current = self._current
        if current is None or current.state in ("done", "aborted"):
            return
        now = self._now_ns()
        if now < current.move.start_ns:
            state = "downloaded"
        elif now < current.move.end_ns:
            state = "running"
        else:
            state = "done"
        changed = state != current.state
        current.state = state
        # Progress while running; a rejection stays shown until the move's state changes.
        if changed or (state == "running" and self._shown == "running"):
            self._publish_move()

    def _on_diagnostics(self, msg: Any) -> None:
        _, statuses = diagnostics_from_msg(msg)
        if any(s.name == "recorder" and s.values.get("ready") == "True" for s in statuses):
            self._recorder_ready = True
        current = self._current
        if current is None or current.state not in ("downloaded", "running"):
            return
        for status in statuses:
            if status.level == ERROR and is_lower_level(status.name):
                current.state = "aborted"
                fault = fault_from_status(status)
                where = status.name
                if status.hardware_id:
                    where += f" ({status.hardware_id})"
                if fault is not None:
                    sentence = (
                        f"Move {current.number} aborted: {where} {fault.kind}: {fault.detail}"
                    )
                    self._react(fault.reaction(str(self.get_parameter("abort_action").value)))
                else:
                    detail = f": {status.message}" if status.message else ""
                    sentence = f"Move {current.number} aborted: {where} reports an error{detail}"
                self._publish(ERROR, "aborted", sentence)
                self.get_logger().error(sentence)
                return

    def _react(self, action: str) -> None:
        """Apply ``abort_action``: every joint holds where it is, or the brakes go on."""
        if action == "brake":
            self._brake_pub.publish(Bool(data=False))
        else:
            self._setpoints_pub.publish(JointTrajectory(joint_names=list(topics.JOINT_NAMES)))

    # -- status -------------------------------------------------------------------------
    def _move_message(self) -> str:
        current = self._current
        assert current is not None
        move, n = current.move, current.number
        if current.state == "downloaded":
            extra = f", preempting move {current.preempted}" if current.preempted else ""
            return (
                f"Move {n} ({move.source}, {len(move.table)} setpoints, h = "
                f"{move.table.h:g} s) downloaded to start at t = {_seconds(move.start_ns)} s{extra}"
            )
        if current.state == "running":
            return f"Move {n} running, {self._progress():.0%} done"
        return f"Move {n} done at t = {_seconds(move.end_ns)} s"

    def _publish_move(self) -> None:
        current = self._current
        assert current is not None
        level = WARN if current.state == "downloaded" and current.preempted else OK
        self._publish(level, current.state, self._move_message())

    def _progress(self) -> float:
        current = self._current
        if current is None:
            return 0.0
        start, end = current.move.start_ns, current.move.end_ns
        if end <= start:
            return 1.0 if self._now_ns() >= start else 0.0
        return float(np.clip((self._now_ns() - start) / (end - start), 0.0, 1.0))

    def _publish(self, level: int, state: str, message: str) -> None:
        current = self._current
        values = {
            "state": state,
            "move": str(current.number) if current else "0",
            "source": current.move.source if current else "",
            "start": _seconds_exact(current.move.start_ns) if current else "",
            "end": _seconds_exact(current.move.end_ns) if current else "",
            "progress": f"{self._progress():.3f}" if current else "",
        }
        status = Status(NAME, level, message, values)
        self._status_pub.publish(status_to_msg(status))
        self._diag_pub.publish(diagnostics_to_msg(self._now_ns(), [status]))
        self._shown = state

    def _now_ns(self) -> int:
        """The node clock's now, ns (simulated time: 0 until the first /clock)."""
        return int(self.get_clock().now().nanoseconds)


def options_of(values: dict[str, Any]) -> GoalOptions:
    """The planning options of the node's parameter values; a bad one raises with its sentence.

    ``max_velocity`` / ``max_acceleration`` unset (None) or empty mean no limit check. The
    read-only ``scenario`` is checked once, when the node reads it at construction.
    """

    def limits(value: Any) -> Any:
        return None if value is None or len(value) == 0 else np.asarray(value, dtype=np.float64)

    return GoalOptions(
        method=str(values["method"]),
        h=float(values["h"]),
        start_delay=float(values["start_delay"]),
        hold_time=float(values["hold_time"]),
        v_max=limits(values["max_velocity"]),
        a_max=limits(values["max_acceleration"]),
    )


ABORT_ACTIONS: Final = ("hold", "brake")


def _check_abort_action(value: object) -> None:
    if value not in ABORT_ACTIONS:
        raise TrajectoryError(
            f"abort_action {value!r} is not one of {', '.join(ABORT_ACTIONS)}"
        )


def is_lower_level(name: str) -> bool:
    """Whether a ``/diagnostics`` status name is the plant's, the board's or a DSP's.

    The name is split at ``/``, ``:`` and blanks; one part must be ``plant``, ``board`` or
    ``dsp``/``dsp<j>`` (``"dsp2"``, ``"/board"``, ``"plant: loop"``).
    """
    return any(_LOWER_LEVEL.fullmatch(part) for part in re.split(r"[/:\s]+", name))


def _seconds(ns: int) -> str:
    return f"{ns / NS_PER_S:.3f}"


def _seconds_exact(ns: int) -> str:
    sign = "-" if ns < 0 else ""
    return f"{sign}{abs(ns) // NS_PER_S}.{abs(ns) % NS_PER_S:09d}"


def main() -> int:
    """Console script ``puma_upper``."""
    return run_node(UpperNode)
