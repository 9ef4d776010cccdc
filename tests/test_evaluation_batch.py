"""The offline loop on N arms at once (the robustness sweep's batch) and the gain overrides."""

from __future__ import annotations

import math

import numpy as np
import pytest

from puma_bringup.graph import describe_graph
from puma_bringup.offline import run_offline, run_offline_batch
from puma_bringup.options import RunOptions, RunOptionsError, plan_run
from puma_description.dynamics import ModelVariant
from puma_dsp.laws import GainError
from puma_tools.evaluation.robustness import (
    ArmFigures,
    arm_verdict,
    parameter_rules,
    robustness_factor,
    scaled_gains,
)

PD_SLOW = ({"kp": 24.0, "kd": 0.57}, {"kp": 24.0, "kd": 0.679}, {"kp": 24.0, "kd": 0.48})
"""The thesis's first PD gain set (§4.1.1.2)."""


@pytest.mark.parametrize("sensors", ["ideal", "hardware"])
def test_a_batch_of_arms_equals_each_arm_run_alone(sensors: str) -> None:
    arms = [
        RunOptions(law="pd", sensors=sensors),
        RunOptions(law="pd", sensors=sensors, gains=PD_SLOW),
        RunOptions(law="pid", sensors=sensors),
    ]
    batch = run_offline_batch(arms)
    for options, record in zip(arms, batch, strict=True):
        alone = run_offline(options)
        # One plant step for all arms (numpy) against the single-arm path (Python floats):
        # the same RK4 on the same terms, equal to rounding.
        np.testing.assert_allclose(record.q, alone.q, rtol=0.0, atol=1e-9)
        np.testing.assert_allclose(record.volts, alone.volts, rtol=0.0, atol=1e-6)
        assert record.faults == alone.faults
    # The slow PD gains do change the run: a larger peak error on joint 2.
    assert batch[1].metrics()[1].peak_error_rad > 1.5 * batch[0].metrics()[1].peak_error_rad
    assert 0.0 < batch[0].plant_s < batch[0].wall_s


def test_a_batch_refuses_arms_that_differ_in_more_than_law_and_gains() -> None:
    with pytest.raises(RunOptionsError, match="arm 1 of the batch differs from arm 0 in scenario"):
        run_offline_batch([RunOptions(), RunOptions(scenario="setpoint")])
    with pytest.raises(RunOptionsError, match="at least one arm"):
        run_offline_batch([])


def test_gain_overrides_are_validated_and_reach_the_law() -> None:
    with pytest.raises(RunOptionsError, match="one mapping per joint"):
        RunOptions(gains=({"kp": 1.0},))
    with pytest.raises(RunOptionsError, match="gain kp of joint 2 is nan"):
        RunOptions(law="pd", gains=({}, {"kp": math.nan}, {}))
    with pytest.raises(GainError, match="unknown pd gain kg"):
        run_offline(RunOptions(law="pd", gains=({"kg": 1.0}, {}, {})))
    assert RunOptions(law="pd", gains=PD_SLOW).joint_gains(2) == PD_SLOW[1]
    assert RunOptions().joint_gains(1) is None


def test_the_graph_passes_gain_overrides_and_the_plant_model_to_its_nodes() -> None:
    options = RunOptions(law="pd", gains=PD_SLOW, plant_model=ModelVariant(inertia=1.25))
    specs = {spec.name: spec for spec in describe_graph(plan_run(options), None)}
    assert specs["dsp2"].parameters["gains.kd"] == 0.679
    assert specs["plant"].parameters["plant_inertia_scale"] == 1.25
    plain = {spec.name: spec for spec in describe_graph(plan_run(RunOptions()), None)}
    assert not any(key.startswith("gains.") for key in plain["dsp1"].parameters)


def test_the_plant_model_changes_the_run() -> None:
    nominal = run_offline(RunOptions(law="pd", sensors="ideal"))
    heavy = run_offline(RunOptions(law="pd", sensors="ideal",
                                   plant_model=ModelVariant(inertia=1.25, friction=1.5)))
    assert abs(heavy.metrics()[1].peak_error_rad - nominal.metrics()[1].peak_error_rad) > 1e-4


def test_the_sweep_scales_gains_holds_counts_and_moves_poles_in_their_time_constant() -> None:
    assert {r.name: r.kind for r in parameter_rules("pid", 1)} == {
        "kg": "scale", "ti": "scale", "td": "scale"}
    rules = {r.name: r.kind for r in parameter_rules("monoreg", 1)}
    assert rules == {"alpha": "time_constant", "horizon": "held"}
    # alpha = 0.7 (§4.4.1.3): × 2 → 0.7^(1/2) (twice the time constant), ÷ 2 → 0.49.
    assert scaled_gains("monoreg", 1, 2.0) == pytest.approx({"alpha": 0.7**0.5, "horizon": 10.0})
    assert scaled_gains("monoreg", 1, 0.5) == pytest.approx({"alpha": 0.49, "horizon": 10.0})
    assert scaled_gains("pd", 2, 3.0) == pytest.approx({"kp": 252.0, "kd": 7.14})


def test_the_arm_verdict_and_the_factor() -> None:
    nominal = ArmFigures(peak=(0.01, 0.02, 0.01), hold_span=(1e-6, 1e-6, 1e-6))
    assert arm_verdict(nominal, ArmFigures((0.05, 0.1, 0.05), (1e-3,) * 3), []) == ""
    assert "joint 2: peak" in arm_verdict(nominal, ArmFigures((0.05, 0.3, 0.05), (0.0,) * 3), [])
    assert "swinging" in arm_verdict(nominal, ArmFigures((0.01,) * 3, (0.0, 0.0, 0.05)), [])
    assert "non-finite" in arm_verdict(nominal, ArmFigures((math.nan,) * 3, (0.0,) * 3), [])
    assert arm_verdict(nominal, nominal, ["board: watchdog"]).startswith("fault")
    # A µrad-level nominal error is not "blown up" at 10× while still under 1e-2 rad.
    tiny = ArmFigures(peak=(1e-5,) * 3, hold_span=(0.0,) * 3)
    assert arm_verdict(tiny, ArmFigures((5e-3,) * 3, (0.0,) * 3), []) == ""
    passed = {1.5: True, 2.0: True, 3.0: False, 5.0: True}
    assert robustness_factor([1.5, 2.0, 3.0, 5.0], passed) == 2.0
    assert robustness_factor([1.5], {1.5: False}) == 1.0
    assert robustness_factor([], {}) == math.inf


def test_arm_figures_take_the_trend_out_of_the_final_hold() -> None:
    h = 0.005
    t = np.arange(1201) * h
    creeping = np.stack([0.05 * np.exp(-t / 3.0)] * 3, axis=1)  # slow, stable, monotonic
    swinging = creeping + np.stack([0.02 * np.sin(2 * np.pi * 5 * t)] * 3, axis=1)
    assert max(ArmFigures.of(creeping, h).hold_span) < 1e-3
    assert min(ArmFigures.of(swinging, h).hold_span) > 0.03
