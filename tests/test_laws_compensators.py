"""The lead, lag and lag-lead laws (thesis §4.2): designed from specifications, stepped as D(z)."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from numpy.typing import NDArray
from scipy import signal

from puma_bringup.offline import RunRecord, run_offline
from puma_bringup.options import RunOptions
from puma_description.linear import holding_voltages, linear_models
from puma_description.parameters import load_parameters
from puma_dsp.design.frequency import open_loop, phase_margin
from puma_dsp.laws import ControlLaw, GainError, Reference, law_info, make_law, preset_gains
from puma_dsp.laws.compensators import (
    SPEC_A,
    SPEC_B,
    CompensatorLaw,
    LagGains,
    LagLeadGains,
    LeadGains,
    designed,
)

H = 0.005  # s
WIDE = 1e9  # V: an output limit the tests' errors never reach, so the law is linear
LAWS = ("lead", "lag", "lag_lead")
JOINTS = (1, 2, 3)


def run(law: ControlLaw, errors: Sequence[float] | NDArray[np.float64]) -> NDArray[np.float64]:
    """Step ``law`` with measurement 0 and setpoint e(k), so that the error is e(k)."""
    return np.array([law.step(0.0, Reference(float(e))) for e in errors])


def random_errors(seed: int, n: int = 200) -> NDArray[np.float64]:
    return np.random.default_rng(seed).uniform(-1e-3, 1e-3, n)


def compensator_law(name: str, joint: int, **kwargs: Any) -> CompensatorLaw:
    law = make_law(name, joint, **kwargs)
    assert isinstance(law, CompensatorLaw)
    return law


# --- registry, presets, the joint --------------------------------------------------------


NO_JOINT = r"^lead is designed on its joint.s model, but its gains name no joint"


@pytest.mark.parametrize(
    ("name", "section", "gains"),
    [("lead", "4.2.1", LeadGains), ("lag", "4.2.2", LagGains), ("lag_lead", "4.2.3", LagLeadGains)],
)
def test_each_law_is_registered_and_follows_the_protocol(
    name: str, section: str, gains: type[Any]
) -> None:
    info = law_info(name)
    assert (info.section, info.gains, info.factory) == (section, gains, CompensatorLaw)
    law = make_law(name, 1)
    assert isinstance(law, CompensatorLaw) and isinstance(law, ControlLaw)
    assert (law.name, law.h, law.u_limit) == (name, 0.005, 40.0)


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize("joint", JOINTS)
def test_presets_are_specification_a(name: str, joint: int) -> None:
    # §4.2.1.2, §4.2.2.2, §4.2.3.2: Kv = 50, 30, 60/s, PM = 45°; corner ratio 10 (eq. 4.24).
    extra = {} if name == "lead" else {"corner_ratio": 10.0}
    assert preset_gains(name, joint) == {**SPEC_A[joint - 1], **extra}
    assert compensator_law(name, joint).gains.joint == joint


def test_the_joint_is_kept_beside_the_gains_not_among_them() -> None:
    gains = LagGains.from_mapping({"kv": 30, "phase_margin_deg": 45, "corner_ratio": 10}, 2)
    assert gains == LagGains(kv=30.0, phase_margin_deg=45.0, corner_ratio=10.0, joint=2)
    assert gains.as_dict() == {"kv": 30.0, "phase_margin_deg": 45.0, "corner_ratio": 10.0}
    with pytest.raises(GainError, match=r"^unknown lead gain joint; the lead gains are kv, "):
        make_law("lead", 1, gains={"joint": 2.0})


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: CompensatorLaw(LeadGains(kv=50.0, phase_margin_deg=45.0)), NO_JOINT),
        (lambda: LeadGains(kv=50.0, phase_margin_deg=45.0, joint=4), r"^lead joint 4 is not a"),
        (lambda: LeadGains(kv=50.0, phase_margin_deg=45.0, joint=True), r"^lead joint True is"),
        (lambda: LagGains(kv=-1.0, phase_margin_deg=45.0, corner_ratio=10.0), r"^lag gain kv is"),
    ],
)
def test_gains_without_a_usable_joint_or_with_bad_values_are_refused(
    build: Any, message: str
) -> None:
    with pytest.raises(GainError, match=message):
        build()


@pytest.mark.parametrize(
    ("name", "gains", "message"),
    [
        # the base checks, naming the joint
        ("lead", {"kv": -1.0}, r"^lead gain kv of joint 2 is -1\.0 1/s; it must be a finite pos"),
        ("lag", {"phase_margin_deg": math.nan}, r"^lag gain phase_margin_deg of joint 2 is nan"),
        ("lag_lead", {"corner_ratio": 0.0}, r"^lag_lead gain corner_ratio of joint 2 is 0\.0 \("),
        # the design's ranges, naming the joint and the parameter
        ("lead", {"phase_margin_deg": 95.0}, r"^lead gains of joint 2: phase_margin_deg is 95\.0 "
         r"deg; it must be a finite number between 0 and 90 deg \(exclusive\)$"),
        ("lag", {"corner_ratio": 1.0}, r"^lag gains of joint 2: corner_ratio is 1\.0; it must"),
        ("lead", {"phase_margin_deg": 85.0}, r"^lead gains of joint 2: phase_margin_deg 85\.0 deg "
         r"is out of reach"),
    ],
)
def test_bad_specifications_are_refused_naming_law_joint_and_parameter(
    name: str, gains: dict[str, float], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        make_law(name, 2, gains=gains)


# --- the design behind each law ----------------------------------------------------------


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize("joint", JOINTS)
def test_each_preset_law_meets_its_phase_margin(name: str, joint: int) -> None:
    law = compensator_law(name, joint)
    plant = linear_models(load_parameters())[joint - 1].zoh(H)
    margin, _ = phase_margin(*open_loop(law.compensator, plant), H)
    assert margin == pytest.approx(45.0, abs=0.01)
    assert law.compensator is designed(law.gains, H)  # designed once, cached


@pytest.mark.parametrize("name", ["lead", "lag"])
@pytest.mark.parametrize("joint", JOINTS)
def test_specification_b_builds_and_meets_its_phase_margin(name: str, joint: int) -> None:
    # PM = 60°; joint 3's K = 280.7 V/rad alone gives 61.2°, so its design is D = K.
    law = compensator_law(name, joint, gains=SPEC_B[joint - 1])
    plant = linear_models(load_parameters())[joint - 1].zoh(H)
    margin, _ = phase_margin(*open_loop(law.compensator, plant), H)
    assert margin == pytest.approx(61.19 if joint == 3 else 60.0, abs=0.01)


@pytest.mark.parametrize(("name", "order"), [("lead", 1), ("lag", 1), ("lag_lead", 2)])
def test_coefficients_are_the_designed_d_z(name: str, order: int) -> None:
    # First order: b2 = a2 = 0 (D(z)·z⁻¹/z⁻¹), so one difference equation serves all three.
    law = compensator_law(name, 1)
    b, a = law.compensator.z_plane()
    assert (len(b), len(a)) == (order + 1, order + 1)
    padding = [0.0] * (2 - order)
    (b0, b1, b2), (a1, a2) = law.coefficients
    assert [b0, b1, b2] == [*b, *padding]
    assert [1.0, a1, a2] == [*a, *padding]


# --- the difference equation is D(z) -----------------------------------------------------


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize("joint", JOINTS)
def test_difference_equation_response_is_the_transfer_function(name: str, joint: int) -> None:
    # u = D(z)·e from the zero state: scipy.signal.lfilter(b, a, e) with the designed b, a.
    e = random_errors(joint)
    law = compensator_law(name, joint, u_limit=WIDE)
    b, a = law.compensator.z_plane()
    assert_allclose(run(law, e), signal.lfilter(b, a, e), rtol=1e-10, atol=1e-12)


def test_joint_1_lead_answers_a_unit_error_step_as_the_design() -> None:
    # D(z) = 1567.2 (z − 0.8530)/(z − 0.7178): u(0) = b0, u(∞) = D(1) = K = 50/0.0612424.
    law = compensator_law("lead", 1, u_limit=WIDE)
    u = run(law, np.ones(400))
    assert u[0] == pytest.approx(1567.2, rel=1e-4)
    assert u[-1] == pytest.approx(50.0 / 0.06124237819, rel=1e-9)


def test_lag_leaves_the_rail_at_once_instead_of_winding_up() -> None:
    # 2 s at e = 0.1 rad: unclamped the lag's output would reach K·0.1 = 81.6 V; clamped it
    # stores 40 V. Then e = −0.05: u = b0·(−0.05) + b1·0.1 − a1·40 = −36.3 V (stored 81.6 V
    # would give +4.9 V, still pushing the wrong way).
    law = compensator_law("lag", 1)
    (b0, b1, _), (a1, _) = law.coefficients
    u = run(law, [0.1] * 400 + [-0.05])
    assert u[-2] == 40.0
    assert u[-1] == pytest.approx(b0 * -0.05 + b1 * 0.1 - a1 * 40.0, rel=1e-12)
    assert u[-1] == pytest.approx(-36.3, abs=0.1)


@pytest.mark.parametrize("name", LAWS)
def test_reset_restores_the_zero_state(name: str) -> None:
    e = random_errors(6, 50)
    law = make_law(name, 2)
    first = run(law, e)
    assert not np.allclose(run(law, e), first, rtol=1e-6, atol=0.0)  # the past matters …
    law.reset()
    assert_array_equal(run(law, e), first)  # … until a reset


@pytest.mark.parametrize("name", LAWS)
@pytest.mark.parametrize(
    ("measurement", "reference"),
    [
        (math.nan, Reference(0.0)),
        (0.0, Reference(math.inf)),
        (math.inf, Reference(math.inf)),  # inf − inf
        (0.0, Reference(0.0, qd=math.nan)),
        (0.0, Reference(0.0, qdd=-math.inf)),
    ],
)
def test_non_finite_input_returns_nan_and_leaves_the_state(
    name: str, measurement: float, reference: Reference
) -> None:
    e = random_errors(7, 8)
    law, clean = make_law(name, 3), make_law(name, 3)
    before = run(law, e[:4])
    assert math.isnan(law.step(measurement, reference))
    # The next finite steps equal those of a law that never saw the faulty sample.
    assert_array_equal(np.concatenate((before, run(law, e[4:]))), run(clean, e))


# --- closed loop on the nonlinear plant (standard scenario) ------------------------------


@functools.cache
def standard_run(name: str, sensors: str) -> RunRecord:
    return run_offline(RunOptions(law=name, sensors=sensors, scenario="standard"))


@pytest.mark.parametrize("sensors", ["ideal", "hardware"])
@pytest.mark.parametrize("name", LAWS)
def test_closed_loop_is_stable_with_errors_of_the_designed_size(name: str, sensors: str) -> None:
    record = standard_run(name, sensors)
    assert record.faults == ()
    metrics = record.metrics()
    kv = np.array([spec["kv"] for spec in SPEC_A])
    # Ramp error 1/Kv (eq. 4.21) at the move's peak velocity 0.441 rad/s: 8.8, 14.7, 7.4 mrad.
    # Joints 1 and 3 peak at 1.0-1.3 times it; joint 2 adds gravity droop.
    ramp = np.abs(record.plan.table.qd).max(axis=0) / kv
    for j in (0, 2):
        assert ramp[j] <= metrics[j].peak_error_rad <= 1.3 * ramp[j]
    assert metrics[1].peak_error_rad < 0.04
    # Type 1: the hold at qf leaves the holding voltage over the DC gain K = Kv/Kv(G):
    # joint 2: 7.389 V/847.2 V/rad = 8.72 mrad (3 %: gravity at the drooped angle, the lag's
    # slow tail); joints 1 and 3: below one encoder count (1.0e-4, 1.2e-4 rad).
    law = compensator_law(name, 2)
    droop = abs(holding_voltages(load_parameters(), record.plan.table.q[-1])[1])
    assert metrics[1].static_error_rad == pytest.approx(droop / law.compensator.gain, rel=0.03)
    assert max(metrics[0].static_error_rad, metrics[2].static_error_rad) < 1e-4


def test_lead_tracks_best_then_lag_lead_then_lag() -> None:
    # §4.2.4: "a Lead controller gives marginally the best response of the three"; Table 7.2
    # ranks lead 1, lag-lead 2, lag 3. Same Kv and PM, so the difference is bandwidth: the
    # crossovers are 45.5, 32.7, 25.8 rad/s on joint 1.
    peaks = {
        name: [m.peak_error_rad for m in standard_run(name, "ideal").metrics()] for name in LAWS
    }
    totals = {
        name: [m.total_error_rad_s for m in standard_run(name, "ideal").metrics()]
        for name in LAWS
    }
    for j in range(3):
        assert peaks["lead"][j] < peaks["lag_lead"][j] < peaks["lag"][j]
        assert totals["lead"][j] < totals["lag_lead"][j] < totals["lag"][j]
