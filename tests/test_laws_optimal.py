"""The optimal controller of thesis §4.3 (eq. 4.44-4.46): its design and the law ``optimal``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import NDArray
from scipy import linalg, signal

from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions
from puma_description.linear import DiscreteModel, holding_voltages
from puma_description.parameters import load_parameters
from puma_dsp.design.optimal import optimal_controller, spectral_factor
from puma_dsp.laws import ControlLaw, GainError, Reference, make_law
from puma_dsp.laws.model_gains import joint_model
from puma_dsp.laws.optimal import OptimalGains, OptimalLaw

H = 0.005  # s
WIDE = 1e9  # V: an output limit the tests never reach, so the law is linear
JOINTS = (1, 2, 3)
BAD_REFERENCES = (Reference(math.nan), Reference(0.0, math.inf), Reference(0.0, 0.0, math.nan))
WEIGHTS = ((1000.0, 1e-3), (100.0, 1e-3), (100.0, 1e-5), (1.0, 1.0))  # (q, r); presets first


def plant(joint: int) -> DiscreteModel:
    return joint_model(joint, H)


def registered(joint: int) -> OptimalLaw:
    law = make_law("optimal", joint)
    assert isinstance(law, OptimalLaw)
    return law


def padded(model: DiscreteModel) -> NDArray[np.float64]:
    """δ(z) with a leading zero, the length of σ(z)."""
    return np.concatenate([[0.0], model.num])


# --- the design ------------------------------------------------------------------------------


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize(("q", "r"), WEIGHTS)
def test_the_spectral_factor_satisfies_eq_4_44_with_its_roots_inside_the_unit_circle(
    joint: int, q: float, r: float
) -> None:
    model = plant(joint)
    d = spectral_factor(model, q, r)
    # on the unit circle z = e^(jω), eq. 4.44 reads |d|² = q·|δ|² + r·|σ|², from ω → 0 (where
    # σ(1) = 0 leaves only q·|δ|²) to π (where r·|σ|² dominates)
    omega = np.geomspace(1e-4, np.pi, 200)
    (_, fd), (_, fdelta), (_, fsigma) = (signal.freqz(p, 1.0, worN=omega)
                                         for p in (d, model.num, model.den))
    assert_allclose(np.abs(fd) ** 2, q * np.abs(fdelta) ** 2 + r * np.abs(fsigma) ** 2, rtol=1e-7)
    assert np.all(np.abs(np.roots(d)) < 1.0)
    # eq. 4.45 with σ(1) = 0 (the integrator): d(1) = √q·δ(1)
    assert math.isclose(np.polyval(d, 1.0), math.sqrt(q) * np.polyval(model.num, 1.0))


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize(("q", "r"), WEIGHTS)
def test_the_closed_loop_poles_are_the_spectral_factors_roots_and_the_cancelled_plant_poles(
    joint: int, q: float, r: float
) -> None:
    model = plant(joint)
    design = optimal_controller(model, q, r)
    # K = N/D on W = δ/σ: the characteristic polynomial is D·σ + N·δ
    characteristic = np.polyadd(
        np.convolve(design.den, model.den), np.convolve(design.num, padded(model))
    )
    expected = np.concatenate([np.roots(design.spectral_factor), model.poles[1:]])  # not z = 1
    poles = np.roots(characteristic)
    assert_allclose(np.sort_complex(poles), np.sort_complex(expected), atol=1e-6)
    assert np.all(np.abs(poles) < 1.0)  # stable: K cancels only the poles 0.83 …, 0.23 …
    # and T = N·δ/(D·σ + N·δ) has T(1) = 1: no static error on the linear model
    assert math.isclose(
        np.polyval(design.num, 1.0) * np.polyval(model.num, 1.0), np.polyval(characteristic, 1.0)
    )


@pytest.mark.parametrize("joint", JOINTS)
def test_the_closed_loop_input_is_the_least_squares_minimiser_of_the_cost(joint: int) -> None:
    # For the unit step r the optimal u minimises J = Σ q·e(k)² + r·u(k)², e = 1 − y, y = M·u
    # with M the plant's impulse-response (Toeplitz) matrix: a linear least-squares problem
    # whose gradient vanishes there. Over a horizon of n samples its solution converges to
    # the infinite-horizon optimum long before the end, so the first samples must agree.
    q, r, n = 1000.0, 1e-3, 400
    model = plant(joint)
    design = optimal_controller(model, q, r)
    num_u = np.convolve(design.num, model.den)  # U/R = N·σ/(D·σ + N·δ)
    den = np.polyadd(np.convolve(design.den, model.den), np.convolve(design.num, padded(model)))
    _, (u,) = signal.dstep((num_u, den, H), n=n)
    _, (g,) = signal.dimpulse((model.num, model.den, H), n=n)
    m = linalg.toeplitz(g[:, 0], np.zeros(n))
    a = np.vstack([math.sqrt(q) * m, math.sqrt(r) * np.eye(n)])
    b = np.concatenate([math.sqrt(q) * np.ones(n), np.zeros(n)])
    best = np.linalg.lstsq(a, b, rcond=None)[0]
    assert_allclose(u[:100, 0], best[:100], rtol=0.0, atol=1e-7 * abs(best[0]))


@pytest.mark.parametrize("joint", JOINTS)
def test_scaling_q_and_r_together_leaves_the_controller_unchanged(joint: int) -> None:
    # eq. 4.44: d scales by √c, so num and den of eq. 4.46 both scale by c. The thesis's K11
    # (q = 100, r = 0.0001) and K13 (q = 1000, r = 0.001) must therefore be one controller;
    # it prints gains 445.86 and 692.49.
    a = optimal_controller(plant(joint), 100.0, 1e-4)
    b = optimal_controller(plant(joint), 1000.0, 1e-3)
    assert_allclose(a.num, b.num, rtol=1e-7)
    assert_allclose(a.den, b.den, rtol=1e-7, atol=1e-12)


def test_the_preset_designs_have_a_proper_second_order_stable_controller() -> None:
    for joint in JOINTS:
        design = optimal_controller(plant(joint), 1000.0, 1e-3)
        assert len(design.num) == len(design.den) == 3  # (z − 1) cancelled from 3rd order
        assert design.den[0] == 1.0
        assert np.all(np.abs(np.roots(design.den)) < 1.0)


def test_a_model_without_an_integrator_is_refused() -> None:
    stable = DiscreteModel(h=H, num=(0.1,), den=(1.0, -0.5), gain=0.1, zeros=(), poles=(0.5,))
    with pytest.raises(ValueError, match="no root at z = 1"):
        optimal_controller(stable, 1.0, 1.0)


# --- the law ---------------------------------------------------------------------------------


def test_the_registered_law_is_the_design_for_its_joint() -> None:
    for joint in JOINTS:
        law = registered(joint)
        assert isinstance(law, ControlLaw)
        assert (law.name, law.h, law.u_limit, law.gains.joint) == ("optimal", H, 40.0, joint)
        assert law.design == optimal_controller(plant(joint), 1000.0, 1e-3)


def test_the_preset_reduces_joint_2_by_the_thesis_ratio() -> None:
    # §4.3.4: joint 2's gain 836.32 "is reduced to 695"
    kscales = [registered(j).gains.kscale for j in JOINTS]
    assert_allclose(kscales, [1.0, 695.0 / 836.32, 1.0], rtol=1e-5)


@pytest.mark.parametrize("kscale", [1.0, 0.5])
def test_the_law_filters_the_error_through_kscale_times_k(kscale: float) -> None:
    gains = OptimalGains(q=1000.0, r=1e-3, kscale=kscale, joint=1)
    law = OptimalLaw(gains, H, WIDE)
    errors = np.random.default_rng(4).uniform(-1e-3, 1e-3, 200)
    volts = [law.step(0.0, Reference(float(e))) for e in errors]
    design = law.design
    assert_allclose(volts, signal.lfilter(np.multiply(kscale, design.num), design.den, errors),
                    rtol=1e-9, atol=1e-12)


def test_the_output_is_clamped_and_the_recursion_stays_linear() -> None:
    law = OptimalLaw(OptimalGains(q=1000.0, r=1e-3, joint=1))
    wide = OptimalLaw(OptimalGains(q=1000.0, r=1e-3, joint=1), H, WIDE)
    errors = [0.1] * 5 + [0.0] * 30  # 0.1 rad → 90 V at first: on the rail
    volts = [law.step(0.0, Reference(e)) for e in errors]
    linear = [wide.step(0.0, Reference(e)) for e in errors]
    assert_allclose(volts, np.clip(linear, -40.0, 40.0))


def test_a_non_finite_input_gives_nan_and_leaves_the_state_untouched() -> None:
    law, twin = make_law("optimal", 2), make_law("optimal", 2)
    errors = np.random.default_rng(7).uniform(-1e-2, 1e-2, 20)
    for k, e in enumerate(errors):
        if k == 5:
            for bad in BAD_REFERENCES:
                assert math.isnan(law.step(0.0, bad))
            assert math.isnan(law.step(math.nan, Reference(0.0)))
        assert law.step(0.0, Reference(float(e))) == twin.step(0.0, Reference(float(e)))


def test_reset_returns_to_the_zero_state() -> None:
    law = make_law("optimal", 3)
    first = [law.step(0.0, Reference(0.01 * k)) for k in range(10)]
    law.reset()
    assert [law.step(0.0, Reference(0.01 * k)) for k in range(10)] == first


@pytest.mark.parametrize(
    ("gains", "message"),
    [
        ({"r": 0.0}, r"^optimal gain r of joint 1 is 0.0 1/V²; it must be a finite positive"),
        ({"r": -1e-3}, r"^optimal gain r of joint 1 is -0.001 1/V²"),
        ({"q": -1.0}, r"^optimal gain q of joint 1 is -1.0 1/rad²"),
        ({"q": 0.0}, r"^optimal gain q of joint 1 is 0.0 1/rad²"),  # u ≡ 0: no controller
        ({"q": math.inf}, r"^optimal gain q of joint 1 is inf"),
        ({"r": math.nan}, r"^optimal gain r of joint 1 is nan"),
        ({"kscale": 0.0}, r"^optimal gain kscale of joint 1 is 0.0"),
    ],
)
def test_a_bad_weight_is_refused_naming_it(gains: dict[str, float], message: str) -> None:
    with pytest.raises(GainError, match=message):
        make_law("optimal", 1, gains=gains)


def test_gains_without_a_joint_cannot_build_the_law() -> None:
    with pytest.raises(GainError, match="name no joint"):
        OptimalLaw(OptimalGains(q=1000.0, r=1e-3))
    with pytest.raises(GainError, match="joint 4 is not a primary joint"):
        OptimalGains(q=1000.0, r=1e-3, joint=4)


# --- on the plant ----------------------------------------------------------------------------


def test_on_the_plant_the_errors_are_moderate_and_worse_than_pid() -> None:
    record = run_offline(RunOptions(law="optimal", sensors="ideal", scenario="standard"))
    metrics = record.metrics()
    pid = run_offline(RunOptions(law="pid", sensors="ideal", scenario="standard")).metrics()
    peaks = [m.peak_error_rad for m in metrics]
    # ours 0.018, 0.073, 0.015 rad (the thesis: 0.2, 0.12, 0.1); PID 0.003, 0.011, 0.002
    assert all(0.005 < p < 0.15 for p in peaks)
    assert all(m.peak_error_rad > p.peak_error_rad for m, p in zip(metrics, pid, strict=True))
    # No integrator in K: joint 2 holds gravity with a static error V_hold/(kscale·K(1))
    law = registered(2)
    final = record.q[-1]
    hold = holding_voltages(load_parameters(), final)[1]
    expected = abs(hold) / (law.gains.kscale * law.design.dc_gain)  # ≈ 7.4 V / 359 V/rad
    assert math.isclose(metrics[1].static_error_rad, expected, rel_tol=0.02)
