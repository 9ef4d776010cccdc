"""Adaptive predictive control, thesis §5.5: gain-scheduled and adaptive Monoreg
(puma_dsp.laws.adaptive_monoreg), adaptive output feedback (puma_dsp.laws.adaptive_output_feedback)
and the float designs they redesign with."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from puma_bringup.offline import RunRecord, run_offline_batch
from puma_bringup.options import RunOptions
from puma_description.linear import LinearJointModel, holding_voltages, linear_models
from puma_description.parameters import load_parameters
from puma_dsp.design.predictive import (
    Den,
    Num,
    monoreg_characteristic,
    monoreg_design,
    monoreg_polynomials,
    schur_stable,
    third_order,
)
from puma_dsp.identification.increments import IdentifiedModel
from puma_dsp.laws import ControlLaw, GainError, Reference, Supervised, law_condition, make_law
from puma_dsp.laws.adaptive_monoreg import (
    AdaptiveMonoregGains,
    AdaptiveMonoregLaw,
    GainScheduledGains,
    GainScheduledLaw,
    monoreg_on,
)
from puma_dsp.laws.adaptive_output_feedback import (
    AdaptiveOutputFeedbackGains,
    AdaptiveOutputFeedbackLaw,
    inverse_model_on,
)
from puma_dsp.laws.model_gains import joint_model
from puma_dsp.laws.predictive import (
    MonoregGains,
    MonoregLaw,
    OutputFeedbackGains,
    OutputFeedbackLaw,
)
from puma_dsp.laws.schedule import ScheduleRow, table_5_2
from puma_msgs_py.faults import FaultKind

H = 0.005  # s
WIDE = 1e9  # V: an output limit the tests never reach
JOINTS = (1, 2, 3)
ADAPTIVE = ("adaptive_monoreg", "adaptive_output_feedback")
LAWS = ("gain_scheduled", *ADAPTIVE)


def padded(joint: int) -> tuple[Den, Num]:
    model = joint_model(joint, H)
    return third_order(model.den, model.num)


class Loop:
    """A law closed around σ(q)·y = δ(q)·(u + d), the padded third-order model (σ, δ), from
    rest at ``y0``; d is an input disturbance (V)."""

    def __init__(self, law: ControlLaw, model: tuple[Den, Num], y0: float = 0.0) -> None:
        self.law = law
        self.den, self.num = model
        self.y = [y0] * 3
        self.v = [0.0] * 3
        self.u: list[float] = []

    def step(self, setpoint: float, disturbance: float = 0.0) -> float:
        u = self.law.step(self.y[-1], Reference(setpoint))
        self.u.append(u)
        self.v.append(u + disturbance)
        (_, b1, b2, b3), (a1, a2, a3) = self.den, self.num
        y, v = self.y, self.v
        y.append(-b1 * y[-1] - b2 * y[-2] - b3 * y[-3] + a1 * v[-1] + a2 * v[-2] + a3 * v[-3])
        return u

    def run(self, setpoints: Sequence[float], disturbance: float = 0.0) -> list[float]:
        return [self.step(s, disturbance) for s in setpoints]


def random_setpoints(seed: int, n: int) -> list[float]:
    """A step every 20 samples to a random level in ±0.05 rad: steady excitation."""
    levels = np.random.default_rng(seed).uniform(-0.05, 0.05, n // 20 + 1)
    return [float(levels[k // 20]) for k in range(n)]


def adaptive_monoreg(
    joint: int, alpha: float = 0.7, horizon: int = 10, order: int = 3, limit: float = WIDE
) -> AdaptiveMonoregLaw:
    gains = AdaptiveMonoregGains(
        alpha=alpha, horizon=horizon, order=order, p0=1000.0, forgetting=0.99, joint=joint
    )
    return AdaptiveMonoregLaw(gains, H, limit)


def adaptive_output_feedback(
    joint: int, horizon: int = 4, order: int = 3, limit: float = WIDE
) -> AdaptiveOutputFeedbackLaw:
    gains = AdaptiveOutputFeedbackGains(
        alpha=0.95, horizon=horizon, window=10, order=order, p0=1000.0, forgetting=0.99,
        joint=joint,
    )
    return AdaptiveOutputFeedbackLaw(gains, H, limit)


# --- the float designs --------------------------------------------------------------------------


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_schur_stable_agrees_with_the_roots(degree: int) -> None:
    rng = np.random.default_rng(degree)
    for _ in range(400):
        pairs = rng.uniform(0.2, 1.3, degree // 2) * np.exp(1j * rng.uniform(0, np.pi, degree // 2))
        real = rng.uniform(-1.3, 1.3, degree % 2)
        roots = np.concatenate([pairs, np.conj(pairs), real])
        poly = [float(c) for c in np.real(np.poly(roots)) * rng.uniform(0.5, 2.0)]
        expected = bool(np.max(np.abs(roots)) < 1.0)
        assert schur_stable(poly) is expected, poly
    assert schur_stable((1.0, -0.5, 0.0, 0.0))  # trailing zeros are roots at 0
    assert not schur_stable((1.0, math.nan, 0.1))
    assert not schur_stable((1.0, -1.0))  # a root on the circle is not inside it


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize(("alpha", "horizon"), [(0.7, 10), (0.1, 3), (0.9, 20), (0.5, 1)])
def test_the_monoreg_closed_loop_is_the_state_feedbacks_with_a_dead_beat_observer(
    joint: int, alpha: float, horizon: int
) -> None:
    # σR + δS = z²·det(zI − A + B·K): the rebuilt states add two poles at 0
    den, num = padded(joint)
    poly = monoreg_polynomials(den, num, alpha, horizon)
    design = monoreg_design(joint_model(joint, H), alpha, horizon)
    expected = np.poly(design.a - np.outer(design.b, design.feedback))
    assert_allclose(monoreg_characteristic(den, num, poly), expected, atol=1e-12)
    assert math.isclose(poly.kr, design.reference_gain, rel_tol=1e-12)


def test_a_second_order_model_padded_to_third_order_gives_its_own_monoreg_design() -> None:
    # (n1·z + n2)/(z² + b1·z + b2) in observable form, 2×2: C·A^H and P by matrix powers
    b1, b2, n1, n2, alpha, horizon = -1.8, 0.8, 2e-5, 1.5e-5, 0.6, 7
    a = np.array([[-b1, 1.0], [-b2, 0.0]])
    b = np.array([n1, n2])
    free = np.linalg.matrix_power(a, horizon)[0]
    p = sum(float(np.linalg.matrix_power(a, i)[0] @ b) for i in range(horizon))
    k = ((1 - alpha**horizon) * np.array([1.0, 0.0]) + free - np.array([1.0, 0.0])) / p
    poly = monoreg_polynomials(*third_order((1.0, b1, b2), (n1, n2)), alpha, horizon)
    # x2(k) = −b2·y(k−1) + n2·u(k−1): u = kr·Cp − k1·y − k2·x2
    assert_allclose(
        (poly.kr, poly.s0, poly.s1, poly.s2, poly.r1, poly.r2),
        ((1 - alpha**horizon) / p, k[0], -k[1] * b2, 0.0, k[1] * n2, 0.0),
        rtol=1e-10,
    )


# --- frozen at the true model: the fixed laws, sample for sample --------------------------------


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize(("alpha", "horizon"), [(0.7, 10), (0.1, 3)])
def test_adaptive_monoreg_at_the_true_model_is_the_fixed_law_sample_for_sample(
    joint: int, alpha: float, horizon: int
) -> None:
    # With order 3, θ0 is the joint's ZOH model; on that plant every prediction error is 0 to
    # rounding, so RLS leaves θ where it is: the estimator stays frozen at the true model
    # while it runs, and every redesign reproduces eq. 4.63's fixed design.
    adaptive = adaptive_monoreg(joint, alpha, horizon)
    fixed = MonoregLaw(MonoregGains(alpha=alpha, horizon=horizon, joint=joint), H, WIDE)
    theta0 = adaptive.estimator.theta
    setpoints = random_setpoints(joint, 400)
    u_adaptive = Loop(adaptive, padded(joint)).run(setpoints)
    u_fixed = Loop(fixed, padded(joint)).run(setpoints)
    assert_allclose(u_adaptive, u_fixed, rtol=1e-9, atol=1e-9)
    assert adaptive.estimator.health.updates > 350  # it did run
    assert_allclose(adaptive.estimator.theta[:-1], theta0[:-1], rtol=1e-9)
    assert abs(adaptive.estimator.theta[-1]) < 1e-12  # the offset w (rad/s)
    assert (adaptive.fallbacks, adaptive.fault) == (0, "")


@pytest.mark.parametrize("joint", JOINTS)
@pytest.mark.parametrize("horizon", [4, 7])
def test_adaptive_output_feedback_at_the_true_model_is_the_fixed_law_sample_for_sample(
    joint: int, horizon: int
) -> None:
    # as above, with the internal model, the mismatch line and the inverse model (eq. 5.91)
    adaptive = adaptive_output_feedback(joint, horizon)
    gains = OutputFeedbackGains(alpha=0.95, horizon=horizon, window=10, compensation=1.0,
                                joint=joint)
    fixed = OutputFeedbackLaw(gains, H, WIDE)
    setpoints = random_setpoints(joint + 3, 400)
    u_adaptive = Loop(adaptive, padded(joint)).run(setpoints)
    u_fixed = Loop(fixed, padded(joint)).run(setpoints)
    assert_allclose(u_adaptive, u_fixed, rtol=1e-9, atol=1e-9)
    assert (adaptive.fallbacks, adaptive.fault) == (0, "")


@pytest.mark.parametrize("joint", JOINTS)
def test_a_one_row_schedule_is_the_fixed_monoreg_law(joint: int) -> None:
    schedule = (ScheduleRow(1.0, 0.7, 10),)
    scheduled = GainScheduledLaw(GainScheduledGains(4.0, joint=joint, schedule=schedule), H, WIDE)
    fixed = MonoregLaw(MonoregGains(alpha=0.7, horizon=10, joint=joint), H, WIDE)
    setpoints = random_setpoints(joint + 6, 300)
    assert_allclose(
        Loop(scheduled, padded(joint)).run(setpoints), Loop(fixed, padded(joint)).run(setpoints),
        rtol=1e-9, atol=1e-9,
    )


# --- the estimate converges ---------------------------------------------------------------------


def increment_theta(den: Den, num: Num, order: int, disturbance: float) -> list[float]:
    """θ = (c1[, c2], g1, g2[, g3], w) of σ = (z − 1)·σ', g = δ's coefficients/h and
    w = δ(1)·d/h for an input disturbance d (V): the model in speeds Δy/h."""
    _, b1, b2, _ = den
    c1, c2 = b1 + 1.0, b2 + b1 + 1.0
    g = [n / H for n in num]
    w = sum(num) * disturbance / H
    if order == 2:
        return [c1, g[0], g[1], w]
    return [c1, c2, *g, w]


@pytest.mark.parametrize("joint", JOINTS)
def test_the_order_3_estimate_converges_to_a_changed_joint(joint: int) -> None:
    # The plant: the joint with 1.6× the inertia (b and a2 scaled by 1/1.6, eq. 2.33, a
    # payload-like change) and a −5 V input disturbance (gravity-like). Noise-free data of
    # the model's own structure: RLS finds it, θ0's weight decaying as μ^k (0.99^2500 ≈ 1e-11).
    base = linear_models(load_parameters())[joint - 1]
    changed = LinearJointModel(joint, base.b / 1.6, base.a1, base.a2 / 1.6).zoh(H)
    model = third_order(changed.den, changed.num)
    law = adaptive_monoreg(joint, limit=40.0)
    Loop(law, model).run(random_setpoints(joint, 2500), disturbance=-5.0)
    assert_allclose(law.estimator.theta, increment_theta(*model, 3, -5.0), rtol=1e-6)
    assert law.model == law.identifier.model(law.estimator.theta)  # designed on, no fallback


@pytest.mark.parametrize(("gain", "pole"), [(60.0, 20.0), (250.0, 45.0)])
def test_the_order_2_estimate_converges_to_a_second_order_joint(gain: float, pole: float) -> None:
    # K/(s(s + a)) sampled with a ZOH: the thesis's second-order model (§5.5.1.1) exactly
    num, den, _ = signal.cont2discrete(([gain], [1.0, pole, 0.0]), H, "zoh")
    model = third_order(tuple(np.trim_zeros(np.ravel(den), "f")),
                        tuple(np.trim_zeros(np.ravel(num), "f")))
    law = adaptive_monoreg(1, alpha=0.5, horizon=10, order=2, limit=40.0)
    loop = Loop(law, model)
    loop.run(random_setpoints(11, 2500), disturbance=3.0)
    assert_allclose(law.estimator.theta, increment_theta(*model, 2, 3.0), rtol=1e-6)
    assert law.model == law.identifier.model(law.estimator.theta)  # designed on, no fallback
    # with h = δ(1)·d in the design (kh·h), the 3 V disturbance leaves no static error
    loop.run([0.02] * 300, disturbance=3.0)
    assert abs(loop.y[-1] - 0.02) < 1e-9


# --- the schedule -------------------------------------------------------------------------------


def test_table_5_2_is_the_thesis_schedule() -> None:
    # §5.5.2.1: first 32 % α = 0.1, H = 3; next 18 % 0.25, 5; 14 % 0.4, 7; 16 % 0.6, 10;
    # 16 % 0.75, 15; final 4 % 0.9, 20
    assert table_5_2() == (
        (0.32, 0.1, 3), (0.18, 0.25, 5), (0.14, 0.4, 7), (0.16, 0.6, 10), (0.16, 0.75, 15),
        (0.04, 0.9, 20),
    )


@pytest.mark.parametrize(
    ("duration", "switches"),
    [  # row starts at 0, 32, 50, 64, 80, 96 % of T, in samples of 5 ms
        (4.0, (0, 256, 400, 512, 640, 768)),
        (1.0, (0, 64, 100, 128, 160, 192)),
        (2.5, (0, 160, 250, 320, 400, 480)),
    ],
)
def test_the_schedule_switches_at_the_tables_times(
    duration: float, switches: tuple[int, ...]
) -> None:
    law = make_law("gain_scheduled", 1, gains={"duration": duration})
    assert isinstance(law, GainScheduledLaw)
    assert law.switch_samples == switches
    used = []
    for k in range(switches[-1] + 100):
        used.append(law.tuning)
        law.step(0.001 * k, Reference(0.002 * k))
        if k == 30:  # a refused sample is no sample: the clock does not advance
            assert math.isnan(law.step(math.nan, Reference(0.0)))
    changes = [k for k in range(1, len(used)) if used[k] != used[k - 1]]
    assert changes == list(switches[1:])
    assert [used[k] for k in switches] == list(table_5_2())
    assert law.tuning == table_5_2()[-1]  # after T the last row stays
    law.reset()
    assert law.tuning == table_5_2()[0]


def test_before_its_first_switch_the_schedule_is_its_first_rows_law() -> None:
    schedule = (ScheduleRow(0.5, 0.7, 10), ScheduleRow(0.5, 0.3, 4))
    scheduled = GainScheduledLaw(GainScheduledGains(1.0, joint=2, schedule=schedule), H, WIDE)
    fixed = MonoregLaw(MonoregGains(alpha=0.7, horizon=10, joint=2), H, WIDE)
    loops = Loop(scheduled, padded(2)), Loop(fixed, padded(2))
    u = [[loop.step(s) for loop in loops] for s in random_setpoints(4, 101)]
    assert_allclose([pair[0] for pair in u[:100]], [pair[1] for pair in u[:100]], rtol=1e-9)
    assert not math.isclose(u[100][0], u[100][1], rel_tol=1e-3)  # sample 100 = 0.5 s: row 2


# --- faults and refusals ------------------------------------------------------------------------


@pytest.mark.parametrize("name", LAWS)
def test_a_non_finite_or_absurd_input_gives_nan_and_leaves_the_state_untouched(name: str) -> None:
    law, twin = make_law(name, 2), make_law(name, 2)
    angles = np.random.default_rng(3).uniform(-1e-2, 1e-2, 40)
    bad = [
        (0.0, Reference(math.nan)), (0.0, Reference(0.0, math.inf)),
        (0.0, Reference(0.0, 0.0, math.nan)), (math.inf, Reference(0.0)),
        (1e7, Reference(0.0)), (0.0, Reference(-1e7)),  # beyond INPUT_LIMIT = 1e6 rad
    ]
    for k, y in enumerate(angles):
        if k in (0, 17):
            for measurement, reference in bad:
                assert math.isnan(law.step(measurement, reference))
        assert law.step(float(y), Reference(0.01)) == twin.step(float(y), Reference(0.01))
    estimator = getattr(law, "estimator", None)
    if estimator is not None:
        other = getattr(twin, "estimator")  # noqa: B009
        assert estimator.theta == other.theta
        assert estimator.covariance == other.covariance
        assert estimator.health == other.health


def wired_backwards(joint: int) -> tuple[Den, Num]:
    den, (a1, a2, a3) = padded(joint)
    return den, (-a1, -a2, -a3)


@pytest.mark.parametrize("name", ADAPTIVE)
@pytest.mark.parametrize("joint", [1, 3])
def test_a_bad_estimate_keeps_the_last_good_design_and_sets_the_fault(
    name: str, joint: int
) -> None:
    # a motor wired backwards: the estimate's gain δ(1) turns negative, no design is made on
    # it, the law keeps the design it had and says so, and the output stays finite
    law = make_law(name, joint)
    assert isinstance(law, AdaptiveMonoregLaw | AdaptiveOutputFeedbackLaw)
    initial = law.design
    loop = Loop(law, wired_backwards(joint))
    for k, s in enumerate(random_setpoints(joint, 400)):
        before, fallbacks = law.design, law.fallbacks
        assert math.isfinite(loop.step(s)), k
        if law.fallbacks > fallbacks:
            assert law.design == before
    assert law.fallbacks > 0
    assert re.match(
        r"^estimate θ = \(.*\) has a non-positive gain δ\(1\)/h = -[0-9.e-]+ rad/\(V·s\); "
        r"keeping the last good gains$", law.fault,
    ), law.fault
    assert law_condition(law)["law_fault"] == law.fault
    law.reset()
    assert (law.fault, law.fallbacks, law.design) == ("", 0, initial)


def test_the_designs_refuse_an_estimate_they_cannot_control() -> None:
    den, num = padded(1)
    model = IdentifiedModel(den, num, 0.0)
    # H = 1 inverts the model: its zero at −2.57 becomes a closed-loop pole
    assert monoreg_on(model, 0.7, 1) == "gives an unstable closed loop"
    assert isinstance(monoreg_on(model, 0.7, 2), tuple)
    backwards = IdentifiedModel(den, (-num[0], -num[1], -num[2]), 0.0)
    assert monoreg_on(backwards, 0.7, 10) == "gives no Monoreg design (P ≤ 0 or non-finite gains)"
    refused = inverse_model_on(backwards, 0.97, 4)
    assert isinstance(refused, str)
    assert refused.startswith("gives an inverse model with a non-positive gain -")
    # H = 4 is u = K·(Cp − y) with K = −α·σ(α)/δ(1): positive only for α between the slow
    # pole 0.827 and 1 (σ(α) < 0 there); α = 0.5 gives K = −544 V/rad, positive feedback
    assert inverse_model_on(model, 0.5, 4) == "gives an unstable closed loop"


@pytest.mark.parametrize(
    ("name", "gains", "message"),
    [
        ("adaptive_monoreg", {"alpha": 1.0}, r"^adaptive_monoreg gain alpha is 1.0 per sample"),
        ("adaptive_monoreg", {"horizon": 2.5}, r"^adaptive_monoreg gain horizon is 2.5 samples"),
        ("adaptive_monoreg", {"order": 4.0}, r"^adaptive_monoreg gain order is 4.0; it must be 2"),
        ("adaptive_monoreg", {"forgetting": 1.5}, r"^adaptive_monoreg gain forgetting is 1.5;"),
        ("adaptive_monoreg", {"p0": 0.0}, r"^adaptive_monoreg gain p0 of joint 1 is 0.0"),
        ("adaptive_monoreg", {"horizon": 1.0},
         r"^adaptive_monoreg design on joint 1's model with alpha = 0.1, horizon = 1.0 fails: "
         r"it gives an unstable closed loop"),
        ("adaptive_output_feedback", {"window": 1.0},
         r"^adaptive_output_feedback gain window is 1.0 samples"),
        ("adaptive_output_feedback", {"order": math.nan},
         r"^adaptive_output_feedback gain order of joint 1 is nan"),
        ("adaptive_output_feedback", {"alpha": 0.5},
         r"^adaptive_output_feedback design on joint 1's model with alpha = 0.5, horizon = 4.0 "
         r"fails: it gives an unstable closed loop"),
        ("gain_scheduled", {"duration": 0.0}, r"^gain_scheduled gain duration of joint 1 is 0.0 s"),
        ("gain_scheduled", {"duration": math.inf}, r"^gain_scheduled gain duration of joint 1 is"),
    ],
)
def test_a_bad_gain_is_refused_naming_it(
    name: str, gains: dict[str, float], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        make_law(name, 1, gains=gains)


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ([(0.5, 0.1, 3), (0.4, 0.5, 5)], r"^gain_scheduled schedule shares add up to 0.9"),
        ([(0.5, 0.1, 3), (0.5, 1.2, 5)], r"^gain_scheduled schedule row 2 alpha is 1.2 per"),
        ([(1.0, 0.1, 0)], r"^gain_scheduled schedule row 1 horizon is 0.0 samples"),
        ([(1.0, 0.1, 2.5)], r"^gain_scheduled schedule row 1 horizon is 2.5 samples"),
        ([(0.0, 0.1, 3), (1.0, 0.1, 3)], r"^gain_scheduled schedule row 1 share is 0.0"),
        ([(1.0, math.nan, 3)], r"^gain_scheduled schedule row 1 alpha is nan; it must be a"),
        ([], r"^gain_scheduled schedule is \(\); it must be a non-empty list"),
    ],
)
def test_a_bad_schedule_is_refused_naming_the_row(
    rows: list[tuple[float, float, float]], message: str
) -> None:
    schedule = tuple(ScheduleRow(*row) for row in rows)  # type: ignore[arg-type]
    with pytest.raises(GainError, match=message):
        GainScheduledGains(4.0, joint=1, schedule=schedule)


@pytest.mark.parametrize("name", LAWS)
def test_the_registered_laws_follow_the_protocol_with_the_thesis_presets(name: str) -> None:
    presets = {  # §5.5.1.2 (the α = 0.1 run), §5.5.2.1, §5.5.3.2
        "adaptive_monoreg": {"alpha": (0.1,) * 3, "horizon": (10.0, 10.0, 5.0)},
        "gain_scheduled": {"duration": (4.0,) * 3},
        "adaptive_output_feedback": {"alpha": (0.97,) * 3, "horizon": (4.0,) * 3},
    }[name]
    for joint in JOINTS:
        law = make_law(name, joint)
        assert isinstance(law, ControlLaw)
        assert (law.name, law.h) == (name, H)
        for key, values in presets.items():
            assert getattr(getattr(law, "gains"), key) == values[joint - 1]  # noqa: B009
        if name in ADAPTIVE:
            assert isinstance(law, Supervised) and law.fault == ""
            assert law_condition(law)["estimator_updates"] == "0"


# --- on the plant -------------------------------------------------------------------------------

THESIS_PEAKS = {  # rad, ideal simulation, the thesis's unstated trajectory
    "adaptive_monoreg": (0.01, 0.01, 0.018),  # §5.5.1.2, α = 0.1
    "gain_scheduled": (0.01, 0.01, 0.018),  # §5.5.2.2
    "adaptive_output_feedback": (0.51, 0.53, 0.22),  # §5.5.3.2
}


@pytest.fixture(scope="module")
def standard() -> dict[tuple[str, str], RunRecord]:
    runs: dict[tuple[str, str], RunRecord] = {}
    for sensors, laws in (("ideal", (*LAWS, "monoreg", "output_feedback")), ("hardware", LAWS)):
        options = [RunOptions(law=law, sensors=sensors) for law in laws]
        for law, record in zip(laws, run_offline_batch(options), strict=True):
            runs[law, sensors] = record
    return runs


def peaks(record: RunRecord) -> np.ndarray:
    return np.array([m.peak_error_rad for m in record.metrics()])


def test_on_the_plant_adaptive_monoreg_lags_by_its_horizon_and_beats_the_fixed_law(
    standard: dict[tuple[str, str], RunRecord],
) -> None:
    # As the fixed law (test_laws_predictive), Cp held over the horizon leaves a lag of
    # v·H·h/(1 − α^H) at the top speed 0.441 rad/s: 0.0221, 0.0221, 0.0110 rad with α = 0.1,
    # H = 10, 10, 5 (ours 0.0220, 0.0220, 0.0110; the thesis 0.01, 0.01, 0.018 on its own,
    # unstated trajectory). The estimated offset absorbs gravity, so joint 2 lags no more than
    # the others, and the fixed law (0.023, 0.032, 0.023) is beaten on every joint (§5.5.4).
    record = standard["adaptive_monoreg", "ideal"]
    top = np.abs(record.plan.table.qd).max(axis=0)
    horizon = np.array([10, 10, 5])
    assert_allclose(peaks(record), top * horizon * H / (1 - 0.1**horizon), rtol=0.05)
    assert np.all(peaks(record) < peaks(standard["monoreg", "ideal"]))
    # static: 3e-8, 8e-7, 2e-8 rad (the fixed law leaves 5.3 mrad of gravity sag on joint 2),
    # inside Table 7.1's grade-2 bands (joint 1 < 1e-5, joints 2-3 < 1e-3)
    assert all(m.static_error_rad < 1e-5 for m in record.metrics())


def test_on_the_plant_the_gain_schedule_lags_by_the_row_in_use_and_sags_at_the_end(
    standard: dict[tuple[str, str], RunRecord],
) -> None:
    # quasi-static lag v(t)·H·h/(1 − α^H) of the row in use peaks at 2.56 s, in the (0.6, 10)
    # row: 0.0222 rad (ours 0.0235, 0.0291 with gravity, 0.0216; the thesis 0.01, 0.01, 0.018)
    record = standard["gain_scheduled", "ideal"]
    qd = np.abs(record.plan.table.qd)
    law = make_law("gain_scheduled", 1)
    assert isinstance(law, GainScheduledLaw)
    rows = np.searchsorted(law.switch_samples, np.arange(len(qd)), side="right") - 1
    lag = np.array([r.horizon * H / (1 - r.alpha**r.horizon) for r in table_5_2()])[rows]
    expected = (qd * lag[:, None]).max(axis=0)
    measured = peaks(record)
    assert_allclose(measured[[0, 2]], expected[[0, 2]], rtol=0.1)
    # less total error than the fixed law on every joint (0.033, 0.087, 0.034 against 0.052,
    # 0.094, 0.052 rad·s): "an improvement on the simple controller in Chapter 4"
    fixed = standard["monoreg", "ideal"].metrics()
    for ours, theirs in zip(record.metrics(), fixed, strict=True):
        assert ours.total_error_rad_s < theirs.total_error_rad_s
    # the last row (0.9, 20) holds gravity with its static gain kr/(1 + K2·(a2 + a3) + K3·a3):
    # e = |V_hold|/gain ≈ 7.4 V / 413 V/rad = 18 mrad on joint 2
    design = monoreg_design(joint_model(2, H), 0.9, 20)
    k, a = design.feedback, design.b
    gain = design.reference_gain / (1 + k[1] * (a[1] + a[2]) + k[2] * a[2])
    hold = holding_voltages(load_parameters(), record.q[-1])[1]
    assert math.isclose(record.metrics()[1].static_error_rad, abs(hold) / gain, rel_tol=0.02)


def test_on_the_plant_adaptive_output_feedback_is_poor(
    standard: dict[tuple[str, str], RunRecord],
) -> None:
    # §5.5.3.2: "far from optimal" (0.51, 0.53, 0.22 rad) and "not very suitable" (§5.5.4).
    # Ours 0.196, 0.384, 0.089: worse than the fixed law (0.069, 0.098, 0.065) and than
    # adaptive Monoreg on every joint. The closed-loop estimate drifts to models the inverse
    # model handles badly: joint 2's ends with two slow poles near 0.91 and a small gain, and
    # the joint is still 0.32 rad off at the end of the run.
    record = standard["adaptive_output_feedback", "ideal"]
    assert np.all(peaks(record) > peaks(standard["output_feedback", "ideal"]))
    assert np.all(peaks(record) > 3 * peaks(standard["adaptive_monoreg", "ideal"]))
    assert np.all(peaks(record) < np.array(THESIS_PEAKS["adaptive_output_feedback"]))


@pytest.mark.parametrize("name", LAWS)
def test_on_the_card_the_laws_track_as_with_ideal_sensors(
    standard: dict[tuple[str, str], RunRecord], name: str
) -> None:
    # encoder counts of ~1e-4 rad and the 12-bit DAC: peaks within 10 % of the ideal run's,
    # and every fault reported is a law's own design fallback, not the loop's
    hardware, ideal = standard[name, "hardware"], standard[name, "ideal"]
    if name != "adaptive_output_feedback":  # its estimate wanders either way (see above)
        assert_allclose(peaks(hardware), peaks(ideal), rtol=0.1)
    assert np.all(np.isfinite(hardware.volts))
    assert all(fault.kind is FaultKind.ADAPTATION and "keeping the last good gains" in fault.detail
               for fault in hardware.faults)


def test_on_a_step_adaptive_monoreg_settles_with_no_static_error() -> None:
    # the setpoint scenario (0.5, −0.5, 0.5 rad): the offset h takes joint 2's gravity, which
    # leaves the fixed law 8.5 mrad off; ours 3.5e-6, 5.7e-7, 5.3e-7 rad after 3 s
    (record,) = run_offline_batch([RunOptions(law="adaptive_monoreg", sensors="ideal",
                                              scenario="setpoint")])
    assert all(m.static_error_rad < 1e-4 for m in record.metrics())
