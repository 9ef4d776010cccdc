"""One DSP's control loop, in hardware words: counts → angle → law → volts → DAC word.

This is everything the thesis's µPD77230 board does each sample period (§8.3), as a plain
object the DSP node calls from its timer and the offline loop calls directly, so both run the
same code. Time is an input (``now_ns``, the DSP's clock); nothing here reads a clock or
raises inside :meth:`JointController.step`: a non-finite law output is replaced by the last
good DAC word and reported in :attr:`JointController.fault`.

Safety (:mod:`puma_dsp.safety`): while a move executes, an error outside the path tolerance
aborts it and the joint holds where it is until the next download; a command on the amplifier's
rail for ``saturation_s`` is flagged. Every such fact is one :class:`~puma_msgs_py.faults.Fault`
appended to :attr:`JointController.events`, which the DSP node (or the offline loop) drains.

The reference the law follows:

* brakes applied (the board's brake line low): 0 V, the law reset;
* with homing (:mod:`puma_dsp.homing`): the homing ramp, then a hold at the homed position
  until ``budget_s`` after homing began, then a quintic approach to the move's first point;
* then the downloaded move (:class:`~puma_dsp.setpoints.JointTable`): its first point before it
  starts, each sample during it, its last point after it;
* with no move downloaded yet: the angle of the first sample;
* after an abort (path tolerance) or a stop (:meth:`JointController.hold`): the angle it
  happened at, until the next download.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from puma_description.board import JointCalibration
from puma_dsp.homing import Homing, HomingPhase, HomingSettings
from puma_dsp.laws import ControlLaw, Reference, Supervised
from puma_dsp.laws.base import KnowsPayload
from puma_dsp.safety import SafetySettings, Supervisor
from puma_dsp.setpoints import JointTable
from puma_msgs_py.codecs.dac_adc import AdcSpec, DacSpec, volts_to_dac_word
from puma_msgs_py.codecs.encoder import unwrap
from puma_msgs_py.codecs.messages import CommandWords, SensorWords
from puma_msgs_py.faults import Fault, FaultKind


@dataclass(frozen=True, slots=True)
class Approach:
    """Rest-to-rest quintic from ``q_from`` to ``q_to`` (rad) over [start_ns, start_ns + T]."""

    q_from: float
    q_to: float
    start_ns: int
    duration_s: float

    def at(self, now_ns: int) -> Reference:
        """Minimum-jerk blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ of the two positions (τ = t/T)."""
        tau = min(max((now_ns - self.start_ns) * 1e-9 / self.duration_s, 0.0), 1.0)
        dq = self.q_to - self.q_from
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / self.duration_s
        dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / self.duration_s**2
        return Reference(self.q_from + dq * s, dq * ds, dq * dds)

    @property
    def end_ns(self) -> int:
        """When the approach arrives (ns)."""
        return self.start_ns + round(self.duration_s * 1e9)


def preset_count(word: int, counts_per_rad: float, joint_range: tuple[float, float]) -> int:
    """The unwrapped count a preset counter holds: the one ≡ ``word`` (mod 2¹⁶) in the range.

    The 16-bit counter holds each joint's whole range (joint 2 with ≈ 850 counts to spare),
    so the count is the one whose angle lies in the window centred on the range.
    """
    lower = joint_range[0] * counts_per_rad
    upper = joint_range[1] * counts_per_rad
    low = math.floor(0.5 * (lower + upper)) - 32768
    return low + (word - low) % 65536


class JointController:
    """The control loop of one joint's DSP board.

    Parameters
    ----------
    law
        The control law (built by :func:`puma_dsp.laws.make_law` for this joint and h).
    calibration
        The joint's encoder, pot and index calibration (the robot's data, as the real DSP
        software holds it).
    dac
        DAC word coding and the amplifier behind it.
    adc
        The pot's ADC (used by homing).
    joint_range
        (lower, upper) joint angle, rad.
    homing
        ``None``: counters preset (count 0 at q = 0, as after calibration); otherwise the
        startup homing runs first.
    safety
        Path tolerance and saturation time; ``None``: the defaults (no tolerance check).
    """

    def __init__(
        self,
        law: ControlLaw,
        calibration: JointCalibration,
        dac: DacSpec,
        adc: AdcSpec,
        joint_range: tuple[float, float],
        homing: HomingSettings | None = None,
        safety: SafetySettings | None = None,
    ) -> None:
        self.law = law  # the property below also notes whether the law can fall back
        self._cal = calibration
        self._dac = dac
        self._range = joint_range
        self._settings = homing
        self._homing = (
            Homing(calibration, adc, joint_range, homing) if homing is not None else None
        )
        self._table: JointTable | None = None
        self._approach: Approach | None = None
        self._count: int | None = None
        self._start_ns: int | None = None  # first sample with the brakes released
        self._hold_q = 0.0
        self._last_word = 0
        self._held: float | None = None  # the angle held after an abort or a stop (rad)
        self._moving = False  # the last sample lay inside the downloaded move
        self._supervisor = Supervisor(
            safety if safety is not None else SafetySettings(),
            round(law.h * 1e9), dac.amplifier_limit_volts,
        )
        self.events: list[Fault] = []  #: faults not yet drained by the node, in order
        self.t_ns = 0  #: time of the last sample (ns), set before the law steps
        #: start (ns) of the first move downloaded (None before any): injected times count from it
        self.first_move_start_ns: int | None = None
        self.angle = math.nan  #: joint angle of the last sample (rad)
        self.reference = Reference(math.nan)  #: reference of the last sample
        self.volts = 0.0  #: law output of the last sample (V)
        self.faults = 0  #: samples whose law output was not finite
        self.fault = ""  #: the last fault, one sentence ("" if none)

    @property
    def law(self) -> ControlLaw:
        """The control law; assigning one switches law from the next sample."""
        return self._law

    @law.setter
    def law(self, law: ControlLaw) -> None:
        self._law = law
        self._supervised = law if isinstance(law, Supervised) else None
        self._fallback = ""  # the law's fallback sentence when last looked at ("" = healthy)

    def set_payload(self, mass: float) -> bool:
        """Tell the law of a known load of ``mass`` kg at the wrist centre (0: removed) if it
        has an internal model of the arm (:class:`~puma_dsp.laws.base.KnowsPayload`); True if
        it was told."""
        law = self._law
        if isinstance(law, KnowsPayload):
            law.set_payload(mass)
            return True
        return False

    # -- setpoints ------------------------------------------------------------------------
    def set_table(self, table: JointTable) -> None:
        """Take a downloaded move; it replaces (preempts) the previous one, or ends a hold."""
        self._table = table
        self._held = None
        if self.first_move_start_ns is None:
            self.first_move_start_ns = table.start_ns

    def hold(self) -> None:
        """Stop: hold the last sample's angle until the next download (an empty trajectory,
        joint_trajectory_controller's "stop and hold")."""
        self._held = self.angle if math.isfinite(self.angle) else self.reference.q

    @property
    def holding(self) -> bool:
        """True after an abort or a stop, until the next download."""
        return self._held is not None

    def drain(self) -> list[Fault]:
        """The events since the last drain, oldest first; the list is emptied."""
        events, self.events = self.events, []
        return events

    @property
    def table(self) -> JointTable | None:
        """The move in use, if any."""
        return self._table

    @property
    def homed(self) -> bool:
        """True when the angle is absolute: preset counters, or homing has found the index."""
        return self._homing is None or self._homing.phase is HomingPhase.FOUND

    # -- the loop -------------------------------------------------------------------------
    def _angle(self, words: SensorWords) -> float:
        if self._homing is not None:
            if self._count is None:
                self._count = 0
                return self._homing.start(words)
            return self._homing.angle_of(words.encoder_count)
        if self._count is None:
            self._count = preset_count(
                words.encoder_count, self._cal.encoder.counts_per_rad, self._range
            )
        else:
            self._count = unwrap(self._count, words.encoder_count)
        return self._count * self._cal.encoder.rad_per_count

    def _reference_at(self, now_ns: int, start_ns: int) -> Reference:
        self._moving = False
        if self._held is not None:
            return Reference(self._held)
        homing, settings = self._homing, self._settings
        if homing is not None and settings is not None:
            if homing.phase is not HomingPhase.FOUND:
                if now_ns >= start_ns + round(settings.budget_s * 1e9) and not self.fault:
                    self.fault = f"no index pulse found within {settings.budget_s!r} s of homing"
                    self.events.append(Fault(now_ns, FaultKind.HOMING, self.fault))
                return Reference(homing.reference(now_ns))
            if self._approach is None:
                if self._table is None or now_ns < start_ns + round(settings.budget_s * 1e9):
                    return Reference(homing.hold_q)
                self._approach = Approach(
                    homing.hold_q, self._table.q[0], now_ns, settings.approach_s
                )
            if now_ns < self._approach.end_ns:
                return self._approach.at(now_ns)
        table = self._table
        if table is None:
            return Reference(self._hold_q)
        self._moving = table.start_ns <= now_ns <= table.end_ns
        return table.at(now_ns)

    def control(self, now_ns: int, angle: float, brakes_released: bool) -> float:
        """The law's volts for ``angle`` (rad) at ``now_ns``; 0 V with the law reset if braked."""
        self.t_ns = now_ns
        if not brakes_released:
            self.law.reset()
            self.volts = 0.0
            return 0.0
        if self._start_ns is None:
            self._start_ns = now_ns
            self._hold_q = angle
        self.reference = self._reference_at(now_ns, self._start_ns)
        if self._moving:
            event = self._supervisor.tolerance(now_ns, self.reference.q - angle)
            if event is not None:
                self.events.append(event)
                self._held = angle
                self.reference = Reference(angle)
        self.volts = self._law.step(angle, self.reference)
        event = self._supervisor.saturation(now_ns, self.volts)
        if event is not None:
            self.events.append(event)
        if self._supervised is not None:
            fault = self._supervised.fault
            if fault and not self._fallback:  # one event per episode, not per fallback
                self.events.append(Fault(now_ns, FaultKind.ADAPTATION, fault))
            self._fallback = fault
        return self.volts

    def _law_fault(self, now_ns: int, sentence: str) -> None:
        self.faults += 1
        self.fault = sentence
        event = self._supervisor.non_finite(now_ns, sentence)
        if event is not None:
            self.events.append(event)

    def step(self, now_ns: int, words: SensorWords) -> CommandWords:
        """One sample period in hardware words; the reply carries the sample's stamp."""
        angle = self._angle(words)
        if self._homing is not None and words.brake_release:
            angle = self._homing.update(now_ns, words, angle)
        self.angle = angle
        volts = self.control(now_ns, angle, words.brake_release)
        if math.isfinite(volts):
            self._last_word = volts_to_dac_word(volts, self._dac)
            self._supervisor.finite()
        else:
            self._law_fault(now_ns, (
                f"law {self.law.name} gave {volts!r} V {self._when(now_ns)} "
                f"(angle {angle!r} rad); holding DAC word {self._last_word}"
            ))
        arm = self._homing is not None and self._homing.arm_reset
        return CommandWords(words.stamp_ns, self._last_word, arm)

    def step_ideal(self, now_ns: int, angle: float, brakes_released: bool = True) -> float:
        """The thesis's simulation: exact angle in, continuous volts out (0 V if not finite;
        0 V with the law reset while the brakes are applied, as in :meth:`step`)."""
        self.angle = angle
        volts = self.control(now_ns, angle, brakes_released)
        if math.isfinite(volts):
            self._supervisor.finite()
            return volts
        self._law_fault(now_ns, f"law {self.law.name} gave {volts!r} V {self._when(now_ns)}")
        return 0.0

    def _when(self, now_ns: int) -> str:
        """When ``now_ns`` is, for a fault's sentence: after the first move's start (the run's
        clock may be Unix time), or on the controller's clock before any move."""
        start = self.first_move_start_ns
        if start is None:
            return f"at t = {now_ns / 1e9:.3f} s"
        return f"{(now_ns - start) / 1e9:.3f} s after the move's start"


__all__ = ["Approach", "JointController", "preset_count"]
