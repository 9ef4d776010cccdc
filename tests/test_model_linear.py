"""The decoupled linear models (eq. 2.33) and their ZOH discretisation (reference check values)."""

from __future__ import annotations

import pytest
from numpy.testing import assert_allclose

from puma_description.linear import linear_models
from puma_description.parameters import ParameterError, load_parameters

MODELS = linear_models(load_parameters())


@pytest.mark.parametrize(
    ("joint", "b", "a1", "a2"),
    [  # thesis §2.4, the three printed transfer functions
        (1, 687.1058, 333.46, 11219.45),
        (2, 225.9552, 333.47, 6380.87),
        (3, 915.7552, 333.58, 12853.34),
    ],
)
def test_linear_models_reproduce_the_thesis_transfer_functions(
    joint: int, b: float, a1: float, a2: float
) -> None:
    model = MODELS[joint - 1]
    assert model.joint == joint
    assert_allclose((model.b, model.a1, model.a2), (b, a1, a2), rtol=1e-6)


def test_joint_1_zoh_model_matches_the_reference_check_value() -> None:
    # G1(z) = 9.774e-6 (z² + 2.74396 z + 0.43694)/((z − 1)(z − 0.82709)(z − 0.22822)):
    # the numerator's roots are the zeros, so their sum is −2.74396 and product 0.43694.
    zoh = MODELS[0].zoh(0.005)
    assert zoh.gain == pytest.approx(9.774e-6, rel=1e-4)
    assert sum(zoh.zeros) == pytest.approx(-2.74396, abs=1e-5)
    assert zoh.zeros[0] * zoh.zeros[1] == pytest.approx(0.43694, abs=1e-5)
    assert_allclose(zoh.poles, (1.0, 0.82709, 0.22822), atol=1e-5)


@pytest.mark.parametrize(
    ("joint", "poles"),
    [(2, (1.0, 0.90312, 0.20899)), (3, (1.0, 0.80069, 0.23560))],
)
def test_joint_2_and_3_zoh_poles_match_the_reference(joint: int, poles: tuple[float, ...]) -> None:
    assert_allclose(MODELS[joint - 1].zoh(0.005).poles, poles, atol=1e-5)


def test_zoh_poles_are_exp_of_the_continuous_poles_times_h() -> None:
    # ZOH maps s-plane poles p to z = e^{p h}: the roots of s² + a1 s + a2 and s = 0.
    import numpy as np  # noqa: PLC0415

    for h in (0.001, 0.005, 0.02):
        for model in MODELS:
            s_poles = np.roots([1.0, model.a1, model.a2])
            expected = sorted(np.exp(np.append(s_poles.real, 0.0) * h), reverse=True)
            assert_allclose(model.zoh(h).poles, expected, rtol=1e-9)


def test_a_non_positive_sampling_interval_is_refused() -> None:
    with pytest.raises(ParameterError, match="sampling interval h"):
        MODELS[0].zoh(0.0)
