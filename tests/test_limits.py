"""The limits every external input is checked against, and the plant's integration within them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from puma_description.parameters import load_parameters
from puma_msgs_py.limits import (
    H_RANGE,
    MAX_SAMPLES,
    LimitError,
    check_range,
    check_samples,
)
from puma_sim.openloop import open_loop
from puma_sim.plant import MAX_RK4_STEP_S, Plant


@pytest.mark.parametrize(("value", "sentence"), [
    (float("nan"), "the step is nan; it must be a finite number in 0.0001 … 0.1 s"),
    (True, "the step is True; it must be a finite number"),
    (1e-12, "the step is 1e-12 s; it must lie in 0.0001 … 0.1 s"),
    (0.2, "the step is 0.2 s; it must lie in 0.0001 … 0.1 s"),
])
def test_a_value_outside_its_range_is_refused_naming_it_and_the_range(
    value: float, sentence: str,
) -> None:
    with pytest.raises(LimitError, match=sentence.replace(".", r"\.")):
        check_range("the step", value, *H_RANGE, "s")


@pytest.mark.parametrize("value", [H_RANGE[0], 0.005, H_RANGE[1]])
def test_both_ends_of_a_range_are_inside_it(value: float) -> None:
    assert check_range("the step", value, *H_RANGE, "s") == value


def test_a_table_is_refused_before_it_would_hold_more_than_an_hour_at_5_ms() -> None:
    assert check_samples("the move", 3600.0, 0.005) == MAX_SAMPLES
    with pytest.raises(LimitError, match="the move would take 721443 samples"):
        check_samples("the move", 3600.0, 0.00499)  # 3600 / 0.00499 = 721442.9 steps


def test_the_plants_longest_rk4_step_is_inside_rk4s_stability_on_the_armature_pole() -> None:
    # RK4's stability interval on the negative real axis ends at -2.785; the armature's
    # electrical pole is -R/L (1.6 Ω / 4.8 mH: 333 s⁻¹), so a single step must stay below
    # 2.785 L/R = 8.4 ms.
    motors = load_parameters().motors
    tau = min(ind / res for ind, res in zip(motors.inductance, motors.resistance, strict=True))
    assert 2.785 * tau > MAX_RK4_STEP_S


@pytest.mark.parametrize("h", [0.01, 0.05, 0.1])
def test_a_step_longer_than_the_rk4_limit_is_integrated_in_substeps_not_to_nan(h: float) -> None:
    # One step of h equals h/0.005 steps of 5 ms, bit for bit (the volts are held over h).
    n = round(h / MAX_RK4_STEP_S)
    long, short = Plant(load_parameters()), Plant(load_parameters())
    long.step([10.0, -5.0, 2.0], h)
    for _ in range(n):
        short.step([10.0, -5.0, 2.0], MAX_RK4_STEP_S)
    assert np.array_equal(long.state, short.state)
    assert np.all(np.isfinite(long.state))


def test_an_open_loop_test_at_a_long_step_gives_the_same_arm_as_at_5_ms() -> None:
    params = load_parameters()
    fine = open_loop(params, (10.0, 0.0, 0.0), 1.0, 0.005)
    coarse = open_loop(params, (10.0, 0.0, 0.0), 1.0, 0.05)
    assert np.allclose(coarse.q[-1], fine.q[-1], rtol=0, atol=1e-12)
    assert math.isfinite(float(coarse.qd[-1].sum()))


def test_open_loop_volts_are_what_the_motors_get_clipped_to_the_rail() -> None:
    params = load_parameters()
    run = open_loop(params, (100.0, -100.0, 3.0), 0.01)
    assert run.volts.tolist() == [params.voltage_limit, -params.voltage_limit, 3.0]
