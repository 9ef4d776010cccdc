"""The RLS estimator of thesis §5.1.1 (eq. 5.6-5.7), its forgetting schedules and safeguards."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import NDArray

from puma_dsp.gains import GainError
from puma_dsp.identification.prbs import Prbs
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings

# θ = (a1, a2, b1, b2) of y(k) = −a1 y(k−1) − a2 y(k−2) + b1 u(k−1) + b2 u(k−2). STABLE:
# z² − 1.5z + 0.7 has poles 0.75 ± 0.371j (|p| = √0.7 = 0.837). JOINT_LIKE: (z − 1)(z − 0.9),
# the integrator and mechanical pole §8.4 finds ("a pole at 1.0 ... the other pole is at 0.9").
STABLE = (-1.5, 0.7, 1.0, 0.5)
JOINT_LIKE = (-1.9, 0.9, 2e-3, 1.8e-3)


def simulate(theta: Sequence[float], u: NDArray[np.float64],
             noise: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """The 2nd-order ARX output for input u, at rest before k = 0, with optional e(k)."""
    a1, a2, b1, b2 = theta
    y = np.zeros(len(u))
    for k in range(2, len(u)):
        y[k] = -a1 * y[k - 1] - a2 * y[k - 2] + b1 * u[k - 1] + b2 * u[k - 2]
        if noise is not None:
            y[k] += noise[k]
    return y


def regressors(y: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rows φ(k−1) = [−y(k−1), −y(k−2), u(k−1), u(k−2)] for k = 2 … N−1."""
    return np.column_stack([-y[1:-1], -y[:-2], u[1:-1], u[:-2]])


def run(rls: Rls, y: NDArray[np.float64], u: NDArray[np.float64]) -> list[float]:
    phi = regressors(y, u)
    return [rls.update(list(row), float(target)) for row, target in zip(phi, y[2:], strict=True)]


def excitation(n: int, seed: int = 1) -> NDArray[np.float64]:
    return Prbs(bits=9, amplitude=1.0, clock=1, seed=seed).sequence(n)


# -- the recursion ------------------------------------------------------------------------
def test_rls_equals_the_regularised_batch_least_squares_solution() -> None:
    # With μ = 1 and P(0) = p0·I, eq. 5.6-5.7 minimise Σ ε² + |θ − θ0|²/p0 exactly, so after
    # N samples θ = (ΦᵀΦ + I/p0)⁻¹ (ΦᵀY + θ0/p0): equal to rounding (p0 small on purpose, so
    # that the prior's pull is large and visible).
    u = excitation(300)
    y = simulate(STABLE, u)
    theta0 = np.array([0.1, -0.2, 0.3, 0.4])
    p0 = 1.0
    rls = Rls(list(theta0), Forgetting.constant(1.0), RlsSettings(p0=p0))
    run(rls, y, u)
    phi = regressors(y, u)
    batch = np.linalg.solve(phi.T @ phi + np.eye(4) / p0, phi.T @ y[2:] + theta0 / p0)
    assert_allclose(rls.theta, batch, rtol=1e-9, atol=1e-12)
    assert_allclose(rls.covariance, np.linalg.inv(phi.T @ phi + np.eye(4) / p0), rtol=1e-7)


@pytest.mark.parametrize("true", [STABLE, JOINT_LIKE], ids=["stable", "joint_like"])
def test_rls_recovers_a_second_order_model_from_noise_free_data(
    true: tuple[float, ...],
) -> None:
    # Noise-free data fit exactly, so the only error is the P(0) prior's pull towards θ(0) = 0:
    # θ̂ − θ = −(ΦᵀΦ + I/p0)⁻¹ θ/p0, of norm ≤ |θ|/(p0·λmin(ΦᵀΦ)). With p0 = 1e8 and 2000
    # PRBS samples that bound is below 1e-6 for both models (asserted), and the estimate lies
    # within it.
    u = excitation(2000)
    y = simulate(true, u)
    p0 = 1e8
    rls = Rls([0.0] * 4, Forgetting.constant(1.0), RlsSettings(p0=p0))
    run(rls, y, u)
    phi = regressors(y, u)
    bound = float(np.linalg.norm(true)) / (p0 * float(np.linalg.eigvalsh(phi.T @ phi)[0]))
    assert bound < 1e-6
    assert float(np.linalg.norm(np.subtract(rls.theta, true))) <= bound
    assert rls.health.updates == len(phi)


def test_the_prior_bias_shrinks_as_one_over_p0() -> None:
    # The bias (ΦᵀΦ + I/p0)⁻¹ θ/p0 ≈ (ΦᵀΦ)⁻¹ θ/p0 once p0·λmin(ΦᵀΦ) ≫ 1, proportional to 1/p0:
    # a thousand times larger p0, a thousand times smaller error (to 1 %). For the joint-like
    # model λmin ≈ 0.065 (its least excited direction is the velocity y(k−1) − y(k−2) of the
    # integrator), so p0 = 1e3 is not yet in that regime (ratio 985) and p0 = 1e4 is (998.5).
    u = excitation(2000)
    y = simulate(JOINT_LIKE, u)
    errors = []
    for p0 in (1e4, 1e7):
        rls = Rls([0.0] * 4, Forgetting.constant(1.0), RlsSettings(p0=p0))
        run(rls, y, u)
        errors.append(float(np.linalg.norm(np.subtract(rls.theta, JOINT_LIKE))))
    assert errors[0] / errors[1] == pytest.approx(1000.0, rel=0.01)


def test_forgetting_tracks_a_parameter_step_and_mu_one_does_not() -> None:
    # The gain halves at sample 800 (a payload change). With μ = 0.95 the data's memory is
    # ~1/(1 − μ) = 20 samples; 200 samples later the old data weigh 0.95^200 ≈ 4e-5 and the
    # noise-free estimate is on the new gains (< 1e-3). With μ = 1 the 800 old samples still
    # outweigh the 200 new: b1 stays far from 0.5 (0.40 of error measured; > 0.3 asserted).
    n, change = 1000, 800
    u = excitation(n, seed=3)
    y = np.zeros(n)
    for k in range(2, n):
        a1, a2, b1, b2 = STABLE if k < change else (-1.5, 0.7, 0.5, 0.25)
        y[k] = -a1 * y[k - 1] - a2 * y[k - 2] + b1 * u[k - 1] + b2 * u[k - 2]
    estimates = {}
    for mu in (0.95, 1.0):
        rls = Rls([0.0] * 4, Forgetting.constant(mu), RlsSettings(p0=1e4))
        run(rls, y, u)
        estimates[mu] = np.subtract(rls.theta, (-1.5, 0.7, 0.5, 0.25))
    assert float(np.max(np.abs(estimates[0.95]))) < 1e-3
    assert abs(estimates[1.0][2]) > 0.3


def test_covariance_stays_exactly_symmetric() -> None:
    # P is updated as (P − w wᵀ)/μ and w_i w_j == w_j w_i in floating point, so P is symmetric
    # bit for bit after any number of samples (here 3000 with μ = 0.95 and random regressors).
    rng = np.random.default_rng(5)
    rls = Rls([0.0] * 5, Forgetting.constant(0.95), RlsSettings(p0=100.0))
    for row in rng.normal(size=(3000, 5)):
        rls.update(list(row), float(row.sum()))
    p = np.array(rls.covariance)
    assert np.array_equal(p, p.T)


def test_reset_returns_to_the_initial_estimate_and_covariance() -> None:
    rls = Rls([1.0, 2.0], Forgetting.exponential(0.8, 0.99, 10.0), RlsSettings(p0=50.0))
    for _ in range(20):
        rls.update([1.0, -1.0], 3.0)
    rls.update([math.nan, 0.0], 1.0)
    rls.reset()
    assert rls.theta == (1.0, 2.0)
    assert rls.covariance == ((50.0, 0.0), (0.0, 50.0))
    assert rls.mu == 0.8
    assert rls.health.updates == 0
    assert rls.health.refused == 0


def test_predict_is_theta_transpose_phi() -> None:
    rls = Rls([1.0, -2.0, 0.5])
    assert rls.predict([3.0, 1.0, 4.0]) == 3.0 - 2.0 + 2.0


# -- forgetting schedules -----------------------------------------------------------------
def test_constant_forgetting_never_changes() -> None:
    f = Forgetting.constant(0.97)
    assert [f.advance() for _ in range(3)] == [0.97, 0.97, 0.97]


def test_exponential_schedule_follows_its_recursion() -> None:
    # μ(k) = ρ μ(k−1) + (1 − ρ) μ∞ ⇒ μ(k) = μ∞ − ρᵏ (μ∞ − μ(0)); ρ = e^(−1/τ).
    f = Forgetting.exponential(0.8, 0.995, 50.0)
    values = [f.advance() for _ in range(101)]
    expected = 0.995 - np.exp(-np.arange(101) / 50.0) * (0.995 - 0.8)
    assert_allclose(values, expected, rtol=1e-12)


def test_equation_5_9_as_read_rises_to_one() -> None:
    # ρ = 0.95, μ∞ = 1 from 0.95: μ(k) = 1 − 0.05·0.95ᵏ.
    f = Forgetting(0.95, 1.0, 0.95)
    values = [f.advance() for _ in range(200)]
    assert values[0] == 0.95
    assert values[1] == pytest.approx(0.95 * 0.95 + 0.05)
    assert values[-1] == pytest.approx(1.0 - 0.05 * 0.95**199)


@pytest.mark.parametrize("samples", [1, 400, 2000])
def test_reaching_schedule_ends_near_final_at_the_end_of_the_test(samples: int) -> None:
    # §8.4: 0.8 rising to 0.995 at the end of the test. ρ = 0.01^(1/N), so after N updates
    # μ = 0.995 − 0.01·(0.995 − 0.8) = 0.99305.
    f = Forgetting.reaching(0.8, 0.995, samples)
    for _ in range(samples):
        f.advance()
    assert f.mu == pytest.approx(0.99305, abs=1e-12)


def test_the_schedule_moves_only_on_updates() -> None:
    # An unexcited sample (φ = 0) neither forgets nor advances μ.
    rls = Rls([0.0, 0.0], Forgetting.exponential(0.8, 1.0, 10.0))
    rls.update([0.0, 0.0], 1.0)
    assert rls.mu == 0.8
    rls.update([1.0, 0.0], 1.0)
    assert rls.mu == pytest.approx(1.0 - 0.2 * math.exp(-0.1))


# -- safeguards ---------------------------------------------------------------------------
def test_covariance_bound_stops_wind_up_without_excitation() -> None:
    # A joint at rest: φ constant, so only its direction is excited and P grows as μ⁻ᵏ in the
    # other three. μ = 0.9: unbounded, trace P passes 1e10 within 200 samples; bounded
    # (default trace_max = 10·n·p0 = 4e4) it is held at the bound and every scaling counted.
    phi, y = [-1.0, -1.0, 0.5, 0.5], 0.2
    free = Rls([0.0] * 4, Forgetting.constant(0.9), RlsSettings(p0=1000.0, trace_max=1e300))
    bounded = Rls([0.0] * 4, Forgetting.constant(0.9), RlsSettings(p0=1000.0))
    for _ in range(200):
        free.update(phi, y)
        bounded.update(phi, y)
    assert free.trace > 1e10
    assert free.health.bounded == 0
    assert bounded.trace == pytest.approx(4e4)
    assert bounded.health.bounded > 150  # from ≈ sample 22: 0.9⁻ᵏ > 10 for k > 21.9
    assert "covariance trace" in bounded.health.last_event


def test_lost_excitation_is_flagged_after_the_window_and_cleared_by_data() -> None:
    rls = Rls([0.5, 0.5], settings=RlsSettings(excitation_window=5))
    rls.update([1.0, 2.0], 1.0)
    theta, p = rls.theta, rls.covariance
    errors = [rls.update([0.0, 0.0], 0.3) for _ in range(5)]
    assert errors == [0.3] * 5  # ε = y − θᵀ·0
    assert rls.health.unexcited == 5
    assert not rls.health.excited
    assert "excitation lost for 5 samples" in rls.health.last_event
    assert (rls.theta, rls.covariance) == (theta, p)
    rls.update([1.0, 0.0], 1.0)
    assert rls.health.excited


def test_parameter_bounds_project_the_estimate() -> None:
    # The data say b1 = −1 but b1 is bounded to [0, 10]: it is held at 0, each projection
    # counted; the unconstrained parameters stay inside their (infinite) boxes.
    u = excitation(200)
    y = simulate((-1.5, 0.7, -1.0, 0.5), u)
    free = (-math.inf, math.inf)
    rls = Rls([0.0, 0.0, 1.0, 0.0],
              settings=RlsSettings(bounds=(free, free, (0.0, 10.0), free)))
    run(rls, y, u)
    assert rls.theta[2] == 0.0
    assert rls.health.constrained > 0
    assert "parameter bounds" in rls.health.last_event


@pytest.mark.parametrize(
    ("phi", "y"),
    [([math.nan, 1.0], 1.0), ([1.0, math.inf], 1.0), ([1.0, 1.0], math.nan),
     ([1.0, 1.0, 1.0], 1.0)],
    ids=["nan_phi", "inf_phi", "nan_y", "wrong_length"],
)
def test_non_finite_or_malformed_samples_are_refused(phi: list[float], y: float) -> None:
    rls = Rls([0.1, 0.2], Forgetting.exponential(0.9, 1.0, 5.0))
    rls.update([1.0, 2.0], 1.0)
    state = (rls.theta, rls.covariance, rls.mu)
    assert math.isnan(rls.update(phi, y))
    assert (rls.theta, rls.covariance, rls.mu) == state
    assert rls.health.refused == 1


@pytest.mark.parametrize(
    ("phi", "mu", "why"),
    [([1e200, 1e200], 1.0, "overflowed"), ([1.0, 2.0], 1e-320, "non-finite")],
    ids=["regressor_overflow", "covariance_overflow"],
)
def test_a_diverging_update_is_undone_and_the_covariance_reset(
    phi: list[float], mu: float, why: str,
) -> None:
    # 1e200·1e3·1e200 overflows φᵀPφ; dividing P by μ = 1e-320 overflows P. Either way θ is
    # kept and P restarts at p0·I.
    rls = Rls([0.1, 0.2], Forgetting.constant(mu), RlsSettings(p0=1000.0))
    rls.update([0.0, 0.0], 0.0)  # unexcited: P untouched
    assert math.isfinite(rls.update(phi, 1.0))  # ε(k) = 1 − θᵀφ is still finite
    assert rls.theta == (0.1, 0.2)
    assert rls.covariance == ((1000.0, 0.0), (0.0, 1000.0))
    assert rls.health.diverged == 1
    assert why in rls.health.last_event


# -- bad settings -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: RlsSettings(p0=0.0), "p0 is 0.0"),
        (lambda: RlsSettings(p0=math.nan), "p0 is nan"),
        (lambda: RlsSettings(trace_max=-1.0), "trace_max is -1.0"),
        (lambda: RlsSettings(excitation_floor=-1e-9), "excitation floor is -1e-09"),
        (lambda: RlsSettings(excitation_window=0), "excitation window is 0"),
        (lambda: RlsSettings(excitation_window=True), "excitation window is True"),
        (lambda: RlsSettings(bounds=((1.0, 0.0),)), r"parameter 0 are \(1.0, 0.0\)"),
        (lambda: RlsSettings(bounds=((0.0,),)),  # type: ignore[arg-type]
         r"need a \(lower, upper\) pair"),
        (lambda: Rls([]), "initial estimate"),
        (lambda: Rls([0.0, math.nan]), r"\[0.0, nan\]"),
        (lambda: Rls(["x"]), "sequence of numbers"),  # type: ignore[list-item]
        (lambda: Rls([0.0], settings=RlsSettings(bounds=((0, 1), (0, 1)))), "2 bounds"),
        (lambda: Rls([2.0], settings=RlsSettings(bounds=((0.0, 1.0),))), "is 2.0, outside"),
        (lambda: Rls([0.0] * 4, settings=RlsSettings(p0=10.0, trace_max=39.0)),
         "trace_max is 39.0"),
        (lambda: Forgetting(1.2), "initial is 1.2"),
        (lambda: Forgetting(0.9, 0.0), "final is 0.0"),
        (lambda: Forgetting(0.9, 0.99, 1.5), "rate is 1.5"),
        (lambda: Forgetting.exponential(0.8, 0.99, 0.0), "time constant is 0.0"),
        (lambda: Forgetting.reaching(0.8, 0.99, 0), "test length is 0"),
        (lambda: Forgetting.reaching(0.8, 0.99, 10, remaining=1.0), "fraction is 1.0"),
    ],
)
def test_bad_settings_raise_gain_error_naming_the_value(build: object, match: str) -> None:
    assert callable(build)
    with pytest.raises(GainError, match=match):
        build()
