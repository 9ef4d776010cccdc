"""The predictive laws of thesis §4.4: adapted Monoreg (eq. 4.63) and output feedback (4.68)."""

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
from puma_description.linear import DiscreteModel, holding_voltages
from puma_description.parameters import load_parameters
from puma_dsp.design.predictive import (
    monoreg_design,
    observable_form,
    output_feedback_design,
)
from puma_dsp.laws import ControlLaw, GainError, Reference, make_law
from puma_dsp.laws.model_gains import joint_model
from puma_dsp.laws.predictive import (
    MonoregGains,
    MonoregLaw,
    OutputFeedbackGains,
    OutputFeedbackLaw,
)

H = 0.005  # s
WIDE = 1e9  # V: an output limit the tests never reach
JOINTS = (1, 2, 3)
BAD_REFERENCES = (Reference(math.nan), Reference(0.0, math.inf), Reference(0.0, 0.0, math.nan))


def plant(joint: int) -> DiscreteModel:
    return joint_model(joint, H)


class Loop:
    """A law closed around a joint's ZOH difference equation, with an input disturbance (V).

    y(k) = −b1·y(k−1) − b2·y(k−2) − b3·y(k−3) + a1·v(k−1) + a2·v(k−2) + a3·v(k−3), v = u + d;
    the joint starts at rest at ``y0``.
    """

    def __init__(self, law: ControlLaw, model: DiscreteModel, y0: float = 0.0) -> None:
        self.law = law
        self.b = np.asarray(model.den) / model.den[0]
        self.a = np.asarray(model.num) / model.den[0]
        self.y = [y0] * 3
        self.u: list[float] = []  # the law's outputs
        self.v = [0.0] * 3  # the volts the joint got

    def plant_step(self, v: float) -> None:
        self.v.append(v)
        b, a, y, past = self.b, self.a, self.y, self.v
        y.append(-b[1] * y[-1] - b[2] * y[-2] - b[3] * y[-3]
                 + a[0] * past[-1] + a[1] * past[-2] + a[2] * past[-3])

    def step(self, setpoint: float, disturbance: float = 0.0) -> float:
        u = self.law.step(self.y[-1], Reference(setpoint))
        self.u.append(u)
        self.plant_step(u + disturbance)
        return u

    def run(self, setpoints: Sequence[float], disturbance: float = 0.0) -> NDArray[np.float64]:
        for s in setpoints:
            self.step(s, disturbance)
        return np.array(self.y[3:])


def monoreg(joint: int, alpha: float = 0.7, horizon: int = 10) -> MonoregLaw:
    return MonoregLaw(MonoregGains(alpha=alpha, horizon=horizon, joint=joint), H, WIDE)


def output_feedback(
    joint: int, horizon: int = 4, window: int = 10, compensation: float = 0.0
) -> OutputFeedbackLaw:
    gains = OutputFeedbackGains(alpha=0.95, horizon=horizon, window=window,
                                compensation=compensation, joint=joint)
    return OutputFeedbackLaw(gains, H, WIDE)


def random_setpoints(seed: int, n: int = 40) -> list[float]:
    return [float(s) for s in np.random.default_rng(seed).uniform(-0.05, 0.05, n)]


# --- Monoreg: the internal model and the coincidence --------------------------------------------


@pytest.mark.parametrize("joint", JOINTS)
def test_the_observable_form_realises_the_joint_model(joint: int) -> None:
    model = plant(joint)
    a, b, c = observable_form(model)
    num, den = signal.ss2tf(a, b[:, None], c[None, :], np.zeros((1, 1)))
    assert_allclose(den, model.den, atol=1e-12)
    assert_allclose(num[0, 1:], model.num, rtol=1e-9)


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize("horizon", [1, 4, 10, 50])
def test_the_prediction_over_h_steps_equals_simulating_the_model(joint: int, horizon: int) -> None:
    design = monoreg_design(plant(joint), 0.7, horizon)
    rng = np.random.default_rng(joint * 100 + horizon)
    x0, u = rng.normal(size=3), float(rng.normal())
    x = x0.copy()
    for _ in range(horizon):  # x(k+1) = A·x(k) + B·u, u held (eq. 4.59)
        x = design.a @ x + design.b * u
    assert math.isclose(design.predict(x0, u), float(design.c @ x), rel_tol=1e-9, abs_tol=1e-12)


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize(("alpha", "horizon"), [(0.7, 10), (0.3, 10), (0.9, 3), (0.5, 2)])
def test_the_law_makes_the_model_meet_the_reference_trajectory_h_samples_ahead(
    joint: int, alpha: float, horizon: int
) -> None:
    # Coincidence, eq. 4.48: with u(k) held H samples the model's error to Cp is α^H times
    # the error at k. The law rebuilds the state from past angles and volts, so this holds at
    # any sample of any history.
    loop = Loop(monoreg(joint, alpha, horizon), plant(joint))
    loop.run(random_setpoints(joint))
    y_k, cp = loop.y[-1], 0.02
    u = loop.step(cp)
    for _ in range(horizon - 1):
        loop.plant_step(u)
    assert math.isclose(cp - loop.y[-1], alpha**horizon * (cp - y_k), rel_tol=1e-6,
                        abs_tol=1e-12)


@pytest.mark.parametrize("joint", JOINTS)
def test_the_preset_closed_loop_is_stable_and_h_1_is_not(joint: int) -> None:
    model = plant(joint)
    preset = monoreg_design(model, 0.7, 10)
    poles = np.linalg.eigvals(preset.a - np.outer(preset.b, preset.feedback))
    assert np.all(np.abs(poles) < 0.87)  # 0.83, 0.86, 0.82 (complex pairs) and ≈ 0.23
    # H = 1 asks for y(k+1) itself: the law inverts the model, and its zero at −2.57 (outside
    # the unit circle) becomes a closed-loop pole
    one = monoreg_design(model, 0.7, 1)
    poles = np.linalg.eigvals(one.a - np.outer(one.b, one.feedback))
    assert np.min(np.abs(poles - min(model.zeros))) < 1e-6


@pytest.mark.parametrize("joint", JOINTS)
def test_the_law_on_the_model_is_its_state_feedback(joint: int) -> None:
    # x1 = y is measured and x2, x3 are rebuilt from the model's update, so stepping the law
    # equals simulating x(k+1) = (A − B·K)·x(k) + B·kr·Cp from rest
    law = monoreg(joint)
    design = law.design
    setpoints = random_setpoints(joint + 10)
    measured = Loop(law, plant(joint)).run(setpoints)
    closed = design.a - np.outer(design.b, design.feedback)
    x, expected = np.zeros(3), []
    for cp in setpoints:
        x = closed @ x + design.b * design.reference_gain * cp
        expected.append(x[0])
    assert_allclose(measured, expected, rtol=1e-8, atol=1e-13)


# --- output feedback: the inverse model and the compensation ------------------------------------


@pytest.mark.parametrize(
    ("joint", "inverse_gain", "sigma"),
    [  # §4.4.2.3: u1(k) = 24471.69 {y1(k+4) − 2.0552 y1(k+3) + 1.2439 y1(k+2) − 0.1887 y1(k+1)}
        (1, 24471.69, (-2.0552, 1.2439, -0.1887)),
        (2, 73701.39, (-2.1121, 1.3003, -0.1887)),
        (3, 18428.47, (-2.0352, 1.2234, -0.1884)),  # OCR'd; ours −2.0363, 1.2249, −0.1886
    ],
)
def test_the_inverse_models_are_the_thesis_printed_ones(
    joint: int, inverse_gain: float, sigma: tuple[float, float, float]
) -> None:
    design = output_feedback_design(plant(joint), 0.95, 4, 10)
    assert math.isclose(1.0 / design.gain, inverse_gain, rel_tol=2e-4)
    assert_allclose(design.b[1:], sigma, rtol=1.5e-3)


@pytest.mark.parametrize("compensation", [0.0, 1.0])
@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize("horizon", [1, 2, 3, 4, 7])
def test_the_law_solves_the_model_equation_at_k_plus_h_on_the_reference_trajectory(
    joint: int, horizon: int, compensation: float
) -> None:
    # On the exact model the mismatch ε is 0. Then u(k) must satisfy
    # Σ_j b_j·y*(k+H−j) = Σ_j a_j·u*(k+H−j): y* the trajectory α^i·y(k) + (1 − α^i)·Cp after k
    # and the measured angles up to k; u* = u(k) from k on and the past volts before.
    # (A short history: H = 1 inverts the model and is unstable, so rounding grows.)
    alpha, cp = 0.95, 0.03
    loop = Loop(output_feedback(joint, horizon, compensation=compensation), plant(joint))
    loop.run(random_setpoints(joint + 20, n=8))
    u = loop.step(cp)
    k = len(loop.y) - 2  # loop.y[k] is y(k), the angle the law just measured
    y_k = loop.y[k]

    def y_star(i: int) -> float:
        return alpha**i * y_k + (1 - alpha**i) * cp if i >= 1 else loop.y[k + i]

    def u_star(i: int) -> float:
        return u if i >= 0 else loop.u[i - 1]

    b, a = loop.b, loop.a
    left = sum(b[j] * y_star(horizon - j) for j in range(4))
    right = sum(a[j - 1] * u_star(horizon - j) for j in range(1, 4))
    assert math.isclose(left, right, rel_tol=1e-9, abs_tol=1e-15)


@pytest.mark.parametrize("joint", JOINTS)
def test_without_mismatch_h_4_is_proportional_control_with_gain_from_alpha(joint: int) -> None:
    # eq. 4.68 with y_r(k+i) = α^i·y + (1 − α^i)·Cp and σ(1) = 0: u = K·(Cp − y),
    # K = −α·σ(α)/δ(1) (joint 1: 0.95·0.00444/4.086e-5 = 103.1 V/rad)
    model = plant(joint)
    expected = -0.95 * np.polyval(model.den, 0.95) / np.polyval(model.num, 1.0)
    law = output_feedback(joint)
    assert math.isclose(law.design.proportional_gain, expected, rel_tol=1e-9)
    assert math.isclose(law.step(0.2, Reference(0.21)), expected * 0.01, rel_tol=1e-9)
    # the closed loop σ(z) + K·δ(z) is stable (0.96, 0.87, 0.23 for joint 1)
    assert np.all(np.abs(np.roots(np.polyadd(model.den, expected * np.array([0, *model.num]))))
                  < 0.97)


@pytest.mark.parametrize("window", [2, 3, 10, 25])
@pytest.mark.parametrize("horizon", [2, 4, 9])
def test_the_mismatch_weights_extrapolate_a_straight_line_exactly(
    window: int, horizon: int
) -> None:
    # ε(k − m) = c0 − c1·m lies on a line, so its least-squares line is itself and
    # Σ_m w_m·ε(k − m) = Σ_i b_(H−i)·(c0 + c1·i) over the target points i ≥ 1
    design = output_feedback_design(plant(1), 0.95, horizon, window)
    c0, c1 = 0.3, -0.02
    past = c0 - c1 * np.arange(window)
    targets = [(j, horizon - j) for j in range(4) if horizon - j >= 1]
    assert math.isclose(
        float(design.mismatch @ past), sum(design.b[j] * (c0 + c1 * i) for j, i in targets),
        rel_tol=1e-9, abs_tol=1e-15,
    )


@pytest.mark.parametrize("joint", JOINTS)
def test_without_the_compensation_a_constant_disturbance_leaves_d_over_k(joint: int) -> None:
    # The preset (§4.4.2.3's law): eq. 4.68 on y_r(k+i) = α^i·y(k) + (1 − α^i)·Cp is
    # u = K·(Cp − y) whatever the mismatch, so at rest K·(Cp − y) + d = 0: e = −d/K.
    # −13.7 V ≈ gravity on joint 2 at q = 0; joint 2: 13.7/121.6 = 0.113 rad.
    law = output_feedback(joint)
    loop = Loop(law, plant(joint))
    y = loop.run([0.01] * 3000, disturbance=-13.7)
    k = law.design.proportional_gain
    assert math.isclose(0.01 - y[-1], 13.7 / k, rel_tol=1e-6)
    # and every sample is the proportional law on the measured angle
    assert_allclose(loop.u, k * (0.01 - np.array(loop.y[2:-1])), rtol=1e-9, atol=1e-12)


def test_the_preset_has_no_compensation() -> None:
    # gains.yaml: compensation 0 on every joint, the law of §4.4.2.3's results
    for joint in JOINTS:
        law = make_law("output_feedback", joint)
        assert isinstance(law, OutputFeedbackLaw)
        assert law.gains.compensation == 0.0


@pytest.mark.parametrize("joint", JOINTS)
def test_the_compensation_removes_a_constant_input_disturbance(joint: int) -> None:
    # −13.7 V ≈ gravity on joint 2 at q = 0. Without the compensation it would leave
    # 13.7/K ≈ 0.1 rad; with it ε ramps and its slope supplies the missing volts.
    loop = Loop(output_feedback(joint, compensation=1.0), plant(joint))
    y = loop.run([0.01] * 600, disturbance=-13.7)
    assert abs(y[-1] - 0.01) < 1e-7
    assert math.isclose(loop.u[-1], 13.7, rel_tol=1e-6)


# --- both laws ----------------------------------------------------------------------------------

LAWS = ("monoreg", "output_feedback")


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize("angle", [0.0, 1.3, -2.0])
def test_a_law_started_at_rest_on_its_setpoint_gives_0_v(name: str, angle: float) -> None:
    # after reset the internal model is at rest at the first measured angle
    law = make_law(name, 2)
    for _ in range(3):
        assert law.step(angle, Reference(angle)) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("name", LAWS)
def test_the_registered_laws_follow_the_protocol_with_the_thesis_presets(name: str) -> None:
    expected = {"monoreg": (0.7, 10.0), "output_feedback": (0.95, 4.0)}[name]
    for joint in JOINTS:
        law = make_law(name, joint)
        assert isinstance(law, MonoregLaw | OutputFeedbackLaw)
        assert isinstance(law, ControlLaw)
        assert (law.name, law.h, law.u_limit, law.gains.joint) == (name, H, 40.0, joint)
        assert (law.gains.alpha, law.gains.horizon) == expected


@pytest.mark.parametrize("name", LAWS)
def test_a_non_finite_input_gives_nan_and_leaves_the_state_untouched(name: str) -> None:
    law, twin = make_law(name, 1), make_law(name, 1)
    angles = np.random.default_rng(3).uniform(-1e-2, 1e-2, 30)
    for k, y in enumerate(angles):
        if k in (0, 12):
            for bad in BAD_REFERENCES:
                assert math.isnan(law.step(float(y), bad))
            assert math.isnan(law.step(math.inf, Reference(0.0)))
        assert law.step(float(y), Reference(0.01)) == twin.step(float(y), Reference(0.01))


@pytest.mark.parametrize("name", LAWS)
def test_reset_forgets_the_past(name: str) -> None:
    law = make_law(name, 3)
    first = [law.step(0.001 * k, Reference(0.05)) for k in range(20)]
    law.reset()
    assert [law.step(0.001 * k, Reference(0.05)) for k in range(20)] == first


@pytest.mark.parametrize("name", LAWS)
def test_the_output_is_clamped(name: str) -> None:
    law = make_law(name, 1)
    assert law.step(0.0, Reference(10.0)) == 40.0
    assert law.step(0.0, Reference(-10.0)) == -40.0


@pytest.mark.parametrize(
    ("name", "gains", "message"),
    [
        ("monoreg", {"alpha": 1.0}, r"^monoreg gain alpha is 1.0 per sample; it must lie strictly"),
        ("monoreg", {"alpha": 1.5}, r"^monoreg gain alpha is 1.5 per sample"),
        ("monoreg", {"alpha": 0.0}, r"^monoreg gain alpha of joint 1 is 0.0 per sample"),
        ("monoreg", {"alpha": math.nan}, r"^monoreg gain alpha of joint 1 is nan"),
        ("monoreg", {"horizon": 0.0}, r"^monoreg gain horizon of joint 1 is 0.0 samples"),
        ("monoreg", {"horizon": 2.5}, r"^monoreg gain horizon is 2.5 samples; it must be a whole"),
        ("monoreg", {"horizon": math.inf}, r"^monoreg gain horizon of joint 1 is inf"),
        ("output_feedback", {"alpha": -0.1}, r"^output_feedback gain alpha of joint 1 is -0.1"),
        ("output_feedback", {"horizon": 0.5}, r"^output_feedback gain horizon is 0.5 samples"),
        ("output_feedback", {"window": 1.0}, r"^output_feedback gain window is 1.0 samples.*≥ 2"),
    ],
)
def test_a_bad_parameter_is_refused_naming_it(
    name: str, gains: dict[str, float], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        make_law(name, 1, gains=gains)


def test_gains_without_a_joint_cannot_build_the_law() -> None:
    with pytest.raises(GainError, match="monoreg is designed on its joint's model"):
        MonoregLaw(MonoregGains(alpha=0.7, horizon=10.0))


# --- on the plant -------------------------------------------------------------------------------


def peaks(law: str) -> list[float]:
    record = run_offline(RunOptions(law=law, sensors="ideal", scenario="standard"))
    return [m.peak_error_rad for m in record.metrics()]


def test_on_the_plant_monoreg_is_second_to_pid_and_output_feedback_is_poor() -> None:
    # Thesis §4.4.3, §4.5: PID best, Monoreg "a close second" (0.03, 0.03, 0.05 rad), better
    # than PD; output feedback poor (0.2, 0.3, 0.25). Ours: PID 0.003, 0.011, 0.002;
    # Monoreg 0.023, 0.032, 0.023; PD 0.09, 0.30, 0.07; output feedback 0.072, 0.21, 0.065.
    pid, pd, mono, of = (peaks(law) for law in ("pid", "pd", "monoreg", "output_feedback"))
    for j in range(3):
        assert pid[j] < mono[j] < min(pd[j], of[j])
    assert all(0.01 < e < 0.05 for e in mono)
    assert all(0.04 < e < 0.25 for e in of)
    assert of[1] > 0.1  # transient grade 3, as Table 7.2


def test_on_the_plant_monoreg_lags_the_move_by_the_horizon() -> None:
    # Cp is held over the horizon, so along a ramp of speed v the coincidence
    # y(k+H) − y(k) = v·H·h = (1 − α^H)·e asks for e = v·H·h/(1 − α^H): at the standard move's
    # top speed 0.441 rad/s, 0.441·0.05/0.972 = 22.7 mrad (joints 1, 3; joint 2 adds gravity)
    record = run_offline(RunOptions(law="monoreg", sensors="ideal", scenario="standard"))
    top = np.abs(record.plan.table.qd).max(axis=0)
    lag = top * 10 * H / (1 - 0.7**10)
    metrics = record.metrics()
    for j in (0, 2):
        assert math.isclose(metrics[j].peak_error_rad, lag[j], rel_tol=0.05)


def test_on_the_plant_monoreg_holds_gravity_with_its_static_gain() -> None:
    # At rest with u = V_hold the rebuilt state is x = y·(1, −(b2+b3), −b3) + u·(0, a2+a3, a3),
    # and K·(1, −(b2+b3), −b3) = kr, so eq. 4.63 gives u = kr·e/(1 + K2·(a2+a3) + K3·a3)
    record = run_offline(RunOptions(law="monoreg", sensors="ideal", scenario="standard"))
    law = make_law("monoreg", 2)
    assert isinstance(law, MonoregLaw)
    k, a = law.design.feedback, law.design.b
    static_gain = law.design.reference_gain / (1 + k[1] * (a[1] + a[2]) + k[2] * a[2])
    hold = holding_voltages(load_parameters(), record.q[-1])[1]
    assert math.isclose(record.metrics()[1].static_error_rad, abs(hold) / static_gain,
                        rel_tol=0.02)  # ≈ 7.4 V / 1416 V/rad = 5.2 mrad


def test_on_the_plant_output_feedback_has_poor_static_accuracy() -> None:
    # §4.4.3: "poor static accuracy". The preset is proportional control, so joint 2 ends the
    # setpoint step about V_hold/K off (≈ 0.1 rad, static grade 3).
    record = run_offline(RunOptions(law="output_feedback", sensors="ideal", scenario="setpoint"))
    error = np.abs(record.plan.table.q[-1] - record.q[-1])
    assert error[1] > 1e-2


def test_on_the_plant_the_compensated_output_feedback_leaves_no_static_error() -> None:
    # with §4.4.2.1's least-squares line the mismatch's slope cancels gravity (see the
    # disturbance test above)
    gains = tuple({"compensation": 1.0} for _ in JOINTS)
    record = run_offline(RunOptions(law="output_feedback", sensors="ideal", scenario="setpoint",
                                    gains=gains))
    final = record.q[-1]
    assert_allclose(final, record.plan.table.q[-1], atol=1e-5)
