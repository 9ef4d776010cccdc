"""The plant node: the PUMA 560 model (:mod:`puma_sim.plant`) on the graph.

Publishes the ground truth ``/joint_states`` of every step (effort = motor torque kt·i, N·m)
and takes the amplifier's ``/plant/motor_volts``, the brake line and the payload. At start-up
it publishes the arm's URDF (:func:`~puma_description.urdf.puma560_urdf`, the nominal arm: the
``plant_*_scale`` variants are not in it) on ``robot_description``, latched.

* **lockstep** (``lockstep: true``, simulated time): step k publishes the state stamped k·h
  (and ``/clock`` = k·h every n-th step, n = 1/(``clock_hz``·h)), waits for the volts stamped
  k·h, then integrates to k + 1. A step with no reply after ``retry_period_s`` (wall) is
  published again, byte for byte (the card's buses are best effort); a wait longer than
  ``reply_timeout_s`` is reported at WARN, one longer than ``stall_timeout_s`` at ERROR. With
  ``rate`` (> 0) a step is published no earlier than its wall time, start + k·h/rate: 1.0
  keeps simulated time at real time for nodes that follow ``/clock``.
* **wall** (the default): a timer every h integrates with the latest volts and publishes the
  state.

``plant_gravity_scale``, ``plant_inertia_scale``, ``plant_friction_scale`` (default 1) select
a model variant (:class:`~puma_description.dynamics.ModelVariant`). The run starts once the
expected subscribers have matched (lockstep: and the brakes are released) and ends
``last_step`` steps after the first brake release (0, the default: it runs until the node
stops). With ``exit_when_finished`` the process ends :data:`EXIT_AFTER_S` after the run has,
once the other nodes' final reports are out (a launch file ends with it).
"""

from __future__ import annotations

import math
from typing import Any

from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from std_msgs.msg import String

from puma_description.dynamics import ModelVariant
from puma_description.urdf import puma560_urdf
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import ERROR, OK, WARN, Status, diagnostics_to_msg
from puma_msgs_py.codecs.messages import joint_states_to_cdr, motor_volts_from_cdr
from puma_msgs_py.codecs.stamps import seconds_to_ns, steps_between
from puma_msgs_py.codecs.wire import clock_to_cdr
from puma_msgs_py.errors import ContractError
from puma_msgs_py.limits import CLOCK_HZ_RANGE, H_RANGE, PAYLOAD_RANGE_KG
from puma_runtime.node import (
    HARDWARE_PRIORITY,
    Matched,
    Throttle,
    TimedNode,
    declare,
    once_when,
    prioritise_lockstep,
    prioritise_wall_time,
    publish_faults,
    publisher,
    run_node,
    steady_ns,
    subscription,
)
from puma_sim.plant import Plant
from puma_sim.stops import StopArrivals

_WAITING, _RUNNING, _FINISHED = "waiting", "running", "finished"
EXIT_AFTER_S = 1.0
"""Wall s between the run's end and the process's, with ``exit_when_finished``: the DSPs
report their final figures within 0.1 s of the last step."""


class PlantNode(TimedNode):
    """Integrates the model; see the module docstring for the two modes."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("plant", **kwargs)
        start_q = declare(self, "start_q", [0.0, 0.0, 0.0], "arm at rest here at t = 0 (rad)")
        h = declare(self, "h", 0.005, "integration and publishing step (s)", read_only=True,
                    low=H_RANGE[0], high=H_RANGE[1])
        self._last_step = declare(
            self, "last_step", 0,
            "steps of the run after the first brake release (0 = for as long as the node runs)",
            low=0,
        )
        self._lockstep = declare(self, "lockstep", False, "own /clock and step on replies")
        self._exit_when_finished = declare(
            self, "exit_when_finished", False,
            f"end the process {EXIT_AFTER_S:g} s (wall) after the run has finished",
            read_only=True,
        )
        clock_hz = declare(
            self, "clock_hz", topics.CLOCK_HZ,
            "lockstep: /clock messages per simulated s (the step rate 1/h divided by a whole "
            "number)", read_only=True, low=CLOCK_HZ_RANGE[0], high=CLOCK_HZ_RANGE[1],
        )
        self._timeout_ns = seconds_to_ns(
            declare(self, "reply_timeout_s", 2.0, "wall s before a wait for volts is reported",
                    low=1e-3, high=3600.0)
        )
        self._stall_ns = seconds_to_ns(
            declare(self, "stall_timeout_s", 20.0, "wall s before that wait is an ERROR",
                    low=1e-3, high=3600.0)
        )
        self._retry_ns = seconds_to_ns(
            declare(self, "retry_period_s", 0.05, "wall s without volts before a step repeats",
                    low=1e-6, high=60.0)
        )
        rate = float(declare(
            self, "rate", 0.0, "lockstep: most simulated s per wall s (1.0 = real time; 0 = as "
            "fast as the loop goes)", read_only=True, low=0.0, high=1000.0,
        ))
        self._payload_mass = declare(self, "payload_mass", 0.0, "scheduled payload (kg)",
                                     low=PAYLOAD_RANGE_KG[0], high=PAYLOAD_RANGE_KG[1])
        payload_time = declare(self, "payload_time", -1.0, "when it is added (s; <0 never)",
                               low=-1.0)
        roles = declare(self, "roles", list(topics.ARM_ROLES), "roles taking part in the run")
        self._h = float(h)
        self._h_ns = seconds_to_ns(self._h)
        # a rate off the step grid refuses to start, naming the parameter
        self._clock_every = steps_between(clock_hz, self._h_ns, "parameter clock_hz: rate")
        self._payload_time_ns = seconds_to_ns(payload_time) if payload_time >= 0.0 else -1
        variant = ModelVariant(*(
            float(declare(self, f"plant_{name}_scale", 1.0, f"{name} factor of the arm's model",
                          read_only=True, low=0.0, high=10.0))
            for name in ("gravity", "inertia", "friction")
        ))
        self.plant = Plant(variant=variant)
        self.plant.set_positions(list(start_q))
        self.plant.set_brakes(True)
        self._volts: tuple[float, ...] = (0.0, 0.0, 0.0)
        self._step = 0
        self._state = _WAITING
        self._released = False
        self._first_step: int | None = None  # the step of the first brake release
        self._waiting_since = 0
        self._sent: tuple[tuple[Any, bytes], ...] = ()  # lockstep: (publisher, bytes) sent
        self._resent_at = 0  # steady ns of the last send of this step
        self.repeats = 0  #: lockstep: steps published again for want of a reply
        self._stall_level = OK  # WARN after reply_timeout_s, ERROR after stall_timeout_s
        self._payload_applied = False
        self._stops = StopArrivals()
        self._rejected = 0  #: inputs refused (volts, payload)
        self._last_rejection = ""
        self._throttle = Throttle()
        self._run_wall_ns = [0, 0]  # steady time of the start and of the finish
        #: lockstep with a rate: wall ns per step, and whether a step waits for its wall time
        self._pace_ns = round(self._h_ns / rate) if rate and self._lockstep else 0
        self._deferred = False

        self._state_pub = publisher(self, topics.JOINT_STATES)
        self._diag_pub = publisher(self, topics.DIAGNOSTICS)
        self._clock_pub = publisher(self, topics.CLOCK) if self._lockstep else None
        self._description_pub = publisher(self, topics.ROBOT_DESCRIPTION)  # latched: sent once
        self._description_pub.publish(String(data=puma560_urdf()))
        watched = [(self._state_pub, topics.JOINT_STATES)]
        if self._clock_pub is not None:
            watched.append((self._clock_pub, topics.CLOCK))
        volts = subscription(self, topics.MOTOR_VOLTS, self._on_volts, raw=True)
        self._matched = Matched(self, watched, roles, readers=[(volts, topics.MOTOR_VOLTS)])
        subscription(self, topics.PLANT_BRAKE_RELEASE, self._on_brakes)
        subscription(self, topics.PAYLOAD, self._on_payload)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.01, self._watch, clock=steady)
        self.create_timer(1.0, self._publish_diagnostics, clock=steady)
        if not self._lockstep:
            self.create_timer(self._h, self._on_wall_tick)
        elif self._pace_ns:
            self.create_timer(self._pace_ns / 1e9, self._on_pace, clock=steady)
        # Warm rclpy's logger (its first call is slow) before the loop runs.
        self.get_logger().info(
            f"{'lockstep' if self._lockstep else 'wall clock'}, h = {self._h:g} s"
        )
        prioritise_lockstep(self, self._lockstep)
        prioritise_wall_time(self, self._lockstep, HARDWARE_PRIORITY)

    @property
    def step(self) -> int:
        """Index of the latest step (its state published, or due; k·h on the run's clock)."""
        return self._step

    @property
    def brakes_released(self) -> bool:
        """The brake line the plant last received: true = brakes off."""
        return self._released

    # -- inputs -------------------------------------------------------------------------
    def _now_ns(self) -> int:
        """The plant's time (ns): lockstep, its step's k·h (simulated time, which it owns);
        else the node's clock."""
        if self._lockstep:
            return self._step * self._h_ns
        return int(self.get_clock().now().nanoseconds)

    def _request_exit(self) -> None:
        self.exit_requested = True

    def _on_brakes(self, msg: Any) -> None:
        if msg.data and self._first_step is None:  # the run's steps count from here (in
            self._first_step = self._step  # lockstep the plant has not stepped before it)
            if not self._lockstep:
                self._run_wall_ns[0] = steady_ns()
        self._released = bool(msg.data)
        self.plant.set_brakes(not self._released)

    def _reject(self, sentence: str) -> None:
        """A refused input: counted, logged (throttled) and shown in the status (WARN)."""
        self._rejected += 1
        self._last_rejection = sentence
        if self._throttle.ready("reject"):
            self.get_logger().error(sentence)

    def _on_payload(self, msg: Any) -> None:
        mass = float(msg.data)
        low, high = PAYLOAD_RANGE_KG
        if not (math.isfinite(mass) and low <= mass <= high):
            self._reject(f"refused payload {mass!r} kg: not a finite mass in {low:g} … {high:g} kg")
            return
        self.plant.set_payload(mass)

    def _on_volts(self, data: bytes) -> None:
        try:
            stamp_ns, volts = motor_volts_from_cdr(data)
        except ContractError as error:
            self._reject(f"refused motor volts: {error}")
            return
        self._volts = volts
        if self._lockstep and self._state == _RUNNING and stamp_ns == self._step * self._h_ns:
            self._advance()

    # -- stepping -----------------------------------------------------------------------
    def _ready(self) -> bool:
        """Subscribers matched, and in lockstep the brakes released (the start of the run)."""
        return self._matched() and (self._released or not self._lockstep)

    def _watch(self) -> None:
        if self._state == _WAITING and self._ready():
            self._state = _RUNNING
            self._run_wall_ns[0] = steady_ns()
            self._publish_state()
            self._publish_diagnostics()
        elif self._lockstep and self._state == _RUNNING and not self._deferred:
            now = steady_ns()
            if now - self._resent_at > self._retry_ns:
                self._repeat()
            waited = now - self._waiting_since
            level = ERROR if waited > self._stall_ns else WARN if waited > self._timeout_ns else OK
            if level > self._stall_level:
                self._stall_level = level
                self._publish_diagnostics()

    def _schedule_payload(self) -> None:
        """Add the scheduled payload before integrating from the first step k·h ≥ its time."""
        if not self._payload_applied and 0 <= self._payload_time_ns <= self._step * self._h_ns:
            self._payload_applied = True
            if self._payload_mass > 0.0:
                self.plant.set_payload(self._payload_mass)

    def _advance(self) -> None:
        if (
            self._last_step
            and self._first_step is not None
            and self._step - self._first_step >= self._last_step
        ):
            if self._state != _FINISHED and self._exit_when_finished:
                once_when(self, lambda: True, self._request_exit, EXIT_AFTER_S)
            self._state = _FINISHED
            self._run_wall_ns[1] = steady_ns()
            self._publish_diagnostics()
            return
        self._schedule_payload()
        hits = self.plant.step(self._volts, self._h).limit_hits[0].tolist()
        self._step += 1
        if self._pace_ns and steady_ns() < self._due_ns():
            self._deferred = True  # published by _on_pace when its wall time comes
        else:
            self._publish_state()
        arrivals = self._stops.update(hits, self._step * self._h_ns, self._step)
        if arrivals:
            publish_faults(self, self._diag_pub, arrivals, stamp_ns=self._now_ns())

    def _due_ns(self) -> int:
        """Lockstep with a rate: the steady time at which this step may be published."""
        return self._run_wall_ns[0] + self._step * self._pace_ns

    def _on_pace(self) -> None:
        if self._deferred and steady_ns() >= self._due_ns():
            self._deferred = False
            self._publish_state()

    def _on_wall_tick(self) -> None:
        if self._state == _RUNNING:
            self._advance()

    def _publish_state(self) -> None:
        stamp_ns = self._now_ns()
        x = self.plant.state[0].tolist()
        state = joint_states_to_cdr(stamp_ns, x[0:3], x[3:6], self.plant.torques()[0].tolist())
        if self._clock_pub is not None and self._step % self._clock_every == 0:
            clock = clock_to_cdr(stamp_ns)
            self._clock_pub.publish(clock)
            self._sent = ((self._clock_pub, clock), (self._state_pub, state))
        else:
            self._sent = ((self._state_pub, state),)
        self._state_pub.publish(state)
        self._waiting_since = self._resent_at = steady_ns()
        self._stall_level = OK

    def _repeat(self) -> None:
        """Lockstep: publish this step's state (and /clock) again (no reply came in time)."""
        for pub, data in self._sent:
            pub.publish(data)
        self._resent_at = steady_ns()
        self.repeats += 1

    # -- diagnostics --------------------------------------------------------------------
    def _status(self) -> Status:
        values = {"state": self._state, "step": str(self._step), "last_step": str(self._last_step),
                  "rejected": str(self._rejected), "repeats": str(self.repeats),
                  **self.timing_values()}
        if self._state == _FINISHED:  # wall time from step 0 to the last step's volts
            values["wall_s"] = f"{(self._run_wall_ns[1] - self._run_wall_ns[0]) * 1e-9:.4f}"
            values["sim_s"] = f"{self._last_step * self._h:.4f}"  # steps since the start
        if self._stall_level != OK:
            limit = self._stall_ns if self._stall_level == ERROR else self._timeout_ns
            return Status(
                "plant", self._stall_level,
                f"no motor volts for step {self._step} within {limit / 1e9:g} s", values,
            )
        if self._last_rejection:
            return Status("plant", WARN, self._last_rejection, values)
        if self._state == _WAITING:  # before step 0
            values["ready"] = "False"
            waiting = self._matched.waiting() or "waiting for the brake release"
            return Status("plant", OK, waiting, values)
        return Status("plant", OK, f"{self._state} at step {self._step}", values)

    def _publish_diagnostics(self) -> None:
        self._diag_pub.publish(
            diagnostics_to_msg(self._now_ns(), [self._status()])
        )


def main() -> int:
    """Console script ``puma_plant``."""
    return run_node(PlantNode)


__all__ = ["PlantNode", "main"]
