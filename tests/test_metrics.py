"""Per-joint tracking metrics (puma_analysis.metrics) on hand-computed arrays."""

from __future__ import annotations

import math
import re

import numpy as np
import numpy.typing as npt
import pytest

from puma_analysis.metrics import JointMetrics, tracking_metrics

H = 0.005

# Three samples of two joints; e = r − q = [[−0.1, 0], [0, 0.5], [−0.5, 0]].
REFERENCE = [[0.0, 0.0], [1.0, 2.0], [2.0, 4.0]]
MEASURED = [[0.1, 0.0], [1.0, 1.5], [2.5, 4.0]]


def test_metrics_of_a_hand_computed_error() -> None:
    # Joint 1: |e| = 0.1, 0, 0.5: peak 0.5, static |e(2)| = 0.5, RMS sqrt((0.01 + 0.25)/3),
    #          total (0.1 + 0 + 0.5)·h = 0.003 rad·s.
    # Joint 2: |e| = 0, 0.5, 0: peak 0.5, static 0 (the error has gone by the end),
    #          RMS sqrt(0.25/3), total 0.5·h = 0.0025 rad·s.
    one, two = tracking_metrics(REFERENCE, MEASURED, H)
    assert one.joint == 1
    assert two.joint == 2
    np.testing.assert_allclose(
        [one.peak_error_rad, one.static_error_rad, one.rms_error_rad, one.total_error_rad_s],
        [0.5, 0.5, math.sqrt(0.26 / 3), 0.003],
        rtol=1e-12,
    )
    np.testing.assert_allclose(
        [two.peak_error_rad, two.static_error_rad, two.rms_error_rad, two.total_error_rad_s],
        [0.5, 0.0, math.sqrt(0.25 / 3), 0.0025],
        rtol=1e-12,
        atol=1e-15,
    )


def test_a_negative_last_error_gives_a_positive_static_error() -> None:
    # e(K−1) = 1 − 1.25 = −0.25: static |e| = 0.25.
    (metrics,) = tracking_metrics([[0.0], [1.0]], [[0.0], [1.25]], H)
    assert metrics.static_error_rad == 0.25


def test_perfect_tracking_is_all_zeros() -> None:
    r = np.linspace(0.0, 1.0, 30).reshape(10, 3)
    expected = [JointMetrics(j, 0.0, 0.0, 0.0, 0.0) for j in (1, 2, 3)]
    assert tracking_metrics(r, r.copy(), H) == expected


def test_the_json_form_names_every_field() -> None:
    assert JointMetrics(2, 0.1, 0.2, 0.3, 0.4).as_dict() == {
        "joint": 2,
        "peak_error_rad": 0.1,
        "static_error_rad": 0.2,
        "rms_error_rad": 0.3,
        "total_error_rad_s": 0.4,
    }


@pytest.mark.parametrize(
    ("reference", "measured", "shapes"),
    [
        (np.zeros((3, 2)), np.zeros((3, 3)), "(3, 2) and measured (3, 3)"),
        (np.zeros((3, 2)), np.zeros((4, 2)), "(3, 2) and measured (4, 2)"),
        (np.zeros(3), np.zeros(3), "(3,) and measured (3,)"),
        (np.zeros((0, 3)), np.zeros((0, 3)), "(0, 3) and measured (0, 3)"),
        (np.zeros((2, 3, 1)), np.zeros((2, 3, 1)), "(2, 3, 1) and measured (2, 3, 1)"),
    ],
)
def test_arrays_that_are_not_two_equal_k_by_n_are_refused(
    reference: npt.NDArray[np.float64],
    measured: npt.NDArray[np.float64],
    shapes: str,
) -> None:
    message = f"reference {shapes} must both be (K, n) with K >= 1"
    with pytest.raises(ValueError, match=re.escape(message)):
        tracking_metrics(reference, measured, H)

