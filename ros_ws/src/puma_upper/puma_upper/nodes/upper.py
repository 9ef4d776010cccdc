"""The upper-level node: goals in, whole setpoint tables out (thesis §3.2 planning, §8.3 download).

A thin adapter around :mod:`puma_upper.goals` (which holds the goal formats) and
:mod:`puma_upper.start_check`: message → arrays → library call → message.

Start-up: the node says ``waiting`` on ``/upper/status`` (naming who is missing) until every
DSP the run's ``roles`` expect listens on ``/upper/setpoints``, then ``ready``. With
``release_brakes`` it then publishes true on ``/board/brake_release`` (once the recorder, if
the run has one, reports ``ready``): the arm holds where it is and waits for goals. With
``scenario`` set (a built-in name or the path of a scenario file, read at construction: a bad
file refuses to start), that scenario is downloaded as soon as the DSPs listen and the brakes
are released after it.

Goals: every goal on ``/upper/goal`` or ``/upper/goal_pose`` gets an id (1, 2, … in arrival
order) and exactly one outcome on ``/upper/status``: ``rejected`` (with the sentence saying
why; nothing is sent), or ``accepted`` (its table is published, latched, ``header.stamp`` =
its start) and later one of ``preempted`` (a newer goal, or a hold or brake, replaced it),
``done`` or ``aborted`` (a plant, board or DSP ERROR). A goal is refused while a DSP does not
listen, while the brakes are applied, while a DSP is homing, and when its first point is more
than ``start_tolerance`` from the arm's position on ``/joint_states``.

Services (``std_srvs/Trigger``, each answered with one sentence): ``/upper/hold`` (every
joint holds where it is), ``/upper/brake`` (hold, then apply the brakes), ``/upper/release``
(release them). A serious fault event of the plant, the board or a DSP applies
``abort_action`` (``hold``: an empty trajectory, every DSP holds where it is; ``brake``), and
one of ``BRAKING_KINDS`` brakes; after a brake, goals wait for a release. The state advances
on a 10 Hz timer on the node's clock.
"""

from __future__ import annotations

import contextlib
import dataclasses
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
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
from puma_msgs_py.codecs.messages import (
    joint_states_from_cdr,
    trajectory_from_msg,
    trajectory_to_cdr,
)
from puma_msgs_py.codecs.stamps import NS_PER_S, ns_to_exact_seconds, stamp_to_ns
from puma_msgs_py.errors import ContractError
from puma_msgs_py.faults import fault_from_status
from puma_msgs_py.limits import H_RANGE
from puma_msgs_py.topics import topic_spec
from puma_runtime.node import (
    Matched,
    NamedParameterNode,
    declare,
    once_when,
    publisher,
    run_node,
    subscription,
)
from puma_upper.goals import (
    DEFAULT_HOLD_TIME,
    GOAL_POSE,
    GoalOptions,
    Move,
    joint_goal_move,
    pose_goal_from_msg,
    pose_goal_move,
    scenario_move,
)
from puma_upper.kinematics import KinematicsError
from puma_upper.start_check import DEFAULT_START_TOLERANCE, check_start
from puma_upper.trajectory import (
    METHODS,
    SCENARIO_NAMES,
    Scenario,
    TimeOrderError,
    TrajectoryError,
    resolve_scenario,
)

NAME: Final = "upper"
STATUS_PERIOD: Final = 0.1
"""s between status updates on the node's clock (10 Hz)."""
GOAL_ERRORS: Final = (TrajectoryError, KinematicsError, ContractError)
"""What a bad goal raises; each message is the one sentence the status reports."""
OUTCOMES: Final = ("accepted", "rejected", "preempted", "done", "aborted")
"""The outcomes a goal gets on ``/upper/status``: ``accepted`` or ``rejected`` at once, and an
accepted one later ``preempted``, ``done`` or ``aborted``."""
_LOWER_LEVEL: Final = re.compile(r"plant|board|dsp\d*")


@dataclass(frozen=True)
class _Parameter:
    default: Any
    description: str
    read_only: bool = False
    low: float | None = None  #: the range of a number (its descriptor's)
    high: float | None = None


PARAMETERS: Final = {
    "scenario": _Parameter(
        "", f"scenario planned and downloaded at startup: a built-in name "
        f"({', '.join(SCENARIO_NAMES)}) or the path of a scenario file (*.yaml); empty = wait "
        "for goals", read_only=True,
    ),
    "method": _Parameter(
        "5cubic", f"planner of pose goals and 2- or 4-point joint goals: {', '.join(METHODS)} "
        "(other joint goals: the (N+1)-cubic spline through their points)",
    ),
    "h": _Parameter(
        0.005, "sampling step of the setpoint table, s (> 0, a whole number of ns)",
        low=H_RANGE[0], high=H_RANGE[1],
    ),
    "start_delay": _Parameter(
        0.0, "s (>= 0) from the node clock's now to the start of a goal stamped 0 or of the "
        "scenario", low=0.0, high=3600.0,
    ),
    "hold_time": _Parameter(
        DEFAULT_HOLD_TIME, "s (>= 0) the table holds the final knot after a goal's move "
        "(a scenario uses its run length)", low=0.0, high=3600.0,
    ),
    "run_length": _Parameter(
        0.0, "s of the scenario's table (>= the move's end); 0 = the scenario's own run length",
        read_only=True, low=0.0, high=3600.0,
    ),
    "release_brakes": _Parameter(
        True, "publish true on /board/brake_release (latched) once the arm is ready (after the "
        "scenario's download when one is set)",
    ),
    "start_tolerance": _Parameter(
        DEFAULT_START_TOLERANCE, "largest distance, rad per joint (>= 0), of a goal's first "
        "point from the arm's position on /joint_states; 0 = unchecked", low=0.0, high=3.2,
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
        list(topics.ARM_ROLES), "roles taking part in the run: goals wait for every DSP among "
        "them, and the brakes for the recorder when it is one", read_only=True,
    ),
}


@dataclass
class _Current:
    """The move last downloaded, and where it is in its life."""

    number: int
    goal: int  # the goal it plans (0: the scenario)
    move: Move
    state: str  # downloaded | running | done | aborted | preempted
    preempted: int | None


class UpperNode(NamedParameterNode):
    """The upper level (the thesis's PC); see the module docstring."""

    def __init__(self, node_name: str = NAME, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        values = {
            name: declare(self, name, p.default, p.description, read_only=p.read_only,
                          low=p.low, high=p.high)
            for name, p in PARAMETERS.items()
        }
        self._options = options_of(values)  # a bad value refuses to start (ValueError)
        name = str(values["scenario"])
        chosen = resolve_scenario(name) if name else None  # a bad file refuses to start too
        _check_abort_action(values["abort_action"])
        self.add_on_set_parameters_callback(self._check_parameters)
        roles = list(self.get_parameter("roles").value)
        self._current: _Current | None = None
        self._count = 0  # moves downloaded
        self._goals = 0  # goals received
        self._shown = ""
        self._waiting = ""  # the last "waiting" sentence shown
        self._brakes_released = False  # the first release is scheduled (or done)
        self._line: bool | None = None  # what this node last published on the brake line
        self._braked = ""  # why the brakes are applied, once they were released
        self._state_cdr = b""  # the latest /joint_states, not yet decoded
        self._decoded: np.ndarray | None = None  # the arm's position from it (rad)
        self._homing: dict[str, bool] = {}  # DSP → homing, from its diagnostics
        #: the brakes wait for the recorder's ``ready`` status when the run records
        self._recorder_ready = "recorder" not in roles

        self._setpoints_pub = publisher(self, topics.SETPOINTS)
        #: the download has matched every subscriber the run's roles expect (DSPs, recorder)
        self._setpoints_matched = Matched(self, [(self._setpoints_pub, topics.SETPOINTS)], roles)
        self._status_pub = publisher(self, topics.STATUS)
        self._brake_pub = publisher(self, topics.BOARD_BRAKE_RELEASE)
        self._diag_pub = publisher(self, topics.DIAGNOSTICS)
        subscription(self, topics.GOAL, self._on_goal)
        subscription(self, GOAL_POSE, self._on_pose_goal)
        subscription(self, topics.DIAGNOSTICS, self._on_diagnostics)
        subscription(self, topics.JOINT_STATES, self._on_joint_states, raw=True)
        for name, serve in ((topics.HOLD, self._on_hold), (topics.BRAKE, self._on_brake),
                            (topics.RELEASE, self._on_release)):
            self.create_service(topics.SERVICES[name].srv_class(), topics.endpoint_name(name),
                                serve)
        self.create_timer(STATUS_PERIOD, self._on_timer)
        # Readiness on steady time: in simulated time the clock starts only with the arm.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(STATUS_PERIOD, self._show_waiting, clock=steady)

        self._scenario = chosen is not None
        if chosen is not None:
            length = float(values["run_length"]) or None
            once_when(
                self, self._setpoints_matched,
                lambda: self._download_scenario(chosen, length), 0.02,
            )
        else:
            self._release_when_ready()
        self._show_waiting()

    def _download_scenario(self, chosen: Scenario, run_length: float | None) -> None:
        """Plan and download the scenario (once the DSPs are listening, so that its start,
        now + start_delay, leaves them the whole lead in wall time)."""
        self._download(
            0, lambda now: scenario_move(chosen, self._options, now_ns=now, run_length=run_length)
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

    # -- readiness ----------------------------------------------------------------------
    def _missing_listeners(self) -> list[str]:
        """The roles of the run that should, but do not, subscribe to ``/upper/setpoints``."""
        roles = list(self.get_parameter("roles").value)
        expected = [r for r in topic_spec(topics.SETPOINTS).subscribers if r in roles]
        present = {info.node_name for info in self.get_subscriptions_info_by_topic(
            self.resolve_topic_name(topics.endpoint_name(topics.SETPOINTS)))}
        return [role for role in expected if role not in present]

    def _arm_ready(self) -> bool:
        """Every DSP (and recorder) of the run listens for setpoints (latched by Matched)."""
        return self._setpoints_matched()

    def _show_waiting(self) -> None:
        """``waiting`` (naming who is missing) until the arm is ready, then ``ready`` once."""
        if self._arm_ready():
            if self._shown in ("", "waiting") and self._current is None and not self._scenario:
                self._publish(OK, "ready",
                              f"Ready: waiting for a goal on {topics.GOAL} or {GOAL_POSE}")
            return
        missing = self._missing_listeners()
        sentence = (
            f"Waiting: {', '.join(missing)} not listening on {topics.SETPOINTS}" if missing
            else f"Waiting: {self._setpoints_matched.waiting()}"
        )
        if sentence != self._waiting:
            self._waiting = sentence
            self._publish(OK, "waiting", sentence)

    def _release_when_ready(self) -> None:
        """Release the brakes once, when the arm is ready and the recorder (if any) too."""
        if self._brakes_released or not bool(self.get_parameter("release_brakes").value):
            return
        self._brakes_released = True
        once_when(
            self, lambda: self._arm_ready() and self._recorder_ready,
            lambda: self._set_line(True), 0.02,
        )

    # -- goals --------------------------------------------------------------------------
    def _refusal(self) -> str:
        """Why no goal can start now ("" if one can)."""
        missing = self._missing_listeners()
        if missing:
            return (
                f"goal refused: {', '.join(missing)} not listening on {topics.SETPOINTS}; "
                "no move starts without every DSP"
            )
        if self._braked:
            return f"goal refused: the brakes are applied ({self._braked}); call {topics.RELEASE}"
        homing = [name for name, busy in sorted(self._homing.items()) if busy]
        if homing:
            return f"goal refused: {', '.join(homing)} homing; wait until every joint is homed"
        if self._position is None and self._start_tolerance() > 0.0:
            return (
                "goal refused: the arm's position is not known yet (nothing heard on "
                f"{topics.JOINT_STATES})"
            )
        return ""

    def _start_tolerance(self) -> float:
        """rad; 0 = unchecked."""
        return float(self.get_parameter("start_tolerance").value)

    def _on_goal(self, msg: Any) -> None:
        self._goal(
            lambda now: joint_goal_move(trajectory_from_msg(msg), self._options, now_ns=now),
            stamped=stamp_to_ns(msg.header.stamp) != 0,
        )

    def _on_pose_goal(self, msg: Any) -> None:
        self._goal(
            lambda now: pose_goal_move(pose_goal_from_msg(msg), self._options, now_ns=now),
            stamped=stamp_to_ns(msg.header.stamp) != 0,
        )

    def _goal(self, build: Callable[[int], Move], *, stamped: bool) -> None:
        """A new goal: its id, then its refusal or its download."""
        self._goals += 1
        goal = self._goals
        refusal = self._refusal()
        if refusal:
            self._reject(goal, refusal)
            return

        def checked(now: int) -> Move:
            move = build(now)
            if self._position is not None:
                check_start(move.table.q[0], self._position, self._start_tolerance())
            return move

        self._download(goal, checked, stamped=stamped)

    def _reject(self, goal: int, sentence: str) -> None:
        self.get_logger().warning(f"goal {goal} rejected: {sentence}")
        self._publish(ERROR, "rejected", sentence, goal=goal, outcome="rejected")

    def _download(
        self, goal: int, build: Callable[[int], Move], *, stamped: bool = False
    ) -> None:
        """Plan with ``build(now_ns)``, then publish the table, or reject with the sentence.

        Planning takes time on the node's clock (a long table, a first import): a move meant
        to start at once starts when its plan is ready, not in the past (where the DSPs would
        join it part way); a ``stamped`` one whose start has passed meanwhile is refused.
        """
        try:
            move = build(self._now_ns())
            now = self._now_ns()
            if move.start_ns < now:
                if stamped:
                    raise TimeOrderError(
                        f"The goal's start time {move.start_ns / NS_PER_S:.6f} s passed while "
                        f"it was planned (now {now / NS_PER_S:.6f} s)"
                    )
                move = dataclasses.replace(move, start_ns=now)
            table = move.table
            data = trajectory_to_cdr(
                move.start_ns, topics.JOINT_NAMES, table.t, table.q, table.qd, table.qdd
            )
        except GOAL_ERRORS as error:
            self._reject(goal, str(error))
            return
        previous = self._preempt(f"goal {goal}")
        self._count += 1
        self._current = _Current(self._count, goal, move, "downloaded", previous)
        self._setpoints_pub.publish(data)
        self.get_logger().info(self._move_message())
        self._publish_move(outcome="accepted" if goal else "")
        self._release_when_ready()

    def _preempt(self, by: str) -> int | None:
        """End the active move (if any) as preempted by ``by``; its number, or None."""
        current = self._current
        if current is None or current.state not in ("downloaded", "running"):
            return None
        current.state = "preempted"
        self._publish(
            WARN, "preempted", f"Move {current.number} preempted by {by}",
            goal=current.goal, outcome="preempted" if current.goal else "",
        )
        return current.number

    # -- services -----------------------------------------------------------------------
    def _stop(self, by: str) -> str:
        """Every DSP holds where its joint is; the active move (if any) is preempted."""
        preempted = self._preempt(by)
        self._setpoints_pub.publish(JointTrajectory(joint_names=list(topics.JOINT_NAMES)))
        return f"; move {preempted} preempted" if preempted else ""

    def _on_hold(self, _request: Any, response: Any) -> Any:
        extra = self._stop(topics.HOLD)
        self._publish(OK, "holding", f"Holding: every joint holds where it is{extra}")
        response.success, response.message = True, f"Every joint holds where it is{extra}"
        return response

    def _on_brake(self, _request: Any, response: Any) -> Any:
        extra = self._stop(topics.BRAKE)
        self._apply_brakes(f"applied by {topics.BRAKE}")
        response.success, response.message = True, f"The brakes are applied{extra}"
        return response

    def _on_release(self, _request: Any, response: Any) -> Any:
        if not self._arm_ready():
            response.success = False
            response.message = f"The arm is not ready: {self._waiting.removeprefix('Waiting: ')}"
            return response
        was = self._braked
        self._braked = ""
        self._brakes_released = True
        self._set_line(True)
        self._publish(OK, "holding", "Brakes released: every joint holds where it is")
        response.success = True
        response.message = (
            f"The brakes are released ({was} before); every joint holds where it is" if was
            else "The brakes are released; every joint holds where it is"
        )
        return response

    def _set_line(self, released: bool) -> None:
        self._line = released
        self._brake_pub.publish(Bool(data=released))

    def _apply_brakes(self, why: str) -> None:
        self._braked = why
        self._set_line(False)
        self._publish(WARN, "braked", f"Braked: the brakes are {why}; call {topics.RELEASE}")

    # -- the move's life ----------------------------------------------------------------
    def _on_timer(self) -> None:
        current = self._current
        if current is None or current.state not in ("downloaded", "running"):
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
            self._publish_move(outcome="done" if state == "done" and current.goal else "")

    def _on_joint_states(self, data: bytes) -> None:
        self._state_cdr = data  # every step: kept as it came, decoded when a goal needs it

    @property
    def _position(self) -> np.ndarray | None:
        """The arm's position (rad) on the latest ``/joint_states``; None before any."""
        if self._state_cdr:
            with contextlib.suppress(ContractError):  # the board reports a malformed one
                self._decoded = joint_states_from_cdr(self._state_cdr).position
            self._state_cdr = b""
        return self._decoded

    def _on_diagnostics(self, msg: Any) -> None:
        _, statuses = diagnostics_from_msg(msg)
        for status in statuses:
            if status.name == "recorder" and status.values.get("ready") == "True":
                self._recorder_ready = True
            if status.name.startswith("dsp") and "homed" in status.values:
                self._homing[status.name] = status.values["homed"] != "True"
        for status in statuses:
            if status.level == ERROR and is_lower_level(status.name):
                self._fault(status)
                return

    def _fault(self, status: Status) -> None:
        """A plant, board or DSP ERROR: a fault event reacts (hold or brake) and aborts the
        active move; a periodic ERROR aborts the active move."""
        fault = fault_from_status(status)
        current = self._current
        active = current is not None and current.state in ("downloaded", "running")
        if fault is None and not active:
            return
        where = status.name + (f" ({status.hardware_id})" if status.hardware_id else "")
        what = (f"{fault.kind}: {fault.detail}" if fault is not None
                else "reports an error" + (f": {status.message}" if status.message else ""))
        if active and current is not None:
            current.state = "aborted"
            sentence = f"Move {current.number} aborted: {where} {what}"
            self._publish(ERROR, "aborted", sentence, goal=current.goal,
                          outcome="aborted" if current.goal else "")
            self.get_logger().error(sentence)
        if fault is not None:
            action = fault.reaction(str(self.get_parameter("abort_action").value))
            if action == "brake" and self._line is None:
                # Before the first release the brakes are on anyway, and the release's edge
                # clears a watchdog that tripped while the nodes were starting.
                self.get_logger().warning(f"before the brakes' release: {where} {what}")
            elif action == "brake":
                self._apply_brakes(f"applied after {where} {fault.kind}")
            else:
                self._setpoints_pub.publish(
                    JointTrajectory(joint_names=list(topics.JOINT_NAMES))
                )

    # -- status -------------------------------------------------------------------------
    def _move_message(self) -> str:
        current = self._current
        assert current is not None
        move, n = current.move, current.number
        if current.state == "downloaded":
            extra = f", preempting move {current.preempted}" if current.preempted else ""
            # Times in the sentence are relative (the run's clock may be Unix time); the
            # status values "start" and "end" hold them on the run's clock.
            lead = max(0, move.start_ns - self._now_ns())
            return (
                f"Move {n} ({move.source}, {len(move.table)} setpoints, h = "
                f"{move.table.h:g} s) downloaded to start in {_seconds(lead)} s{extra}"
            )
        if current.state == "running":
            return f"Move {n} running, {self._progress():.0%} done"
        return f"Move {n} done, {_seconds(move.end_ns - move.start_ns)} s after its start"

    def _publish_move(self, outcome: str = "") -> None:
        current = self._current
        assert current is not None
        level = WARN if current.state == "downloaded" and current.preempted else OK
        self._publish(level, current.state, self._move_message(), goal=current.goal,
                      outcome=outcome)

    def _progress(self) -> float:
        current = self._current
        if current is None:
            return 0.0
        start, end = current.move.start_ns, current.move.end_ns
        if end <= start:
            return 1.0 if self._now_ns() >= start else 0.0
        return float(np.clip((self._now_ns() - start) / (end - start), 0.0, 1.0))

    def _publish(
        self, level: int, state: str, message: str, *, goal: int = 0, outcome: str = ""
    ) -> None:
        current = self._current
        values = {
            "state": state,
            "goal": str(goal),
            "outcome": outcome,
            "move": str(current.number) if current else "0",
            "source": current.move.source if current else "",
            "start": ns_to_exact_seconds(current.move.start_ns) if current else "",
            "end": ns_to_exact_seconds(current.move.end_ns) if current else "",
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


def main() -> int:
    """Console script ``puma_upper``."""
    return run_node(UpperNode)
