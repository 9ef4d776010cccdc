"""The interface-board node: the card (:class:`puma_sim.board.Board`) between plant and DSPs.

``/joint_states`` → counters, index, pot ADC → ``/board/joint{j}/sensors`` (stamped with the
state's step); ``/board/joint{j}/command`` DAC words → amplifier → ``/plant/motor_volts``; the
operator's ``/board/brake_release`` request and the watchdog → ``/plant/brake_release``.

* **lockstep**: step k's volts go out once the three replies stamped k are in; once every DSP
  has answered once, a reply missing ``reply_timeout_s`` (wall) counts as a missed period, so a
  dead DSP stops the arm, not the run; once its watchdog limit is reached it is no longer
  waited for (the loop runs on at full speed; a reply in time still counts). A repeated state
  is answered with what was sent for it.
* **wall** (the default): a word is fresh for the sample in hand when it arrives; a joint
  that has not written by the next sample misses a period. The brakes are released only once
  every DSP has written (a DSP still loading its move must not leave a joint at 0 V while the
  plant runs).

The brake release passes on once the board's publishers have matched the run's ``roles``.
Injected faults (``inject_*`` parameters, off by default): :mod:`puma_sim.board.link`.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from std_msgs.msg import Bool

from puma_description.board import load_board_spec
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import ERROR, OK, WARN, Status, diagnostics_to_msg
from puma_msgs_py.codecs.messages import (
    command_from_cdr,
    joint_states_from_cdr,
    motor_volts_to_cdr,
    sensors_to_cdr,
)
from puma_msgs_py.codecs.stamps import seconds_to_ns
from puma_msgs_py.errors import ContractError
from puma_msgs_py.faults import Fault, FaultKind
from puma_runtime.node import (
    HARDWARE_PRIORITY,
    Matched,
    Throttle,
    TimedNode,
    declare,
    prioritise_lockstep,
    prioritise_wall_time,
    publish_faults,
    publisher,
    run_node,
    steady_ns,
    subscription,
)
from puma_sim.board import Board, BoardInputError, BoardOutput, LinkFaults


class BoardNode(TimedNode):
    """The emulated interface card; see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("board", **kwargs)
        start_q = declare(self, "start_q", [0.0, 0.0, 0.0], "arm's true start (rad)")
        preset = declare(self, "preset", True, "counters preset (count 0 at q = 0)")
        words = declare(self, "power_on_words", [0, 0, 0], "counter words at power-on")
        self._lockstep = declare(self, "lockstep", False, "reply to each stamped step")
        self._timeout_ns = seconds_to_ns(
            declare(self, "reply_timeout_s", 0.5, "wall s before a DSP reply counts as missed",
                    low=1e-3, high=3600.0)
        )
        roles = declare(self, "roles", list(topics.ARM_ROLES), "roles taking part in the run")
        link = LinkFaults(
            tuple(declare(self, "inject_drop_encoder", [0.0, 0.0, 0.0],
                          "P(a joint's sample is lost), joints 1-3", read_only=True)),
            tuple(declare(self, "inject_drop_dac", [0.0, 0.0, 0.0],
                          "P(a DSP's reply is lost), joints 1-3", read_only=True)),
            int(declare(self, "inject_adc_noise_lsb", 0, "pot noise, ±LSB", read_only=True,
                        low=0, high=4095)),
            int(declare(self, "inject_seed", 0, "seed of the injected faults", read_only=True,
                        low=0)),
        )
        self._delay_ns = [seconds_to_ns(d) for d in declare(
            self, "inject_encoder_delay_s", [0.0, 0.0, 0.0], "sample delay (s), joints 1-3",
            read_only=True,
        )]
        spec = load_board_spec()
        periods = int(declare(
            self, "watchdog_periods", spec.watchdog_periods,
            "missed periods before 0 V and the brakes (the card's 3; more on a host that is "
            "not real-time)", read_only=True, low=1, high=1000,
        ))
        self.board = Board(
            dataclasses.replace(spec, watchdog_periods=periods), list(start_q),
            preset=bool(preset), power_on_words=list(words), link=link,
        )
        self._pending: int | None = None  # stamp of the step waiting for replies (lockstep)
        self._sent: dict[int, bytes] = {}  # lockstep: the pending step's samples, as sent
        self._volts_sent: tuple[int, bytes] | None = None  # lockstep: last step's volts
        self._fresh: set[int] = set()
        self._expected: set[int] = set()  # joints whose sample of the step went out
        self._delayed: list[tuple[int, int, bytes]] = []  # (due steady ns, joint, message)
        self._requested = False  # the operator's / upper level's BRAKE RELEASE request
        self._sensed_at = 0
        self._line: bool | None = None  # brake line as last published
        self._fault = ""
        self._tripped = False  # the watchdog latch as last seen (a trip is one fault event)
        self._rejected = 0
        self._last_rejection = ""
        self._throttle = Throttle()

        self._sensor_pubs = {j: publisher(self, topics.sensors_topic(j)) for j in topics.JOINTS}
        self._volts_pub = publisher(self, topics.MOTOR_VOLTS)
        self._brake_pub = publisher(self, topics.PLANT_BRAKE_RELEASE)
        self._diag_pub = publisher(self, topics.DIAGNOSTICS)
        watched = [
            *((pub, topics.sensors_topic(j)) for j, pub in self._sensor_pubs.items()),
            (self._volts_pub, topics.MOTOR_VOLTS),
            (self._brake_pub, topics.PLANT_BRAKE_RELEASE),
        ]
        readers = [(subscription(self, topics.JOINT_STATES, self._on_state, raw=True),
                    topics.JOINT_STATES)]
        for j in topics.JOINTS:
            readers.append((subscription(
                self, topics.command_topic(j), functools.partial(self._on_command, j), raw=True
            ), topics.command_topic(j)))
        self._matched = Matched(self, watched, roles, readers)
        self._ready = False
        subscription(self, topics.BOARD_BRAKE_RELEASE, self._on_brake_request)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.01, self._watch, clock=steady)
        self.create_timer(1.0, self._publish_diagnostics, clock=steady)
        if any(self._delay_ns):
            self.create_timer(0.0005, self._release_delayed, clock=steady)
        # Warm rclpy's logger (its first call is slow) before the loop runs.
        self.get_logger().info(f"{'lockstep' if self._lockstep else 'wall clock'}, watchdog on")
        prioritise_lockstep(self, self._lockstep)
        prioritise_wall_time(self, self._lockstep, HARDWARE_PRIORITY)

    # -- inputs -------------------------------------------------------------------------
    def _on_brake_request(self, msg: Any) -> None:
        self._requested = bool(msg.data)
        self._apply_enable()

    def _apply_enable(self) -> None:
        """Lockstep: the request. Wall: the request once every DSP is alive (has written)."""
        alive = self._lockstep or all(self.board.watched)
        if self.board.brake_enable != (self._requested and alive):
            self.board.set_brake_enable(self._requested and alive)
        self._publish_line()

    def _on_state(self, data: bytes) -> None:
        try:
            state = joint_states_from_cdr(data)
        except ContractError as error:
            self._reject(f"refused joint state: {error}")
            return
        if self._lockstep and self._answer_repeat(state.stamp_ns):
            return
        if self._pending is not None:
            self._actuate()  # the previous step did not get all its replies: misses counted
        try:
            words = self.board.sense(state.stamp_ns, state.position.tolist())
        except BoardInputError as error:
            self._reject(f"refused joint state: {error}")
            return
        self._pending = state.stamp_ns
        self._sent = {}
        self._fresh = set()
        self._sensed_at = steady_ns()
        delivered, silent = self.board.delivered, self.board.silent
        # Lockstep waits for the replies of the joints whose sample went out, but not for a
        # DSP the watchdog has given up on (its joint is at 0 V and braked): the loop runs on
        # at full speed, so the recording shows the arm come to rest. Its reply still counts
        # when it comes in time (a restarted DSP takes part again).
        self._expected = {j for j in topics.JOINTS if delivered[j - 1] and not silent[j - 1]}
        for j, w in zip(topics.JOINTS, words, strict=True):
            if not delivered[j - 1]:
                continue  # lost on the way (injected)
            sample = self._sent[j] = sensors_to_cdr(j, w)
            if self._delay_ns[j - 1]:
                self._delayed.append((self._sensed_at + self._delay_ns[j - 1], j, sample))
            else:
                self._sensor_pubs[j].publish(sample)
        if self._lockstep and not self._expected:
            self._actuate()  # every sample lost: no reply can come

    def _answer_repeat(self, stamp_ns: int) -> bool:
        """Lockstep: answer a state published again (``stamp_ns`` already seen) with what
        was sent for it: the samples still unanswered, or the volts. True if it was one."""
        if stamp_ns == self._pending:
            delayed = {j for _, j, _ in self._delayed}  # still to go out for the first time
            for j in self._expected - self._fresh - delayed:
                self._sensor_pubs[j].publish(self._sent[j])
            return True
        if self._volts_sent is not None and stamp_ns == self._volts_sent[0]:
            self._volts_pub.publish(self._volts_sent[1])
            return True
        return False

    def _release_delayed(self) -> None:
        now = steady_ns()
        due = [item for item in self._delayed if item[0] <= now]
        if due:
            self._delayed = [item for item in self._delayed if item[0] > now]
            for _, j, msg in due:
                self._sensor_pubs[j].publish(msg)

    def _on_command(self, joint: int, data: bytes) -> None:
        try:
            words = command_from_cdr(joint, data)
        except ContractError as error:
            self._reject(f"refused joint {joint} command: {error}")
            return
        if not self._lockstep:
            # The DAC register holds whatever word was written last: in wall time a word is
            # fresh when it arrives, whichever sample it answered. A silent DSP writes none.
            stamp = self.board.stamp_ns
            if stamp is None:
                return  # no sample yet, nothing to answer
            words = words._replace(stamp_ns=stamp)
        self.board.command(joint, words)
        if words.stamp_ns == self._pending:
            self._fresh.add(joint)
            if self._fresh >= self._expected:
                self._actuate()

    def _reject(self, sentence: str) -> None:
        """A refused input: counted and reported (WARN); the card goes on with what it has."""
        self._rejected += 1
        self._last_rejection = sentence
        if self._throttle.ready("reject"):
            self.get_logger().error(sentence)

    # -- outputs ------------------------------------------------------------------------
    def _actuate(self) -> None:
        out: BoardOutput = self.board.actuate()
        self._pending = None
        self._apply_enable()
        volts = motor_volts_to_cdr(out.stamp_ns, out.volts)
        self._volts_pub.publish(volts)
        self._volts_sent = (out.stamp_ns, volts)
        if out.tripped and not self._tripped:
            trip = Fault(out.stamp_ns, FaultKind.WATCHDOG, out.fault)
            publish_faults(self, self._diag_pub, [trip])
        self._tripped = out.tripped
        # ERROR while the watchdog is tripped; a release's edge clears it, and the status
        # (the trip stays in the fault events)
        self._fault = out.fault if out.tripped else ""

    def _publish_line(self) -> None:
        line = self.board.brake_release
        if self._ready and line != self._line:
            self._line = line
            self._brake_pub.publish(Bool(data=line))

    def _watch(self) -> None:
        if not self._ready:
            self._ready = self._matched()
            self._publish_line()
        elif (
            self._lockstep
            and self._pending is not None
            and all(self.board.watched)
            and steady_ns() - self._sensed_at > self._timeout_ns
        ):
            self._actuate()  # a DSP fell silent: the card's watchdog counts the period missed

    def _publish_diagnostics(self) -> None:
        values = {
            "ready": str(self._ready),
            "brake_release": str(self.board.brake_release),
            "rejected": str(self._rejected),
            "stale_commands": " ".join(map(str, self.board.stale_commands)),
            **self.timing_values(),
        }
        level = ERROR if self._fault else WARN if self._last_rejection else OK
        message = self._fault or self._last_rejection or self._matched.waiting() or "ready"
        # Lockstep: stamped with the latest state's time (simulated; 0 before the first), as
        # every node's; else the node's clock.
        stamp = (self.board.stamp_ns or 0) if self._lockstep else self.get_clock().now().nanoseconds
        self._diag_pub.publish(diagnostics_to_msg(stamp, [Status("board", level, message, values)]))


def main() -> int:
    """Console script ``puma_board``."""
    return run_node(BoardNode)


__all__ = ["BoardNode", "main"]
