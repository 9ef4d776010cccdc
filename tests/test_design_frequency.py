"""The w-plane Bode designs of thesis §4.2 (lead, lag, lag-lead) on the ZOH joint models."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from puma_description.linear import DiscreteModel, LinearJointModel, linear_models
from puma_description.parameters import load_parameters
from puma_dsp.design.frequency import (
    Compensator,
    DesignError,
    Network,
    design_lag,
    design_lag_lead,
    design_lead,
    open_loop,
    phase_margin,
    velocity_constant,
    w_plane,
)

H = 0.005  # s
MODELS = linear_models(load_parameters())
SPEC_A = {1: (50.0, 45.0), 2: (30.0, 45.0), 3: (60.0, 45.0)}  # §4.2.1.2: Kv (1/s), PM (deg)
SPEC_B = {1: (25.0, 60.0), 2: (15.0, 60.0), 3: (20.0, 60.0)}
DESIGNS: dict[str, Callable[..., Compensator]] = {
    "lead": design_lead,
    "lag": design_lag,
    "lag_lead": design_lag_lead,
}


def plant(joint: int, h: float = H) -> DiscreteModel:
    return MODELS[joint - 1].zoh(h)


def thesis_kv(joint: int) -> float:
    """The Kv of the thesis's K = 800 V/rad (it used 800 for every joint)."""
    model = plant(joint)
    return 800.0 * velocity_constant(model.num, model.den, H)


def achieved(compensator: Compensator, model: DiscreteModel) -> tuple[float, float, float]:
    """(phase margin deg, crossover rad/s, Kv 1/s) of D(z)·G(z), checked in the z-domain."""
    num, den = open_loop(compensator, model)
    margin, crossover = phase_margin(num, den, model.h)
    return margin, crossover, velocity_constant(num, den, model.h)


def zpk(compensator: Compensator) -> tuple[float, list[float], list[float]]:
    """D(z) as gain·Π(z − zeros)/Π(z − poles), roots largest first."""
    zeros, poles, gain = signal.tf2zpk(*compensator.z_plane())
    return float(gain), sorted(np.real(zeros), reverse=True), sorted(np.real(poles), reverse=True)


# --- the plant in the w-plane (eq. 4.16) -------------------------------------------------


def test_joint_1_w_plane_model_is_the_thesis_g1_w() -> None:
    # §4.2: G1(w) = 2.864e-6 (w² − 344.645 w − 511810.7)(w − 400)/(w (w + 251.356)(w + 37.854));
    # 400 = 2/h is the image of z = ∞ (G(z) has one zero fewer than poles). The OCR'd gain
    # 2.864e-6 transposes two digits of the 2.846e-6 the model gives.
    num, den = w_plane(plant(1))
    assert_allclose(np.sort(np.roots(den)), [-251.356, -37.854, 0.0], atol=6e-3)
    quadratic, remainder = np.polydiv(num / num[0], [1.0, -400.0])
    assert_allclose(remainder, 0.0, atol=1e-6)
    assert_allclose(quadratic, [1.0, -344.645, -511810.7], rtol=5e-5)
    assert num[0] == pytest.approx(2.846e-6, rel=1e-3)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"joint{m.joint}")
def test_w_plane_response_is_the_z_response_at_the_warped_frequency(
    model: LinearJointModel,
) -> None:
    # G(w) = G(z) at w = (2/h)(z − 1)/(z + 1): on z = e^{jωh}, w = j·(2/h)·tan(ωh/2).
    discrete = model.zoh(H)
    omega = np.geomspace(0.1, 600.0, 50)
    _, in_z = signal.freqz(discrete.num, discrete.den, worN=omega * H)
    in_z *= np.exp(-1j * omega * H)  # freqz reads powers of z⁻¹: num is a degree short
    _, in_w = signal.freqs(*w_plane(discrete), worN=2.0 / H * np.tan(omega * H / 2.0))
    assert_allclose(in_w, in_z, rtol=1e-9)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: f"joint{m.joint}")
def test_the_zoh_model_keeps_the_continuous_velocity_constant(model: LinearJointModel) -> None:
    # lim s·G(s) = b/a2 (eq. 2.33): 687.1058/11219.45 = 0.061242 1/(V·s) for joint 1.
    discrete = model.zoh(H)
    assert velocity_constant(discrete.num, discrete.den, H) == pytest.approx(
        model.b / model.a2, rel=1e-10
    )


def test_uncompensated_joint_1_at_k_800_has_the_thesis_phase_margin() -> None:
    # §4.2.1.2 step 2: PM 35° at ω_c = 35.3 rad/s (read off Fig 4.9a).
    model = plant(1)
    margin, crossover = phase_margin(800.0 * np.asarray(model.num), model.den, H)
    assert margin == pytest.approx(35.0, abs=0.05)
    assert crossover == pytest.approx(35.3, rel=0.01)


# --- the designs meet their specifications -----------------------------------------------


@pytest.mark.parametrize("kind", DESIGNS)
@pytest.mark.parametrize(
    ("joint", "spec"),
    [(j, SPEC_A[j]) for j in (1, 2, 3)] + [(j, SPEC_B[j]) for j in (1, 2)],
    ids=["1a", "2a", "3a", "1b", "2b"],
)
def test_designs_meet_phase_margin_and_kv(
    kind: str, joint: int, spec: tuple[float, float]
) -> None:
    # The free choice of each procedure is solved so that the phase margin is met; the networks
    # have unit DC gain, so Kv is K·Kv(G) exactly. Checked on D(z)·G(z), not in the w-plane.
    kv, margin = spec
    model = plant(joint)
    compensator = DESIGNS[kind](model, kv, margin)
    got_margin, crossover, got_kv = achieved(compensator, model)
    assert abs(got_margin - margin) < 0.01  # the brief asks for 2°
    assert got_kv == pytest.approx(kv, rel=1e-9)
    # the design's w-plane crossover ν_c maps to the z-domain ω_c = (2/h)·atan(ν_c·h/2)
    assert crossover == pytest.approx(2.0 / H * math.atan(compensator.crossover * H / 2.0), 1e-6)
    assert [n.a > 1.0 for n in compensator.networks] == {
        "lead": [True], "lag": [False], "lag_lead": [False, True],
    }[kind]


def test_lag_lead_sections_satisfy_eq_4_25() -> None:
    lag, lead = design_lag_lead(plant(1), 50.0, 45.0).networks
    assert lag.a * lead.a == pytest.approx(1.0, rel=1e-12)  # a·b = 1


def test_a_design_at_another_sampling_interval_meets_its_spec() -> None:
    model = plant(2, h=0.01)
    margin, _, kv = achieved(design_lead(model, 30.0, 45.0), model)
    assert margin == pytest.approx(45.0, abs=0.01)
    assert kv == pytest.approx(30.0, rel=1e-9)


@pytest.mark.parametrize("kind", DESIGNS)
def test_a_spec_the_gain_alone_meets_adds_no_network(kind: str) -> None:
    # Spec b, joint 3: K = 20/0.0712465 = 280.72 V/rad already gives PM 61.2° ≥ 60°.
    model = plant(3)
    compensator = DESIGNS[kind](model, 20.0, 60.0)
    assert compensator.networks == ()
    assert compensator.gain == pytest.approx(280.716, rel=1e-5)
    assert achieved(compensator, model)[0] == pytest.approx(61.19, abs=0.01)


# --- the thesis's procedures, run as printed (K = 800, fixed safety margins) -------------


def test_the_thesis_lead_k_w_maps_to_the_corrected_not_the_printed_k_z() -> None:
    # K(w) = 800 (1 + 0.0305 w)/(1 + 0.018 w), w = 400 (z − 1)/(z + 1):
    # 800·(13.2 z − 11.2)/(8.2 z − 6.2) = 1287.80 (z − 0.848485)/(z − 0.756098), not 1256 (… 0.762).
    thesis = Compensator("lead", H, 800.0, (Network(0.0305 / 0.018, 0.018),), 42.62)
    gain, zeros, poles = zpk(thesis)
    assert_allclose((gain, *zeros, *poles), (800 * 13.2 / 8.2, 11.2 / 13.2, 6.2 / 8.2), rtol=1e-12)


def test_joint_1_lead_procedure_reproduces_the_corrected_thesis_design() -> None:
    # §4.2.1.2: Φm = 45 − 35 + 5 = 15°, a = (1 + sin 15°)/(1 − sin 15°) = 1.698, ν_m where
    # |KG| = −2.3 dB, τ = 1/(ν_m·√a). The thesis reads ν_m = 42.62 off its plot and rounds
    # τ = 0.018, aτ = 0.0305; the model gives ν_m = 42.36, τ = 0.01812, aτ = 0.03077, hence
    # 1291.0 (z − 0.8497)/(z − 0.7575) against the reference's 1287.8 (z − 0.8485)/(z − 0.7561):
    # 0.25 % in gain, 0.0014 in the roots, all from the thesis's plot reading and rounding.
    model = plant(1)
    compensator = design_lead(model, thesis_kv(1), 45.0, safety_deg=5.0)
    (lead,) = compensator.networks
    assert lead.a == pytest.approx(1.698, abs=5e-4)
    assert lead.tau == pytest.approx(0.018, abs=2e-4)
    assert lead.a * lead.tau == pytest.approx(0.0305, abs=4e-4)
    assert compensator.crossover == pytest.approx(42.62, rel=0.01)
    gain, (zero,), (pole,) = zpk(compensator)
    assert gain == pytest.approx(1287.8, rel=3e-3)
    assert (zero, pole) == pytest.approx((0.8485, 0.7561), abs=2e-3)
    assert abs(pole - 0.762) > 4e-3  # the printed pole is further off than our procedure
    # "the PM ≈ 45° … the specifications have been met": with a 5° safety margin it is 42.8°
    assert achieved(compensator, model)[0] == pytest.approx(42.8, abs=0.05)


def test_joint_1_lag_procedure_reproduces_the_thesis_design() -> None:
    # §4.2.2.2: Φ2 = 45 + 5 = 50° at ν_c2 = 23.8 rad/s, gain 4.754 dB → a = 0.5785, aτ = 10/ν_c2,
    # τ = 0.726 s; K(z) = 464 (z − 0.988)/(z − 0.993). The model: ν_c2 = 23.82, a = 0.5734,
    # τ = 0.7339, K(z) = 459.9 (z − 0.98819)/(z − 0.99321).
    compensator = design_lag(plant(1), thesis_kv(1), 45.0, corner_ratio=10.0, safety_deg=5.0)
    (lag,) = compensator.networks
    assert (lag.a, lag.tau) == pytest.approx((0.5785, 0.726), rel=0.012)
    gain, (zero,), (pole,) = zpk(compensator)
    assert gain == pytest.approx(464.0, rel=0.01)
    assert (zero, pole) == pytest.approx((0.988, 0.993), abs=5e-4)


def test_joint_1_lag_lead_procedure_reproduces_the_thesis_design() -> None:
    # §4.2.3.2: lag gaining 15° (b = 0.568, τ2 = 0.747), lead a = 1/b = 1.76, τ1 = 0.0257;
    # 770 (z − 0.988)(z − 0.895)/((z − 0.993)(z − 0.822)), PM = 57°. The model: 771.8,
    # zeros 0.9882, 0.8948, poles 0.9932, 0.8234, PM 56.3°.
    model = plant(1)
    compensator = design_lag_lead(model, thesis_kv(1), 45.0, lag_phase_deg=15.0)
    gain, zeros, poles = zpk(compensator)
    assert gain == pytest.approx(770.0, rel=3e-3)
    assert_allclose(zeros + poles, [0.988, 0.895, 0.993, 0.822], atol=2e-3)
    assert achieved(compensator, model)[0] == pytest.approx(57.0, abs=1.0)


# --- refusals ----------------------------------------------------------------------------

BAD_SPECS: list[tuple[str, dict[str, Any], str]] = [
    ("lead", {"kv": 0.0}, r"^kv is 0\.0 1/s; it must be a finite number above 0 1/s$"),
    ("lag", {"kv": -5.0}, r"^kv is -5\.0 1/s; it must be a finite number above 0"),
    ("lead", {"kv": math.nan}, r"^kv is nan 1/s; it must be"),
    ("lag_lead", {"kv": math.inf}, r"^kv is inf 1/s; it must be"),
    ("lead", {"kv": "50"}, r"^kv is '50'; it must be a finite number"),
    ("lead", {"phase_margin_deg": 0.0}, r"^phase_margin_deg is 0\.0 deg; it must be a finite "
     r"number between 0 and 90 deg \(exclusive\)$"),
    ("lag", {"phase_margin_deg": 90.0}, r"^phase_margin_deg is 90\.0 deg; it must be"),
    ("lag_lead", {"phase_margin_deg": -10.0}, r"^phase_margin_deg is -10\.0 deg"),
    ("lead", {"phase_margin_deg": math.nan}, r"^phase_margin_deg is nan deg"),
    ("lag", {"corner_ratio": 1.0}, r"^corner_ratio is 1\.0; it must be a finite number above 1$"),
    ("lag_lead", {"corner_ratio": math.nan}, r"^corner_ratio is nan; it must be"),
    ("lead", {"safety_deg": -1.0}, r"^safety_deg is -1\.0 deg; it must be a finite number at "
     r"least 0 deg$"),
    ("lag", {"safety_deg": math.inf}, r"^safety_deg is inf deg"),
    ("lag_lead", {"lag_phase_deg": 0.0}, r"^lag_phase_deg is 0\.0 deg; it must be a finite"),
]


@pytest.mark.parametrize(("kind", "change", "message"), BAD_SPECS)
def test_bad_specifications_are_refused_naming_the_parameter(
    kind: str, change: dict[str, Any], message: str
) -> None:
    specs: dict[str, Any] = {"kv": 50.0, "phase_margin_deg": 45.0, **change}
    with pytest.raises(DesignError, match=message):
        DESIGNS[kind](plant(1), **specs)
    assert issubclass(DesignError, ValueError)


def test_a_phase_margin_one_lead_cannot_reach_is_refused() -> None:
    # One network supplies at most 60° (the thesis uses two above that, §4.2.1.1).
    with pytest.raises(DesignError, match=r"^phase_margin_deg 85\.0 deg is out of reach: a lead"):
        design_lead(plant(1), 50.0, 85.0)
    # Φm = 80 − 34.45 + 15 = 60.55° of lead asked for explicitly
    with pytest.raises(DesignError, match=r"^the lead must supply 60\.5\d deg; one network"):
        design_lead(plant(1), 50.0, 80.0, safety_deg=15.0)


def test_velocity_constant_refuses_a_loop_without_an_integrator() -> None:
    with pytest.raises(DesignError, match=r"^the loop is not type 1"):
        velocity_constant([1.0], [1.0, -0.5], H)


def test_open_loop_refuses_a_compensator_for_another_sampling_interval() -> None:
    compensator = design_lead(plant(1), 50.0, 45.0)
    with pytest.raises(DesignError, match=r"^compensator h 0\.005 s differs from plant h 0\.01 s"):
        open_loop(compensator, plant(1, h=0.01))
