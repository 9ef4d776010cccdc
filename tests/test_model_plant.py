"""The motor + link model integrated by RK4: energy, batch = single, holding, open loop,
hard stops, brakes, payload, the thesis's (q, q̇, q̈) form, and bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from lagrangian import LagrangianModel
from puma_description.dynamics import Dynamics
from puma_description.linear import holding_voltages
from puma_description.parameters import PlantParameters, load_parameters
from puma_sim.openloop import open_loop
from puma_sim.plant import Plant, PlantInputError

PARAMS = load_parameters()
H = 0.005


def rigid_body_params() -> PlantParameters:
    """Friction and back-EMF removed: with 0 V and zero current, i stays exactly 0, so the
    motors add only their rotor inertia Ia; joint limits out of the way."""
    motors = dataclasses.replace(PARAMS.motors, friction=(0.0,) * 3, emf_constant=(0.0,) * 3)
    return dataclasses.replace(PARAMS, motors=motors, joint_limits=((-100.0, 100.0),) * 3)


def energy_drift(h: float) -> float:
    params = rigid_body_params()
    dynamics, lagrangian = Dynamics(params), LagrangianModel(params)

    def energy(state: np.ndarray) -> float:
        q, qd = state[:3], state[3:6]
        return float(0.5 * qd @ dynamics.inertia(q, with_actuators=True) @ qd
                     + lagrangian.potential(q).real)

    plant = Plant(params)
    plant.set_state([0.3, -0.5, 1.2, 1.0, -0.5, 1.0, 0.0, 0.0, 0.0])
    start, worst = energy(plant.state[0]), 0.0
    for _ in range(round(2.0 / h)):
        plant.step((0.0, 0.0, 0.0), h)
        worst = max(worst, abs(energy(plant.state[0]) - start))
    return worst


def test_energy_is_conserved_without_friction_and_motor_to_rk4_accuracy() -> None:
    # 2 s of free swinging (|E| ≈ 15 J, speeds up to ~2 rad/s). RK4's global error is O(h⁴),
    # so halving h divides the drift by ≈ 2⁴ = 16. A model error (a wrong Christoffel term)
    # would make the drift O(1) J and independent of h.
    coarse, fine = energy_drift(0.002), energy_drift(0.001)
    assert coarse < 1e-8
    assert 12.0 < coarse / fine < 20.0


def test_batch_of_arms_equals_the_same_arms_run_one_by_one() -> None:
    rng = np.random.default_rng(5)
    arms = 6
    starts = np.zeros((arms, 9))
    starts[:, 0:3] = rng.uniform(-0.5, 0.5, (arms, 3))
    starts[:, 3:6] = rng.uniform(-1.0, 1.0, (arms, 3))
    starts[5, 1] = 0.78  # this arm runs into joint 2's upper stop (0.785 rad)
    volts = rng.uniform(-12.0, 12.0, (200, arms, 3))
    brakes = np.zeros((arms, 3), dtype=bool)
    brakes[2, 1] = True
    batch = Plant(PARAMS, arms=arms)
    batch.set_state(starts)
    batch.set_brakes(brakes)
    batch_hits = np.zeros((arms, 3), dtype=bool)
    for k in range(200):
        batch_hits |= batch.step(volts[k], H).limit_hits
    for arm in range(arms):
        single = Plant(PARAMS)
        single.set_state(starts[arm])
        single.set_brakes(brakes[arm])
        hits = np.zeros(3, dtype=bool)
        for k in range(200):
            hits |= single.step(volts[k, arm], H).limit_hits[0]
        assert_allclose(batch.state[arm], single.state[0], rtol=1e-12, atol=1e-12)
        assert (hits == batch_hits[arm]).all()
    assert batch_hits[5, 1]


@pytest.mark.parametrize("q", [(0.0, 0.0, 0.0), (0.5, -0.7, 1.1), (-1.0, -2.0, 2.5)])
def test_holding_voltages_keep_the_arm_still(q: tuple[float, float, float]) -> None:
    run = open_loop(PARAMS, None, duration=2.0, h=H, start=q)
    assert np.abs(run.q - np.asarray(q)).max() < 1e-9
    assert np.abs(run.qd).max() < 1e-9


def test_holding_voltages_at_zero_match_r_g_over_kt() -> None:
    # Reference file: V = R·G/kt = (0, −13.69, +0.028) V with set A at q = 0.
    assert_allclose(holding_voltages(PARAMS, (0, 0, 0)), (0.0, -13.69, 0.028), atol=0.005)


def test_zero_volts_lets_the_arm_fall_as_the_reference_says() -> None:
    # Test 2a, RK4 at 5 ms from rest at q = 0: q2 ≈ +0.44 rad at 1 s (positive q2 = down).
    run = open_loop(PARAMS, (0.0, 0.0, 0.0), duration=1.0, h=H)
    assert run.q[-1, 1] == pytest.approx(0.44, abs=0.01)


def test_ten_volts_on_joint_1_turns_the_waist_as_the_reference_says() -> None:
    # Test 1a: (10, 0, 0) V gives q1 ≈ 0.55 rad at 1 s; joint 2 falls meanwhile.
    run = open_loop(PARAMS, (10.0, 0.0, 0.0), duration=1.0, h=H)
    assert run.q[-1, 0] == pytest.approx(0.55, abs=0.01)
    assert run.q[-1, 1] > 0.3


def test_a_joint_that_would_pass_its_limit_stops_at_it_and_reports_the_hit() -> None:
    # From q2 = 0.7 rad at 0 V the arm falls towards +q2 and meets the 45° stop (0.7854 rad).
    plant = Plant(PARAMS)
    plant.set_positions((0.0, 0.7, 0.0))
    upper = PARAMS.joint_limits[1][1]
    hits = []
    for _ in range(200):
        report = plant.step((0.0, 0.0, 0.0), H)
        hits.append(bool(report.limit_hits[0, 1]))
        assert plant.state[0, 1] <= upper
    assert any(hits)
    assert plant.state[0, 1] == upper
    assert plant.state[0, 4] == 0.0


def test_brakes_lock_their_joints_and_leave_the_others_free() -> None:
    plant = Plant(PARAMS)
    plant.set_state([0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0])
    plant.set_brakes([False, True, False])
    assert plant.state[0, 4] == 0.0  # engaging stops the joint at once
    for _ in range(100):
        plant.step((5.0, 0.0, 5.0), H)
    assert plant.state[0, 1] == 0.0
    assert plant.accelerations()[0, 1] == 0.0
    assert abs(plant.state[0, 0]) > 0.1 and abs(plant.state[0, 2]) > 0.1
    plant.set_brakes(False)
    plant.step((0.0, 0.0, 0.0), H)
    assert plant.state[0, 1] > 0.0  # released: gravity pulls joint 2 down


def test_adding_the_payload_between_steps_makes_the_holding_voltage_insufficient() -> None:
    run_free = open_loop(PARAMS, None, duration=0.5, h=H)
    assert abs(run_free.q[-1, 1]) < 1e-9
    plant = Plant(PARAMS)
    state = plant.state
    hold = holding_voltages(PARAMS, (0, 0, 0))
    state[0, 6:9] = hold / np.asarray(PARAMS.motors.resistance)
    plant.set_state(state)
    plant.set_payload(2.5)
    for _ in range(100):
        plant.step(hold, H)
    assert plant.state[0, 1] > 0.01  # the extra 11 N·m pulls the arm down
    plant.set_payload(0.0)
    assert plant.payload is None


def test_one_arm_steps_alike_whatever_form_its_volts_take() -> None:
    # A tuple, a list, a (3,) array and a (1, 3) array of the same volts: the same state.
    volts = (3.0, -45.0, 0.5)  # joint 2 beyond the ±40 V rails: clipped the same way too
    states = []
    for form in (volts, list(volts), np.array(volts), np.array([volts])):
        plant = Plant(PARAMS)
        plant.set_positions([0.2, -0.4, 0.6])
        for _ in range(20):
            report = plant.step(form, H)
        assert report.saturated.tolist() == [[False, True, False]]
        states.append(plant.state)
    for state in states[1:]:
        assert_allclose(state, states[0], rtol=0, atol=0)


def test_volts_beyond_the_rails_are_clipped_and_reported() -> None:
    plant = Plant(PARAMS)
    report = plant.step((50.0, 0.0, -40.0), H)
    assert report.saturated[0].tolist() == [True, False, False]


def thesis_form_derivative(params: PlantParameters, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Eq. 2.26-2.30: states (q, q̇, q̈); the time derivatives Ḋ q̈, ċ and Ġ along the motion
    by central differences in time (δ = 1e-6 s: truncation ~1e-12, rounding ~1e-10)."""
    dyn, m = Dynamics(params), params.motors
    q, qd, qdd = x[:3], x[3:6], x[6:9]
    R, L, kt = np.asarray(m.resistance), np.asarray(m.inductance), np.asarray(m.torque_constant)
    emf, friction = np.asarray(m.emf_constant) * np.asarray(m.gear_ratio), np.asarray(m.friction)

    def torque_without_inertia(qq: np.ndarray, ww: np.ndarray, aa: np.ndarray) -> np.ndarray:
        torque: np.ndarray = dyn.inertia(qq) @ aa + dyn.coriolis(qq, ww) + dyn.gravity(qq)
        return torque

    delta = 1e-6
    ahead = torque_without_inertia(q + delta * qd, qd + delta * qdd, qdd)
    behind = torque_without_inertia(q - delta * qd, qd - delta * qdd, qdd)
    rate = (ahead - behind) / (2 * delta)  # Ḋ q̈ + ċ + Ġ
    force = dyn.inverse(q, qd, qdd)
    jerk: np.ndarray = np.linalg.solve(dyn.inertia(q, with_actuators=True),
                           kt / L * (v - emf * qd) - R / L * force - rate - friction * qdd)
    derivative: np.ndarray = np.concatenate([qd, qdd, jerk])
    return derivative


def test_current_form_equals_the_thesis_third_order_form() -> None:
    # Same ODE in two state sets: (q, q̇, i) integrated by Plant, (q, q̇, q̈) by eq. 2.26 here.
    # Both start from rest at q0 with zero current ⇔ q̈0 = −(D+Ia)⁻¹ G. RK4 at 1 ms for
    # 0.5 s: they differ by discretisation (O(h⁴)) and the differencing above only.
    h, v = 0.001, np.array([6.0, -4.0, 3.0])
    q0 = np.array([0.2, -0.4, 0.6])
    plant = Plant(PARAMS)
    plant.set_positions(q0)
    x = np.concatenate([q0, np.zeros(3), plant.accelerations()[0]])
    for _ in range(500):
        plant.step(v, h)
        k1 = thesis_form_derivative(PARAMS, x, v)
        k2 = thesis_form_derivative(PARAMS, x + 0.5 * h * k1, v)
        k3 = thesis_form_derivative(PARAMS, x + 0.5 * h * k2, v)
        k4 = thesis_form_derivative(PARAMS, x + h * k3, v)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert_allclose(plant.state[0, 0:6], x[0:6], atol=1e-6)
    assert_allclose(plant.accelerations()[0], x[6:9], atol=1e-4)
    assert np.abs(x[0:3] - q0).max() > 0.05  # the arm really moved


@pytest.mark.parametrize(
    ("volts", "message"),
    [
        ((0.0, float("nan"), 0.0), r"volts\[arm 0, joint 2\] is nan"),
        ((0.0, 0.0, float("inf")), r"volts\[arm 0, joint 3\] is inf"),
        ((0.0, 0.0), r"volts must have shape \(3,\) or \(1, 3\), got \(2,\)"),
    ],
)
def test_bad_volts_are_refused_naming_the_joint(volts: tuple[float, ...], message: str) -> None:
    plant = Plant(PARAMS)
    before = plant.state
    with pytest.raises(PlantInputError, match=message):
        plant.step(volts, H)
    assert_allclose(plant.state, before)  # nothing was lost or changed


def test_bad_states_and_steps_are_refused_naming_the_field() -> None:
    plant = Plant(PARAMS, arms=2)
    state = np.zeros((2, 9))
    state[1, 4] = np.nan
    with pytest.raises(PlantInputError, match=r"state\[arm 1, qd2\] is nan"):
        plant.set_state(state)
    with pytest.raises(PlantInputError, match=r"state must have shape \(9,\) or \(2, 9\)"):
        plant.set_state(np.zeros(8))
    with pytest.raises(PlantInputError, match="step h must be"):
        plant.step((0.0, 0.0, 0.0), 0.0)
    with pytest.raises(PlantInputError, match="substeps"):
        plant.step((0.0, 0.0, 0.0), H, substeps=0)
    with pytest.raises(PlantInputError, match="arms must be"):
        Plant(PARAMS, arms=0)


def test_substeps_converge_to_the_finer_step() -> None:
    coarse, split, fine = Plant(PARAMS), Plant(PARAMS), Plant(PARAMS)
    for _ in range(100):
        coarse.step((5.0, 5.0, 5.0), H)
        split.step((5.0, 5.0, 5.0), H, substeps=5)
        for _ in range(5):
            fine.step((5.0, 5.0, 5.0), H / 5)
    assert_allclose(split.state, fine.state, rtol=1e-13, atol=1e-13)
    assert np.abs(coarse.state - fine.state).max() > 1e-12
