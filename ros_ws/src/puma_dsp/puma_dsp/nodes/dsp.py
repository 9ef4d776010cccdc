"""The DSP node: one joint's µPD77230 board (thesis §8.1) as an rclpy node.

Each sample of ``/board/joint{j}/sensors`` goes through
:meth:`puma_dsp.controller.JointController.step`, and the DAC word goes out on
``/board/joint{j}/command``, stamped with the sample it answers. Two modes (``lockstep``):

* **lockstep** (simulated time): the sample's arrival is the tick. Each step's
  sample, stamped k·h, is answered once, at once, so every step uses its own sample and the
  lockstep graph equals the offline loop; the same sample again (the plant repeating a step
  whose reply was lost) gets the same answer again, byte for byte, with no second law step.
  The node's time is the stamp of its latest sample
  (no ``/clock`` subscription, no timer: the thesis's 5 ms interrupt is the plant's step,
  the way the board answers each stamped state).
* **timer** (``lockstep: false``, the default): a timer every h (200 Hz) on the node's
  clock (wall time, or a simulated clock with ``use_sim_time``) controls on the latest sample.

Until a move is downloaded the DSP holds its joint where it is once the brakes are released.
With ``wait_for_setpoints`` (a scenario run) it instead waits for the move's download before
its first reply (the board keeps the brakes on until every DSP has replied). In timer mode a
download is decoded beside the loop (:mod:`puma_dsp.downloads`) and taken whole at a sample's
start.
Loop messages travel as CDR bytes (:mod:`puma_msgs_py.codecs.wire`).

Parameters: ``joint`` (1..3), ``law`` (a registry name; a bad one is refused with the list),
``gains.<name>`` (the law's gains, defaults from its presets), ``homing`` and its settings,
``path_tolerance`` (rad, 0 = off) and ``saturation_s`` (:mod:`puma_dsp.safety`),
``sensor_timeout_periods``, ``inject_nan_at`` (s; the law's output is NaN from then on, an
injected fault; < 0 off), ``lockstep``, ``thread_priority`` (timer mode: every thread of the
process under SCHED_FIFO at this priority, ros2_control's default for its loop; 0 off;
refused without CAP_SYS_NICE, with a warning). Diagnostics every wall second: ticks, missed
periods, period jitter, compute time, faults; every fault (:mod:`puma_msgs_py.faults`) also
at once; in lockstep also as soon as the loop has gone quiet (:data:`QUIET_S`), so a run's
final figures come when it ends.

Safety: an error outside the path tolerance aborts the move and holds the joint; an empty
``/upper/setpoints`` trajectory means "stop and hold" (as joint_trajectory_controller reads
one). In timer mode, a sample older than ``sensor_timeout_periods`` periods is not controlled
on: the DSP writes 0 V until fresh counts arrive, and reports it once.
"""

from __future__ import annotations

import time
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from puma_description.board import load_board_spec
from puma_description.dynamics import ModelVariant
from puma_description.parameters import load_parameters
from puma_dsp.build import joint_controller, joint_range
from puma_dsp.controller import JointController
from puma_dsp.downloads import Downloads
from puma_dsp.homing import HomingSettings
from puma_dsp.injection import inject_nan
from puma_dsp.laws import LawError, law_condition, law_names, make_law, preset_gains
from puma_dsp.loopstats import LoopStats
from puma_dsp.safety import SafetySettings
from puma_dsp.setpoints import JointTable, SetpointError, joint_table
from puma_msgs_py import topics
from puma_msgs_py.codecs.dac_adc import volts_to_dac_word
from puma_msgs_py.codecs.diagnostics import ERROR, OK, WARN, Status, diagnostics_to_msg
from puma_msgs_py.codecs.messages import (
    CommandWords,
    SensorWords,
    command_to_cdr,
    sensors_from_cdr,
    trajectory_arrays,
)
from puma_msgs_py.codecs.stamps import seconds_to_ns
from puma_msgs_py.codecs.trajectory_cdr import trajectory_fields_from_cdr
from puma_msgs_py.errors import ContractError
from puma_msgs_py.faults import Fault, FaultKind
from puma_msgs_py.limits import H_RANGE
from puma_runtime.node import (
    CONTROLLER_PRIORITY,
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

QUIET_S = 0.1
"""Wall s without a tick after which a lockstep DSP reports its figures (the run ended)."""


class DspNode(TimedNode):
    """One joint's lower-level controller; see the module docstring."""

    def __init__(self, node_name: str = "dsp", **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.joint = topics.check_joint(declare(self, "joint", 1, "joint 1..3", read_only=True,
                                                       low=1, high=3))
        law = declare(self, "law", "pid", f"control law: {', '.join(law_names())}")
        self._h = float(declare(self, "h", 0.005, "sample period (s)", read_only=True,
                                  low=H_RANGE[0], high=H_RANGE[1]))
        homing = declare(self, "homing", False, "home at startup (else counters preset)")
        speed = declare(self, "homing_speed_rev_s", 1.0, "search speed (motor rev/s)",
                        low=1e-3, high=100.0)
        budget = declare(self, "homing_budget_s", 2.0, "s allowed for homing", low=0.0,
                         high=3600.0)
        approach = declare(self, "homing_approach_s", 2.0, "s of the approach to the start",
                           low=0.0, high=3600.0)
        tolerance = declare(
            self, "path_tolerance", 0.0, "largest |error| in a move (rad), 0 off", read_only=True,
            low=0.0, high=6.3,
        )
        saturation = declare(
            self, "saturation_s", 0.5, "s on the rail before it is reported", read_only=True,
            low=0.0, high=3600.0,
        )
        self._sensor_timeout = int(declare(
            self, "sensor_timeout_periods", 3, "periods without counts before 0 V (wall time)",
            read_only=True, low=1, high=1000,
        ))
        self._model = ModelVariant(gravity=float(declare(
            self, "model_gravity_scale", 1.0,
            "gravity factor of the law's internal model (mismatch: 0.5)", read_only=True,
            low=0.0, high=10.0,
        )))
        self._model_payload_kg = float(declare(
            self, "model_payload_kg", 0.0,
            "a known load (kg at the wrist centre) the law's internal model is told of",
            read_only=True,
            low=0.0, high=100.0,
        ))
        at = float(declare(
            self, "model_payload_time", -1.0,
            "s on the loop's clock from which the law knows model_payload_kg (< 0: never)",
            read_only=True, low=-1.0, high=1e6,
        ))
        self._model_payload_ns = seconds_to_ns(at) if at >= 0.0 else None
        lockstep = bool(declare(
            self, "lockstep", False,
            "answer each stamped sample as it arrives (simulated time); false: a timer every h",
            read_only=True,
        ))
        self._wait_for_setpoints = declare(
            self, "wait_for_setpoints", False,
            "first reply only once a move is downloaded (false: hold where the joint is)"
        )
        roles = declare(self, "roles", list(topics.ARM_ROLES), "roles taking part in the run")
        gains = self._declare_gains(law)
        self._params = load_parameters()
        board = load_board_spec()
        settings = HomingSettings(speed, budget, approach) if homing else None
        self.controller: JointController = joint_controller(
            self.joint, law, self._h, settings, gains, board, self._params, self._model,
            SafetySettings(tolerance, saturation),
        )
        nan_at = float(declare(self, "inject_nan_at", -1.0, "law output NaN from (s); <0 off",
                               read_only=True, low=-1.0))
        self._nan_from_ns = seconds_to_ns(nan_at) if nan_at >= 0.0 else None
        if self._nan_from_ns is not None:
            inject_nan(self.controller, self._nan_from_ns)
        self._lockstep = lockstep
        self._h_ns = seconds_to_ns(self._h)
        self._sample: SensorWords | None = None
        self._stale_ticks = 0  # wall time: ticks in a row that found no new sample
        self._starved = False  # wall time: writing 0 V for want of fresh counts
        self._zero_word = volts_to_dac_word(0.0, board.dac)
        self._answered: int | None = None  # stamp of the last sample answered
        self._sent = b""  # that answer, as sent
        self._stats = LoopStats(self._h_ns)
        self._throttle = Throttle()
        self.rejected = 0  #: inputs refused (setpoint tables, sensor samples)
        self.last_rejection = ""  #: the sentence of the last refusal

        self._downloads = Downloads(
            self._decode, (ContractError, SetpointError), background=not lockstep
        )
        self._command_pub = publisher(self, topics.command_topic(self.joint))
        self._diag_pub = publisher(self, topics.DIAGNOSTICS)
        sensors = topics.sensors_topic(self.joint)
        self._matched = Matched(  # this node is heard by the card and hears it
            self,
            [(self._command_pub, topics.command_topic(self.joint))], roles,
            readers=[(subscription(self, sensors, self._on_sensors, raw=True), sensors)],
        )
        self.add_on_set_parameters_callback(self._check_parameters)
        if not lockstep:
            self.create_timer(self._h, self._on_timer)
        once_when(self, self._matched, self._join, 0.01)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0, self._publish_diagnostics, clock=steady)
        if lockstep:
            self._reported_ticks = self._quiet_ticks = 0
            self.create_timer(QUIET_S, self._report_when_quiet, clock=steady)
        # The first rclpy log call builds inspect's module cache, which takes several periods:
        # pay for it now, not at the first overrun inside the 5 ms loop (that would trip the
        # watchdog).
        self.get_logger().info(
            f"joint {self.joint}: law {law}, h = {self._h:g} s, "
            f"{'homing' if homing else 'counters preset'}"
        )
        prioritise_lockstep(self, lockstep)
        prioritise_wall_time(self, lockstep, CONTROLLER_PRIORITY)

    # -- parameters ---------------------------------------------------------------------
    def _declare_gains(self, law: str) -> dict[str, float]:
        """Declare ``gains.<key>`` for each of the law's gains; a bad law raises LawError."""
        presets = preset_gains(law, self.joint)
        return {
            key: float(declare(self, f"gains.{key}", value, f"{law} gain {key} (SI units)"))
            for key, value in presets.items()
        }

    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        """Refuse a bad law name or gain with the reason; switch law or gains when valid."""
        law = self.controller.law.name
        gains: dict[str, float] = {}
        for p in parameters:
            if p.name == "law":
                law = str(p.value)
            elif p.name.startswith("gains."):
                gains[p.name.removeprefix("gains.")] = float(p.value)
        if law == self.controller.law.name and not gains:
            return SetParametersResult(successful=True)
        try:
            if law != self.controller.law.name:
                gains = {**preset_gains(law, self.joint), **gains}
            else:
                gains = {**self._current_gains(), **gains}
            new_law = make_law(law, self.joint, self._h, gains, model=self._model)
        except LawError as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.controller.law = new_law
        if self._nan_from_ns is not None:  # the injected fault outlives a change of law
            inject_nan(self.controller, self._nan_from_ns)
        self.get_logger().info(f"law {law} with gains {gains} from the next tick")
        return SetParametersResult(successful=True)

    def _current_gains(self) -> dict[str, float]:
        names = self.get_parameters_by_prefix("gains")
        return {name: float(self.get_parameter(f"gains.{name}").value) for name in names}

    # -- inputs -------------------------------------------------------------------------
    def _join(self) -> None:
        """Listen for setpoints, once this node can take part in the loop: the card's samples
        reach it (its own side of discovery has matched the board's writer) and its words
        reach the card and the recorder. The upper level downloads the move and releases the
        brakes only when every DSP listens, so no first sample or word is dropped."""
        subscription(self, topics.SETPOINTS, self._on_setpoints, raw=True)

    def _on_setpoints(self, data: bytes) -> None:
        """A download: decoded beside the loop in timer mode (:mod:`puma_dsp.downloads`),
        at once in lockstep; taken at the start of a sample."""
        self._downloads.submit(data)
        if self._lockstep:
            self._try_tick()

    def _decode(self, data: bytes) -> JointTable | None:
        """A download's bytes → this joint's table (``None``: empty, "stop and hold"), decoded
        column-wise (rclpy's typed message would build a Python object per point)."""
        fields = trajectory_fields_from_cdr(data)
        if not fields.time_from_start_ns.size:
            return None
        arrays = trajectory_arrays(fields)
        return joint_table(
            arrays, topics.joint_name(self.joint), self._h_ns,
            joint_range(self._params, self.joint),
        )

    def _apply_downloads(self) -> None:
        """Apply the downloads decoded since the last sample, in order, whole."""
        for download in self._downloads.take():
            if download.refusal:
                self.rejected += 1
                self.last_rejection = f"refused setpoints: {download.refusal}"
                self.get_logger().error(self.last_rejection)
            elif download.table is None:
                self.controller.hold()
                self.get_logger().info(f"empty trajectory: joint {self.joint} stops and holds")
            else:
                self.controller.set_table(download.table)

    def _on_sensors(self, data: bytes) -> None:
        try:
            self._sample = sensors_from_cdr(self.joint, data)
        except ContractError as error:
            self.rejected += 1
            self.last_rejection = f"refused sensor sample: {error}"
            if self._throttle.ready("sensors"):
                self.get_logger().error(self.last_rejection)
            return
        if not self._lockstep:
            return
        if self._sample.stamp_ns == self._answered:
            self._command_pub.publish(self._sent)  # a repeat (a reply was lost): same answer
        else:
            self._try_tick()

    def _on_timer(self) -> None:
        if self._answered is not None:  # wall-clock figures, once running
            missed = self._stats.missed
            interval_ns = self._stats.callback_at(steady_ns())
            if self._stats.missed > missed and self._throttle.ready("overrun"):
                self.get_logger().warning(
                    f"Overrun detected! dsp{self.joint} missed its desired rate of "
                    f"{1.0 / self._h:g} Hz. The loop took {interval_ns / 1e6:.2f} ms "
                    f"(missed cycles: {self._stats.missed - missed})"
                )
        self._try_tick()

    # -- the tick -----------------------------------------------------------------------
    def _can_answer(self) -> bool:
        if self._wait_for_setpoints and self.controller.table is None:
            return False
        return self._matched()

    def _try_tick(self) -> None:
        self._apply_downloads()
        sample = self._sample
        if sample is None or not self._can_answer():
            return
        if self._lockstep:
            if sample.stamp_ns == self._answered:
                return  # this step is answered; wait for the next sample
            now_ns = sample.stamp_ns
        else:
            now_ns = self._now_ns()
            if self._starving(now_ns, sample):
                return
        if self._model_payload_ns is not None and now_ns >= self._model_payload_ns:
            self.controller.set_payload(self._model_payload_kg)  # a known load, from now on
            self._model_payload_ns = None
        started = time.perf_counter_ns()
        command = self.controller.step(now_ns, sample)
        self._sent = command_to_cdr(self.joint, command)
        self._command_pub.publish(self._sent)
        self._stats.computed(time.perf_counter_ns() - started)
        self._answered = sample.stamp_ns
        if self.controller.events:
            self._publish_faults(self.controller.drain())

    def _starving(self, now_ns: int, sample: SensorWords) -> bool:
        """Wall time: True (0 V written, reported once) after ``sensor_timeout_periods`` ticks
        in a row found no sample newer than the one already answered.

        Counted in ticks, not wall time: a tick this node itself delayed (a download being
        decoded) finds the samples queued meanwhile right after it, so it is no gap.
        """
        if sample.stamp_ns != self._answered:
            self._stale_ticks = 0
            self._starved = False
            return False
        self._stale_ticks += 1
        if self._stale_ticks < self._sensor_timeout:
            return False
        self._command_pub.publish(
            command_to_cdr(self.joint, CommandWords(sample.stamp_ns, self._zero_word, False))
        )
        if not self._starved:
            self._starved = True
            self._publish_faults([Fault(now_ns, FaultKind.SENSOR_TIMEOUT, (
                f"no fresh counts for {self._stale_ticks} periods in a row "
                f"(limit {self._sensor_timeout}); writing 0 V"
            ))])
        return True

    def _now_ns(self) -> int:
        """The node's time (ns): lockstep, its latest sample's stamp (0 before any); else the
        clock's."""
        if self._lockstep:
            return self._sample.stamp_ns if self._sample is not None else 0
        return int(self.get_clock().now().nanoseconds)

    def _publish_faults(self, faults: list[Fault]) -> None:
        publish_faults(
            self, self._diag_pub, faults, topics.joint_name(self.joint), stamp_ns=self._now_ns()
        )

    # -- diagnostics --------------------------------------------------------------------
    def _status(self) -> Status:
        c = self.controller
        values = {
            **self._stats.summary().as_values(),
            "law": c.law.name,
            "homed": str(c.homed),
            "faults": str(c.faults),
            "rejected": str(self.rejected),
            "angle_rad": repr(c.angle),
            **law_condition(c.law),
            **self.timing_values(),
        }
        name = f"dsp{self.joint}"
        if c.fault:
            return Status(name, ERROR, c.fault, values, topics.joint_name(self.joint))
        if values.get("law_fault"):
            return Status(name, WARN, values["law_fault"], values, topics.joint_name(self.joint))
        if self.last_rejection:
            return Status(name, WARN, self.last_rejection, values, topics.joint_name(self.joint))
        waiting = self._matched.waiting()
        if waiting:
            values["ready"] = "False"
        return Status(name, OK, waiting or f"running {c.law.name}", values,
                      topics.joint_name(self.joint))

    def _publish_diagnostics(self) -> None:
        self._diag_pub.publish(
            diagnostics_to_msg(self._now_ns(), [self._status()])
        )

    def _report_when_quiet(self) -> None:
        """Lockstep: publish the diagnostics once the loop has ticked but then not for a whole
        :data:`QUIET_S` (the plant stopped stepping: a run's end, or a stall), so that its
        final figures come at once rather than at the next 1-s report."""
        ticks = self._stats.ticks
        if ticks == self._quiet_ticks and ticks != self._reported_ticks:
            self._reported_ticks = ticks
            self._publish_diagnostics()
        self._quiet_ticks = ticks


    def destroy_node(self) -> None:
        self._downloads.close()
        super().destroy_node()


def named_for_its_joint() -> DspNode:
    """A DspNode named ``dsp<joint>`` after its ``-p joint:=N`` (``dsp`` when the value is not
    a joint, which the node then refuses); a ``__node:=`` remap names it instead."""
    probe = Node("dsp", automatically_declare_parameters_from_overrides=True)
    joint = probe.get_parameter("joint").value if probe.has_parameter("joint") else 1
    probe.destroy_node()
    valid = isinstance(joint, int) and not isinstance(joint, bool) and joint in topics.JOINTS
    return DspNode(f"dsp{joint}" if valid else "dsp")


def main() -> int:
    """Console script ``puma_dsp`` (one process per joint: ``-p joint:=2`` names it dsp2)."""
    return run_node(named_for_its_joint)


__all__ = ["DspNode", "main"]
