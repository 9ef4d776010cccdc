"""Startup homing of one joint (thesis §8.2): find an index pulse, read the pot, set the origin.

The thesis's procedure: rotate the motor until an index pulse is found, halt, read the
potentiometer, zero the counters; the absolute position is then the pot reading rounded to
the nearest motor revolution (the pot is accurate to much less than ½ revolution) plus the
counts. On the card the index resets the counter by itself once ARM RESET has armed the reset
circuit; ARMED STATUS drops when that has happened (§8.2.4).

Here, in hardware words:

1. **arming**: send ARM RESET (re-sent every other sample) and hold still until ARMED STATUS
   reads true. The angle is the pot's coarse reading plus the counts moved since power-on.
2. **search**: the reference ramps at ``speed_rev_s`` motor revolutions per second towards the
   middle of the joint range, until a sample shows the circuit disarmed (the index reset the
   counter).
3. **found**: the index angle is the index nearest (pot angle − counts since the reset); from
   then on the angle is index angle + counts. The reference is shifted by the same correction
   as the angle, so the law's error is continuous, and stops ramping: the joint halts.

The search runs the selected control law (it is the only law the DSP has), on the coarse angle.
Homing only advances while the brakes are released (the controller does not call
:meth:`Homing.update` on a braked sample), so the ramp never runs against a held joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from puma_description.board import JointCalibration
from puma_msgs_py.codecs.dac_adc import AdcSpec, adc_word_to_volts
from puma_msgs_py.codecs.encoder import unwrap
from puma_msgs_py.codecs.messages import SensorWords


class HomingPhase(Enum):
    """Where a joint is in its startup homing."""

    ARMING = "arming"
    SEARCH = "search"
    FOUND = "found"


@dataclass(frozen=True, slots=True)
class HomingSettings:
    """How homing moves and how long the run allows it.

    ``speed_rev_s``: motor revolutions per second while searching (> 0).
    ``budget_s``: s from the start of homing until the approach to the move begins (> 0);
    a joint that has not found its index by then is reported as faulty.
    ``approach_s``: s of the smooth approach from the homed position to the move's first point.
    """

    speed_rev_s: float = 1.0
    budget_s: float = 2.0
    approach_s: float = 2.0

    def __post_init__(self) -> None:
        for name in ("speed_rev_s", "budget_s", "approach_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"homing {name} {value!r} is not a finite positive number")


class Homing:
    """The homing state of one joint; fed every sample, it yields the angle and reference."""

    def __init__(
        self,
        calibration: JointCalibration,
        adc: AdcSpec,
        joint_range: tuple[float, float],
        settings: HomingSettings,
    ) -> None:
        self._cal = calibration
        self._adc = adc
        self._mid = 0.5 * (joint_range[0] + joint_range[1])
        self._speed = settings.speed_rev_s * calibration.index_period_rad  # joint rad/s
        self.phase = HomingPhase.ARMING
        self._count = 0  # unwrapped counter (relative to power-on, then to the index)
        self._origin = 0.0  # angle of count 0 (rad): coarse from the pot, then the index
        self._direction = 1.0
        self._search_from_ns = 0
        self._search_q = 0.0
        self.hold_q = 0.0  #: reference held once found (rad)
        self._samples = 0  # samples seen with the brakes released
        self._last_angle = 0.0

    def _pot_angle(self, words: SensorWords) -> float:
        return self._cal.pot_angle(adc_word_to_volts(words.pot_adc, self._adc))

    def start(self, words: SensorWords) -> float:
        """First sample: origin from the pot; returns the coarse angle (rad)."""
        self._count = words.encoder_count
        self._origin = self._pot_angle(words) - self._count * self._cal.encoder.rad_per_count
        angle = self.angle_of(words.encoder_count)
        self._direction = 1.0 if angle < self._mid else -1.0
        self.hold_q = self._last_angle = angle
        return angle

    def angle_of(self, word: int) -> float:
        """Unwrap ``word`` and return the joint angle (rad) in the current origin."""
        self._count = unwrap(self._count, word)
        return self._origin + self._count * self._cal.encoder.rad_per_count

    def update(self, now_ns: int, words: SensorWords, angle: float) -> float:
        """Advance the phase with this sample; returns the (possibly corrected) angle (rad).

        ``angle`` is :meth:`angle_of` this sample's word. The counter has been reset when the
        circuit reads disarmed after it was seen armed; the sample that shows it holds a word
        counted from the index, so its ``angle`` is not comparable with the last one.
        """
        self._samples += 1
        if self.phase is HomingPhase.ARMING:
            if words.armed:
                self.phase = HomingPhase.SEARCH
                self._search_from_ns = now_ns
                self._search_q = self.hold_q
            elif self._samples > 1:
                angle = self._rebase(words, angle)
        elif self.phase is HomingPhase.SEARCH and not words.armed:
            return self._found(now_ns, words)
        self._last_angle = angle
        return angle

    def _rebase(self, words: SensorWords, angle: float) -> float:
        """Not armed after a request: an index may have reset the counter unseen (the joint
        started on one), so take the coarse origin from the pot again, and keep the held
        reference where it was relative to the joint."""
        rebased = self._pot_angle(words)
        self._origin = rebased - self._count * self._cal.encoder.rad_per_count
        self.hold_q += rebased - angle
        return rebased

    def _found(self, now_ns: int, words: SensorWords) -> float:
        """The index reset the counter: origin at the index, reference shifted with the angle.

        The shift is against the previous sample's coarse angle (the joint moves less than
        speed·h, 0.5 mrad, in one sample), so the law's error stays continuous.
        """
        self._count = unwrap(0, words.encoder_count)
        rpc = self._cal.encoder.rad_per_count
        index_q = self._cal.nearest_index_angle(self._pot_angle(words) - self._count * rpc)
        corrected = index_q + self._count * rpc
        self.hold_q = self.reference(now_ns) + (corrected - self._last_angle)
        self._origin = index_q
        self.phase = HomingPhase.FOUND
        return corrected

    def reference(self, now_ns: int) -> float:
        """Reference angle (rad): hold while arming and once found, a ramp while searching."""
        if self.phase is HomingPhase.SEARCH:
            elapsed = (now_ns - self._search_from_ns) * 1e-9
            return self._search_q + self._direction * self._speed * elapsed
        return self.hold_q

    @property
    def arm_reset(self) -> bool:
        """ARM RESET line for this sample's reply.

        While arming it is high on odd samples and low on even ones: a rising edge every other
        sample until ARMED is seen, so an arm request lost on the way, or an index crossed at
        once, is simply tried again. High while searching, low once found.
        """
        if self.phase is HomingPhase.ARMING:
            return self._samples % 2 == 1
        return self.phase is HomingPhase.SEARCH

    @property
    def count(self) -> int:
        """Unwrapped count of the last sample."""
        return self._count


__all__ = ["Homing", "HomingPhase", "HomingSettings"]
