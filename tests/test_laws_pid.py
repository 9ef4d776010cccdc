"""The fixed PD and PID laws (thesis §4.1.1 eq. 4.9, §4.1.2 eq. 4.11-4.15), stepped by hand."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from numpy.typing import NDArray
from scipy import signal

from puma_description.linear import linear_models
from puma_description.parameters import load_parameters
from puma_dsp.laws import (
    ControlLaw,
    GainError,
    LawError,
    PdGains,
    PdLaw,
    PidGains,
    PidLaw,
    Reference,
    make_law,
    pd_coefficients,
    pid_coefficients,
)

H = 0.005  # s, the thesis's 200 Hz
WIDE = 1e9  # V: an output limit the tests' errors never reach, so the law is linear
PD_1 = PdGains(kp=84.0, kd=1.995)  # §4.1.1 final gains, joint 1
PID_1 = PidGains(kg=800.0, ti=0.225, td=0.05625)  # §4.1.2 best gains, joint 1


def run(law: ControlLaw, errors: Sequence[float] | NDArray[np.float64]) -> NDArray[np.float64]:
    """Step ``law`` with measurement 0 and setpoint e(k), so that the error is e(k)."""
    return np.array([law.step(0.0, Reference(float(e))) for e in errors])


def random_errors(seed: int, n: int = 200) -> NDArray[np.float64]:
    return np.random.default_rng(seed).uniform(-1e-3, 1e-3, n)


def test_every_law_follows_the_control_law_protocol() -> None:
    laws = (
        (PdLaw(PD_1), "pd"),
        (PidLaw(PID_1), "pid"),
    )
    for law, name in laws:
        assert isinstance(law, ControlLaw)
        assert (law.name, law.h, law.u_limit) == (name, 0.005, 40.0)  # the defaults


# --- PD, eq. (4.9) ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("gains", "b0", "b1"),
    [
        # b0 = (Kp·h + Kd)/h = Kp + Kd/h, b1 = −Kd/h, h = 5 ms
        (PD_1, 84 + 399.0, -399.0),  # Kd/h = 1.995/0.005
        (PdGains(kp=84.0, kd=2.38), 84 + 476.0, -476.0),  # joint 2
        (PdGains(kp=84.0, kd=1.68), 84 + 336.0, -336.0),  # joint 3
        (PdGains(kp=24.0, kd=0.0), 24.0, 0.0),  # P only
    ],
)
def test_pd_coefficients_are_eq_4_9(gains: PdGains, b0: float, b1: float) -> None:
    assert_allclose(pd_coefficients(gains, H), (b0, b1), rtol=1e-13)
    assert_allclose(PdLaw(gains, H).coefficients, (b0, b1), rtol=1e-13)


def test_pd_zero_cancels_the_joint_1_zoh_pole() -> None:
    # Eq. 4.10: the zero is Kd/(Kp·h + Kd) = 1.995/2.415 = 0.8261, the thesis's "0.827" pole.
    b0, b1 = pd_coefficients(PD_1, H)
    assert -b1 / b0 == pytest.approx(0.8261, abs=1e-4)


@pytest.mark.parametrize("gains", [PD_1, PdGains(kp=84.0, kd=2.38), PdGains(kp=84.0, kd=1.68)])
def test_pd_response_to_a_unit_error_step(gains: PdGains) -> None:
    # e(k) = 1 for k ≥ 0, e(−1) = 0: u(0) = (Kp·h + Kd)/h = Kp + Kd/h, then u(k) = Kp.
    u = run(PdLaw(gains, H, u_limit=WIDE), np.ones(5))
    expected = [gains.kp + gains.kd / H] + [gains.kp] * 4
    assert_allclose(u, expected, rtol=1e-13)


def test_pd_error_is_reference_minus_measurement() -> None:
    # q_ref = 0.5, q = 0.3 → e = 0.2 rad; u(0) = 483 · 0.2 = 96.6 V (unclamped).
    law = PdLaw(PD_1, H, u_limit=WIDE)
    assert law.step(0.3, Reference(0.5)) == pytest.approx(96.6, rel=1e-12)
    # q_ref = 0.1, q = 0.3 → e = −0.2 rad; fresh law: u(0) = −96.6 V.
    assert PdLaw(PD_1, H, u_limit=WIDE).step(0.3, Reference(0.1)) == pytest.approx(-96.6)


@pytest.mark.parametrize(
    ("error", "expected"),
    [
        (0.1, [40.0, 8.4, 8.4]),  # u(0) = 48.3 V → clamped to 40; then Kp·0.1 = 8.4 V
        (-0.1, [-40.0, -8.4, -8.4]),
        (1.0, [40.0, 40.0, 40.0]),  # 483 V, then 84 V: both beyond the rail
        (0.04, [19.32, 3.36, 3.36]),  # 483 · 0.04 = 19.32 V: inside ±40, untouched
    ],
)
def test_pd_output_is_clamped_to_the_amplifier_rails(error: float, expected: list[float]) -> None:
    assert_allclose(run(PdLaw(PD_1, H), [error] * 3), expected, rtol=1e-12)


# --- PID, eq. (4.11)-(4.15) ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("gains", "q"),
    [
        # q0 = Kg(1 + Td/h), q1 = Kg(h/Ti − 2Td/h − 1), q2 = Kg·Td/h
        # joint 1: Td/h = 11.25, h/Ti = 1/45
        (PID_1, (800 * 12.25, 800 * (1 / 45 - 23.5), 800 * 11.25)),  # 9800, −18782.2, 9000
        # joint 2: Td/h = 13.75, h/Ti = 1/55
        (PidGains(1000.0, 0.275, 0.06875), (14750.0, 1000 * (1 / 55 - 28.5), 13750.0)),
        # joint 3: Td/h = 7.5, h/Ti = 1/30
        (PidGains(800.0, 0.15, 0.0375), (6800.0, 800 * (1 / 30 - 16.0), 6000.0)),
    ],
)
def test_pid_coefficients_are_eq_4_15(gains: PidGains, q: tuple[float, float, float]) -> None:
    assert_allclose(pid_coefficients(gains, H), q, rtol=1e-13)
    assert_allclose(PidLaw(gains, H).coefficients, q, rtol=1e-13)
    # q0 + q1 + q2 = Kg·h/Ti: the integral gain per sample
    assert sum(q) == pytest.approx(gains.kg * H / gains.ti, rel=1e-9)


def test_pid_joint_1_coefficients_in_numbers() -> None:
    # 9800, 800·(0.0222… − 23.5) = −18782.22…, 9000
    assert_allclose(pid_coefficients(PID_1, H), (9800.0, -18782.2222222, 9000.0), rtol=1e-10)


@pytest.mark.parametrize("error", [1e-3, -2e-4])
def test_pid_response_to_a_constant_error_is_a_discrete_pi_ramp(error: float) -> None:
    # Eq. 4.11 with e(k) = E, e(−1) = 0: u(0) = Kg·E·(1 + Td/h) (the derivative kick),
    # u(k) = Kg·E·(1 + k·h/Ti) for k ≥ 1 (P plus the rectangle-rule integral Σ_{i<k} E·h/Ti).
    n = 400
    u = run(PidLaw(PID_1, H, u_limit=WIDE), np.full(n, error))
    k = np.arange(n)
    expected = 800.0 * error * (1.0 + k * H / 0.225)
    expected[0] = 800.0 * error * (1.0 + 0.05625 / H)  # 9800·E
    assert_allclose(u, expected, rtol=1e-10)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_pid_velocity_form_equals_the_positional_form_eq_4_11(seed: int) -> None:
    # u(k) = Kg·[e(k) + (h/Ti)·Σ_{i=0}^{k−1} e(i) + (Td/h)·(e(k) − e(k−1))], e(−1) = 0.
    e = random_errors(seed)
    kg, ti, td = 1000.0, 0.275, 0.06875  # joint 2
    integral = np.concatenate(([0.0], np.cumsum(e)[:-1]))
    previous = np.concatenate(([0.0], e[:-1]))
    expected = kg * (e + H / ti * integral + td / H * (e - previous))
    u = run(PidLaw(PidGains(kg, ti, td), H, u_limit=WIDE), e)
    assert_allclose(u, expected, rtol=1e-9, atol=1e-9)


def test_pid_impulse_response_is_the_z_transform_eq_4_13() -> None:
    # U/E = (q0 + q1 z⁻¹ + q2 z⁻²)/(1 − z⁻¹) = (q0 z² + q1 z + q2)/(z² − z): impulse response
    # q0, q0 + q1, then q0 + q1 + q2 = Kg·h/Ti forever.
    q0, q1, q2 = pid_coefficients(PID_1, H)
    impulse = np.zeros(50)
    impulse[0] = 1e-3
    reference = signal.dlsim(([q0, q1, q2], [1.0, -1.0, 0.0], H), impulse)[1][:, 0]
    u = run(PidLaw(PID_1, H, u_limit=WIDE), impulse)
    assert_allclose(u, reference, rtol=1e-10, atol=1e-12)
    assert_allclose(u[:3], [9.8, 9.8 - 18.7822222, 800 * H / 0.225 * 1e-3], rtol=1e-6)


@pytest.mark.parametrize("seed", [4, 5])
def test_pid_response_to_any_error_is_the_filter_of_eq_4_13(seed: int) -> None:
    e = random_errors(seed)
    gains = PidGains(800.0, 0.15, 0.0375)  # joint 3
    reference = signal.lfilter(pid_coefficients(gains, H), [1.0, -1.0], e)
    assert_allclose(run(PidLaw(gains, H, u_limit=WIDE), e), reference, rtol=1e-9, atol=1e-9)


def _windup_pid(gains: PidGains, errors: Sequence[float], limit: float) -> list[float]:
    """The same velocity form storing the *unclamped* u: what the anti-windup avoids."""
    q0, q1, q2 = pid_coefficients(gains, H)
    u1 = e1 = e2 = 0.0
    out = []
    for e in errors:
        u1 = u1 + q0 * e + q1 * e1 + q2 * e2
        e1, e2 = e, e1
        out.append(min(max(u1, -limit), limit))
    return out


def test_pi_leaves_the_rail_as_soon_as_the_error_changes_sign() -> None:
    # Td = 0 (PI): 1 s of a constant 0.1 rad error puts the output on the +40 V rail and holds
    # it there (u(0) = Kg·0.1 = 80 V; then +Kg·h/Ti·0.1 = 1.78 V per sample); then e = −0.001.
    gains = PidGains(kg=800.0, ti=0.225, td=0.0)
    errors = [0.1] * 200 + [-0.001]
    u = run(PidLaw(gains, H), errors)
    assert u[-2] == 40.0
    # The stored u(k−1) is the clamped 40 V, so u(k) = 40 + q0·e(k) + q1·0.1 =
    # 40 − 800·0.001 + 800·(1/45 − 1)·0.1 = 40 − 0.8 − 78.22 = −39.02 V (inside the rails).
    assert u[-1] == pytest.approx(40.0 - 0.8 + 800.0 * (1 / 45 - 1.0) * 0.1, rel=1e-12)
    # A law storing the unclamped u would have wound up to 80 + 200·1.78 = 435.6 V, minus
    # 79.0 V, and still sit on the rail.
    assert _windup_pid(gains, errors, 40.0)[-1] == 40.0


def test_pid_leaves_the_rail_before_the_error_crosses_zero() -> None:
    # Joint-1 PID: 0.1 rad for 1 s (on the +40 V rail), then a ramp of −1 mrad per sample that
    # crosses zero 100 samples later.
    errors = np.concatenate((np.full(200, 0.1), 0.1 - 1e-3 * np.arange(1, 121)))
    u = run(PidLaw(PID_1, H), errors)
    crossing = int(np.argmax(errors < 0.0))  # first negative error, sample 300
    assert u[199] == 40.0
    # The increment q0·e(k) + q1·e(k−1) + q2·e(k−2) = Kg·[Δe(k) + (h/Ti)·e(k−1) + (Td/h)·Δ²e(k)]
    # turns negative at the kink: at sample 200, 800·(−0.001 + 0.1/45 − 11.25·0.001) = −8.02 V,
    # so the output leaves the rail there, at 31.98 V.
    assert u[200] == pytest.approx(40.0 + 800 * (-1e-3 + 0.1 / 45 - 11.25 * 1e-3), rel=1e-9)
    # The integral part (h/Ti)·e(k−1) then outweighs Δe = −1 mrad and puts it back on the rail
    # until e(k−1) < Ti/h · 1 mrad = 0.045 rad (sample 255); from there it falls steadily.
    assert u[230] == 40.0
    assert np.all(np.diff(u[256 : crossing + 1]) < 0.0) and u[256] < 40.0
    # Wound up (unclamped state), the output would still sit on the rail at the crossing.
    assert _windup_pid(PID_1, list(errors), 40.0)[crossing] == 40.0


def test_pid_error_step_that_saturates_swings_to_the_opposite_rail() -> None:
    # The price of clamping the stored u with derivative action (documented on PidLaw): for an
    # error step of 0.1 rad, u(0) = 980 V → 40 V, and the next increment (q0 + q1)·0.1 =
    # −898.2 V drives the output to −40 V; it then climbs by Kg·h/Ti·0.1 = 1.78 V per sample.
    u = run(PidLaw(PID_1, H), [0.1] * 4)
    assert_allclose(u, [40.0, -40.0, -40.0 + 1.7777778, -40.0 + 2 * 1.7777778], rtol=1e-7)


MAKERS: list[Callable[[], ControlLaw]] = [
    lambda: PdLaw(PD_1, H),
    lambda: PidLaw(PID_1, H),
]
MAKER_IDS = ["pd", "pid"]


@pytest.mark.parametrize("make", MAKERS, ids=MAKER_IDS)
def test_reset_restores_the_zero_state(make: Callable[[], ControlLaw]) -> None:
    e = random_errors(6, 50)
    law = make()
    first = run(law, e)
    continued = run(law, e)  # without a reset the stored past changes the response …
    assert not np.allclose(continued, first, rtol=1e-6, atol=0.0)
    law.reset()
    assert_array_equal(run(law, e), first)  # … after it, the fresh law's response again


@pytest.mark.parametrize("make", MAKERS, ids=MAKER_IDS)
@pytest.mark.parametrize(
    ("measurement", "reference"),
    [
        (math.nan, Reference(0.0)),
        (math.inf, Reference(0.0)),
        (0.0, Reference(math.nan)),
        (0.0, Reference(-math.inf)),
        (math.inf, Reference(math.inf)),  # inf − inf
        (0.0, Reference(0.0, qd=math.nan)),
        (0.0, Reference(0.0, qdd=math.inf)),
    ],
)
def test_non_finite_input_returns_nan_and_leaves_the_state(
    make: Callable[[], ControlLaw], measurement: float, reference: Reference
) -> None:
    e = random_errors(7, 6)
    law, clean = make(), make()
    before = run(law, e[:3])
    assert math.isnan(law.step(measurement, reference))  # no exception in the loop
    after = run(law, e[3:])
    # The next finite steps equal those of a law that never saw the faulty sample.
    assert_array_equal(np.concatenate((before, after)), run(clean, e))


# --- gains, h and u_limit are validated on construction -----------------------------------


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: PdGains(kp=-1.0, kd=0.0), r"^pd gain kp is -1\.0 V/rad; it must be a finite non-"),
        (lambda: PdGains(kp=1.0, kd=math.nan), r"^pd gain kd is nan V·s/rad; it must be a finite"),
        (lambda: PidGains(kg=math.inf, ti=0.2, td=0.0), r"^pid gain kg is inf V/rad"),
        (lambda: PidGains(kg=1.0, ti=0.0, td=0.0), r"pid gain ti is 0\.0 s; .* positive number$"),
        (lambda: PidGains(kg=1.0, ti=-0.1, td=0.0), r"pid gain ti is -0\.1 s"),
        (lambda: PidGains(kg=1.0, ti=0.1, td=-1e-3), r"pid gain td is -0\.001 s; .*non-negative"),
    ],
)
def test_bad_gains_are_refused_naming_gain_value_and_unit(
    build: Callable[[], object], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        build()


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"kg": "800", "ti": 0.2, "td": 0.1}, r"^pid gain kg of joint 2 is '800'; it must be"),
        ({"kg": True, "ti": 0.2, "td": 0.1}, r"^pid gain kg of joint 2 is True"),
        ({"kg": 1.0, "ti": -0.1, "td": 0.1}, r"^pid gain ti of joint 2 is -0\.1 s; it must be a "),
        ({"kg": 1.0, "ti": 0.1}, r"^missing pid gain td$"),
        ({"kg": 1.0, "ti": 0.1, "td": 0.0, "ki": 2.0}, r"^unknown pid gain ki; the pid gains"),
    ],
)
def test_gains_from_a_mapping_name_the_joint(values: dict[str, object], message: str) -> None:
    with pytest.raises(GainError, match=message):
        PidGains.from_mapping(values, joint=2)


def test_gains_are_floats_and_gain_errors_are_value_errors() -> None:
    gains = PdGains(kp=84, kd=2)
    assert (type(gains.kp), type(gains.kd)) == (float, float)
    assert gains.as_dict() == {"kp": 84.0, "kd": 2.0}
    assert issubclass(GainError, LawError) and issubclass(LawError, ValueError)


BUILDERS: list[Callable[[float, float], ControlLaw]] = [
    lambda h, u_limit: PdLaw(PD_1, h, u_limit),
    lambda h, u_limit: PidLaw(PID_1, h, u_limit),
]


@pytest.mark.parametrize(("build", "name"), list(zip(BUILDERS, MAKER_IDS, strict=True)))
@pytest.mark.parametrize(
    ("h", "u_limit", "message"),
    [
        (0.0, 40.0, r"sampling interval h is 0\.0 s; it must be a finite positive number"),
        (math.nan, 40.0, r"sampling interval h is nan s"),
        (H, -40.0, r"output limit u_limit is -40\.0 V; it must be a finite positive number"),
        (H, math.inf, r"output limit u_limit is inf V"),
    ],
)
def test_bad_sampling_interval_or_limit_is_refused(
    build: Callable[[float, float], ControlLaw], name: str, h: float, u_limit: float, message: str
) -> None:
    with pytest.raises(GainError, match=f"^{name} {message}"):
        build(h, u_limit)


@pytest.mark.parametrize("name", ["pd", "pid"])
@pytest.mark.parametrize("joint", [1, 2, 3])
def test_presets_settle_a_small_step_on_the_linear_joint_model(name: str, joint: int) -> None:
    # Closed loop on the thesis's decoupled model Q/V = b/(s³ + a1 s² + a2 s) (eq. 2.33), ZOH at
    # 5 ms, the law reading q(k) and its u(k) held for the next interval. A 1 mrad step keeps
    # u inside ±40 V (PID: u(0) = q0·1e-3 ≤ 14.75 V), so the loop is linear. Both are type-1
    # loops: the error of a step tends to 0; PD gives the thesis's overdamped response (§4.1.1).
    model = linear_models(load_parameters())[joint - 1]
    a, b, c, _, _ = signal.cont2discrete(
        signal.tf2ss([model.b], [1.0, model.a1, model.a2, 0.0]), H, "zoh"
    )
    law = make_law(name, joint)
    x = np.zeros((3, 1))
    q = np.empty(600)  # 3 s
    for k in range(q.size):
        q[k] = float((c @ x)[0, 0])
        u = law.step(q[k], Reference(1e-3))
        assert abs(u) < 40.0
        x = a @ x + b * u
    assert abs(q[-1] - 1e-3) < 1e-6  # within 0.1 % of the step after 3 s
    if name == "pd":
        assert q.max() <= 1e-3  # no overshoot
