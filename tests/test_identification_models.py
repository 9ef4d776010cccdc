"""The §5.1 model structures (RLS, MRLS, ELS, NLS) fed raw samples, and the 2nd-order helper."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose
from numpy.typing import NDArray

from puma_dsp.gains import GainError
from puma_dsp.identification.models import ArxEstimator, second_order
from puma_dsp.identification.prbs import Prbs
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings

# (a1, a2, b1, b2) of G(z) = (b1 z + b2)/(z² + a1 z + a2): poles 0.75 ± 0.371j, zero −0.5.
A1, A2, B1, B2 = -1.5, 0.7, 1.0, 0.5
EXACT = RlsSettings(p0=1e8)  # the P(0) prior's bias is ~|θ|/(p0·λmin) < 1e-8 here


def prbs(n: int, seed: int = 1) -> NDArray[np.float64]:
    return Prbs(bits=10, amplitude=1.0, clock=1, seed=seed).sequence(n)


def armax(
    u: NDArray[np.float64], *, h: float = 0.0, c1: float = 0.0, n1: float = 0.0,
    n2: float = 0.0, e: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """y(k) = −a1 y(k−1) − a2 y(k−2) + b1 u(k−1) + b2 u(k−2) + h + n1 u²(k−1) + n2 u³(k−1)
    + e(k) + c1 e(k−1), at rest before k = 2."""
    noise = np.zeros(len(u)) if e is None else e
    y = np.zeros(len(u))
    for k in range(2, len(u)):
        v = u[k - 1]
        y[k] = (-A1 * y[k - 1] - A2 * y[k - 2] + B1 * v + B2 * u[k - 2] + h
                + n1 * v * v + n2 * v**3 + noise[k] + c1 * noise[k - 1])
    return y


def identify(est: ArxEstimator, y: NDArray[np.float64], u: NDArray[np.float64]) -> list[float]:
    """Feed samples k = 1 … N−1: y(k) with the u(k−1) applied before it."""
    return [est.update(float(y[k]), float(u[k - 1])) for k in range(1, len(y))]


# -- structure and sign convention --------------------------------------------------------
@pytest.mark.parametrize(
    ("options", "names"),
    [
        ({}, ("a1", "a2", "b1", "b2")),
        ({"forcing": True}, ("a1", "a2", "b1", "b2", "h")),
        ({"noise_order": 2}, ("a1", "a2", "b1", "b2", "c1", "c2")),
        ({"nonlinear": True}, ("a1", "a2", "b1", "b2", "n1", "n2")),
        ({"na": 1, "nb": 3, "forcing": True, "noise_order": 1, "nonlinear": True},
         ("a1", "b1", "b2", "b3", "h", "c1", "n1", "n2")),
    ],
)
def test_parameter_names_follow_the_chosen_structure(
    options: dict[str, Any], names: tuple[str, ...],
) -> None:
    est = ArxEstimator(**options)
    assert est.names == names
    assert tuple(est.parameters) == names
    assert len(est.rls.theta) == len(names)


def test_arx_estimator_is_rls_on_the_negated_output_regressor() -> None:
    # The sign convention: φ(k−1) = [−y(k−1), −y(k−2), u(k−1), u(k−2)], so θ holds a1, a2 with
    # the sign they have in z² + a1 z + a2. Same numbers as a hand-built Rls, bit for bit.
    # Fed from k = 1, the estimator's first update is at k = 3 (y(1), y(2) stored first).
    u = prbs(300)
    y = armax(u)
    est = ArxEstimator(forgetting=Forgetting.constant(0.98))
    rls = Rls([0.0] * 4, Forgetting.constant(0.98))
    identify(est, y, u)
    for k in range(3, len(y)):
        rls.update([-y[k - 1], -y[k - 2], u[k - 1], u[k - 2]], float(y[k]))
    assert est.theta == rls.theta


def test_noise_free_arx_data_give_the_model_exactly() -> None:
    u = prbs(1500)
    y = armax(u)
    est = ArxEstimator(settings=EXACT)
    identify(est, y, u)
    assert_allclose(list(est.parameters.values()), [A1, A2, B1, B2], atol=1e-7)


def test_the_first_samples_fill_the_histories_and_return_nan() -> None:
    # na = nb = 2: y(k−2) is known from the 3rd call on, so calls 1-2 only store data.
    est = ArxEstimator()
    assert math.isnan(est.update(0.1, 1.0))
    assert not est.ready
    assert math.isnan(est.update(0.2, 1.0))
    assert est.ready
    assert math.isfinite(est.update(0.3, -1.0))
    assert est.rls.health.updates == 1


@pytest.mark.parametrize(("na", "nb"), [(2, 2), (1, 3), (3, 1), (1, 1)])
def test_ready_turns_true_just_before_the_first_update(na: int, nb: int) -> None:
    # The regressor needs y(k−1) … y(k−na) stored and u(k−2) … u(k−nb) stored (u(k−1) comes
    # with the call): max(na, nb − 1) calls only store data.
    est = ArxEstimator(na, nb)
    fills = max(na, nb - 1)
    for k in range(fills):
        assert not est.ready
        assert math.isnan(est.update(0.1 * k, 1.0))
    assert est.ready
    assert math.isfinite(est.update(0.5, -1.0))
    assert est.rls.health.updates == 1


def test_a_refused_sample_leaves_every_history_untouched() -> None:
    # A NaN output between two samples is as if it had never arrived: the estimate after the
    # record with it equals the estimate after the record without it, and it is counted.
    u = prbs(200)
    y = armax(u)
    clean, faulty = ArxEstimator(noise_order=1), ArxEstimator(noise_order=1)
    for k in range(1, len(y)):
        if k == 100:
            assert math.isnan(faulty.update(math.nan, float(u[k - 1])))
            assert math.isnan(faulty.update(float(y[k]), math.inf))
        clean.update(float(y[k]), float(u[k - 1]))
        faulty.update(float(y[k]), float(u[k - 1]))
    assert faulty.theta == clean.theta
    assert faulty.rls.health.refused == 2
    assert "non-finite sample refused" in faulty.rls.health.last_event


def test_predict_gives_the_next_output_of_an_identified_model() -> None:
    u = prbs(1001)
    y = armax(u)
    est = ArxEstimator(settings=EXACT)
    for k in range(1, 1000):
        est.update(float(y[k]), float(u[k - 1]))
    # ŷ(1000) = −a1 y(999) − a2 y(998) + b1 u(999) + b2 u(998)
    assert est.predict(float(u[999])) == pytest.approx(y[1000], abs=1e-6)


def test_reset_forgets_histories_and_estimate() -> None:
    u = prbs(100)
    est = ArxEstimator(noise_order=1)
    identify(est, armax(u), u)
    est.reset()
    assert not est.ready
    assert est.theta == (0.0,) * 5
    assert est.rls.health.updates == 0


# -- MRLS, ELS, NLS -----------------------------------------------------------------------
def test_forcing_term_absorbs_a_constant_offset() -> None:
    # y gets a constant 0.3 each sample (a gravity torque through the plant): plain ARX is
    # biased (a1 off by 0.015 measured, > 5e-3 asserted); MRLS (eq. 5.10-5.13) finds h = 0.3.
    u = prbs(2000)
    y = armax(u, h=0.3)
    plain, forced = ArxEstimator(settings=EXACT), ArxEstimator(forcing=True, settings=EXACT)
    identify(plain, y, u)
    identify(forced, y, u)
    assert abs(plain.parameters["a1"] - A1) > 5e-3
    assert_allclose(list(forced.parameters.values()), [A1, A2, B1, B2, 0.3], atol=1e-7)


def test_extended_least_squares_removes_the_bias_of_coloured_noise() -> None:
    # ARMAX noise e(k) + 0.8 e(k−1), σ = 1, 4000 PRBS samples. The equation error is then
    # correlated with y(k−1) (E[y(k−1)·0.8 e(k−1)] = 0.8σ²), so RLS converges to the wrong a1,
    # a2: 0.095-0.106 off over 12 seeds. ELS (eq. 5.14-5.17, a-posteriori residuals, nc = 1)
    # models C(q⁻¹) and is consistent: ≤ 0.021 off over the same seeds (statistical error).
    # Margins: RLS > 0.07, ELS < 0.035, and c1 found to 0.05.
    rng = np.random.default_rng(0)
    u = prbs(4000, seed=1)
    y = armax(u, c1=0.8, e=rng.normal(0.0, 1.0, 4000))
    rls, els = ArxEstimator(settings=RlsSettings(p0=1e4)), ArxEstimator(
        noise_order=1, settings=RlsSettings(p0=1e4))
    identify(rls, y, u)
    identify(els, y, u)
    for name, true in (("a1", A1), ("a2", A2)):
        assert abs(rls.parameters[name] - true) > 0.07
        assert abs(els.parameters[name] - true) < 0.035
    assert els.parameters["c1"] == pytest.approx(0.8, abs=0.05)


def test_nonlinear_least_squares_finds_the_polynomial_input_terms() -> None:
    # n1 u² + n2 u³ with a multi-level input (uniform in ±2 V). A binary input could not do
    # this: with u = ±A, u² = A² is a constant and u³ = A²u is collinear with u(k−1).
    rng = np.random.default_rng(3)
    u = rng.uniform(-2.0, 2.0, 2000)
    y = armax(u, n1=0.2, n2=-0.1)
    plain, nls = ArxEstimator(settings=EXACT), ArxEstimator(nonlinear=True, settings=EXACT)
    identify(plain, y, u)
    identify(nls, y, u)
    assert abs(plain.parameters["b1"] - B1) > 0.1  # the u³ term leaks into b1 (0.75 measured)
    assert_allclose(list(nls.parameters.values()), [A1, A2, B1, B2, 0.2, -0.1], atol=1e-7)


# -- the 2nd-order helper -----------------------------------------------------------------
def test_second_order_of_a_joint_model() -> None:
    # (z − 1)(z − 0.9) = z² − 1.9z + 0.9, numerator 2e-3 z + 1.8e-3: integrator first, zero at
    # −0.9, DC gain infinite (a pole at exactly 1: 1 + a1 + a2 = 0).
    g = second_order((-1.9, 0.9, 2e-3, 1.8e-3))
    assert g.p1 == pytest.approx(1.0)
    assert g.p2 == pytest.approx(0.9)
    assert g.zero == pytest.approx(-0.9)
    assert g.dc_gain == math.inf or abs(g.dc_gain) > 1e12  # 1 + a1 + a2 is 0 to rounding


def test_second_order_printed_equation_5_25_is_the_integrator() -> None:
    # Eq. 5.25's p2 = (−a1 + √(a1² − 4a0))/2 = (1.9 + 0.1)/2 = 1 for the joint above: the
    # integrator, not the pole §5.2.1 cancels. second_order puts that one in p2.
    a1, a0 = -1.9, 0.9
    assert (-a1 + math.sqrt(a1 * a1 - 4 * a0)) / 2 == pytest.approx(1.0)
    assert second_order((a1, a0, 1.0, 0.0)).p2 == pytest.approx(0.9)


def test_second_order_complex_poles_stable_gain_and_mapping_input() -> None:
    g = second_order({"a1": A1, "a2": A2, "b1": B1, "b2": B2, "h": 9.0})
    assert g.p1 == pytest.approx(complex(0.75, math.sqrt(0.7 - 0.5625)))
    assert g.p2 == g.p1.conjugate()
    assert abs(g.p1) == pytest.approx(math.sqrt(0.7))  # |p|² = a2
    assert g.zero == -0.5
    assert g.dc_gain == pytest.approx(1.5 / 0.2)  # (b1 + b2)/(1 + a1 + a2)


@pytest.mark.parametrize(
    ("theta", "expected"),
    [((-1.0, 0.0, 0.0, 1.0), (1.0, 0.0, -math.inf)),  # poles 1, 0; −b2/b1 = −1/0
     ((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, math.nan)),  # all zero: b2/b1 = 0/0
     ((0.5, -0.5, 1.0, 0.0), (0.5, -1.0, 0.0))],  # (z + 1)(z − 0.5): p1 = 0.5, p2 = −1
)
def test_second_order_edge_cases(theta: tuple[float, ...],
                                 expected: tuple[float, float, float]) -> None:
    g = second_order(theta)
    p1, p2, zero = expected
    assert (g.p1, g.p2) == (p1, p2)
    assert g.zero == zero or (math.isnan(zero) and math.isnan(g.zero))


def test_second_order_of_a_non_finite_estimate_is_nan_not_an_error() -> None:
    g = second_order((math.nan, 0.9, 1.0, 1.0))
    assert math.isnan(g.p1.real) and math.isnan(g.p2.real)


def test_estimator_second_order_uses_its_current_estimate() -> None:
    u = prbs(1500)
    est = ArxEstimator(forcing=True, settings=EXACT)
    identify(est, armax(u, h=0.1), u)
    assert est.second_order().p1 == pytest.approx(complex(0.75, math.sqrt(0.1375)), abs=1e-6)


# -- bad options --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"na": 0}, "order na is 0"),
        ({"nb": 9}, "order nb is 9"),
        ({"na": 2.0}, "order na is 2.0"),
        ({"noise_order": -1}, "noise order nc is -1"),
        ({"forcing": "yes"}, "forcing is 'yes'"),
        ({"nonlinear": 1}, "nonlinear is 1"),
        ({"theta0": [0.0, 0.0]}, "has 2 values"),
    ],
)
def test_bad_options_raise_gain_error_naming_the_value(options: dict[str, Any],
                                                       match: str) -> None:
    with pytest.raises(GainError, match=match):
        ArxEstimator(**options)


@pytest.mark.parametrize(
    ("call", "match"),
    [(lambda: ArxEstimator(na=3).second_order(), "na = 3"),
     (lambda: second_order((1.0, 2.0, 3.0)), "got 3 values")],
)
def test_second_order_needs_four_coefficients(call: Any, match: str) -> None:
    with pytest.raises(GainError, match=match):
        call()
