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
from puma_tools.evaluation.cases import Case, CaseError, Settings, run_case
from puma_tools.evaluation.robustness import (
    PARAMETER_FACTORS,
    ArmFigures,
    arm_verdict,
    parameter_rules,
    robustness_factor,
    scaled_gains,
    swept_parameters,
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


def test_one_parameter_alone_is_scaled_with_the_others_at_their_presets() -> None:
    assert scaled_gains("pd", 2, 3.0, only="kd") == pytest.approx({"kp": 84.0, "kd": 7.14})
    assert scaled_gains("monoreg", 1, 2.0, only="alpha") == pytest.approx(
        {"alpha": 0.7**0.5, "horizon": 10.0})
    assert swept_parameters("monoreg") == ("alpha",)  # the horizon is held


def test_a_per_parameter_sweep_names_the_parameter_that_limits_the_law() -> None:
    together = run_case(Case("lead", "robustness", Settings(factors=(2.0,))))
    assert together["per_parameter"] is None
    assert all(arm["parameter"] is None for arm in together["arms"])
    case = Case("lead", "robustness", Settings(factors=(2.0,), per_parameter=True))
    result = run_case(case)
    assert result["factor"] == together["factor"]  # the graded sweep is the same
    # ×/÷ 2 and 5 for each of kv and the phase margin; the margin alone cannot be met × 2
    alone = [a for a in result["arms"] if a["parameter"] is not None]
    assert sorted({a["parameter"] for a in alone}) == ["kv", "phase_margin_deg"]
    assert len(alone) == 2 * 2 * len(PARAMETER_FACTORS)
    assert result["per_parameter"]["phase_margin_deg"] == 1.0
    assert case.inputs() != Case("lead", "robustness", Settings(factors=(2.0,))).inputs()


def test_a_per_parameter_sweep_is_refused_in_the_graph() -> None:
    with pytest.raises(CaseError, match="--per-parameter sweeps offline only"):
        Settings(sensors="hardware", graph=True, per_parameter=True)


H = 0.005  # s, the standard scenario's step
T = np.arange(1201) * H  # a 6 s run


def joints(*columns: np.ndarray) -> np.ndarray:
    return np.stack(columns, axis=1)


def verdict(error: np.ndarray, faults: tuple[str, ...] = (), lost: tuple[str, ...] = ()) -> str:
    return arm_verdict(ArmFigures.of(error, H), list(faults), list(lost))


def test_a_large_error_that_decays_is_stable() -> None:
    # §7.1: robustness is the variation permitted "before the closed-loop system becomes
    # unstable". An arm whose gains are ÷ 10 may track 0.3 rad off and ring at first; as long
    # as the ringing decays it passes (the old rule failed it at 10× the nominal peak).
    ringing = 0.3 * np.exp(-T / 0.8) * np.cos(2 * np.pi * 3 * T)
    assert verdict(joints(ringing, ringing, ringing)) == ""


def test_a_slowly_converging_static_error_is_stable() -> None:
    # an integrator still creeping in at the end of the hold (e-folding 3 s): monotonic, no
    # oscillation about its trend
    creeping = 0.05 * np.exp(-T / 3.0)
    assert verdict(joints(creeping, creeping, creeping)) == ""


def test_an_unstable_arm_fails_on_its_growing_oscillation() -> None:
    # poles outside the unit circle: an oscillation growing by e every 2 s, still 2 mrad at the
    # end; its span about the trend in the last 0.5 s (≈ 4e-3 rad) exceeds the 0.5 s before
    growing = 1e-4 * np.exp(T / 2.0) * np.sin(2 * np.pi * 4 * T)
    still = np.zeros_like(T)
    reason = verdict(joints(still, growing, still))
    assert reason.startswith("joint 2: a growing oscillation")
    # the same oscillation under the 1e-3 rad floor is not counted (sensor-level wobble)
    assert verdict(joints(still, growing / 100.0, still)) == ""


def test_a_sustained_oscillation_that_is_not_growing_passes() -> None:
    # a constant-amplitude ±2 mrad wobble (a limit cycle off the rails): its spans in the two
    # windows agree to rounding, under the 5 % growth
    steady = 2e-3 * np.sin(2 * np.pi * 5 * T)
    assert verdict(joints(steady, steady, steady)) == ""


def test_a_saturating_arm_fails_as_having_lost_control() -> None:
    # the DSP's saturation warning (0.5 s on the rail) or a hard stop: the loop is not
    # controlling the joint any more, whatever its error looks like
    quiet = np.zeros((len(T), 3))
    rail = "dsp2 saturation at 1.200 s: command on the +40 V rail for 0.5 s"
    assert verdict(quiet, lost=(rail,)) == f"lost control: {rail}"
    assert verdict(quiet, faults=("board: watchdog",)).startswith("fault: board: watchdog")


def test_a_non_finite_arm_fails() -> None:
    error = np.zeros((len(T), 3))
    error[700:, 0] = np.nan
    assert verdict(error) == "joint 1: non-finite error"


def test_the_factor_is_the_largest_passing_before_the_first_failure() -> None:
    passed = {1.5: True, 2.0: True, 3.0: False, 5.0: True}
    assert robustness_factor([1.5, 2.0, 3.0, 5.0], passed) == 2.0
    assert robustness_factor([1.5], {1.5: False}) == 1.0
    assert robustness_factor([], {}) == math.inf


def test_safeguards_and_facts_of_the_run_are_held_not_swept_as_tuning() -> None:
    # declared tuning=False: the implicit STR's pole radius (eq. 5.89's acceptance test), the
    # explicit STR's cancellation radius, the gain schedule's trajectory time (Table 5.2's
    # percentages are of it)
    def kinds(law: str) -> dict[str, str]:
        return {r.name: r.kind for r in parameter_rules(law, 1)}

    assert kinds("str_implicit")["pole_radius"] == "fixed"
    assert kinds("str_explicit")["cancel_radius"] == "fixed"
    assert kinds("gain_scheduled") == {"duration": "fixed"}
    assert kinds("str_implicit")["pole"] == "time_constant"  # the design's pole is tuning
    pole_radius = next(r for r in parameter_rules("str_implicit", 1) if r.name == "pole_radius")
    assert pole_radius.scaled(10.0) == pole_radius.scaled(0.1) == pole_radius.preset
