"""Startup homing (thesis §8.2) closed around the emulated card and the plant model.

Each run is the offline loop of :func:`puma_bringup.offline.run_offline` (plant → board →
three DSPs → board → plant) re-written here so the test can see what the offline record does
not hold: each sample's raw counter words and the controllers' angles, references and homed
flags.
The arm starts at rest at an arbitrary angle with arbitrary power-on counter words.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pytest

from puma_bringup.offline import StepTrace, run_offline
from puma_bringup.options import RunOptions
from puma_description.board import load_board_spec
from puma_description.parameters import load_parameters
from puma_dsp.build import joint_controller, joint_range
from puma_dsp.homing import Homing, HomingPhase, HomingSettings
from puma_msgs_py.codecs.dac_adc import volts_to_adc_word
from puma_msgs_py.codecs.messages import SensorWords
from puma_msgs_py.faults import FaultKind
from puma_sim.board import Board

SPEC = load_board_spec()
CAL = SPEC.joints
PARAMS = load_parameters()
RANGES = tuple(joint_range(PARAMS, j) for j in (1, 2, 3))
MIDS = tuple(0.5 * (lower + upper) for lower, upper in RANGES)  # 0, −π/2, π/2 rad
H_NS = 5_000_000
DEFAULT_SETTINGS = HomingSettings()  # 1 rev/s, budget 2 s, approach 2 s

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
Start = tuple[float, float, float]
Words = tuple[int, int, int]


@dataclass(frozen=True)
class HomingRun:
    """Every sample k of a homing run, shape (K, 3): truth, raw words and what the DSPs saw."""

    q: FloatArray  #: true joint angles (rad)
    words: IntArray  #: the board's counter words
    angle: FloatArray  #: each controller's angle (rad)
    reference: FloatArray  #: each controller's reference position (rad)
    homed: BoolArray  #: each controller's homed flag after the sample
    faults: tuple[tuple[str, str, str], ...]  #: each controller's fault after the sample

    def found_at(self, j: int) -> int:
        """First sample at which joint ``j`` (0-based) is homed."""
        return int(np.argmax(self.homed[:, j]))


@functools.cache
def homing_run(
    start: Start, power_on_words: Words, settings: HomingSettings = DEFAULT_SETTINGS
) -> HomingRun:
    """A whole homing run offline, with the DSPs' angle, reference and homed flag per sample."""
    options = RunOptions(
        homing=True, homing_settings=settings, start_q=start, power_on_words=power_on_words
    )
    raw: list[list[int]] = []
    angle: list[list[float]] = []
    reference: list[list[float]] = []
    homed: list[list[bool]] = []
    faults: list[tuple[str, str, str]] = []

    def observe(trace: StepTrace) -> None:
        raw.append([w.encoder_count for w in trace.sensors])
        angle.append([c.angle for c in trace.controllers])
        reference.append([c.reference.q for c in trace.controllers])
        homed.append([c.homed for c in trace.controllers])
        c1, c2, c3 = trace.controllers
        faults.append((c1.fault, c2.fault, c3.fault))

    record = run_offline(options, observe)
    return HomingRun(
        record.q, np.array(raw, dtype=np.int64), np.array(angle), np.array(reference),
        np.array(homed, dtype=np.bool_), tuple(faults),
    )


def on_index(n1: int, n2: int, n3: int) -> Start:
    return CAL[0].index_angle(n1), CAL[1].index_angle(n2), CAL[2].index_angle(n3)


# Ranges: joint 1 ±2.7925, joint 2 −3.9270..0.7854, joint 3 −0.7854..3.9270 rad. Index pulses
# every 2π/N = 0.10035, 0.05828, 0.11699 rad from 0.03011, 0.03205, 0.09359 rad.
STARTS: dict[str, tuple[Start, Words]] = {
    "inside the ranges": ((0.5, -1.0, 0.3), (12345, 40000, 777)),
    "near the lower ends": ((-2.78, -3.91, -0.775), (65000, 3, 30000)),
    "near the upper ends": ((2.78, 0.775, 3.91), (1, 65534, 50000)),
    # 0.03011 + 10·0.10035 = 1.0336, 0.03205 − 20·0.05828 = −1.1335, 0.09359 + 15·0.11699 =
    # 1.8485 rad: each start exactly on an index angle (the board's own formula offset + n·2π/N).
    "on index angles": (on_index(10, -20, 15), (100, 200, 300)),
    # Above mid-range (0, −π/2, π/2) the search goes down from word 0: 0 → 65535.
    "word 0 searching down": ((0.5, -1.0, 2.0), (0, 0, 0)),
    # Below mid-range the search goes up from word 65535: 65535 → 0.
    "word 65535 searching up": ((-0.5, -2.5, 1.0), (65535, 65535, 65535)),
}
WRAPPING = ("word 0 searching down", "word 65535 searching up")


@pytest.mark.parametrize("name", STARTS)
def test_homing_finds_the_true_angle_to_half_a_count(name: str) -> None:
    # After the index reset the counter is 0 at the index angle offset + n·2π/N, and the DSP
    # takes n from the pot (error ≤ 0.0126 rad < half a motor revolution ≥ 0.029 rad), so
    # angle = index + count·rpc with count = floor((q − index)/rpc + ½): |angle − q| ≤ ½·rpc
    # (+1e-12 rad for rounding in q − index), at every sample from the reset on, the approach
    # and the move included.
    start, power_on = STARTS[name]
    run = homing_run(start, power_on)
    for j in range(3):
        k = run.found_at(j)
        assert run.homed[k:, j].all()
        rpc = CAL[j].encoder.rad_per_count
        error = np.abs(run.angle[k:, j] - run.q[k:, j])
        assert error.max() <= 0.5 * rpc + 1e-12, f"joint {j + 1}"
        assert run.faults[-1][j] == ""


@pytest.mark.parametrize("name", STARTS)
def test_before_the_index_the_angle_is_the_pots_and_off_by_its_error(name: str) -> None:
    # Until the reset the DSP's angle is the pot's reading at power-on plus the counts since:
    # its error is the pot error e/k (0.0124, −0.0126, 0.0084 rad) ± half an ADC LSB/k ± one
    # count. That is many counts (> 10), so the half-count agreement above is homing's doing.
    start, power_on = STARTS[name]
    run = homing_run(start, power_on)
    for j in range(3):
        k = run.found_at(j)
        assert k >= 1  # the first sample is never homed: the card is armed by its reply
        slope = CAL[j].pot_volts_per_rad
        pot_error = SPEC.pot_error_volts[j] / slope
        bound = 0.5 * SPEC.adc.lsb_volts / abs(slope) + CAL[j].encoder.rad_per_count
        error = run.angle[:k, j] - run.q[:k, j]
        np.testing.assert_allclose(error, pot_error, atol=bound)
        assert np.abs(error).min() > 10 * CAL[j].encoder.rad_per_count


@pytest.mark.parametrize("name", WRAPPING)
def test_homing_across_a_counter_wrap(name: str) -> None:
    # The raw words cross 0 ↔ 65535 before the reset (a step of more than half the modulus
    # between two samples), and the coarse angle stays within the pot's error (the test
    # above), so the wrap was unwrapped; homing then still lands within half a count.
    start, power_on = STARTS[name]
    run = homing_run(start, power_on)
    for j in range(3):
        k = run.found_at(j)
        jumps = np.abs(np.diff(run.words[:k, j]))
        assert jumps.max() > 32768, f"joint {j + 1} did not wrap before its index"
        rpc = CAL[j].encoder.rad_per_count
        assert np.abs(run.angle[k:, j] - run.q[k:, j]).max() <= 0.5 * rpc + 1e-12


@pytest.mark.parametrize(
    ("name", "direction"),
    [("near the lower ends", 1.0), ("near the upper ends", -1.0)],
)
def test_the_search_moves_towards_mid_range(name: str, direction: float) -> None:
    # Near a lower limit the joint must search upwards, near an upper one downwards (towards
    # mid-range, away from the hard stop): the search reference has ramped that way by the
    # sample before the reset, and at the index the joint has moved that way.
    start, power_on = STARTS[name]
    run = homing_run(start, power_on)
    for j in range(3):
        k = run.found_at(j)
        assert k >= 3  # arming at 0, search from 1: at least one ramp step before k − 1
        ramped = run.reference[k - 1, j] - run.reference[0, j]
        moved = run.q[k, j] - start[j]
        assert math.copysign(1.0, ramped) == direction, f"joint {j + 1}"
        assert math.copysign(1.0, moved) == direction, f"joint {j + 1}"


def pot_words(stamp_ns: int, joint: int, q: float, armed: bool) -> SensorWords:
    """A made-up sample of ``joint`` at angle ``q``: exact pot word, counter 0."""
    cal = CAL[joint - 1]
    pot = volts_to_adc_word(cal.pot_volts(q), SPEC.adc)
    return SensorWords(stamp_ns, 0, pot, False, armed, True)


def phase_of(homing: Homing) -> HomingPhase:
    """The phase, read through a call (mypy would keep a narrowed attribute across updates)."""
    return homing.phase


@pytest.mark.parametrize("joint", [1, 2, 3])
@pytest.mark.parametrize("side", [-1.0, 1.0])
def test_the_search_ramp_heads_for_mid_range_at_the_set_speed(joint: int, side: float) -> None:
    # Start 0.5 rad below (side −1) or above (+1) mid-range; once ARMED reads true the
    # reference ramps at speed_rev_s·2π/N rad/s towards mid-range: after 0.5 s at 1 rev/s it
    # has moved −side·0.5·(2π/N) (0.0502, 0.0291, 0.0585 rad for joints 1-3).
    settings = HomingSettings(speed_rev_s=1.0)
    homing = Homing(CAL[joint - 1], SPEC.adc, RANGES[joint - 1], settings)
    q = MIDS[joint - 1] + side * 0.5
    coarse = homing.start(pot_words(0, joint, q, armed=False))
    assert phase_of(homing) is HomingPhase.ARMING
    assert homing.reference(H_NS) == coarse  # holds still while arming
    homing.update(H_NS, pot_words(H_NS, joint, q, armed=True), coarse)
    assert phase_of(homing) is HomingPhase.SEARCH
    ramp = homing.reference(H_NS + 500_000_000) - homing.reference(H_NS)
    np.testing.assert_allclose(ramp, -side * 0.5 * CAL[joint - 1].index_period_rad, rtol=1e-12)


def midway_between_indexes(n1: int, n2: int, n3: int) -> Start:
    # Half a motor revolution from the nearest index: 0.0502, 0.0291, 0.0585 rad.
    q1, q2, q3 = on_index(n1, n2, n3)
    half = [0.5 * c.index_period_rad for c in CAL]
    return q1 + half[0], q2 + half[1], q3 + half[2]


NO_INDEX = HomingSettings(speed_rev_s=1e-3, budget_s=0.1)
# At 1e-3 rev/s the search creeps 1e-3·2π/N rad/s: in the 9.1 s run (0.1 + 2 + 1 s before
# the 6 s move) 0.009 of a revolution, far short of the half revolution to the next index.


def test_no_index_within_the_budget_is_a_fault_from_the_budget_on() -> None:
    # The fault is set on the first sample at or after budget_s = 0.1 s of homing, k = 20.
    run = homing_run(midway_between_indexes(5, -10, 20), (0, 0, 0), NO_INDEX)
    assert run.faults[19] == ("", "", "")
    assert run.faults[20] == ("no index pulse found within 0.1 s of homing",) * 3
    assert not run.homed.any()


def test_run_offline_reports_a_joint_that_found_no_index() -> None:
    record = run_offline(
        RunOptions(
            homing=True,
            homing_settings=NO_INDEX,
            start_q=midway_between_indexes(5, -10, 20),
        )
    )
    assert [(f.node, f.kind, f.detail) for f in record.faults] == [
        (f"dsp{j}", FaultKind.HOMING, "no index pulse found within 0.1 s of homing")
        for j in (1, 2, 3)
    ]


def test_run_offline_homes_every_joint_without_a_fault() -> None:
    record = run_offline(RunOptions(homing=True, start_q=(0.5, -1.0, 0.3)))
    assert record.faults == ()


# --- homing's corner cases: a lost arm request, the error across the reset, the hold ---------


def test_an_index_crossed_before_the_card_was_armed_does_not_home_the_joint() -> None:
    # The DSP's first reply (ARM RESET high) does not reach the card (the card ignores a
    # missing or stale word, ARM RESET included), so the reset circuit is not armed. The
    # joint then crosses index 5 downwards: the card flags the index pulse but, not armed,
    # does not zero the counter. Expected: the DSP is not homed by that pulse (or, if it
    # claims to be, its angle is within half a count).
    q_index = CAL[0].index_angle(5)
    above, below = (q_index + 2e-3, -1.0, 1.0), (q_index - 2e-3, -1.0, 1.0)
    board = Board(SPEC, above, preset=False, power_on_words=(1000, 0, 0))
    board.set_brake_enable(True)
    controller = joint_controller(1, "pid", homing=HomingSettings())
    controller.step(0, board.sense(0, above)[0])  # the reply is lost
    board.actuate()
    sensed = board.sense(H_NS, below)[0]
    assert sensed.index_pulse and not sensed.armed
    board.command(1, controller.step(H_NS, sensed))
    board.actuate()
    error = abs(controller.angle - below[0])
    assert not controller.homed or error <= 0.5 * CAL[0].encoder.rad_per_count


SEARCH_STEP = tuple(DEFAULT_SETTINGS.speed_rev_s * c.index_period_rad * 0.005 for c in CAL)
# One sample of the 1 rev/s search ramp: 0.50, 0.29, 0.58 mrad on joints 1-3.


def test_finding_the_index_does_not_jump_the_laws_error() -> None:
    # Homing's promise: at the reset "the reference is shifted by the same correction as the
    # angle, so the law's error is continuous". Across the reset sample e = r − angle may
    # change by the ramp's step (≤ SEARCH_STEP) minus the joint's own motion in one sample
    # (≤ about the same at search speed) and a count of quantisation: bound 3·step + 2·rpc.
    start, power_on = STARTS["inside the ranges"]
    run = homing_run(start, power_on)
    error = run.reference - run.angle
    for j in range(3):
        k = run.found_at(j)
        bound = 3 * SEARCH_STEP[j] + 2 * CAL[j].encoder.rad_per_count
        assert abs(error[k, j] - error[k - 1, j]) <= bound, f"joint {j + 1}"


def test_the_joint_halts_at_its_index_until_the_approach() -> None:
    # The thesis: "the motor is then halted". From 1 rev/s (0.10, 0.058, 0.117 rad/s) the PID
    # stops the joint within a few mrad; allow half a motor revolution (0.050, 0.029,
    # 0.058 rad) from the angle at the reset, up to the approach at budget_s = 2 s (k = 400).
    start, power_on = STARTS["near the lower ends"]
    run = homing_run(start, power_on)
    for j in range(3):
        k = run.found_at(j)
        drift = np.abs(run.q[k:400, j] - run.q[k, j]).max()
        assert drift <= 0.5 * CAL[j].index_period_rad, f"joint {j + 1}"
