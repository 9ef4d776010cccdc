"""The adaptive PD and PID laws of thesis §5.2 (eq. 5.23-5.43) and their design functions."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from numpy.testing import assert_allclose

from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions
from puma_dsp.design.adaptive_pid import (
    closed_loop_polynomial,
    pid_from_estimate,
    reduced_model,
    split_poles,
)
from puma_dsp.laws import GainError, Reference, make_law
from puma_dsp.laws.adaptive_pd import (
    AdaptivePdFeedback,
    AdaptivePdLaw,
    initial_estimate,
    pd_from_estimate,
)
from puma_dsp.laws.adaptive_pid import AdaptivePidLaw
from puma_dsp.laws.model_gains import joint_model

H = 0.005  # s
JOINTS = (1, 2, 3)


class ArxPlant:
    """y(k) = −a1·y(k−1) − a0·y(k−2) + b1·u(k−1) + b0·u(k−2), at rest at 0 (eq. 5.24)."""

    def __init__(self, theta: Sequence[float]) -> None:
        self.a1, self.a0, self.b1, self.b0 = theta
        self.y1 = self.y2 = self.u1 = self.u2 = 0.0

    def output(self) -> float:
        return -self.a1 * self.y1 - self.a0 * self.y2 + self.b1 * self.u1 + self.b0 * self.u2

    def apply(self, y: float, u: float) -> None:
        self.y2, self.y1, self.u2, self.u1 = self.y1, y, self.u1, u


def square(k: int) -> float:
    """A reference that excites a 4-parameter model: two square waves (0.4 s and 0.14 s), rad."""
    return 0.05 * (1.0 if (k // 40) % 2 else -1.0) + 0.01 * (1.0 if (k // 14) % 2 else -1.0)


def run_closed_loop(law: AdaptivePdLaw | AdaptivePidLaw, plant: ArxPlant, samples: int) -> None:
    for k in range(samples):
        y = plant.output()
        u = law.step(y, Reference(square(k)))
        plant.apply(y, u)


# -- design: eq. 5.25-5.29 ---------------------------------------------------------------------
def test_pd_from_estimate_cancels_p2_and_meets_kv() -> None:
    # θ = (−1.8, 0.8, 1e-5, 4e-5): z² − 1.8z + 0.8 = (z − 1)(z − 0.8), so p2 = 0.8 and
    # b1 + b0 = 5e-5 rad/V. With Kv = 0.2, h = 5 ms (eq. 5.28, 5.29):
    # Kp·h + Kd = Kv·h/(b1 + b0) = 0.2·0.005/5e-5 = 20, Kd = p2·20 = 16 V·s/rad,
    # Kp = (20 − 16)/0.005 = 800 V/rad.
    kp, kd = pd_from_estimate((-1.8, 0.8, 1e-5, 4e-5), 0.2, H) or (math.nan, math.nan)
    assert_allclose((kp, kd), (800.0, 16.0), rtol=1e-12)
    assert_allclose(kd / (kp * H + kd), 0.8, rtol=1e-12)  # eq. 5.26: the PD zero is p2
    assert_allclose(kd / kp, 0.8 * H / (1 - 0.8), rtol=1e-12)  # eq. 5.27
    assert_allclose(5e-5 * (kp * H + kd) / H, 0.2, rtol=1e-12)  # eq. 5.28


def test_p2_is_the_root_away_from_the_integrator_whichever_is_larger() -> None:
    # Eq. 5.25 as printed takes the larger root, which is p1 ≈ 1: (z − 1.02)(z − 0.5) and
    # (z − 0.98)(z − 0.5) must both give p2 = 0.5.
    assert_allclose(split_poles(-1.52, 0.51) or (), (1.02, 0.5), rtol=1e-12)
    assert_allclose(split_poles(-1.48, 0.49) or (), (0.98, 0.5), rtol=1e-12)


@pytest.mark.parametrize(
    "theta",
    [
        (-1.0, 0.9, 1e-5, 4e-5),  # complex poles
        (-0.7, -0.3, 1e-5, 4e-5),  # (z − 1)(z + 0.3): p2 < 0, a negative Kd
        (-2.2, 1.2, 1e-5, 4e-5),  # (z − 1)(z − 1.2): p2 unstable
        (-1.8, 0.8, 1e-5, -1e-5),  # b1 + b0 = 0: no gain
        (-1.8, 0.8, -1e-5, -4e-5),  # negative gain
        (-1.8, math.nan, 1e-5, 4e-5),
    ],
)
def test_pd_from_estimate_refuses_an_estimate_with_no_valid_design(
    theta: tuple[float, ...],
) -> None:
    assert pd_from_estimate(theta, 0.2, H) is None


def test_the_initial_estimate_is_the_zoh_model_without_its_fast_pole() -> None:
    # Joint 1: poles 1, 0.827088, 0.228218; zeros −2.574223, −0.169738; gain 9.773986e-6.
    # Velocity constant lim (z − 1)G = 9.773986e-6·3.574223·1.169738/(0.172912·0.771782)
    # = 3.0624e-4; reduced: b1·(1 + 2.574223)/(1 − 0.827088) = 3.0624e-4 → b1 = 1.4814e-5,
    # b0 = 2.574223·b1 = 3.8134e-5.
    a1, a0, b1, b0 = reduced_model(joint_model(1, H))
    assert_allclose((a1, a0), (-1.827088, 0.827088), atol=1e-6)
    assert_allclose((b1, b0), (1.4814e-5, 3.8134e-5), rtol=1e-4)
    full = joint_model(1, H)
    velocity = full.gain * np.prod([1 - z for z in full.zeros]) / np.prod(
        [1 - p for p in full.poles[1:]]
    )
    assert_allclose((b1 + b0) / (1 + a1 + 1), velocity, rtol=1e-9)  # (b1 + b0)/(1 − p2)


# -- design: eq. 5.30-5.43 ---------------------------------------------------------------------
@pytest.mark.parametrize("joint", JOINTS)
def test_pole_placement_gives_the_chosen_closed_loop_polynomial(joint: int) -> None:
    theta = initial_estimate(joint, H)
    c = closed_loop_polynomial(10.0, 1.0, H)
    s1, r0, r1, r2 = pid_from_estimate(theta, c) or (math.nan,) * 4
    a1, a0, b1, b0 = theta
    # A·S + z⁻¹·B·R in powers of z⁻¹: (1 + a1 q + a0 q²)(1 − q)(1 + s1 q) + (b1 q + b0 q²)·R
    a_s = np.polymul(np.polymul([1.0, a1, a0], [1.0, -1.0]), [1.0, s1])
    b_r = np.polymul([0.0, b1, b0], [r0, r1, r2])
    assert_allclose(np.polyadd(a_s, b_r), [1.0, *c], atol=1e-12)
    # ζ = 1, ωn = 10 rad/s: a double pole at e^(−10·0.005) = 0.951229, two at the origin.
    assert_allclose(c, (-2 * math.exp(-0.05), math.exp(-0.1), 0.0, 0.0), rtol=1e-12)


def test_pole_placement_refuses_a_model_with_no_gain() -> None:
    assert pid_from_estimate((-1.8, 0.8, 0.0, 0.0), closed_loop_polynomial(10, 1, H)) is None


# -- the laws in closed loop -------------------------------------------------------------------
def test_the_adaptive_pd_estimate_converges_to_a_linear_plant_in_closed_loop() -> None:
    # A plant unlike θ0 = (−1.827, 0.827, 1.48e-5, 3.81e-5) of joint 1: poles 1 and 0.85,
    # gain (b1 + b0) 6.5e-5 rad/V. Noise-free, it is exactly eq. 5.24, so RLS must find it.
    true = (-1.85, 0.85, 2.0e-5, 4.5e-5)
    law = make_law("adaptive_pd", 1)
    assert isinstance(law, AdaptivePdLaw)
    run_closed_loop(law, ArxPlant(true), 1600)  # 8 s
    assert_allclose(law.feedback.theta, true, rtol=1e-4)
    kp, kd = pd_from_estimate(true, 0.2, H) or (math.nan, math.nan)
    assert_allclose((law.feedback.kp, law.feedback.kd), (kp, kd), rtol=1e-3)
    assert law.fault == ""


def test_the_adaptive_pid_estimate_converges_to_a_linear_plant_in_closed_loop() -> None:
    # The PID's identifier keeps θ0's zero (−b0/b1 = −2.574223 for joint 1): a plant with that
    # zero, a pole at 0.86 and 1.5 times the gain.
    b1, b0 = initial_estimate(1, H)[2:]
    true = (-1.86, 0.86, 1.5 * b1, 1.5 * b0)
    law = make_law("adaptive_pid", 1)
    assert isinstance(law, AdaptivePidLaw)
    run_closed_loop(law, ArxPlant(true), 2400)  # 12 s
    assert_allclose(law.theta, true, rtol=1e-5)
    c = closed_loop_polynomial(10.0, 1.0, H)
    assert_allclose(law.coefficients, pid_from_estimate(true, c) or (), rtol=1e-3)


def test_the_self_tuning_pid_freezes_its_controller_after_learning() -> None:
    frozen, adaptive = make_law("adaptive_pid_frozen", 1), make_law("adaptive_pid", 1)
    assert isinstance(frozen, AdaptivePidLaw) and isinstance(adaptive, AdaptivePidLaw)
    plants = ArxPlant((-1.86, 0.86, 2e-5, 5.1e-5)), ArxPlant((-1.86, 0.86, 2e-5, 5.1e-5))
    run_closed_loop(frozen, plants[0], 201)  # learning: 1 s = 200 samples
    run_closed_loop(adaptive, plants[1], 201)
    designed, updates = frozen.coefficients, frozen.estimator.health.updates
    fresh = make_law("adaptive_pid_frozen", 1)
    assert isinstance(fresh, AdaptivePidLaw)
    assert designed != fresh.coefficients  # designed on the learned estimate, not on θ0
    first = adaptive.coefficients
    for k in range(201, 400):
        for law, plant in zip((frozen, adaptive), plants, strict=True):
            y = plant.output()
            plant.apply(y, law.step(y, Reference(square(k))))
    assert frozen.coefficients == designed
    assert frozen.estimator.health.updates == updates  # identification is off
    assert adaptive.coefficients != first


@pytest.fixture(scope="module")
def standard_peaks() -> dict[str, list[float]]:
    peaks = {}
    for law in ("pd", "adaptive_pd"):
        record = run_offline(RunOptions(law=law, sensors="ideal"))
        peaks[law] = [m.peak_error_rad for m in record.metrics()]
    return peaks


def test_the_adaptive_pd_beats_the_fixed_pd_on_the_standard_move(
    standard_peaks: dict[str, list[float]],
) -> None:
    # §5.2.1.2: 0.06/0.06/0.08 rad against the fixed PD's 0.12/0.19/0.12 (Fig 4.5, 5.5). Here
    # ≈ 0.011/0.019/0.011 against 0.086/0.30/0.072: Kv = 0.2 is 40 1/s, the fixed PD's 5.1,
    # 3.0 and 6.0 1/s.
    for fixed, adaptive in zip(standard_peaks["pd"], standard_peaks["adaptive_pd"], strict=True):
        assert adaptive < 0.5 * fixed


# -- faults ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["adaptive_pd", "adaptive_pid", "adaptive_pid_frozen"])
@pytest.mark.parametrize(
    ("measurement", "reference"),
    [
        (math.nan, Reference(0.1)),
        (0.0, Reference(math.inf)),
        (0.0, Reference(0.1, math.nan)),
        (0.0, Reference(0.1, 0.0, -math.inf)),
        (1e300, Reference(0.1)),
    ],
)
def test_an_unusable_input_gives_nan_and_leaves_the_state_unchanged(
    name: str, measurement: float, reference: Reference
) -> None:
    laws = make_law(name, 2), make_law(name, 2)
    plants = ArxPlant(initial_estimate(2, H)), ArxPlant(initial_estimate(2, H))
    outputs: list[list[float]] = [[], []]
    for k in range(300):
        for i, (law, plant) in enumerate(zip(laws, plants, strict=True)):
            if i == 1 and k == 150:
                assert math.isnan(law.step(measurement, reference))
            y = plant.output()
            u = law.step(y, Reference(square(k)))
            plant.apply(y, u)
            outputs[i].append(u)
    assert outputs[0] == outputs[1]
    estimators = [law.estimator for law in laws]  # type: ignore[attr-defined]
    assert estimators[0].theta == estimators[1].theta
    assert estimators[0].covariance == estimators[1].covariance


def test_the_feedback_refuses_an_unusable_applied_voltage() -> None:
    feedback = AdaptivePdFeedback(initial_estimate(1, H), 0.2, H)
    feedback.update(0.01, 0.0, 0.0)
    theta = feedback.theta
    assert math.isnan(feedback.update(0.01, 0.0, math.nan))
    assert feedback.theta == theta


def excite(feedback: AdaptivePdFeedback, plant: ArxPlant, samples: int) -> list[float]:
    """Drive ``plant`` open loop with a ±1 V pseudo-random sequence; return Kp per sample."""
    rng = np.random.default_rng(5)
    kps = []
    u = 0.0
    for _ in range(samples):
        y = plant.output()
        feedback.update(0.0, y, u)
        kps.append(feedback.kp)
        plant.apply(y, u)
        u = float(rng.choice((-1.0, 1.0)))
    return kps


def test_an_estimate_with_no_valid_design_keeps_the_last_good_gains() -> None:
    # A joint whose gain has the wrong sign (b1 + b0 = −5e-5): the estimate crosses b1 + b0 = 0,
    # after which pd_from_estimate has no design.
    feedback = AdaptivePdFeedback(initial_estimate(1, H), 0.2, H)
    kps = excite(feedback, ArxPlant((-1.8, 0.8, -1e-5, -4e-5)), 200)
    assert feedback.fallbacks > 0
    assert "failed (complex or unstable pole, or no positive gain)" in feedback.fault
    first = len(kps) - 1 - kps[::-1].index(kps[-1])  # the last sample the gains changed
    assert all(kp == kps[-1] for kp in kps[first:])
    assert pd_from_estimate(feedback.theta, 0.2, H) is None
    assert math.isfinite(feedback.kp) and feedback.kp > 0
    assert f"keeping Kp = {kps[-1]:.4g} V/rad" in feedback.fault


def test_an_implausible_design_is_refused_like_an_invalid_one() -> None:
    # A joint with a 50th of the nominal gain: valid, but Kp would be 50 times the initial
    # design's, beyond the default bound of 10.
    a1, a0, b1, b0 = initial_estimate(1, H)
    feedback = AdaptivePdFeedback((a1, a0, b1, b0), 0.2, H)
    excite(feedback, ArxPlant((a1, a0, b1 / 50, b0 / 50)), 200)
    assert "outside [65.31, 6531]" in feedback.fault
    assert feedback.kp <= 6531.5


@pytest.mark.parametrize(
    ("name", "gains", "message"),
    [
        ("adaptive_pd", {"kv": -0.2}, r"^adaptive_pd gain kv of joint 1 is -0\.2 \(Kv·h\)"),
        ("adaptive_pd", {"mu": 1.5}, r"^adaptive_pd gain mu is 1\.5; it must lie in \(0, 1\]"),
        ("adaptive_pd", {"forcing": 0.5}, r"^adaptive_pd gain forcing is 0\.5; it must be 0"),
        ("adaptive_pd", {"p0": 0.0}, r"^adaptive_pd gain p0 of joint 1 is 0\.0"),
        ("adaptive_pid", {"wn": math.nan}, r"^adaptive_pid gain wn of joint 1 is nan rad/s"),
        ("adaptive_pid_frozen", {"learning": -1.0}, r"^adaptive_pid_frozen gain learning of "),
        ("adaptive_pid", {"gain": 1.0}, r"^unknown adaptive_pid gain gain; the adaptive_pid "),
    ],
)
def test_bad_gains_are_refused_naming_the_value(
    name: str, gains: dict[str, float], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        make_law(name, 1, gains=gains)


@pytest.mark.parametrize(
    ("theta0", "message"),
    [
        ((-1.0, 0.9, 1e-5, 4e-5), r"initial estimate \[-1\.0, 0\.9, 1e-05, 4e-05\] admits no"),
        ((-1.8, 0.8, 1e-5), r"initial estimate \[-1\.8, 0\.8, 1e-05\] admits no"),
    ],
)
def test_a_feedback_on_an_unusable_initial_estimate_is_refused(
    theta0: tuple[float, ...], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        AdaptivePdFeedback(theta0, 0.2, H)


def test_a_kv_that_is_not_positive_is_refused_by_the_feedback() -> None:
    with pytest.raises(GainError, match=r"^adaptive PD velocity constant kv is 0\.0"):
        AdaptivePdFeedback(initial_estimate(1, H), 0.0, H)
