"""PD by pole cancellation and Ziegler-Nichols tuning on the ZOH joint models (thesis §4.1)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import NDArray
from scipy import optimize, signal

from puma_description.linear import DiscreteModel, linear_models
from puma_description.parameters import load_parameters
from puma_dsp.design.frequency import DesignError
from puma_dsp.design.pid_design import (
    THESIS_PD_GAINS,
    joint_model,
    pd_by_pole_cancellation,
    pd_zero,
    proportional_loop_error,
    slow_pole,
    transient_response,
    ultimate_gain_and_period,
    ultimate_sensitivity,
    velocity_error_constant,
    ziegler_nichols_pid,
    ziegler_nichols_transient_pid,
)
from puma_dsp.laws import PdGains, PdLaw, PidGains, Reference, preset_gains

H = 0.005  # s
JOINTS = (1, 2, 3)
CONTINUOUS = linear_models(load_parameters())
MODELS = {joint: joint_model(joint) for joint in JOINTS}


def characteristic_roots(model: DiscreteModel, kp: float) -> NDArray[np.complex128]:
    """Roots of den(z) + kp·num(z): the P loop's closed-loop poles, largest modulus first."""
    roots = np.roots(np.polyadd(model.den, kp * np.asarray(model.num))).astype(np.complex128)
    return roots[np.argsort(-np.abs(roots))]


def ultimate_gain_by_roots(model: DiscreteModel) -> float:
    """The gain at which the largest closed-loop pole modulus crosses 1 (brentq on the roots)."""
    return float(
        optimize.brentq(
            lambda k: np.max(np.abs(characteristic_roots(model, k))) - 1.0, 1.0, 1e5, xtol=1e-9
        )
    )


# --- the thesis's PD gain sets (§4.1.1.2) -------------------------------------------------


def test_the_final_thesis_pd_set_is_the_shipped_pd_preset() -> None:
    for joint, gains in zip(JOINTS, THESIS_PD_GAINS["tracking"], strict=True):
        assert gains.as_dict() == preset_gains("pd", joint)


@pytest.mark.parametrize("name", list(THESIS_PD_GAINS))
@pytest.mark.parametrize("joint", [1, 3])
def test_thesis_pd_zeros_cancel_the_slow_poles_of_joints_1_and_3(name: str, joint: int) -> None:
    # Every set keeps Kp/Kd = 42.1 (joint 1) and 50 (joint 3): zero 1/(1 + 42.1·h) = 0.8261 on
    # the pole 0.82709 and 1/(1 + 50·h) = 0.8 on 0.80069, within the thesis's 3-digit poles.
    gains = THESIS_PD_GAINS[name][joint - 1]
    pole = slow_pole(MODELS[joint])
    assert pd_zero(gains, H) == pytest.approx(pole, abs=1.5e-3)


@pytest.mark.parametrize("name", list(THESIS_PD_GAINS))
def test_thesis_joint_2_pd_zero_misses_the_pole_0_903(name: str) -> None:
    # Kp/Kd = 35.3 gives the zero 1/(1 + 35.3·0.005) = 0.850, not the pole 0.90312.
    gains = THESIS_PD_GAINS[name][1]
    assert pd_zero(gains, H) == pytest.approx(0.850, abs=1e-3)
    assert slow_pole(MODELS[2]) - pd_zero(gains, H) > 0.05


@pytest.mark.parametrize(
    ("pole", "ratio", "tolerance"),
    [
        # Kp/Kd = (1 − c)/(c·h), from c = Kd/(Kp·h + Kd) (eq. 4.10); the tolerance is half the
        # last printed digit.
        (0.827, 41.84, 0.005),  # the thesis's joint-1 pole and its printed ratio
        (0.8006, 49.8, 0.05),  # joint 3, printed (49.81)
        (0.82709, 41.81, 0.005),  # the model's poles
        (0.90312, 21.46, 0.01),  # joint 2: what cancelling 0.90312 would need (21.455)
        (0.80069, 49.78, 0.005),
    ],
)
def test_cancelling_a_pole_fixes_the_gain_ratio(
    pole: float, ratio: float, tolerance: float
) -> None:
    model = MODELS[1]  # any model: the ratio depends on the pole and h alone
    gains = pd_by_pole_cancellation(model, pole, kv=5.0)
    assert gains.kp / gains.kd == pytest.approx(ratio, abs=tolerance)


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize("kv", [1.47, 5.0, 20.0])
def test_pole_cancellation_places_the_zero_on_the_pole_and_meets_kv(joint: int, kv: float) -> None:
    model = MODELS[joint]
    pole = slow_pole(model)
    gains = pd_by_pole_cancellation(model, pole, kv, H)
    assert pd_zero(gains, H) == pytest.approx(pole, rel=1e-12)
    assert velocity_error_constant(model, gains) == pytest.approx(kv, rel=1e-12)
    # The PD numerator (Kp·h + Kd)·z − Kd (eq. 4.8) vanishes on the pole: a common factor of
    # the open loop Gc·G, i.e. the pole is cancelled.
    assert (gains.kp * H + gains.kd) * pole - gains.kd == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize("name", list(THESIS_PD_GAINS))
def test_kv_is_kp_times_the_plant_velocity_gain_b_over_a2(joint: int, name: str) -> None:
    # Gc(1) = Kp and (1/h)·lim (z − 1)·G(z) = lim s·G(s) = b/a2 for the ZOH of eq. (2.33):
    # Kv = Kp·b/a2, e.g. joint 1, Kp = 84: 84·687.1058/11219.45 = 5.144 1/s.
    gains = THESIS_PD_GAINS[name][joint - 1]
    plant = CONTINUOUS[joint - 1]
    expected = gains.kp * plant.b / plant.a2
    assert velocity_error_constant(MODELS[joint], gains) == pytest.approx(expected, rel=1e-9)


def test_kv_after_cancellation_is_the_thesis_2_1178_times_kp_h_plus_kd() -> None:
    # §4.1.1.2: Kv = (1/h)·9.774e-6·(1 + 2.74394 + 0.4369)·(Kp·h + Kd)/(h·(1 − 0.2282))
    # = 2.1178·(Kp·h + Kd) for joint 1 once the pole 0.827 is cancelled; the exact model gives
    # 2.11791 (the thesis's inputs have 4 digits).
    model = MODELS[1]
    gains = pd_by_pole_cancellation(model, slow_pole(model), kv=5.0)
    assert 5.0 / (gains.kp * H + gains.kd) == pytest.approx(2.1178, rel=1e-4)


def test_pd_zero_of_a_p_controller_is_the_origin() -> None:
    assert pd_zero(PdGains(kp=24.0, kd=0.0), H) == 0.0  # Kd = 0: Gc(z) = Kp·z/z


# --- Ziegler-Nichols, ultimate sensitivity (Table 4.2) ------------------------------------


@pytest.mark.parametrize(
    ("joint", "kmax", "tp"),
    [  # on our model; the thesis printed 2000, 2500, 2000 V/rad and 0.45, 0.55, 0.3 s
        (1, 3027.6, 0.08057),
        (2, 5192.5, 0.10670),
        (3, 2610.3, 0.07532),
    ],
)
def test_ultimate_gain_and_period_of_the_zoh_models(joint: int, kmax: float, tp: float) -> None:
    found = ultimate_gain_and_period(joint)
    assert found.kmax == pytest.approx(kmax, rel=1e-4)
    assert found.tp == pytest.approx(tp, rel=1e-4)


@pytest.mark.parametrize("joint", JOINTS)
def test_ultimate_gain_by_simulation_is_the_root_locus_crossing(joint: int) -> None:
    # Bisection to rtol 1e-4 on the simulated growth; the roots of den + K·num cross |z| = 1 at
    # the gain brentq finds independently.
    model = MODELS[joint]
    found = ultimate_sensitivity(model, rtol=1e-4)
    assert found.kmax == pytest.approx(ultimate_gain_by_roots(model), rel=2e-4)
    dominant = characteristic_roots(model, found.kmax)[0]
    assert abs(dominant) == pytest.approx(1.0, abs=1e-5)  # marginally stable
    # The oscillation of a pole pair r·e^{±jθ} on the unit circle has period 2π·h/θ.
    assert found.tp == pytest.approx(2.0 * math.pi * H / abs(np.angle(dominant)), rel=1e-4)


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize(("factor", "grows"), [(0.9, False), (1.1, True)])
def test_the_p_loop_decays_below_and_grows_above_the_ultimate_gain(
    joint: int, factor: float, grows: bool
) -> None:
    model = MODELS[joint]
    kp = factor * ultimate_sensitivity(model).kmax
    assert bool(np.max(np.abs(characteristic_roots(model, kp))) > 1.0) == grows
    e = np.abs(proportional_loop_error(model, kp, 2000))  # 10 s
    # ±10 % moves the dominant modulus by ≈ ±0.008 per sample: over 5 s, a factor e^{±8}.
    assert bool(e[1000:].max() > e[:1000].max()) == grows


def test_the_p_loop_simulation_is_the_p_law_stepped_on_the_zoh_state_space() -> None:
    # An independent loop: the continuous model sampled by cont2discrete in state space, the
    # PD law with Kd = 0 reading q(k), its u(k) held over the next interval.
    plant = CONTINUOUS[0]
    kp = 1000.0
    a, b, c, _, _ = signal.cont2discrete(
        signal.tf2ss([plant.b], [1.0, plant.a1, plant.a2, 0.0]), H, "zoh"
    )
    law = PdLaw(PdGains(kp=kp, kd=0.0), H, u_limit=1e12)
    x = np.zeros((3, 1))
    errors = []
    for k in range(300):
        q = float((c @ x)[0, 0])
        reference = 1.0 if k == 0 else 0.0
        errors.append(reference - q)
        x = a @ x + b * law.step(q, Reference(reference))
    assert_allclose(proportional_loop_error(MODELS[1], kp, 300), errors, rtol=1e-7, atol=1e-12)


def test_the_ultimate_point_of_a_sampled_integrator_is_the_pole_at_minus_1() -> None:
    # G(z) = h/(z − 1): the P loop's pole 1 − K·h leaves the unit circle at −1 for K = 2/h =
    # 400 V/rad, where the error alternates sign every sample: Tp = 2·h.
    integrator = DiscreteModel(H, (H,), (1.0, -1.0), H, (), (1.0,))
    found = ultimate_sensitivity(integrator)
    assert found.kmax == pytest.approx(400.0, rel=1e-4)
    assert found.tp == pytest.approx(2.0 * H, rel=1e-9)


def test_a_loop_that_never_goes_unstable_is_reported() -> None:
    # G(z) = h·z/(z − 1): the P loop's pole is 1/(1 + K·h), inside the unit circle for all K.
    never = DiscreteModel(H, (H, 0.0), (1.0, -1.0), H, (0.0,), (1.0,))
    with pytest.raises(DesignError, match="stays stable up to"):
        ultimate_sensitivity(never, duration=1.0)


def test_a_loop_unstable_at_low_gain_is_reported() -> None:
    # G(z) = h/(z − 2), open-loop unstable: the P loop's pole 2 − K·h is outside the unit
    # circle for every K < 1/h = 200 V/rad, so there is no boundary to find from below.
    unstable = DiscreteModel(H, (H,), (1.0, -2.0), H, (), (2.0,))
    with pytest.raises(DesignError, match="unstable down to"):
        ultimate_sensitivity(unstable, duration=1.0)


@pytest.mark.parametrize(
    ("kmax", "tp", "expected"),
    [  # the thesis's printed Kmax and Tp → its printed Kg, Ti, Td (§4.1.2.2)
        (2000.0, 0.45, PidGains(1200.0, 0.225, 0.05625)),
        (2500.0, 0.55, PidGains(1500.0, 0.275, 0.06875)),
        (2000.0, 0.30, PidGains(1200.0, 0.15, 0.0375)),
    ],
)
def test_ziegler_nichols_reproduces_the_thesis_table(
    kmax: float, tp: float, expected: PidGains
) -> None:
    gains = ziegler_nichols_pid(kmax, tp)
    assert_allclose(list(gains.as_dict().values()), list(expected.as_dict().values()), rtol=1e-12)


def test_the_shipped_pid_preset_keeps_the_thesis_ziegler_nichols_times() -> None:
    # Ti = Tp/2 and Td = Tp/8 from Tp = 0.45, 0.55, 0.3 s; only Kg was retuned (800, 1000, 800).
    for joint, tp in zip(JOINTS, (0.45, 0.55, 0.3), strict=True):
        preset = preset_gains("pid", joint)
        zn = ziegler_nichols_pid(2000.0, tp)
        assert (preset["ti"], preset["td"]) == pytest.approx((zn.ti, zn.td), rel=1e-12)


# --- Ziegler-Nichols, transient response (Table 4.1) --------------------------------------


@pytest.mark.parametrize("joint", JOINTS)
def test_reaction_curve_of_a_type_1_joint_is_its_ramp_asymptote(joint: int) -> None:
    # Q/V = (b/a2)/(s·(s²/a2 + (a1/a2)·s + 1)): the unit-step response tends to
    # (b/a2)·(t − a1/a2), so R = b/a2 and L = a1/a2 (joint 1: 0.06124 rad/(V·s), 29.7 ms).
    plant = CONTINUOUS[joint - 1]
    curve = transient_response(MODELS[joint])
    assert curve.slope == pytest.approx(plant.b / plant.a2, rel=1e-9)
    assert curve.delay == pytest.approx(plant.a1 / plant.a2, rel=1e-9)


def test_transient_response_rule_is_table_4_1() -> None:
    # Kg = 1.2/(R·L), Ti = 2·L, Td = L/2: R = 0.05 rad/(V·s), L = 0.03 s → 800 V/rad, 60 ms, 15 ms.
    gains = ziegler_nichols_transient_pid(0.05, 0.03)
    assert_allclose((gains.kg, gains.ti, gains.td), (800.0, 0.06, 0.015), rtol=1e-12)


# --- bad inputs ----------------------------------------------------------------------------

FIRST_ORDER = DiscreteModel(H, (0.5,), (1.0, -1.5), 0.5, (), (1.5,))  # 0.5/(z − 1.5): type 0


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: pd_by_pole_cancellation(MODELS[1], 1.0, 5.0), r"^pd design pole is 1\.0; it"),
        (lambda: pd_by_pole_cancellation(MODELS[1], 0.0, 5.0), r"^pd design pole is 0\.0;"),
        (lambda: pd_by_pole_cancellation(MODELS[1], -0.5, 5.0), r"pole is -0\.5; .*between 0"),
        (lambda: pd_by_pole_cancellation(MODELS[1], math.nan, 5.0), r"pole is nan"),
        (lambda: pd_by_pole_cancellation(MODELS[1], True, 5.0), r"pole is True"),
        (lambda: pd_by_pole_cancellation(MODELS[1], 0.8, 0.0), r"^pd design kv is 0\.0 1/s;"),
        (lambda: pd_by_pole_cancellation(MODELS[1], 0.8, -1.0), r"kv is -1\.0 1/s; .*positive"),
        (lambda: pd_by_pole_cancellation(MODELS[1], 0.8, math.inf), r"kv is inf 1/s"),
        (
            lambda: pd_by_pole_cancellation(MODELS[1], 0.8, 5.0, h=0.01),
            r"^sampling interval h is 0\.01 s but the model was sampled at 0\.005 s$",
        ),
        (
            lambda: pd_by_pole_cancellation(FIRST_ORDER, 0.5, 5.0),
            r"not type 1: its denominator has no root at z = 1",
        ),
        (lambda: slow_pole(FIRST_ORDER), r"^the model has no real pole in \(0, 1\)"),
        (lambda: pd_zero(PdGains(0.0, 0.0), H), r"undefined for kp = kd = 0"),
        (lambda: pd_zero(PdGains(1.0, 0.0), math.nan), r"^sampling interval h is nan s"),
        (lambda: ziegler_nichols_pid(0.0, 0.1), r"^ziegler-nichols kmax is 0\.0 V/rad"),
        (lambda: ziegler_nichols_pid(2000.0, math.nan), r"^ziegler-nichols tp is nan s"),
        (lambda: ziegler_nichols_transient_pid(-1.0, 0.1), r"^ziegler-nichols slope is -1\.0"),
        (lambda: ziegler_nichols_transient_pid(0.1, 0.0), r"^ziegler-nichols delay is 0\.0 s"),
        (lambda: joint_model(4), r"^joint is 4; it must be 1, 2 or 3$"),
        (lambda: ultimate_gain_and_period(True), r"^joint is True"),
        (lambda: ultimate_gain_and_period(1, h=-1.0), r"^sampling interval h is -1\.0 s"),
        (lambda: ultimate_sensitivity(MODELS[1], duration=0.1), r"duration is 0\.1 s; .*40·h"),
        (lambda: ultimate_sensitivity(MODELS[1], rtol=0.0), r"^ultimate-sensitivity rtol is 0"),
        (lambda: ultimate_sensitivity(MODELS[1], rtol=1.0), r"rtol is 1\.0; it must be < 1$"),
        (lambda: transient_response(MODELS[1], 0.0), r"^transient-response duration is 0\.0 s"),
        (lambda: proportional_loop_error(MODELS[1], -1.0, 10), r"^proportional gain kp is -1"),
        (lambda: proportional_loop_error(MODELS[1], 1.0, 0), r"^samples is 0; it must be a"),
    ],
)
def test_bad_design_inputs_are_refused_naming_the_parameter(
    call: Callable[[], object], message: str
) -> None:
    with pytest.raises(DesignError, match=message):
        call()
