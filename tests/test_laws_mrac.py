"""MRAC by hyperstability (thesis §5.3): reference model, adaptation and the law ``mrac``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import NDArray
from scipy import optimize, signal

from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions
from puma_description.linear import linear_models
from puma_description.parameters import load_parameters
from puma_dsp.design.mrac import (
    matching_gains,
    model_coefficients,
    reference_model,
    strictly_positive_real,
)
from puma_dsp.laws import GainError, Reference, law_info, make_law
from puma_dsp.laws.base import ControlLaw, Supervised, law_condition
from puma_dsp.laws.model_gains import joint_model
from puma_dsp.laws.mrac import MracGains, MracLaw

H = 0.005  # s
WIDE = 1e9  # V: an output limit the tests never reach
JOINTS = (1, 2, 3)
THESIS_MODELS = ((10.0, 20.0), (30.0, 20.0))  # §5.3.3 Tests 1-2 and Test 3, poles in 1/s
BAD_REFERENCES = (Reference(math.nan), Reference(0.0, math.inf), Reference(0.0, 0.0, math.nan))
FloatArray = NDArray[np.float64]


def registered(joint: int, **gains: float) -> MracLaw:
    law = make_law("mrac", joint, gains=gains or None, u_limit=WIDE if gains else 40.0)
    assert isinstance(law, MracLaw)
    return law


def square_wave(seconds: float, amplitude: float = 0.2, period: float = 2.0) -> FloatArray:
    """±amplitude (rad), starting high: a reference that excites both q̈ and q̇ every half period."""
    t = np.arange(round(seconds / H)) * H
    return np.where(t % period < period / 2, amplitude, -amplitude)


def follow(
    law: MracLaw, num: tuple[float, ...], den: tuple[float, ...], r: FloatArray
) -> FloatArray:
    """Close the loop of ``law`` on the plant num/den (z, highest power first, strictly proper);
    return the model-following error e(k) = q_m(k) − y(k) (rad)."""
    num_z = [0.0] * (len(den) - len(num)) + list(num)  # coefficients of z⁻ⁱ, i = 0 … n
    n = len(den)
    ys, us = [0.0] * n, [0.0] * n  # newest last
    errors = np.zeros(len(r))
    for k, rk in enumerate(r):
        y = sum(-den[i] * ys[-i] + num_z[i] * us[-i] for i in range(1, n))
        errors[k] = law.model_state[0] - y if k else 0.0  # the first step starts the model at y
        u = law.step(y, Reference(float(rk)))
        ys = [*ys[1:], y]
        us = [*us[1:], u]
    return errors


def rms(x: FloatArray) -> float:
    return float(np.sqrt(np.mean(x**2)))


# --- the reference model -------------------------------------------------------------------


def test_the_thesis_models_have_the_coefficients_of_eq_5_45() -> None:
    # 200/((s + 10)(s + 20)) = 1/(0.005·s² + 0.15·s + 1),
    # 600/((s + 30)(s + 20)) = 1/(s²/600 + s/12 + 1)
    assert_allclose(model_coefficients(10.0, 20.0), (0.005, 0.15), rtol=1e-15)
    assert_allclose(model_coefficients(30.0, 20.0), (1 / 600, 1 / 12), rtol=1e-15)


@pytest.mark.parametrize(("p1", "p2"), THESIS_MODELS)
@pytest.mark.parametrize("h", [H, 0.001])
def test_the_sampled_model_has_poles_exp_minus_p_h_and_unity_dc_gain(
    p1: float, p2: float, h: float
) -> None:
    model = reference_model(*model_coefficients(p1, p2), h)
    # ZOH maps a continuous pole −p to exp(−p·h): 0.951229, 0.904837 for (10, 20) at 5 ms
    assert_allclose(sorted(abs(p) for p in model.poles), sorted([math.exp(-p1 * h),
                                                                 math.exp(-p2 * h)]), rtol=1e-12)
    assert all(p.imag == 0.0 for p in model.poles)
    assert math.isclose(model.dc_gain, 1.0, rel_tol=1e-12)  # "unity dc gain" (§5.3.3)


@pytest.mark.parametrize(("p1", "p2"), THESIS_MODELS)
def test_the_sampled_step_response_is_the_continuous_one_at_the_samples(
    p1: float, p2: float
) -> None:
    model = reference_model(*model_coefficients(p1, p2), H)
    q, qd = model.step(200)
    t = np.arange(200) * H
    # r = 1 is constant, so the ZOH is exact: inverse Laplace of p1·p2/(s(s + p1)(s + p2)) and
    # of the "velocity model" s·p1·p2/(s(s + p1)(s + p2)) (§5.3.3)
    expected_q = 1.0 - (p2 * np.exp(-p1 * t) - p1 * np.exp(-p2 * t)) / (p2 - p1)
    expected_qd = p1 * p2 / (p2 - p1) * (np.exp(-p1 * t) - np.exp(-p2 * t))
    assert_allclose(q, expected_q, atol=1e-12)
    assert_allclose(qd, expected_qd, atol=1e-10)
    assert np.all(np.diff(q) >= 0.0)  # real poles: no overshoot


@pytest.mark.parametrize(
    ("d0", "d1", "d2", "spr"),
    [
        (1.0, 10.0, 0.0, True),  # the thesis's: c = 10·0.15 − 0.005 = 1.495 > 0
        (1.0, 0.01, 0.0, False),  # c = 0.0015 − 0.005 < 0: Re H < 0 above ω ≈ 17 rad/s
        (1.0, 0.0, 0.0, False),  # relative degree two: never SPR
        (1.0, 0.05, 0.01, True),  # c = −0.0075 but c² = 5.6e-5 < 4·d0·d2·a_m = 2e-4
        (1.0, 0.01, 0.05, False),  # c = −0.0535, c² = 2.9e-3 > 1e-3: Re H < 0 near ω = 10
        (1.0, 0.0, 0.01, False),  # zeros on the imaginary axis at ω = 10
    ],
)
def test_the_positive_real_test_agrees_with_a_frequency_sweep(
    d0: float, d1: float, d2: float, spr: bool
) -> None:
    am, bm = model_coefficients(10.0, 20.0)
    assert strictly_positive_real(am, bm, d0, d1, d2) is spr
    omega = np.geomspace(1e-3, 1e6, 20001)
    s = 1j * omega
    re_h = np.real((d2 * s**2 + d1 * s + d0) / (am * s**2 + bm * s + 1.0))
    # relative degree one (d2 = 0) needs ω²·Re H bounded away from 0 as ω → ∞ as well
    weighted = re_h * (1.0 + omega**2) if d2 == 0.0 else re_h
    assert (float(np.min(weighted)) > 1e-9) is spr


# --- the gains -------------------------------------------------------------------------------


def test_the_presets_are_the_thesis_tuning() -> None:
    # §5.3.3: model 200/((s + 10)(s + 20)), α = β = 1e-5, d0 = 1, d1 = 10, d2 = 0, and the
    # "optimal initial values" Kp = 500, 500, 600, Kd = 30, 60, 10
    for joint, (kp, kd) in zip(JOINTS, ((500.0, 30.0), (500.0, 60.0), (600.0, 10.0)), strict=True):
        gains = registered(joint).gains
        assert (gains.pole1, gains.pole2) == (10.0, 20.0)
        assert (gains.alpha, gains.beta, gains.d0, gains.d1, gains.d2) == (1e-5, 1e-5, 1, 10, 0)
        assert (gains.kp, gains.kd) == (kp, kd)
        assert registered(joint).adapted == (kp, kd)


@pytest.mark.parametrize(
    ("gains", "message"),
    [
        ({"pole1": 0.0}, r"^mrac gain pole1 of joint 1 is 0.0 1/s; it must be a finite positive"),
        ({"alpha": -1e-5}, r"^mrac gain alpha of joint 1 is -1e-05 s³/rad²"),
        ({"beta": math.nan}, r"^mrac gain beta of joint 1 is nan s/rad²"),
        ({"kp": math.inf}, r"^mrac gain kp of joint 1 is inf V/rad"),
        ({"kd": -30.0}, r"^mrac gain kd of joint 1 is -30.0 V·s/rad"),
        ({"d0": 0.0}, r"^mrac gain d0 of joint 1 is 0.0"),
        ({"kp": 2500.0}, r"^mrac gain kp is 2500.0 V/rad, outside \[kp_min, kp_max\] = \[24.0, "),
        ({"kp": 10.0}, r"^mrac gain kp is 10.0 V/rad, outside \[kp_min, kp_max\]"),
        ({"kd": 61.0}, r"^mrac gain kd is 61.0 V·s/rad, above kd_max = 60.0"),
        ({"d1": 0.01}, r"^mrac gains d0 = 1.0, d1 = 0.01 s, d2 = 0.0 s² .* not make"),
    ],
)
def test_a_bad_gain_is_refused_naming_it(gains: dict[str, float], message: str) -> None:
    with pytest.raises(GainError, match=message):
        make_law("mrac", 1, gains=gains)


def test_the_registry_entry_and_the_supervision_interface() -> None:
    info = law_info("mrac")
    assert (info.section, info.gains, info.factory) == ("5.3", MracGains, MracLaw)
    law = registered(1)
    assert isinstance(law, ControlLaw)
    assert isinstance(law, Supervised)
    assert (law.name, law.h, law.u_limit, law.fault) == ("mrac", H, 40.0, "")
    assert law_condition(law) == {}


# --- the law ---------------------------------------------------------------------------------


def test_without_adaptation_the_law_is_the_pd_of_eq_5_65() -> None:
    law = registered(2, alpha=0.0, beta=0.0)
    kp, kd = 500.0, 60.0
    ys = [0.0, 0.001, 0.003, 0.002, 0.004]
    r = 0.1
    volts = [law.step(y, Reference(r)) for y in ys]
    # u = Kp·(r − y) − Kd·(y(k) − y(k−1))/h, with y(−1) = y(0) on the first step
    previous = [ys[0], *ys[:-1]]
    expected = [kp * (r - y) - kd * (y - y1) / H for y, y1 in zip(ys, previous, strict=True)]
    assert_allclose(volts, expected, rtol=1e-12)
    assert law.adapted == (kp, kd)


def test_one_step_of_the_derived_adaptation() -> None:
    alpha, beta = 1e-3, 1e-2
    law = registered(1, alpha=alpha, beta=beta)
    am, bm = 0.005, 0.15
    kp, kd = 500.0, 30.0
    law.step(0.0, Reference(1.0))  # starts the model at rest at 0; e = 0, so no adaptation
    assert law.adapted == (kp, kd)
    qm, _ = law.model_state  # the model's response to the held r = 1 after one sample
    y = 0.002
    law.step(y, Reference(1.0))
    # e = q_m − y; past e = 0, so ė ≈ e/h (d2 = 0); ẏ ≈ y/h, q̈_p ≈ (y − 2·0 + 0)/h²
    e = qm - y
    v = 1.0 * e + 10.0 * e / H
    a_rate = -alpha * v * (y / H**2)  # eq. 5.63
    b_rate = -beta * v * (y / H)  # eq. 5.64
    expected_kp = kp - H * a_rate * kp / am  # eq. 5.60
    expected_kd = kd + H * kp * (b_rate - bm * a_rate / am)  # derived (not eq. 5.61)
    assert_allclose(law.adapted, (expected_kp, expected_kd), rtol=1e-12)
    # the plant lags the model (e > 0) while accelerating (q̈ > 0): Kp rises
    assert law.adapted[0] > kp


def test_the_first_step_starts_the_model_at_the_measured_angle() -> None:
    law = registered(3, alpha=1.0, beta=1.0)
    assert law.step(1.2, Reference(1.2)) == 0.0
    assert law.model_state == pytest.approx((1.2, 0.0), abs=1e-12)  # a rest state of eq. 5.45
    for _ in range(5):
        assert law.step(1.2, Reference(1.2)) == pytest.approx(0.0, abs=1e-9)
    assert law.adapted == (600.0, 10.0)


def test_the_adaptation_is_frozen_while_the_output_is_on_a_rail() -> None:
    ys = [0.001 * k * k for k in range(10)]  # accelerating, lagging a 0.5 rad step
    railed = make_law("mrac", 1, gains={"alpha": 1e-3, "beta": 1e-2}, u_limit=1.0)
    free = make_law("mrac", 1, gains={"alpha": 1e-3, "beta": 1e-2}, u_limit=WIDE)
    assert isinstance(railed, MracLaw) and isinstance(free, MracLaw)
    for y in ys:
        assert railed.step(y, Reference(0.5)) == 1.0  # 500·(0.5 − y) ≫ 1 V
        free.step(y, Reference(0.5))
    assert railed.adapted == (500.0, 30.0)
    assert free.adapted != (500.0, 30.0)


def test_a_non_finite_input_gives_nan_and_leaves_the_state_untouched() -> None:
    law, twin = registered(2, alpha=1e-3, beta=1e-2), registered(2, alpha=1e-3, beta=1e-2)
    r = square_wave(0.2, amplitude=0.05, period=0.1)
    ys = np.random.default_rng(3).uniform(-0.01, 0.01, len(r)).cumsum()
    for k, (rk, y) in enumerate(zip(r, ys, strict=True)):
        if k == 17:
            state = (law.adapted, law.model_state, law.fault)
            for bad in BAD_REFERENCES:
                assert math.isnan(law.step(float(y), bad))
            assert math.isnan(law.step(math.nan, Reference(float(rk))))
            assert math.isnan(law.step(math.inf, Reference(float(rk))))
            assert (law.adapted, law.model_state, law.fault) == state
        assert law.step(float(y), Reference(float(rk))) == twin.step(float(y), Reference(float(rk)))
    assert law.adapted == twin.adapted


def test_an_absurd_adapted_gain_is_refused_and_reported() -> None:
    law = registered(1, alpha=1.0, beta=1.0)  # 1e5 times the thesis's α, β
    law.step(0.0, Reference(1.0))
    # q_m(1) = 1 − (20·e^(−0.05) − 10·e^(−0.1))/10 = 0.00238, so e = q_m − y = 0.0124 rad,
    # v = e·(1 + 10/h) = 24.8 rad and q̈ ≈ Δ²y/h² = −400 rad/s²: the Euler step multiplies Kp
    # by 1 + (α/(a_m·h))·v·Δ²y = 1 − 40000·24.8·0.01 ≈ −9900
    u = law.step(-0.01, Reference(1.0))
    assert law.adapted == (500.0, 30.0)
    assert u == pytest.approx(500.0 * 1.01 - 30.0 * -0.01 / H)  # the last good gains: 565 V
    assert law.fault.startswith("the adaptation gave Kp = -")
    assert "outside [24, 2000], so kept the last good Kp = 500 V/rad and Kd = " in law.fault
    assert law_condition(law) == {"law_fault": law.fault}
    law.reset()
    assert (law.adapted, law.fault) == ((500.0, 30.0), "")


def test_the_adapted_gains_stay_finite_and_in_range_on_wild_inputs() -> None:
    law = registered(2, alpha=1e-2, beta=1e-1)
    rng = np.random.default_rng(11)
    for k in range(3000):
        y = float(rng.choice([rng.normal(0, 0.1), rng.normal(0, 1e3), 1e300 * rng.choice([-1, 1])]))
        r = float(rng.normal(0, 1.0))
        u = law.step(y, Reference(r))
        kp, kd = law.adapted
        assert 24.0 <= kp <= 2500.0 and 0.0 <= kd <= 180.0, k
        assert math.isnan(u) or -WIDE <= u <= WIDE
    assert law.fault  # it did refuse some


# --- adaptation on linear plants ---------------------------------------------------------------


def reduced_plant(joint: int) -> tuple[float, float, tuple[float, ...], tuple[float, ...]]:
    """(J/K, B/K, ZOH num, den) of the joint without its electrical pole: eq. (2.33) with the s³
    term dropped, (a1/b)·q̈ + (a2/b)·q̇ = u, the model class of eq. (5.44)."""
    model = linear_models(load_parameters())[joint - 1]
    num, den, _ = signal.cont2discrete(([model.b / model.a1], [1.0, model.a2 / model.a1, 0.0]),
                                       H, "zoh")
    num = np.trim_zeros(np.squeeze(num), "f")
    return model.a1 / model.b, model.a2 / model.b, tuple(num), tuple(np.asarray(den, float))


def least_squares_gains(
    num: tuple[float, ...], den: tuple[float, ...], am: float, bm: float, r: FloatArray,
    start: tuple[float, float],
) -> tuple[float, float]:
    """The fixed (Kp, Kd) minimising Σ (q_m − y)² on the discrete loop of eq. (5.65)."""
    model = reference_model(am, bm, H)
    a = np.array(model.phi).reshape(2, 2)
    b = np.array(model.gamma).reshape(2, 1)
    _, qm, _ = signal.dlsim((a, b, np.array([[1.0, 0.0]]), np.zeros((1, 1)), H), r)
    plant_num = np.concatenate([np.zeros(len(den) - len(num)), num])

    def cost(gains: FloatArray) -> float:
        kp, kd = gains
        # u = Kp·r − (Kp + Kd/h)·y + (Kd/h)·z⁻¹·y on y = (num/den)·u, in z⁻¹ coefficients
        loop = np.polyadd(np.concatenate([den, [0.0]]),
                          np.convolve(plant_num, [kp + kd / H, -kd / H]))
        y = signal.lfilter(np.concatenate([kp * plant_num, [0.0]]), loop, r)
        return float(np.sum((qm[:, 0] - y) ** 2))

    best = optimize.minimize(cost, start, method="Nelder-Mead",
                             options={"xatol": 1e-4, "fatol": 1e-16, "maxiter": 2000})
    return float(best.x[0]), float(best.x[1])


def test_on_its_own_model_class_the_gains_converge_to_the_model_following_ones() -> None:
    # Joint 2 reduced to eq. (5.44)'s class and the thesis's model (s + 10)(s + 20): the
    # continuous matching gains are Kp* = (J/K)/a_m = 295.2 V/rad, Kd* = b_m·Kp* − B/K = 16.0;
    # the sampled loop (ZOH, backward-difference ẏ) is followed best by 280.8 and 14.6, leaving
    # 3e-5 rad RMS: nearly perfect model following. β = 3e-2 (α = 3e-5) so that the slow
    # Kd channel converges within the test (the thesis's 1e-5 would take hours).
    inertia, damping, num, den = reduced_plant(2)
    am, bm = model_coefficients(10.0, 20.0)
    r = square_wave(60.0)
    law = registered(2, alpha=3e-5, beta=3e-2, kd=30.0)
    errors = follow(law, num, den, r)
    best = least_squares_gains(num, den, am, bm, r[:4000], matching_gains(inertia, damping, am, bm))
    # the adaptation's fixed point (E[v·q̈] = E[v·q̇] = 0) and the least-squares one weight the
    # small residual differently; they agree to 0.3 % (Kp) and 1.0 % (Kd): 2 % tolerance
    assert_allclose(law.adapted, best, rtol=0.02)
    # error over the first and the last square-wave period: 1.1e-2 → 9e-5 rad RMS
    assert rms(errors[-400:]) < rms(errors[:400]) / 50.0
    assert law.fault == ""


@pytest.mark.parametrize("joint", JOINTS)
def test_on_the_joint_model_the_model_following_error_shrinks(joint: int) -> None:
    # The joints' full ZOH models (eq. 2.33, with the motor's electrical pole) are outside the
    # model class: no PD follows the model exactly (the least-squares gains leave ≈ 1.1e-3 rad
    # RMS on this wave). Test 3's model (s + 30)(s + 20) asks for Kd > 0 on every joint. After
    # 60 s the error over the last period must be at most half the fixed initial gains' error
    # over the same period; ours: 3.0, 15 and 15 times smaller (9.2e-3 → 3.1e-3, 5.3e-2 →
    # 3.5e-3, 4.6e-2 → 3.0e-3 rad RMS).
    model = joint_model(joint, H)
    r = square_wave(60.0)
    adapting = registered(joint, pole1=30.0, beta=1e-2)
    fixed = registered(joint, pole1=30.0, alpha=0.0, beta=0.0)
    adapted_errors = follow(adapting, model.num, model.den, r)
    fixed_errors = follow(fixed, model.num, model.den, r)
    assert rms(adapted_errors[-400:]) < rms(fixed_errors[-400:]) / 2.0
    # and towards the reduced model's matching gains (continuous, Kp* = 291, 885, 219 V/rad)
    inertia, damping, _, _ = reduced_plant(joint)
    target = np.array(matching_gains(inertia, damping, *model_coefficients(30.0, 20.0)))
    start = np.array([fixed.gains.kp, fixed.gains.kd])
    assert np.linalg.norm((np.array(adapting.adapted) - target) / target) < np.linalg.norm(
        (start - target) / target
    )


# --- on the plant ----------------------------------------------------------------------------


def test_on_the_standard_move_it_tracks_as_its_pd_with_thesis_sized_errors() -> None:
    record = run_offline(RunOptions(law="mrac", sensors="ideal", scenario="standard"))
    assert record.faults == ()
    peaks = [m.peak_error_rad for m in record.metrics()]
    statics = [m.static_error_rad for m in record.metrics()]
    # With α = β = 1e-5 the gains move < 0.1 % over the move, so the law is the PD of eq. 5.65
    # with Kd on ẏ. Its ramp lag is e = v·(B/K + Kd)/Kp (type-1 loop: Kv = Kp·b/(a2 + b·Kd)),
    # at the peak speed v = 0.441 rad/s, where q̈ ≈ 0: 0.0409 (joint 1), 0.0177 (joint 3) rad.
    # Joint 2 adds the gravity sag V_hold/Kp (no integral action).
    speed = float(np.max(np.abs(np.diff(record.plan.table.q, axis=0)))) / H
    models = linear_models(load_parameters())
    for joint in (1, 3):
        gains, model = registered(joint).gains, models[joint - 1]
        lag = speed * (model.a2 / model.b + gains.kd) / gains.kp
        assert math.isclose(peaks[joint - 1], lag, rel_tol=0.02)
    # §5.3.3 Test 2 (its own, unstated trajectory): 0.1, 0.2, 0.08 rad. Ours 0.041, 0.102,
    # 0.018: the same order, and below it.
    assert all(p <= thesis for p, thesis in zip(peaks, (0.1, 0.2, 0.08), strict=True))
    assert 0.005 < statics[1] < 0.03  # 7.6 V of gravity at qf over Kp = 500: 0.015 rad
