"""The self-tuning regulators of thesis §5.4: the Diophantine design and both laws."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import NDArray
from scipy import signal

from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions
from puma_description.linear import DiscreteModel
from puma_dsp.design.self_tuning import (
    DesignError,
    StrController,
    arx_fit,
    diophantine,
    explicit_design,
    implicit_controller,
    implicit_parameters,
    minimum_phase,
    reference_model,
)
from puma_dsp.identification.rls import Rls
from puma_dsp.laws import ControlLaw, GainError, Reference, make_law
from puma_dsp.laws.base import Supervised
from puma_dsp.laws.model_gains import joint_model
from puma_dsp.laws.self_tuning import ExplicitStrLaw, ImplicitStrLaw

H = 0.005  # s
LAWS = ("str_explicit", "str_implicit")
FloatArray = NDArray[np.float64]


def closed_loop(theta: Sequence[float], c: StrController) -> FloatArray:
    """A·R + B·S for A = z² + a1 z + a2, B = b0 z + b1, R = z + r1, S = s0 z + s1."""
    a1, a2, b0, b1 = theta[:4]
    result: FloatArray = np.polyadd(np.polymul([1.0, a1, a2], [1.0, c.r1]),
                                    np.polymul([b0, b1], [c.s0, c.s1]))
    return result


# -- the design ------------------------------------------------------------------------------

def test_the_diophantine_solution_places_the_closed_loop_poles_exactly() -> None:
    # A = (z − 1)(z − 0.5) = z² − 1.5z + 0.5, B = z + 1, asked for A R + B S = z³ (Am = z²,
    # dead-beat observer). By hand: z²: r1 + s0 = 1.5; z: −1.5 r1 + s0 + s1 = −0.5;
    # 1: 0.5 r1 + s1 = 0  ⇒  r1 = 2/3, s0 = 5/6, s1 = −1/3. T = Am(1)/B(1)·z = z/2.
    r, s = diophantine([1.0, -1.5, 0.5], [1.0, 1.0], [1.0, 0.0, 0.0, 0.0])
    assert_allclose(r, [1.0, 2.0 / 3.0], rtol=0, atol=1e-15)
    assert_allclose(s, [5.0 / 6.0, -1.0 / 3.0], rtol=0, atol=1e-15)
    theta = (-1.5, 0.5, 1.0, 1.0)
    c = explicit_design(theta, reference_model(0.0), cancel_radius=0.0, observer_pole=0.0)
    assert_allclose(tuple(c), (2.0 / 3.0, 5.0 / 6.0, -1.0 / 3.0, 0.5, 0.0, 0.0), atol=1e-15)
    assert_allclose(closed_loop(theta, c), [1.0, 0.0, 0.0, 0.0], atol=1e-15)


def test_the_cancelling_design_is_the_thesis_eq_5_84_with_t_over_k() -> None:
    # B = 2z − 1 = K(z − b), K = 2, b = 0.5 inside the radius; Hm1: p1 = −1.4, p2 = 0.49.
    # Eq. 5.83: r0 = 1, s0 = (p1 − a1)/K = 0.1/2, s1 = (p2 − a2)/K = −0.01/2, R = z − b,
    # T = z·(1 + p1 + p2)/K = 0.045 z; A R + B S = (z − b)·Am.
    theta = (-1.5, 0.5, 2.0, -1.0)
    c = explicit_design(theta, reference_model(0.7), cancel_radius=0.9, observer_pole=0.3)
    assert_allclose(tuple(c), (-0.5, 0.05, -0.005, 0.045, 0.0, 0.0), atol=1e-15)
    assert_allclose(closed_loop(theta, c), np.polymul([1.0, -0.5], [1.0, -1.4, 0.49]),
                    atol=1e-15)


@pytest.mark.parametrize("joint", (1, 2, 3))
@pytest.mark.parametrize("pole, observer", ((0.7, 0.0), (0.4, 0.3)))
def test_the_float_design_solves_the_general_diophantine_equation(
    joint: int, pole: float, observer: float
) -> None:
    theta = arx_fit(joint_model(joint, H))  # zero near −4.4: kept
    model = reference_model(pole)
    c = explicit_design(theta, model, cancel_radius=0.5, observer_pole=observer)
    target = np.polymul([1.0, model.p1, model.p2], [1.0, -observer])
    r, s = diophantine([1.0, theta[0], theta[1]], theta[2:], target)
    assert_allclose((c.r1, c.s0, c.s1), (r[1], s[0], s[1]), rtol=1e-9)
    assert_allclose(closed_loop(theta, c), target, rtol=0, atol=1e-12)
    # T = t0 (z − ao), t0 = Am(1)/B(1): unity d.c. gain of B·T/(Am·Ao)
    assert c.t0 * (theta[2] + theta[3]) == pytest.approx(1.0 + model.p1 + model.p2)


def test_a_forcing_term_is_cancelled_at_d_c() -> None:
    # A y = B u + h, R u = T u_c − S y − v: at d.c. A(1) y = B(1) u + h and R(1) u =
    # T(1) u_c − S(1) y − v. With v = R(1) h/B(1) the steady state is y = u_c (A(1) = 0 here).
    theta = (-1.9, 0.9, 1e-5, 4e-5, 3e-4)
    c = explicit_design(theta, reference_model(0.4), 0.5, 0.0)
    b1_sum = theta[2] + theta[3]
    u = (c.t0 + c.t1 - c.s0 - c.s1 - c.v) / (1.0 + c.r1)  # u for y = u_c = 1
    assert b1_sum * u + theta[4] == pytest.approx(0.0, abs=1e-12)  # A(1)·1 = 0 = B(1) u + h


@pytest.mark.parametrize(
    "theta, reason",
    [
        ((-1.5, 0.5, 1e-5, -0.5e-5), "common factor"),  # A, B share z − 0.5
        ((-1.9, 0.9, 1e-5, -2e-5), "not positive"),  # B(1) < 0
    ],
)
def test_an_estimate_without_a_design_raises_a_design_error(
    theta: tuple[float, ...], reason: str
) -> None:
    with pytest.raises(DesignError, match=reason):
        explicit_design(theta, reference_model(0.4), cancel_radius=0.0, observer_pole=0.0)


def test_the_general_solver_refuses_a_common_factor() -> None:
    with pytest.raises(DesignError, match="common factor"):
        diophantine([1.0, -1.5, 0.5], [1.0, -0.5], [1.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("joint", (1, 2, 3))
def test_the_implicit_controller_is_the_explicit_cancelling_design(joint: int) -> None:
    # §5.4.2: with B⁻ = K, θ̃ = (p1 − a1, p2 − a2, b0, b1, h) identifies K·R, K·S, h.
    theta = (*minimum_phase(arx_fit(joint_model(joint, H))), 2e-4)
    model = reference_model(0.7)
    explicit = explicit_design(theta, model, cancel_radius=1.0, observer_pole=0.0)
    implicit = implicit_controller(implicit_parameters(theta, model), model, pole_radius=1.0)
    assert_allclose(tuple(implicit), tuple(explicit), rtol=1e-12, atol=1e-12)


def test_the_implicit_controller_refuses_an_unstable_zero() -> None:
    theta = implicit_parameters(arx_fit(joint_model(1, H)), reference_model(0.7))
    with pytest.raises(DesignError, match="unstable zero"):
        implicit_controller(theta, reference_model(0.7), pole_radius=0.95)


def test_the_arx_fit_recovers_a_second_order_model_exactly() -> None:
    # G = 1e-4 (z + 0.5)/((z − 1)(z − 0.8)): the fit's equation error is 0 at the true θ.
    model = DiscreteModel(H, (1e-4, 5e-5), (1.0, -1.8, 0.8), 1e-4, (-0.5,), (1.0, 0.8))
    assert_allclose(arx_fit(model), (-1.8, 0.8, 1e-4, 5e-5), rtol=1e-9)


def test_the_minimum_phase_image_keeps_the_gain_and_reflects_the_zero() -> None:
    a1, a2, b0, b1 = arx_fit(joint_model(2, H))
    m = minimum_phase((a1, a2, b0, b1))
    assert m[2] + m[3] == pytest.approx(b0 + b1)
    assert -m[3] / m[2] == pytest.approx(1.0 / (-b1 / b0))
    assert minimum_phase(m) == m


# -- the laws on a linear plant ----------------------------------------------------------

class ArxPlant:
    """y(k) = −a1 y(k−1) − a2 y(k−2) + b0 (u + w)(k−1) + b1 (u + w)(k−2), from rest at 0.

    ``w`` is a constant input disturbance (V), like gravity: h = B(1)·w in the MRLS model.
    """

    def __init__(self, theta: Sequence[float], w: float = 0.0) -> None:
        self.theta = tuple(theta)
        self.w = w
        self.y = [0.0, 0.0]
        self.u = [0.0, 0.0]

    def run(self, law: ControlLaw, setpoints: FloatArray) -> FloatArray:
        """The measured angles y(0) … y(n − 1) with the law closed around the plant."""
        a1, a2, b0, b1 = self.theta
        measured = []
        for r in setpoints:
            measured.append(self.y[-1])
            self.u.append(law.step(self.y[-1], Reference(float(r))) + self.w)
            self.y.append(-a1 * self.y[-1] - a2 * self.y[-2] + b0 * self.u[-1] + b1 * self.u[-2])
        return np.asarray(measured)


def square_wave(amplitude: float, period: int, samples: int) -> FloatArray:
    k = np.arange(samples)
    return np.where((k // (period // 2)) % 2 == 0, amplitude, -amplitude)


def model_response(theta: Sequence[float], pole: float, uc: FloatArray, cancel: bool) -> FloatArray:
    """What the design asks for: Hm = z·Am(1)/Am (zero cancelled) or B·Am(1)/(B(1)·Am)."""
    p1, p2 = reference_model(pole)
    gain = 1.0 + p1 + p2
    b0, b1 = theta[2], theta[3]
    num = [0.0, gain, 0.0] if cancel else [0.0, gain * b0 / (b0 + b1), gain * b1 / (b0 + b1)]
    response: FloatArray = signal.lfilter(num, [1.0, p1, p2], uc)
    return response


JOINT1 = arx_fit(joint_model(1, H))
HEAVIER = (JOINT1[0], JOINT1[1], 1.5 * JOINT1[2], 1.5 * JOINT1[3])  # zero −4.35: kept
HEAVIER_MP = minimum_phase(HEAVIER)  # zero −0.23: cancelled (radius 0.5)


@pytest.mark.parametrize(
    "name, gains, plant, cancel",
    [
        ("str_explicit", {}, HEAVIER, False),
        ("str_explicit", {}, HEAVIER_MP, True),
        ("str_implicit", {}, HEAVIER_MP, True),
        ("str_implicit", {"pole": 0.4}, HEAVIER_MP, True),
    ],
)
@pytest.mark.parametrize("w", (0.0, 2.0))
def test_the_law_adapts_until_the_plant_follows_the_reference_model(
    name: str, gains: dict[str, float], plant: tuple[float, ...], cancel: bool, w: float
) -> None:
    # The plant is joint 1's second-order fit with 1.5 times its gain (a heavier load), with or
    # without a constant 2 V input disturbance: it lies in the estimator's model set (forcing
    # term on) and is noise-free, and the ±2 mrad square wave (1 s period) excites all five
    # parameters, so θ converges to the truth and the designed closed loop becomes exact. What
    # is left after 6 s is the decaying transient of the adaptation (about ×0.5 a second):
    # below 1e-6 rad (2.5e-4 of the 4 mrad step; 1e-11 without the disturbance) over the last
    # 2 s, where the law without adaptation (P0 ≈ 0) stays off by more than 1e-4 rad.
    uc = square_wave(0.002, 200, 1600)
    law = make_law(name, 1, gains=gains)
    assert isinstance(law, ExplicitStrLaw | ImplicitStrLaw)
    wanted = model_response(plant, law.gains.pole, uc, cancel)
    error = ArxPlant(plant, w).run(law, uc) - wanted
    assert np.abs(error[1200:]).max() < (1e-6 if w else 1e-9)
    assert np.abs(error[1400:]).max() < 0.8 * np.abs(error[1200:1400]).max()  # still falling
    assert law.fault == ""
    frozen = make_law(name, 1, gains={**gains, "p0": 1e-30})
    stale = ArxPlant(plant, w).run(frozen, uc) - wanted
    assert np.abs(stale[1200:]).max() > 1e-4


def test_the_explicit_law_ends_with_the_design_on_the_true_plant() -> None:
    uc = square_wave(0.002, 200, 1600)
    law = make_law("str_explicit", 1)
    assert isinstance(law, ExplicitStrLaw)
    ArxPlant(HEAVIER, 2.0).run(law, uc)
    # After 8 s θ is within 0.05 % of the truth (a1, a2 converge slowest: the move is slow
    # against their pole at 0.87) and the controller within 2 % of the design on the truth;
    # the starting controller, designed for 1/1.5 of the gain, is 33 % off in s0, s1, t0.
    h = 2.0 * (HEAVIER[2] + HEAVIER[3])  # the MRLS forcing term of a 2 V input disturbance
    assert_allclose(law.estimator.theta, (*HEAVIER, h), rtol=5e-4, atol=1e-12)
    expected = explicit_design((*HEAVIER, h), law.reference, 0.5, 0.0)
    assert_allclose(tuple(law.controller), tuple(expected), rtol=0.02)
    law.reset()
    assert_allclose(tuple(law.controller)[1:4], 1.5 * np.asarray(expected[1:4]), rtol=0.01)


# -- the contract ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", LAWS)
def test_the_registered_laws_follow_the_protocol_and_expose_their_estimator(name: str) -> None:
    law = make_law(name, 2)
    assert isinstance(law, ControlLaw) and isinstance(law, Supervised)
    assert isinstance(law, ExplicitStrLaw | ImplicitStrLaw)
    assert isinstance(law.estimator, Rls) and law.fault == ""
    assert law.name == name and law.h == H


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize(
    "bad", (Reference(math.nan), Reference(0.0, math.inf), Reference(0.0, 0.0, math.nan))
)
def test_a_non_finite_input_gives_nan_and_leaves_the_state_untouched(
    name: str, bad: Reference
) -> None:
    law, twin = make_law(name, 2), make_law(name, 2)
    assert isinstance(law, ExplicitStrLaw | ImplicitStrLaw)
    assert isinstance(twin, ExplicitStrLaw | ImplicitStrLaw)
    for k in range(40):  # a falling joint 2 moves the estimate every sample
        y, r = 1e-4 * k * k, Reference(0.01 * math.sin(0.3 * k))
        assert law.step(y, r) == twin.step(y, r)
        if k % 7 == 3:
            assert math.isnan(law.step(math.nan, r)) and math.isnan(law.step(y, bad))
            assert law.estimator.theta == twin.estimator.theta
            assert law.estimator.covariance == twin.estimator.covariance
            assert law.estimator.health == twin.estimator.health
            assert law.controller == twin.controller and law.fallbacks == twin.fallbacks


def drive_estimate(rls: Rls, target: Sequence[float]) -> None:
    """One RLS update that lands θ on ``target`` (P = p0·I, φ along the step Δ).

    θ' = θ + p0·φ·ε/(μ + p0·|φ|²) with φ = Δ equals θ + Δ for ε = (μ + p0·|Δ|²)/p0.
    """
    theta = np.asarray(rls.theta)
    delta = np.asarray(target) - theta
    p0 = rls.covariance[0][0]
    rls.update(tuple(delta), float(theta @ delta + (rls.mu + p0 * delta @ delta) / p0))
    assert_allclose(rls.theta, target, rtol=1e-9, atol=1e-20)


@pytest.mark.parametrize(
    "name, gains, target, reason",
    [
        ("str_explicit", {"cancel_radius": 0.0}, (-1.5, 0.5, 1e-5, -0.5e-5, 0.0), "common factor"),
        ("str_explicit", {}, (-1.9, 0.9, -1e-5, -2e-5, 0.0), "not positive"),
        ("str_implicit", {}, (*implicit_parameters(JOINT1, reference_model(0.7)), 0.0),
         "unstable zero"),
    ],
)
def test_an_estimate_without_a_design_keeps_the_last_good_controller_and_says_why(
    name: str, gains: dict[str, float], target: tuple[float, ...], reason: str
) -> None:
    law = make_law(name, 1, gains=gains)
    assert isinstance(law, ExplicitStrLaw | ImplicitStrLaw)
    assert law.step(0.0, Reference(0.0)) == 0.0  # at rest: no update, h = 0 → 0 V
    good = law.controller
    drive_estimate(law.estimator, target)
    # φ(0) = (0, 0, 0, 0, 1) and y(1) = 0 predicted exactly (h = 0): the estimate stays put
    assert law.step(0.0, Reference(0.0)) == 0.0
    assert law.estimator.theta == pytest.approx(target, rel=1e-9, abs=1e-20)
    assert law.controller == good
    assert law.fallbacks == 1 and reason in law.fault and "keeping the last good" in law.fault
    law.reset()
    assert law.fault == "" and law.fallbacks == 0


@pytest.mark.parametrize("name", LAWS)
def test_the_output_is_clamped(name: str) -> None:
    law = make_law(name, 1, u_limit=5.0)
    law.step(0.0, Reference(0.0))
    assert law.step(0.0, Reference(1.0)) == 5.0  # t0 ≈ 1300-5300 V/rad: far past the rail


@pytest.mark.parametrize(
    "name, key, value, shown",
    [
        ("str_explicit", "pole", 1.0, "pole is 1.0"),
        ("str_explicit", "pole", -0.1, "pole of joint 1 is -0.1"),
        ("str_explicit", "observer_pole", 1.5, "observer_pole is 1.5"),
        ("str_explicit", "cancel_radius", 1.2, "cancel_radius is 1.2"),
        ("str_explicit", "mu", 0.0, "mu of joint 1 is 0.0"),
        ("str_explicit", "mu", 1.01, "mu is 1.01"),
        ("str_explicit", "p0", math.nan, "p0 of joint 1 is nan"),
        ("str_explicit", "forcing", 0.5, "forcing is 0.5"),
        ("str_implicit", "pole_radius", 0.0, "pole_radius of joint 1 is 0.0"),
        ("str_implicit", "pole_radius", 1.5, "pole_radius is 1.5"),
        ("str_implicit", "pole", math.inf, "pole of joint 1 is inf"),
    ],
)
def test_a_bad_gain_is_refused_naming_it(name: str, key: str, value: float, shown: str) -> None:
    with pytest.raises(GainError, match=shown):
        make_law(name, 1, gains={key: value})


# -- on the arm: the standard scenario --------------------------------------------------------

@pytest.mark.parametrize("sensors", ("ideal", "hardware"))
def test_on_the_arm_the_explicit_str_tracks_within_the_thesis_grade_1(sensors: str) -> None:
    # Thesis §5.4.1.2 with Hm2: peak errors 0.006, 0.008, 0.012 rad; ours 0.0066, 0.0068,
    # 0.0069 (ideal), 0.0052, 0.0063, 0.0066 (hardware): Hm2's lag of 2.3 samples at the move's
    # 0.5 rad/s. Table 7.1's grade 1 is a peak < 1e-2; its static grade 2 is < 1e-3 on joints
    # 2 and 3 (ours: ~1e-5, still falling as the estimator explains the hold).
    record = run_offline(RunOptions(law="str_explicit", sensors=sensors))
    metrics = record.metrics()
    assert all(m.peak_error_rad < 0.008 for m in metrics)
    assert all(m.static_error_rad < 1e-4 for m in metrics)
    if sensors == "ideal":
        assert record.faults == ()


def test_on_the_arm_the_implicit_str_is_worse_and_freezes() -> None:
    # Thesis §5.4.2.2 with Hm1: peak errors 0.1, 0.1, 0.013 rad, "not as good as the explicit
    # algorithm". Ours: 0.011, 0.014, 0.012 with the identified R non-minimum-phase on most
    # samples, so the law keeps its last good controller and reports it.
    record = run_offline(RunOptions(law="str_implicit", sensors="ideal"))
    peaks = [m.peak_error_rad for m in record.metrics()]
    assert all(0.008 < p < 0.02 for p in peaks)
    assert any("keeping the last good controller" in f.detail for f in record.faults)
