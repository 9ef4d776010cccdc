"""Computed torque (thesis §6.2.1, eq. 6.3-6.6) and computed torque + adaptive PD (§6.2.2)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from numpy.testing import assert_allclose

from puma_bringup.offline import RunRecord, run_offline
from puma_bringup.options import RunOptions
from puma_description.dynamics import Dynamics, ModelVariant, Payload
from puma_description.parameters import load_parameters
from puma_dsp.laws import ControlLaw, GainError, Reference, Supervised, make_law
from puma_dsp.laws.adaptive_pd import AdaptivePdFeedback, initial_estimate
from puma_dsp.laws.base import KnowsPayload
from puma_dsp.laws.computed_torque import (
    ComputedTorqueApdGains,
    ComputedTorqueApdLaw,
    ComputedTorqueGains,
    ComputedTorqueLaw,
)
from puma_dsp.laws.feedforward import (
    Desired,
    Feedforward,
    JointInverse,
    forward_differences,
    joint_inverse,
)
from puma_sim.plant import Plant

H = 0.005  # s
JOINTS = (1, 2, 3)
LAWS = ("computed_torque", "computed_torque_apd")
HALF_GRAVITY = ModelVariant(gravity=0.5)
PARAMS = load_parameters()
MOTORS = PARAMS.motors


# --- a smooth test trajectory with its exact derivatives --------------------------------------
Q0, AMP, OMEGA, PHASE = (0.2, -0.8, 0.9), (0.4, -0.5, 0.6), (3.0, 2.0, 4.0), (0.3, 1.1, -0.7)


def smooth(t: float) -> Desired:
    """q*(t) = Q0 + A·sin(ωt + φ) per joint, with q̇*, q̈*, q⃛* differentiated by hand."""
    s = [math.sin(w * t + p) for w, p in zip(OMEGA, PHASE, strict=True)]
    c = [math.cos(w * t + p) for w, p in zip(OMEGA, PHASE, strict=True)]
    a, w = AMP, OMEGA
    return Desired(
        (Q0[0] + a[0] * s[0], Q0[1] + a[1] * s[1], Q0[2] + a[2] * s[2]),
        (a[0] * w[0] * c[0], a[1] * w[1] * c[1], a[2] * w[2] * c[2]),
        (-a[0] * w[0] ** 2 * s[0], -a[1] * w[1] ** 2 * s[1], -a[2] * w[2] ** 2 * s[2]),
        (-a[0] * w[0] ** 3 * c[0], -a[1] * w[1] ** 3 * c[1], -a[2] * w[2] ** 3 * c[2]),
    )


def rows(q: Callable[[float], tuple[float, float, float]], t: float) -> tuple[
    tuple[float, float, float], ...
]:
    """Reference.ahead at time t: the positions at t, t + h, t + 2h, t + 3h."""
    return tuple(q(t + i * H) for i in range(4))


def smooth_reference(joint: int, t: float) -> Reference:
    d = smooth(t)
    j = joint - 1
    return Reference(d.q[j], d.qd[j], d.qdd[j], rows(lambda s: smooth(s).q, t))


# --- eq. 6.3-6.5 ------------------------------------------------------------------------------
CUBIC = ((0.1, 0.7, -1.3, 2.9), (-0.4, -0.2, 0.8, -5.0), (1.0, 0.0, 3.0, 0.5))  # c0 … c3


@pytest.mark.parametrize("t", [0.0, 0.37, 2.0])
def test_forward_differences_are_eq_6_3_to_6_5_on_a_cubic(t: float) -> None:
    def q(s: float) -> tuple[float, float, float]:
        c1, c2, c3 = (c[0] + c[1] * s + c[2] * s**2 + c[3] * s**3 for c in CUBIC)
        return c1, c2, c3

    got = forward_differences(rows(q, t), H)
    # For q = c0 + c1·t + c2·t² + c3·t³ the forward differences are exact polynomials in h:
    # Δq/h = c1 + c2(2t + h) + c3(3t² + 3th + h²), Δ²q/h² = 2c2 + 6c3(t + h), Δ³q/h³ = 6c3,
    # i.e. the derivatives at t + h/2 (velocity, up to c3·h²/4), t + h (acceleration) and
    # any t (jerk).
    for j, (c0, c1, c2, c3) in enumerate(CUBIC):
        assert got.q[j] == pytest.approx(c0 + c1 * t + c2 * t**2 + c3 * t**3, abs=1e-14)
        assert got.qd[j] == pytest.approx(
            c1 + c2 * (2 * t + H) + c3 * (3 * t**2 + 3 * t * H + H**2), rel=1e-9
        )
        assert got.qdd[j] == pytest.approx(2 * c2 + 6 * c3 * (t + H), rel=1e-6)
        assert got.qddd[j] == pytest.approx(6 * c3, rel=1e-3)  # Δ³ over h³: rounding ~1e-16/h³


# --- the row is the plant's inverse -----------------------------------------------------------
@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize("t", [0.0, 0.41, 1.3])
def test_the_row_is_the_voltage_the_motor_equations_need(joint: int, t: float) -> None:
    # Independent route: F(t) from Dynamics.inverse (numpy), dF/dt by a central difference in
    # time (δ = 1e-5 s: truncation δ²·F'''/6 ≈ 1e-9 N·m/s, rounding ≈ 1e-10/δ), and the armature
    # equation V = L·di/dt + R·i + ke·N·q̇ with i = F/kt.
    dyn = Dynamics(PARAMS)
    j, delta = joint - 1, 1e-5

    def force(s: float) -> float:
        d = smooth(s)
        return float(dyn.inverse(d.q, d.qd, d.qdd)[j])

    rate = (force(t + delta) - force(t - delta)) / (2 * delta)
    kt = MOTORS.torque_constant[j]
    expected = (MOTORS.inductance[j] * rate + MOTORS.resistance[j] * force(t)) / kt + (
        MOTORS.emf_constant[j] * MOTORS.gear_ratio[j] * smooth(t).qd[j]
    )
    model = JointInverse(joint)
    assert model.torque_and_rate(smooth(t)) == pytest.approx((force(t), rate), rel=1e-7)
    assert model.volts(smooth(t)) == pytest.approx(expected, rel=1e-7, abs=1e-9)


def test_the_plant_driven_by_the_three_rows_follows_the_trajectory() -> None:
    # The plant (puma_sim.plant, its own gear factors and armature equation) started on
    # the trajectory, i(0) = F*(0)/kt, and driven for 0.5 s by the rows' volts held over 0.1 ms
    # steps (evaluated mid-step) stays on it to a few nrad: the held volts' error is O(dt²).
    start = smooth(0.0)
    torque = Dynamics(PARAMS).inverse(start.q, start.qd, start.qdd)
    plant = Plant(PARAMS)
    plant.set_state([*start.q, *start.qd, *(torque / np.asarray(MOTORS.torque_constant))])
    assert_allclose(plant.accelerations()[0], start.qdd, rtol=1e-12)
    models = [JointInverse(joint) for joint in JOINTS]
    dt, steps = 1e-4, 5000
    for n in range(steps):
        middle = smooth((n + 0.5) * dt)
        plant.step([m.volts(middle) for m in models], dt)
    assert_allclose(plant.state[0, :3], smooth(steps * dt).q, atol=1e-8)


# --- at rest: the holding voltages ------------------------------------------------------------
def at_rest(q: tuple[float, float, float]) -> Reference:
    return Reference(0.0, ahead=(q, q, q, q))


@pytest.mark.parametrize(
    ("variant", "expected"),
    [
        # The model file's test 2b: V = R·G(0)/kt with G(0) = (0, −43.71882, 0.06389) N·m (its
        # check values), R = 1.6 Ω, kt = (3.75984, 5.10840, 3.63518) N·m/A: (0, −13.6932,
        # +0.028121) V. The mismatch scenario's internal model supplies half of it.
        (ModelVariant(), (0.0, -13.6932, 0.028121)),
        (HALF_GRAVITY, (0.0, -6.8466, 0.0140605)),
    ],
)
def test_at_rest_the_law_gives_the_holding_voltages(
    variant: ModelVariant, expected: tuple[float, float, float]
) -> None:
    volts = [
        make_law("computed_torque", joint, model=variant).step(0.0, at_rest((0.0, 0.0, 0.0)))
        for joint in JOINTS
    ]
    assert_allclose(volts, expected, rtol=1e-4, atol=1e-12)


# --- no table: the documented fallback --------------------------------------------------------
def test_without_a_table_the_other_joints_stay_at_their_last_desired_positions() -> None:
    law = ComputedTorqueLaw(ComputedTorqueGains(joint=2), H, 1e9)
    pose = (0.3, -0.6, 1.2)
    law.step(0.0, at_rest(pose))
    assert law.feedforward.known == pose
    # No table: joint 2 at its own reference (with its velocity and acceleration), joints 1
    # and 3 at rest where the table last had them, zero jerk.
    got = law.step(0.0, Reference(-0.5, 0.2, -1.0))
    expected = joint_inverse(2).volts(
        Desired((0.3, -0.5, 1.2), (0.0, 0.2, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 0.0))
    )
    assert got == pytest.approx(expected, rel=1e-12)
    assert law.feedforward.known == (0.3, -0.5, 1.2)


def test_without_any_table_the_other_joints_are_taken_at_the_calibration_pose() -> None:
    law = ComputedTorqueLaw(ComputedTorqueGains(joint=3), H, 1e9)
    expected = joint_inverse(3).volts(Desired((0.0, 0.0, 0.4), (0.0,) * 3, (0.0,) * 3, (0.0,) * 3))
    assert law.step(0.4, Reference(0.4)) == pytest.approx(expected, rel=1e-12)


# --- the feedback layer ------------------------------------------------------------------------
def test_the_apd_identifier_is_fed_the_total_clamped_input() -> None:
    # Rebuild the law by hand from its documented parts: u = clamp(u_ff + u_fb, 40 V), the
    # feedback updated with e = q* − y, y and the previous *total* output.
    gains = ComputedTorqueApdGains(kv=0.4, mu=0.99, p0=1000.0, learning=0.0, forcing=0.0, joint=2)
    law = ComputedTorqueApdLaw(gains, H, 40.0)
    ff = Feedforward(JointInverse(2), H)
    fb = AdaptivePdFeedback(initial_estimate(2, H), 0.4, H, mu=0.99, p0=1000.0)
    applied = 0.0
    for k in range(200):
        t = k * H
        reference = smooth_reference(2, t)
        y = reference.q + 0.02 * math.sin(7.0 * t)  # a made-up tracking error
        expected = min(max(ff.volts(reference) + fb.update(reference.q - y, y, applied), -40.0),
                       40.0)
        applied = expected
        assert law.step(y, reference) == expected
    assert law.estimator.theta == fb.estimator.theta
    assert law.estimator is law.feedback.estimator


def test_the_apd_law_reports_its_estimator_and_fault() -> None:
    law = make_law("computed_torque_apd", 1)
    assert isinstance(law, Supervised)
    assert isinstance(law, ComputedTorqueApdLaw)
    assert law.fault == ""
    assert law.estimator.theta == pytest.approx(initial_estimate(1, H))


# --- inputs that must not change the state ----------------------------------------------------
def _bad_ahead(value: float) -> tuple[tuple[float, float, float], ...]:
    return ((0.1, 0.2, 0.3), (0.1, value, 0.3), (0.1, 0.2, 0.3), (0.1, 0.2, 0.3))


BAD_SAMPLES = [
    pytest.param(math.nan, Reference(0.1), id="measurement-nan"),
    pytest.param(0.0, Reference(math.nan), id="q-nan"),
    pytest.param(0.0, Reference(0.1, math.inf), id="qd-inf"),
    pytest.param(0.0, Reference(0.1, 0.0, -math.inf), id="qdd-inf"),
    pytest.param(0.0, Reference(0.1, ahead=_bad_ahead(math.nan)), id="ahead-nan"),
    pytest.param(0.0, Reference(0.1, ahead=_bad_ahead(math.inf)), id="ahead-inf"),
    pytest.param(0.0, Reference(0.1, ahead=_bad_ahead(1e300)), id="ahead-overflow"),
]


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize(("measurement", "reference"), BAD_SAMPLES)
def test_unusable_inputs_give_nan_and_leave_the_state_unchanged(
    name: str, measurement: float, reference: Reference
) -> None:
    law, twin = make_law(name, 2), make_law(name, 2)
    for k in range(5):
        for each in (law, twin):
            each.step(smooth(k * H).q[1] + 1e-3, smooth_reference(2, k * H))
    assert math.isnan(law.step(measurement, reference))
    for k in range(5, 10):
        reference_k = smooth_reference(2, k * H)
        assert law.step(reference_k.q, reference_k) == twin.step(reference_k.q, reference_k)


@pytest.mark.parametrize("name", LAWS)
def test_reset_returns_to_the_zero_state(name: str) -> None:
    law, fresh = make_law(name, 2), make_law(name, 2)
    for k in range(20):
        law.step(0.01, smooth_reference(2, k * H))
    law.reset()
    for k in range(5):
        assert law.step(0.0, Reference(0.3 * k)) == fresh.step(0.0, Reference(0.3 * k))


# --- construction errors name the bad value ---------------------------------------------------
@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: ComputedTorqueGains(joint=4), r"^computed_torque joint 4 is not a primary joint"),
        (lambda: ComputedTorqueLaw(ComputedTorqueGains()), r"^computed_torque .* name no joint"),
        (lambda: make_law("computed_torque", 1, gains={"kp": 1.0}),
         r"^unknown computed_torque gain kp; the computed_torque gains are $"),
        (lambda: make_law("computed_torque", 1, h=0.0),
         r"^computed_torque sampling interval h is 0\.0 s"),
        (lambda: make_law("computed_torque", 1, u_limit=-1.0),
         r"^computed_torque output limit u_limit is -1\.0 V"),
        (lambda: make_law("computed_torque_apd", 2, gains={"mu": 1.5}),
         r"^computed_torque_apd gain mu is 1\.5; it must lie in \(0, 1\]$"),
        (lambda: make_law("computed_torque_apd", 2, gains={"kv": 0.0}),
         r"^computed_torque_apd gain kv of joint 2 is 0\.0"),
        (lambda: make_law("computed_torque_apd", 2, gains={"forcing": 0.5}),
         r"^computed_torque_apd gain forcing is 0\.5; it must be 0 \(off\) or 1 \(on\)$"),
        (lambda: make_law("computed_torque_apd", 3, gains={"p0": math.nan}),
         r"^computed_torque_apd gain p0 of joint 3 is nan"),
    ],
)
def test_bad_gains_are_refused_naming_the_value(
    build: Callable[[], object], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        build()


# --- closed loop on the standard scenarios ----------------------------------------------------
@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str], RunRecord]:
    cases = [(law, scenario) for law in (*LAWS, "pid") for scenario in ("standard", "mismatch")]
    return {
        (law, scenario): run_offline(RunOptions(law=law, sensors="ideal", scenario=scenario))
        for law, scenario in cases
        if not (law == "pid" and scenario == "mismatch")
    }


def peaks(record: RunRecord) -> np.ndarray:
    return np.array([m.peak_error_rad for m in record.metrics()])


def statics(record: RunRecord) -> np.ndarray:
    return np.array([m.static_error_rad for m in record.metrics()])


def test_computed_torque_tracks_an_order_below_pid(runs: dict[tuple[str, str], RunRecord]) -> None:
    # Ideal sensors, standard move; PID 0.0027/0.0108/0.0015 rad. Feedforward alone: about
    # 1.4e-4/5.3e-3/5.3e-5 rad (thesis 5.5e-4/1e-3/3e-4). Joint 2's error is the fall of the
    # first samples (its current starts at 0 while the law assumes the holding current: an
    # impulse G2·L/R against the back-EMF damping, ≈ 1.4e-3 rad) plus the drift of the open
    # loop, unstable by gravity at q2 = −1 (e-folding ≈ 2.4 s), so it is bounded at PID/2.
    ratio = peaks(runs["computed_torque", "standard"]) / peaks(runs["pid", "standard"])
    assert ratio[0] < 0.1 and ratio[2] < 0.1
    assert ratio[1] < 0.5


def test_computed_torque_with_feedback_tracks_two_orders_below_pid(
    runs: dict[tuple[str, str], RunRecord],
) -> None:
    # With the adaptive PD layer (about 4e-5/2e-4/2e-5 rad, moving by a factor ≈ 2 with the
    # adaptive PD's identifier tuning) the ratio to PID is ≈ 1/70, 1/55, 1/70, and the static
    # error goes to rounding (thesis: 6e-11/5e-8/1e-10 rad).
    ratio = peaks(runs["computed_torque_apd", "standard"]) / peaks(runs["pid", "standard"])
    assert np.all(ratio < 1.0 / 20.0)
    assert np.all(statics(runs["computed_torque_apd", "standard"]) < 1e-9)


def test_model_mismatch_leaves_a_static_error_that_feedback_removes(
    runs: dict[tuple[str, str], RunRecord],
) -> None:
    # Internal gravity × 0.5. Alone, joint 2 lacks ≈ 12 N·m (3.7 V) at the end pose and,
    # with nothing to stop it, falls far past the thesis's 0.11 rad (its open loop has no
    # stiffness; here it ends ≈ 1.7 rad below the setpoint): > 0.1 rad is the thesis's claim.
    # With the PD layer (no integrator) the error is that voltage over Kp: 3.7 V / ≈ 3700 V/rad
    # ≈ 1e-3 rad, so < 2e-3 rad, and a hundredth of the thesis's feedforward-only figure.
    alone = statics(runs["computed_torque", "mismatch"])
    with_feedback = statics(runs["computed_torque_apd", "mismatch"])
    assert alone[1] > 0.1
    assert with_feedback[1] < 2e-3
    assert with_feedback[1] < alone[1] / 100.0


def test_the_laws_satisfy_the_protocol() -> None:
    for name in LAWS:
        law = make_law(name, 1)
        assert isinstance(law, ControlLaw)
        assert law.name == name and law.h == H


# --- a known payload (§6.2: "load variation can be accounted for, as long as the load variation
# is known") --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", LAWS)
def test_a_known_payload_adds_its_gravity_to_the_holding_voltages(name: str) -> None:
    # At rest V_j = R_j·G_j(q)/kt_j (eq. 6.6): the told law's extra volts are R/kt times the
    # payload's gravity in the plant's own model (at q = 0, 2.5 kg at the wrist centre:
    # ΔG = (0, −11.05, −0.468) N·m ≈ −m·g·(a2 + a3·…, a3), a2 = 0.4318 m).
    mot = PARAMS.motors
    plain = Dynamics(PARAMS)
    loaded = Dynamics(PARAMS, payload=Payload(2.5, PARAMS.payload_position))
    added = loaded.gravity(np.zeros(3)) - plain.gravity(np.zeros(3))
    for joint in JOINTS:
        told, untold = make_law(name, joint), make_law(name, joint)
        assert isinstance(told, KnowsPayload)
        told.set_payload(2.5)
        j = joint - 1
        rest = at_rest((0.0, 0.0, 0.0))
        extra = told.step(0.0, rest) - untold.step(0.0, rest)
        assert math.isclose(extra, mot.resistance[j] * added[j] / mot.torque_constant[j],
                            rel_tol=1e-6, abs_tol=1e-12)


def test_a_payload_is_kept_across_reset_and_removed_with_0_kg() -> None:
    law, plain = make_law("computed_torque", 2), make_law("computed_torque", 2)
    assert isinstance(law, KnowsPayload)
    rest = at_rest((0.0, 0.0, 0.0))
    law.set_payload(2.5)
    loaded = law.step(0.0, rest)
    law.reset()
    assert law.step(0.0, rest) == loaded
    law.set_payload(0.0)
    assert law.step(0.0, rest) == plain.step(0.0, rest)


@pytest.mark.parametrize("mass", [-1.0, math.nan, math.inf])
def test_a_bad_payload_is_refused_naming_it(mass: float) -> None:
    with pytest.raises(GainError, match=r"^computed_torque: a payload must be a finite mass"):
        law = make_law("computed_torque", 1)
        assert isinstance(law, KnowsPayload)
        law.set_payload(mass)


def test_only_the_laws_with_an_arm_model_know_a_payload() -> None:
    assert isinstance(make_law("computed_torque_apd", 1), KnowsPayload)
    assert not isinstance(make_law("pid", 1), KnowsPayload)


def test_the_payload_scenario_tells_computed_torque_and_payload_unknown_does_not() -> None:
    # The error the 2.5 kg adds to the standard move, Σ_k |Δe(k)| per joint (the campaign's
    # payload figure): told of the load, the feedforward supplies its gravity and only the
    # step's transient through the open loop remains (0.10 / 1.2 / 1.4 rad); kept from it,
    # joint 2's open loop falls (6.2 / 107 / 45 rad).
    def added(scenario: str) -> np.ndarray:
        record = run_offline(RunOptions(law="computed_torque", sensors="ideal",
                                        scenario=scenario))
        k0 = record.plan.start_step
        return np.asarray(record.plan.table.q - record.q[k0:])

    standard = added("standard")
    told = np.abs(added("payload") - standard).sum(axis=0)
    untold = np.abs(added("payload-unknown") - standard).sum(axis=0)
    assert max(told) < 1.75  # payload grade 2 (the thesis's 0.0149 / 0.213 / 0.0189: grade 1)
    assert max(untold) > 3.5  # grade 4
    assert np.all(told < untold / 10)
