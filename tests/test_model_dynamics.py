"""Bejczy's closed forms (corrected) against the reference check values and an independent
Lagrangian (tests/lagrangian.py: DH transforms + pseudo-inertia, derivatives by complex step)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from lagrangian import LagrangianModel
from puma_description.dynamics import Dynamics, ModelVariant, Payload
from puma_description.parameters import ParameterError, load_parameters

PARAMS = load_parameters()
LIMITS = np.asarray(PARAMS.joint_limits)


def random_q(count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(LIMITS[:, 0], LIMITS[:, 1], size=(count, 3))


@pytest.fixture(scope="module")
def dynamics() -> Dynamics:
    return Dynamics(PARAMS)


@pytest.mark.parametrize(
    ("q", "d", "g", "c"),
    [
        # Reference file "Check values" (d3 = 0.1505 m, link terms only, q̇ = (1, 1, 1)).
        ((0.0, 0.0, 0.0), (2.07572, -0.00226, -0.00226, 2.20675, 0.07290, 0.07571),
         (0.0, -43.71882, 0.06389), (2.2816, 0.0127, -0.0133)),
        ((0.5, -0.7, 1.1), (1.90435, -1.46125, -0.00298, 2.22140, 0.08022, 0.07571),
         (0.0, -33.48543, 0.00143), (2.2907, -0.2359, -0.0353)),
    ],
)
def test_closed_forms_reproduce_the_reference_check_values(
    dynamics: Dynamics, q: tuple[float, ...], d: tuple[float, ...], g: tuple[float, ...],
    c: tuple[float, ...],
) -> None:
    D = dynamics.inertia(q)
    assert_allclose(D[np.triu_indices(3)], d, atol=6e-6)  # printed to 5 decimals
    assert_allclose(dynamics.gravity(q), g, atol=6e-6)
    assert_allclose(dynamics.coriolis(q, (1.0, 1.0, 1.0)), c, atol=6e-5)  # 4 decimals


def test_inertia_is_symmetric_and_positive_definite_with_actuators_over_the_joint_ranges(
    dynamics: Dynamics,
) -> None:
    grid = np.stack(np.meshgrid(*[np.linspace(lo, hi, 15) for lo, hi in LIMITS]), -1)
    q = np.concatenate([grid.reshape(-1, 3), random_q(5000, seed=1)])
    D = dynamics.inertia(q)
    assert_allclose(D, np.swapaxes(D, -1, -2), rtol=0, atol=0)
    eigen = np.linalg.eigvalsh(dynamics.inertia(q, with_actuators=True))
    # Reference file: min eigenvalue of D + Ia ≈ 0.90 kg·m² (D alone reaches −0.37).
    assert eigen.min() > 0.85
    assert np.linalg.eigvalsh(D).min() < 0.0  # Bejczy's link-2 data is not realisable


@pytest.mark.parametrize("seed", range(5))
def test_closed_form_inertia_equals_the_lagrangian_pseudo_inertia_route(
    dynamics: Dynamics, seed: int
) -> None:
    model = LagrangianModel(PARAMS)
    for q in random_q(20, seed):
        assert_allclose(dynamics.inertia(q), model.inertia(q).real, rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_closed_form_coriolis_equals_christoffel_symbols_of_d(
    dynamics: Dynamics, seed: int
) -> None:
    model = LagrangianModel(PARAMS)
    rng = np.random.default_rng(100 + seed)
    for q in random_q(20, seed):
        qd = rng.uniform(-3.0, 3.0, 3)
        assert_allclose(dynamics.coriolis(q, qd), model.coriolis(q, qd), rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_closed_form_gravity_equals_the_gradient_of_the_potential_energy(
    dynamics: Dynamics, seed: int
) -> None:
    model = LagrangianModel(PARAMS)
    for q in random_q(20, seed):
        assert_allclose(dynamics.gravity(q), model.gravity_torque(q), rtol=0, atol=1e-9)


def test_d_dot_minus_two_c_is_skew_symmetric(dynamics: Dynamics) -> None:
    # Ḋ = Σ_k ∂D/∂q_k q̇_k and C_ij = Σ_k Γ_ijk q̇_k, with the closed-form c as c = C q̇;
    # N = Ḋ − 2C must satisfy N + Nᵀ = 0 (passivity). Γ from the closed forms: the
    # symmetric part in (j, k) is recovered from c at q̇ = e_j + e_k.
    model = LagrangianModel(PARAMS)
    rng = np.random.default_rng(7)
    for q in random_q(10, seed=11):
        qd = rng.uniform(-2.0, 2.0, 3)
        gamma = np.empty((3, 3, 3))
        eye = np.eye(3)
        for j in range(3):
            for k in range(3):
                both = dynamics.coriolis(q, eye[j] + eye[k])
                gamma[:, j, k] = 0.5 * (both - dynamics.coriolis(q, eye[j])
                                        - dynamics.coriolis(q, eye[k]))
            gamma[:, j, j] = dynamics.coriolis(q, eye[j])
        C = np.einsum("ijk,k->ij", gamma, qd)
        d_dot = np.einsum("kij,k->ij", model.inertia_derivatives(q), qd)
        N = d_dot - 2.0 * C
        assert_allclose(N + N.T, 0.0, atol=1e-9)
        assert np.abs(N).max() > 1e-3  # not trivially zero


def test_payload_on_link_3_matches_the_lagrangian_with_the_point_mass(
    dynamics: Dynamics,
) -> None:
    payload = Payload(2.5, PARAMS.payload_position)
    loaded = Dynamics(PARAMS, payload=payload)
    model = LagrangianModel(PARAMS, 2.5, PARAMS.payload_position)
    for q in random_q(10, seed=3):
        assert_allclose(loaded.inertia(q), model.inertia(q).real, atol=1e-9)
        assert_allclose(loaded.gravity(q), model.gravity_torque(q), atol=1e-9)
        assert_allclose(loaded.coriolis(q, (1.0, -2.0, 0.5)), model.coriolis(q, (1.0, -2.0, 0.5)),
                        atol=1e-9)
    # At q = 0 the wrist centre is straight above link 3's frame origin, a2 + a3 out from
    # the shoulder and a3 out from the elbow: the 2.5 kg adds −g·m·(a2 + a3)
    # = −9.80665·2.5·0.4509 = −11.0545 N·m to G2 and −g·m·a3 = −0.4683 N·m to G3.
    assert_allclose(loaded.gravity((0, 0, 0)) - dynamics.gravity((0, 0, 0)),
                    (0.0, -9.80665 * 2.5 * 0.4509, -9.80665 * 2.5 * 0.0191), atol=1e-9)


def test_payload_off_link_3_z_axis_is_refused_with_its_position() -> None:
    with pytest.raises(ParameterError, match=r"off link 3's z axis"):
        Payload(1.0, (0.1, 0.0, 0.4))
    with pytest.raises(ParameterError, match="payload mass"):
        Payload(float("nan"), (0.0, 0.0, 0.4))


def test_model_variant_scales_gravity_inertia_and_friction_separately(dynamics: Dynamics) -> None:
    q = (0.3, -0.4, 0.9)
    half_gravity = Dynamics(PARAMS, ModelVariant(gravity=0.5))
    assert_allclose(half_gravity.gravity(q), 0.5 * dynamics.gravity(q), rtol=1e-14)
    assert_allclose(half_gravity.inertia(q), dynamics.inertia(q), rtol=1e-14)
    heavy = Dynamics(PARAMS, ModelVariant(inertia=2.0))
    assert_allclose(heavy.inertia(q), 2.0 * dynamics.inertia(q), rtol=1e-14)
    assert_allclose(heavy.coriolis(q, (1, 1, 1)), 2.0 * dynamics.coriolis(q, (1, 1, 1)),
                    rtol=1e-13)
    assert_allclose(heavy.gravity(q), dynamics.gravity(q), rtol=1e-14)
    sticky = Dynamics(PARAMS, ModelVariant(friction=3.0))
    assert_allclose(sticky.constants.friction, 3.0 * np.asarray(PARAMS.motors.friction))
    with pytest.raises(ParameterError, match="gravity scale"):
        ModelVariant(gravity=-1.0)


def test_inverse_dynamics_adds_inertia_coriolis_gravity_and_friction(dynamics: Dynamics) -> None:
    q, qd, qdd = np.array([0.2, -0.5, 0.7]), np.array([0.4, -0.3, 0.2]), np.array([1.0, 2.0, -1.0])
    expected = (dynamics.inertia(q, with_actuators=True) @ qdd + dynamics.coriolis(q, qd)
                + dynamics.gravity(q) + np.asarray(PARAMS.motors.friction) * qd)
    assert_allclose(dynamics.inverse(q, qd, qdd), expected, rtol=1e-14)
    batch = dynamics.inverse(np.tile(q, (4, 1)), np.tile(qd, (4, 1)), np.tile(qdd, (4, 1)))
    assert batch.shape == (4, 3)


def test_wrong_shaped_joint_vectors_are_refused_with_their_shape(dynamics: Dynamics) -> None:
    with pytest.raises(ValueError, match=r"q must have shape \(3,\) or \(N, 3\), got \(4,\)"):
        dynamics.gravity(np.zeros(4))
