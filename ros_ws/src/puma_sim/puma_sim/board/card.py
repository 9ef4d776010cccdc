"""The interface card for joints 1-3, stepped once per sample period (thesis §8.1.3, §8.2).

A step is ``sense`` → ``command`` (one per joint, from the DSPs) → ``actuate``::

    words = board.sense(stamp_ns, q)          # counters, pots, index, ARMED, brake line
    for j in (1, 2, 3):
        board.command(j, dsp_output[j])       # DAC word + ARM RESET, stamped stamp_ns
    out = board.actuate()                     # motor volts for the plant, watchdog, brakes

No clock is read: time is the stamp the caller passes (ns, strictly increasing). The counters
follow the encoder codec's rule (§8.2.1), an armed reset circuit zeroes a counter at the first
index crossed (§8.2.4), a command word counts only if stamped with the current step, and the
watchdog puts a silent joint at 0 V and drops the brake line (§8.2.2, §8.2.4); each method
states its rule.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from puma_description.board import JOINTS, BoardSpec
from puma_msgs_py.codecs.dac_adc import dac_word_to_volts, volts_to_adc_word
from puma_msgs_py.codecs.messages import CommandWords, SensorWords
from puma_sim.board.errors import BoardInputError
from puma_sim.board.link import Link, LinkFaults

_floor = math.floor
_isfinite = math.isfinite


class BoardOutput(NamedTuple):
    """What the card drives at the end of a step.

    ``volts``: motor terminal volts (V) after the ×4 amplifier and its ±40 V saturation;
    ``dac_words``: the words driving the DACs (0 for a joint over the watchdog limit);
    ``brake_release``: the BRAKE RELEASE ENABLE line (true = brakes released);
    ``missed``: consecutive periods without a fresh command, per joint;
    ``tripped``: the watchdog latch; ``fault``: "" or one sentence naming the joint(s) and the
    missed periods that tripped it.
    """

    stamp_ns: int
    volts: tuple[float, float, float]
    dac_words: tuple[int, int, int]
    brake_release: bool
    missed: tuple[int, int, int]
    tripped: bool
    fault: str


def _angles(q: Sequence[float], what: str) -> tuple[float, float, float]:
    """Three finite joint angles as floats, or :class:`BoardInputError` naming the joint."""
    if len(q) != JOINTS:
        raise BoardInputError(f"{what} has {len(q)} joint angles, expected 3")
    try:
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
    except (TypeError, ValueError):
        raise BoardInputError(f"{what} {list(q)!r} are not all numbers") from None
    for j, value in enumerate((q1, q2, q3)):
        if not _isfinite(value):
            raise BoardInputError(f"{what} of joint {j + 1} is {value!r} rad, not finite")
    return q1, q2, q3


class Board:
    """The emulated card (three joints), stepped by the caller once per sample period.

    Parameters
    ----------
    spec
        The card's description (:func:`~puma_sim.board.load_board_spec`).
    q_start
        The joint angles (rad) at power-on.
    preset
        True: counters read zero at q = 0 (as after calibration). False: each counter reads
        ``power_on_words[j]`` at the start angle (homing runs).
    power_on_words
        Counter words at power-on, 0 … 2**bits − 1 (only with ``preset=False``).
    link
        Injected link faults; ``None``: a healthy card.

    The brake enable starts false (brakes on); ARMED STATUS starts false; the held DAC words 0.
    """

    __slots__ = (
        "_arm_line",
        "_armed",
        "_base",
        "_count",
        "_cpr",
        "_dac",
        "_delivered",
        "_enabled",
        "_fault",
        "_fresh",
        "_index_n",
        "_link",
        "_missed",
        "_modulus",
        "_offset",
        "_period",
        "_pot_slope",
        "_pot_zero",
        "_spec",
        "_stale",
        "_stamp",
        "_step_open",
        "_taken",
        "_tripped",
        "_watchdog",
        "_watched",
        "_word",
        "_word_max",
        "_word_min",
        "_zero",
    )

    def __init__(
        self,
        spec: BoardSpec,
        q_start: Sequence[float],
        *,
        preset: bool,
        power_on_words: Sequence[int] = (0, 0, 0),
        link: LinkFaults | None = None,
    ) -> None:
        q0 = _angles(q_start, "start angle")
        if len(power_on_words) != JOINTS:
            raise BoardInputError(f"power_on_words {list(power_on_words)!r} needs 3 words")
        joints = spec.joints
        self._modulus = [c.encoder.modulus for c in joints]
        for j, w in enumerate(power_on_words):
            if isinstance(w, bool) or not isinstance(w, int) or not 0 <= w < self._modulus[j]:
                raise BoardInputError(
                    f"power-on word of joint {j + 1} {w!r} is not in 0..{self._modulus[j] - 1}"
                )
        if preset and any(power_on_words):
            raise BoardInputError(
                f"power_on_words {list(power_on_words)!r} given with preset=True "
                "(preset counters read 0 at q = 0)"
            )
        self._spec = spec
        self._cpr = [c.encoder.counts_per_rad for c in joints]
        self._period = [c.index_period_rad for c in joints]
        self._offset = [c.index_offset_rad for c in joints]
        self._pot_zero = [
            c.pot_volts_at_zero + e for c, e in zip(joints, spec.pot_error_volts, strict=True)
        ]
        self._pot_slope = [c.pot_volts_per_rad for c in joints]
        self._dac = spec.dac
        self._word_min = spec.dac.word_min
        self._word_max = spec.dac.word_max
        self._watchdog = spec.watchdog_periods

        self._zero = [0.0, 0.0, 0.0] if preset else list(q0)
        self._base = [0, 0, 0] if preset else list(power_on_words)
        self._index_n = [_floor((q0[j] - self._offset[j]) / self._period[j]) for j in range(JOINTS)]
        self._count = [
            _floor((q0[j] - self._zero[j]) * self._cpr[j] + 0.5) + self._base[j]
            for j in range(JOINTS)
        ]
        self._armed = [False, False, False]
        self._arm_line = [False, False, False]
        self._word = [0, 0, 0]
        self._fresh = [False, False, False]
        self._missed = [0, 0, 0]
        self._watched = [False, False, False]
        self._stale = [0, 0, 0]
        self._stamp: int | None = None
        self._step_open = False
        self._enabled = False
        self._tripped = False
        self._fault = ""
        self._link = Link(link) if link is not None and link.active else None
        self._delivered: tuple[bool, ...] = (True, True, True)
        self._taken: tuple[bool, ...] = (True, True, True)

    # --- the step -----------------------------------------------------------------------------

    def sense(
        self, stamp_ns: int, q: Sequence[float]
    ) -> tuple[SensorWords, SensorWords, SensorWords]:
        """Start step ``stamp_ns`` (ns, > the previous) at joint angles ``q`` (rad).

        Returns each joint's counter word, pot word, index flag, ARMED STATUS and brake line:

        * counter: ``floor((q − q_zero)·S·N/(2π) + ½) + base`` mod 2**bits (the codec's rule,
          :func:`puma_msgs_py.codecs.encoder.joint_angle_to_count`); ``preset=True``: q_zero =
          0, base = 0; ``preset=False``: q_zero = the start angle, base = the power-on word;
        * index flag: the index number floor((q − offset)/(2π/N)) differs from the previous
          sample's (a pulse crossed and crossed back within one sample goes unseen); when the
          reset circuit is armed, the first index crossed in the direction of motion sets
          q_zero to its angle and base to 0, and disarms the circuit;
        * pot: the ADC word of v0 + k·q plus the pot's error (unknown to the DSP) and any
          injected noise (clamped to the ADC's range);
        * a sample lost on its link (injected) is still sensed, but not :attr:`delivered`.

        Raises :class:`BoardInputError` (state unchanged) for a non-finite angle or a stamp
        that does not increase.
        """
        if len(q) != JOINTS:
            raise BoardInputError(f"sense got {len(q)} joint angles, expected 3")
        q1, q2, q3 = q
        try:
            finite = _isfinite(q1) and _isfinite(q2) and _isfinite(q3)
        except TypeError:
            finite = False
        if not finite:
            _angles(q, "joint angle")  # raises, naming the joint
        if type(stamp_ns) is not int:
            raise BoardInputError(f"stamp {stamp_ns!r} ns is not an integer")
        if self._stamp is not None and stamp_ns <= self._stamp:
            raise BoardInputError(
                f"stamp {stamp_ns} ns does not follow the previous step's {self._stamp} ns"
            )
        self._stamp = stamp_ns
        self._step_open = True
        self._fresh[0] = self._fresh[1] = self._fresh[2] = False
        line = self._enabled and not self._tripped
        adc = self._spec.adc
        noise: tuple[int, ...] = (0, 0, 0)
        if self._link is not None:
            self._delivered, self._taken, noise = self._link.step()
        out = []
        for j, qj in enumerate((float(q1), float(q2), float(q3))):
            offset = self._offset[j]
            period = self._period[j]
            n = _floor((qj - offset) / period)
            n_prev = self._index_n[j]
            crossed = n != n_prev
            if crossed:
                if self._armed[j]:
                    # The first index in the direction of motion: n_prev + 1 going up, n_prev
                    # going down; the counter is zero there from now on.
                    k = n_prev + 1 if n > n_prev else n_prev
                    self._zero[j] = offset + k * period
                    self._base[j] = 0
                    self._armed[j] = False
                self._index_n[j] = n
            count = _floor((qj - self._zero[j]) * self._cpr[j] + 0.5) + self._base[j]
            self._count[j] = count
            pot = volts_to_adc_word(self._pot_zero[j] + self._pot_slope[j] * qj, adc)
            if noise[j]:
                pot = min(max(pot + noise[j], 0), adc.word_max)
            out.append(
                SensorWords(stamp_ns, count % self._modulus[j], pot, crossed, self._armed[j], line)
            )
        return out[0], out[1], out[2]

    def command(self, joint: int, words: CommandWords) -> None:
        """Take DSP ``joint``'s output (joint 1, 2 or 3) for the current step.

        Fresh (stamped with the current step, before :meth:`actuate`): the DAC word is taken
        and a 0 → 1 edge of ``arm_reset`` arms the reset circuit. Otherwise the word is counted
        in :attr:`stale_commands` and ignored (ARM RESET included); a reply lost on its link
        (injected) is dropped as if it had never come. Raises :class:`BoardInputError` for a
        joint other than 1-3 or a DAC word outside −2048 … 2047.
        """
        if type(joint) is not int or not 1 <= joint <= JOINTS:
            raise BoardInputError(f"joint {joint!r} is not one of 1, 2, 3")
        j = joint - 1
        if words.stamp_ns != self._stamp or not self._step_open:
            self._stale[j] += 1
            return
        if not self._taken[j]:
            return  # lost on the way (an injected fault): the watchdog will miss it
        word = words.dac_word
        if type(word) is not int or not self._word_min <= word <= self._word_max:
            raise BoardInputError(
                f"DAC word of joint {joint} {word!r} is not an integer in "
                f"{self._word_min}..{self._word_max}"
            )
        self._word[j] = word
        self._fresh[j] = True
        self._watched[j] = True
        arm = bool(words.arm_reset)
        if arm and not self._arm_line[j]:
            self._armed[j] = True
        self._arm_line[j] = arm

    def actuate(self) -> BoardOutput:
        """End the step: drive the DACs, run the watchdog, set the brake line.

        A joint's watchdog is armed by its first fresh word (a DSP still starting up is not
        silent; its DAC reads 0). A watched joint with no fresh word holds its last one; after
        ``watchdog_periods`` consecutive misses its output is 0 V (until a fresh word comes)
        and the watchdog trips: the BRAKE RELEASE ENABLE line (``enabled and not tripped``)
        drops and stays down until the enable is toggled off and on while no joint is still
        over the limit.

        Raises :class:`BoardInputError` if no step is open (before the first :meth:`sense`, or
        a second call for the same step).
        """
        if not self._step_open or self._stamp is None:
            raise BoardInputError(
                f"actuate() without a new sense() step (last stamp {self._stamp!r} ns)"
            )
        self._step_open = False
        limit = self._watchdog
        over = False
        words = [0, 0, 0]
        for j in range(JOINTS):
            if self._fresh[j]:
                self._missed[j] = 0
                words[j] = self._word[j]
            elif self._watched[j]:
                missed = self._missed[j] + 1
                self._missed[j] = missed
                if missed >= limit:
                    over = True
                else:
                    words[j] = self._word[j]
        if over:
            self._tripped = True
            self._fault = self._fault_sentence()
        dac = self._dac
        w1, w2, w3 = words
        return BoardOutput(
            self._stamp,
            (dac_word_to_volts(w1, dac), dac_word_to_volts(w2, dac), dac_word_to_volts(w3, dac)),
            (w1, w2, w3),
            self._enabled and not self._tripped,
            (self._missed[0], self._missed[1], self._missed[2]),
            self._tripped,
            self._fault,
        )

    def _fault_sentence(self) -> str:
        late = [
            f"joint {j + 1} missed {m} consecutive command periods"
            for j, m in enumerate(self._missed)
            if m >= self._watchdog
        ]
        outputs = "its output is" if len(late) == 1 else "their outputs are"
        return (
            f"Watchdog tripped: {' and '.join(late)} "
            f"(limit {self._watchdog}), so {outputs} 0 V and the brakes are applied."
        )

    # --- the operator ------------------------------------------------------------------------

    def set_brake_enable(self, enabled: bool) -> None:
        """The upper level's BRAKE RELEASE request; the line is ``enabled and not tripped``.

        A false → true edge clears a tripped watchdog, unless a joint is still over the limit.
        """
        enabled = bool(enabled)
        rising = enabled and not self._enabled
        if rising and self._tripped and max(self._missed) < self._watchdog:
            self._tripped = False
            self._fault = ""
        self._enabled = enabled

    # --- diagnostics -------------------------------------------------------------------------

    @property
    def delivered(self) -> tuple[bool, ...]:
        """Per joint: whether this step's sample reaches its DSP (False: lost, injected)."""
        return self._delivered

    @property
    def spec(self) -> BoardSpec:
        """The card's description."""
        return self._spec

    @property
    def stamp_ns(self) -> int | None:
        """The current step's stamp (ns), ``None`` before the first :meth:`sense`."""
        return self._stamp

    @property
    def brake_release(self) -> bool:
        """The BRAKE RELEASE ENABLE line now (true = brakes released)."""
        return self._enabled and not self._tripped

    @property
    def brake_enable(self) -> bool:
        """The last :meth:`set_brake_enable` request."""
        return self._enabled

    @property
    def tripped(self) -> bool:
        """The watchdog latch."""
        return self._tripped

    @property
    def fault(self) -> str:
        """The empty string, or the sentence describing why the watchdog tripped."""
        return self._fault

    @property
    def armed(self) -> tuple[bool, bool, bool]:
        """ARMED STATUS per joint."""
        return self._armed[0], self._armed[1], self._armed[2]

    @property
    def counts(self) -> tuple[int, int, int]:
        """Unwrapped counter value per joint at the last :meth:`sense` (or power-on)."""
        return self._count[0], self._count[1], self._count[2]

    @property
    def watched(self) -> tuple[bool, bool, bool]:
        """Per joint: its watchdog is armed (a fresh word has come at least once)."""
        return self._watched[0], self._watched[1], self._watched[2]

    @property
    def missed(self) -> tuple[int, int, int]:
        """Consecutive periods without a fresh command, per joint."""
        return self._missed[0], self._missed[1], self._missed[2]

    @property
    def silent(self) -> tuple[bool, bool, bool]:
        """Per joint: its watchdog limit is reached (0 V until a fresh word comes)."""
        limit = self._watchdog
        return tuple(m >= limit for m in self._missed)  # type: ignore[return-value]

    @property
    def stale_commands(self) -> tuple[int, int, int]:
        """Command words ignored as stale (wrong stamp, or after :meth:`actuate`), per joint."""
        return self._stale[0], self._stale[1], self._stale[2]


__all__ = ["Board", "BoardOutput"]
