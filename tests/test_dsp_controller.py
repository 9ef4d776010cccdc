"""One DSP's loop in hardware words (puma_dsp.controller), stepped with made-up words and time."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import numpy as np
import pytest

from puma_description.board import load_board_spec
from puma_description.parameters import load_parameters
from puma_dsp.build import joint_controller, joint_range
from puma_dsp.controller import Approach, JointController, preset_count
from puma_dsp.laws import ControlLaw, Reference, make_law
from puma_dsp.setpoints import JointTable
from puma_msgs_py.codecs.dac_adc import dac_word_to_volts, volts_to_dac_word
from puma_msgs_py.codecs.encoder import joint_angle_to_count
from puma_msgs_py.codecs.messages import CommandWords, SensorWords

SPEC = load_board_spec()
PARAMS = load_parameters()
H_NS = 5_000_000  # 200 Hz
MS = 1_000_000  # ns per ms
POT_MID = 2048  # any pot word: preset counters never read the pot


def words(stamp_ns: int, word: int, brake_release: bool = True) -> SensorWords:
    """A sensor sample with counter ``word``, no index pulse, circuit disarmed."""
    return SensorWords(stamp_ns, word, POT_MID, False, False, brake_release)


def pd_controller(kp: float, joint: int = 1) -> JointController:
    """Joint ``joint`` with preset counters and PD kd = 0: b0 = (kp·h + 0)/h = kp, b1 = 0,
    so u = kp·e exactly up to rounding."""
    return joint_controller(joint, "pd", gains={"kp": kp, "kd": 0.0})


class ScriptedLaw:
    """A :class:`ControlLaw` whose k-th step returns ``outputs[k]``; counts its resets."""

    def __init__(self, outputs: Sequence[float]) -> None:
        self._outputs = list(outputs)
        self.steps = 0
        self.resets = 0

    @property
    def name(self) -> str:
        """``"scripted"``."""
        return "scripted"

    @property
    def h(self) -> float:
        """5 ms."""
        return 0.005

    def reset(self) -> None:
        """Count the reset."""
        self.resets += 1

    def step(self, measurement: float, reference: Reference) -> float:
        """The next scripted output (V)."""
        u = self._outputs[self.steps]
        self.steps += 1
        return u


def scripted_controller(outputs: Sequence[float], joint: int = 1) -> JointController:
    law: ControlLaw = ScriptedLaw(outputs)
    spec = SPEC.joints[joint - 1]
    return JointController(law, spec, SPEC.dac, SPEC.adc, joint_range(PARAMS, joint))


def test_the_scripted_law_satisfies_the_control_law_protocol() -> None:
    # ControlLaw is runtime_checkable: name, h, reset and step are all there.
    assert isinstance(ScriptedLaw([0.0]), ControlLaw)


# --- preset counters ------------------------------------------------------------------------


def test_preset_count_of_joint_2_at_minus_3_rad_is_negative() -> None:
    # Joint 2: counts/rad = 800·107.815/(2π) = 13727.43; −3.0 rad → floor(−41182.30 + ½) =
    # −41182, word −41182 mod 65536 = 24354. The window is centred on the range's middle,
    # floor(½(−53907.5 + 10781.5)) − 32768 = −54331 … 11204, which holds −41182, not 24354.
    cpr = SPEC.joints[1].encoder.counts_per_rad
    assert preset_count(24354, cpr, joint_range(PARAMS, 2)) == -41182


def angles_across_the_ranges() -> list[tuple[int, float]]:
    cases = []
    for joint in (1, 2, 3):
        lower, upper = joint_range(PARAMS, joint)
        for q in (lower, lower + 0.01, -3.0, -0.5, -1e-5, 0.0, 1e-5, 0.7, upper - 0.01, upper):
            if lower <= q <= upper:
                cases.append((joint, q))
    return cases


@pytest.mark.parametrize(("joint", "q"), angles_across_the_ranges())
def test_preset_count_recovers_the_count_from_its_word_across_the_range(
    joint: int, q: float
) -> None:
    # The counter shows count mod 65536; every joint's range is < 65536 counts (joint 2:
    # 64689), so the window of 65536 counts centred on the range holds exactly one count ≡ word,
    # the true one (the codec's floor(q·S·N/2π + ½)), on both sides of the wrap.
    encoder = SPEC.joints[joint - 1].encoder
    count = joint_angle_to_count(q, encoder)
    word = count % encoder.modulus
    assert preset_count(word, encoder.counts_per_rad, joint_range(PARAMS, joint)) == count


@pytest.mark.parametrize(
    ("joint", "counts"),
    [
        (1, (3, 1, 0, -1, -3, -2, 0, 2)),  # crosses word 0 ↔ 65535 both ways
        (2, (-41182, -41100, -40000, -39990)),  # negative counts from the first sample
        (2, (2, 0, -1, -200, 5)),
        (3, (33000, 33500, 33566, 33400)),  # near the upper end (window ends at 46193)
    ],
)
def test_preset_angle_is_count_times_rad_per_count_exactly(
    joint: int, counts: tuple[int, ...]
) -> None:
    # The first word is placed by preset_count, the rest unwrapped against the last count;
    # the angle is count·rad_per_count, the same float product (== with no tolerance).
    controller = pd_controller(10.0, joint)
    rpc = SPEC.joints[joint - 1].encoder.rad_per_count
    for k, count in enumerate(counts):
        controller.step(k * H_NS, words(k * H_NS, count % 65536))
        assert controller.angle == count * rpc


def test_without_homing_the_controller_is_homed_and_never_arms_the_reset() -> None:
    controller = pd_controller(10.0)
    command = controller.step(0, words(0, 0))
    assert controller.homed
    assert command.arm_reset is False


def test_the_command_echoes_the_samples_stamp_not_the_dsp_clock() -> None:
    # The board refuses a reply whose stamp is not the step's; the DSP clock (now_ns) may
    # differ from the board's stamp, the reply must carry the latter.
    controller = pd_controller(10.0)
    command = controller.step(123_456_789, words(5 * H_NS, 0))
    assert command == CommandWords(5 * H_NS, 0, False)


# --- the reference -------------------------------------------------------------------------

# A three-sample move from t = 20 ms, h = 5 ms: rows at 20, 25, 30 ms.
TABLE = JointTable(
    start_ns=20 * MS,
    period_ns=H_NS,
    q=(0.1, 0.2, 0.4),
    qd=(1.0, 2.0, 3.0),
    qdd=(10.0, 20.0, 30.0),
)


@pytest.mark.parametrize(
    ("now_ms", "expected"),
    [
        (0, Reference(0.1)),  # before the move: its first point, at rest
        (15, Reference(0.1)),
        (20, Reference(0.1, 1.0, 10.0)),  # row 0 at 20 + 0·5 ms
        (25, Reference(0.2, 2.0, 20.0)),  # row 1 at 20 + 1·5 ms
        (30, Reference(0.4, 3.0, 30.0)),  # row 2 at 20 + 2·5 ms
        (35, Reference(0.4)),  # after the move: its last point, at rest
        (500, Reference(0.4)),
    ],
)
def test_the_reference_holds_first_follows_rows_then_holds_last(
    now_ms: int, expected: Reference
) -> None:
    # Angle 0 (counter word 0) throughout, so e = q_ref and u = kp·q_ref with kp = 10 V/rad.
    controller = pd_controller(10.0)
    controller.set_table(TABLE)
    command = controller.step(now_ms * MS, words(now_ms * MS, 0))
    assert controller.reference == expected
    np.testing.assert_allclose(controller.volts, 10.0 * expected.q, rtol=1e-12)
    # u = 10·0.1 = 1 V → 1/0.01953125 = 51.2 → 51; 2 V → 102.4 → 102; 4 V → 204.8 → 205.
    assert command.dac_word == {0.1: 51, 0.2: 102, 0.4: 205}[expected.q]


def test_without_a_table_the_first_samples_angle_is_held() -> None:
    # First sample at count 3000: hold 3000·rpc; later at count 2000 the error is 1000 counts.
    controller = pd_controller(10.0)
    rpc = SPEC.joints[0].encoder.rad_per_count
    controller.step(0, words(0, 3000))
    controller.step(H_NS, words(H_NS, 2000))
    assert controller.reference == Reference(3000 * rpc)
    np.testing.assert_allclose(controller.volts, 10.0 * 1000 * rpc, rtol=1e-12)


def test_a_new_table_preempts_the_previous_one() -> None:
    controller = pd_controller(10.0)
    controller.set_table(TABLE)
    other = JointTable(0, H_NS, (-0.3,), (0.0,), (0.0,))
    controller.set_table(other)
    assert controller.table is other
    controller.step(0, words(0, 0))
    assert controller.reference == Reference(-0.3)


# --- brakes ----------------------------------------------------------------------------------


def test_applied_brakes_give_dac_word_0_and_reset_the_law() -> None:
    law = ScriptedLaw([5.0, 5.0])
    controller = JointController(
        law, SPEC.joints[0], SPEC.dac, SPEC.adc, joint_range(PARAMS, 1)
    )
    assert controller.step(0, words(0, 0)).dac_word == 256  # 5 V / 19.53125 mV = 256
    braked = controller.step(H_NS, words(H_NS, 0, brake_release=False))
    assert braked.dac_word == 0
    assert controller.volts == 0.0
    assert law.resets == 1
    assert law.steps == 1  # the law is not stepped while braked


def test_a_pids_integral_does_not_carry_over_a_brake() -> None:
    # Joint 1 PID presets (Kg 800 V/rad, Ti 0.225 s, Td 0.05625 s) with a constant error of
    # one count, e = rpc = 1.0035e-4 rad (reference 1·rpc, counter word 0), small enough that
    # nothing clamps. Ten released samples build up u(k−1), e(k−1), e(k−2); one braked sample
    # resets them, so the next released sample gives what a fresh law gives on its first step,
    # q0·e = 800·(1 + 11.25)·1.0035e-4 = 0.983 V, not what the law would give had it kept its
    # state (u(k−1) + (q0 + q1 + q2)·e, the integral having grown by Kg·h/Ti·e per sample).
    rpc = SPEC.joints[0].encoder.rad_per_count
    table = JointTable(0, H_NS, (1.0 * rpc,), (0.0,), (0.0,))  # 1 count above the angle
    controller = joint_controller(1, "pid")
    controller.set_table(table)
    kept = make_law("pid", 1)
    for k in range(10):
        controller.step(k * H_NS, words(k * H_NS, 0))
        kept.step(0.0, Reference(rpc))
    controller.step(10 * H_NS, words(10 * H_NS, 0, brake_release=False))
    controller.step(11 * H_NS, words(11 * H_NS, 0))
    fresh = make_law("pid", 1).step(0.0, Reference(rpc))
    assert controller.volts == fresh
    assert controller.volts != kept.step(0.0, Reference(rpc))


# --- non-finite law outputs ------------------------------------------------------------------


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_law_output_holds_the_previous_word_and_is_reported(bad: float) -> None:
    # 1 V → word 51 (51.2 rounded); then the bad output: the DAC keeps 51; then 2 V → 102.
    controller = scripted_controller([1.0, bad, 2.0])
    assert controller.step(0, words(0, 0)).dac_word == 51
    assert controller.faults == 0
    assert controller.fault == ""
    held = controller.step(2 * H_NS, words(2 * H_NS, 0))
    assert held.dac_word == 51
    assert controller.faults == 1
    assert re.fullmatch(
        rf"law scripted gave {re.escape(repr(bad))} V at t = 0\.010 s \(angle 0\.0 rad\); "
        r"holding DAC word 51",
        controller.fault,
    )
    assert controller.step(3 * H_NS, words(3 * H_NS, 0)).dac_word == 102
    assert controller.faults == 1  # the count of bad samples, not of samples since


def test_step_ideal_returns_continuous_volts() -> None:
    # kp = 10, hold 0 rad, angle −0.0123 rad: u = 10·0.0123 = 0.123 V, which is not on the DAC
    # grid (0.123/0.01953125 = 6.30 words, word 6 would give 0.1171875 V).
    controller = pd_controller(10.0)
    assert controller.step_ideal(0, 0.0) == 0.0
    volts = controller.step_ideal(H_NS, -0.0123)
    np.testing.assert_allclose(volts, 0.123, rtol=1e-12)
    assert volts != dac_word_to_volts(volts_to_dac_word(volts, SPEC.dac), SPEC.dac)
    assert controller.angle == -0.0123


def test_step_ideal_gives_0_volts_for_a_non_finite_output_and_reports_it() -> None:
    controller = scripted_controller([0.5, math.nan])
    assert controller.step_ideal(0, 0.0) == 0.5
    assert controller.step_ideal(H_NS, 0.0) == 0.0
    assert controller.faults == 1
    assert controller.fault == "law scripted gave nan V at t = 0.005 s"


# --- the approach quintic --------------------------------------------------------------------

APPROACH = Approach(q_from=-0.4, q_to=0.6, start_ns=1_000 * MS, duration_s=2.0)


def test_the_approach_starts_and_ends_at_rest_on_its_endpoints() -> None:
    # s(0) = 0, s(1) = 1; s'(τ) = 30τ²(1−τ)², s''(τ) = 60τ(1−τ)(1−2τ) vanish at τ = 0 and 1.
    assert APPROACH.end_ns == 3_000 * MS
    assert APPROACH.at(APPROACH.start_ns) == Reference(-0.4, 0.0, 0.0)
    np.testing.assert_allclose(APPROACH.at(APPROACH.end_ns)[:3], (0.6, 0.0, 0.0), atol=1e-15)
    # Outside [start, end] the endpoints are held.
    assert APPROACH.at(0) == Reference(-0.4, 0.0, 0.0)
    np.testing.assert_allclose(APPROACH.at(10_000 * MS)[:3], (0.6, 0.0, 0.0), atol=1e-15)


def test_the_approach_is_the_minimum_jerk_blend_at_its_midpoint() -> None:
    # τ = ½: s = 1/8·(10 − 7.5 + 1.5) = ½; s' = 30/16 = 1.875 → 1 rad·1.875/2 s = 0.9375 rad/s;
    # s'' = 0 by symmetry.
    reference = APPROACH.at(2_000 * MS)
    np.testing.assert_allclose(reference[:3], (0.1, 0.9375, 0.0), atol=1e-12)


def test_a_positive_approach_is_monotone() -> None:
    times = np.linspace(APPROACH.start_ns, APPROACH.end_ns, 2001).round().astype(np.int64)
    q = np.array([APPROACH.at(int(t)).q for t in times])
    assert np.all(np.diff(q) >= 0.0)
    assert q[0] == -0.4
    assert q[-1] == pytest.approx(0.6, abs=1e-15)


def test_the_approachs_velocity_and_acceleration_are_its_derivatives() -> None:
    # Central differences over ±δ, δ = 0.1 ms: truncation δ²/6·max|q'''| with
    # q''' = 60·Δq/T³·(1 − 6τ + 6τ²) ≤ 7.5 rad/s³ gives ≤ 1.3e-8; rounding ~1e-16/δ = 1e-12.
    delta_ns = 100_000
    delta = delta_ns * 1e-9
    for t in np.linspace(APPROACH.start_ns + delta_ns, APPROACH.end_ns - delta_ns, 97):
        now = round(float(t))
        before, here, after = (APPROACH.at(now + d) for d in (-delta_ns, 0, delta_ns))
        assert here.qd == pytest.approx((after.q - before.q) / (2 * delta), abs=1e-6)
        assert here.qdd == pytest.approx((after.qd - before.qd) / (2 * delta), abs=1e-6)
