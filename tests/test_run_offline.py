"""The offline run loop (plant + board + three DSPs, no ROS) against the thesis's figures."""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import numpy as np
import pytest

from puma_analysis.metrics import JointMetrics
from puma_bringup.graph import describe_graph
from puma_bringup.offline import RunRecord, StepTrace, build_controllers, run_offline
from puma_bringup.options import RunOptions, RunOptionsError, plan_run
from puma_dsp.homing import HomingSettings
from puma_dsp.laws import law_names
from puma_dsp.laws.model_gains import ModelGains
from puma_msgs_py.codecs.messages import CommandWords
from puma_tools.cli import main
from puma_upper.trajectory import SCENARIO_NAMES

# Thesis §4.1.2.2 / Fig 4.8a-c: PID peak errors on the cubic spline 0.006, 0.011, 0.008 rad;
# §4.1.1.2 / Fig 4.5a-c: PD 0.12, 0.19, 0.12 rad. Ours (standard scenario): PID ≈ 0.0027,
# 0.0108, 0.0015 rad; PD ≈ 0.086, 0.298, 0.072 rad.
PID_PEAK_LIMIT = 0.015  # rad, the thesis's magnitude (its largest, 0.011, plus a margin)


@functools.cache
def run(law: str, sensors: str) -> RunRecord:
    """The standard scenario, no homing (brakes released at 0, counters preset)."""
    return run_offline(RunOptions(law=law, sensors=sensors))


def metrics(law: str, sensors: str) -> list[JointMetrics]:
    return run(law, sensors).metrics()


def peaks(law: str, sensors: str) -> list[float]:
    return [m.peak_error_rad for m in metrics(law, sensors)]


def test_pid_peak_errors_are_of_the_theses_magnitude() -> None:
    assert max(peaks("pid", "ideal")) < PID_PEAK_LIMIT


def test_pd_peak_errors_are_of_the_theses_magnitude() -> None:
    # Thesis 0.12, 0.19, 0.12 rad; ours 0.086, 0.298, 0.072: within 0.05 … 0.5 rad.
    for peak in peaks("pd", "ideal"):
        assert 0.05 < peak < 0.5


def test_pid_tracks_at_least_ten_times_better_than_pd_on_every_joint() -> None:
    # Thesis ratios 0.12/0.006 = 20, 0.19/0.011 = 17, 0.12/0.008 = 15; ours ≈ 32, 28, 50.
    for pid, pd in zip(peaks("pid", "ideal"), peaks("pd", "ideal"), strict=True):
        assert 10 * pid <= pd


@pytest.mark.parametrize("sensors", ["ideal", "hardware"])
def test_pid_static_errors_are_below_1e_4_rad(sensors: str) -> None:
    # The integral removes the final error: ideal ≈ 1e-9 rad; hardware ≈ 2e-5 rad, a
    # fraction of a count (1.0e-4, 7.3e-5, 1.2e-4 rad) plus the DAC's 19.5 mV steps.
    for m in metrics("pid", sensors):
        assert m.static_error_rad < 1e-4


def test_hardware_sensors_give_pid_peaks_within_20_percent_of_ideal() -> None:
    # Counts of ≈ 1e-4 rad and 19.5 mV DAC steps against peaks of 1.5 … 11 mrad.
    np.testing.assert_allclose(peaks("pid", "hardware"), peaks("pid", "ideal"), rtol=0.2)


def test_the_run_records_every_sample_of_the_move() -> None:
    # Standard scenario: a 6 s move at h = 5 ms, k = 0 … 1200 at t = k·h.
    record = run("pid", "hardware")
    assert record.q.shape == record.qd.shape == record.torque.shape == (1201, 3)
    assert record.volts.shape == (1201, 3)
    np.testing.assert_allclose(record.t, np.arange(1201) * 0.005, rtol=1e-15)
    assert record.faults == ()


@pytest.mark.parametrize("sensors", ["ideal", "hardware"])
def test_run_offline_is_deterministic(sensors: str) -> None:
    first = run_offline(RunOptions(sensors=sensors))
    second = run_offline(RunOptions(sensors=sensors))
    for a, b in ((first.q, second.q), (first.qd, second.qd), (first.torque, second.torque),
                 (first.volts, second.volts)):
        assert a.tobytes() == b.tobytes()  # bit-identical, not just close
    assert first.faults == second.faults


# --- options -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value", "valid"),
    [
        ("law", "lqr", ", ".join(law_names())),  # the valid names, listed
        ("scenario", "circle", ", ".join(SCENARIO_NAMES)),
        ("clock", "gps", "sim, wall"),
        ("sensors", "perfect", "hardware, ideal"),
    ],
)
def test_an_unknown_option_is_refused_listing_the_valid_ones(
    field: str, value: str, valid: str
) -> None:
    message = f"unknown {field} {value!r}; valid: {valid}"
    with pytest.raises(RunOptionsError, match=re.escape(message)):
        RunOptions(**{field: value})  # type: ignore[arg-type]


def test_ideal_sensors_with_homing_are_refused() -> None:
    message = "--sensors ideal has no encoders to home; use --no-homing"
    with pytest.raises(RunOptionsError, match=re.escape(message)):
        RunOptions(sensors="ideal", homing=True)


def test_a_negative_hold_is_refused() -> None:
    with pytest.raises(RunOptionsError, match=re.escape("hold time -0.5 s must be >= 0")):
        RunOptions(hold_s=-0.5)


def test_run_options_error_is_a_value_error() -> None:
    assert issubclass(RunOptionsError, ValueError)


# --- the schedule ----------------------------------------------------------------------------


def test_without_homing_the_move_starts_at_0() -> None:
    plan = plan_run(RunOptions())
    assert (plan.start_ns, plan.start_step, plan.last_step) == (0, 0, 1200)


@pytest.mark.parametrize(
    ("settings", "hold_s", "start_s"),
    [
        (HomingSettings(), 1.0, 5.0),  # 2 + 2 + 1 s, the defaults
        (HomingSettings(budget_s=1.5, approach_s=1.0), 0.5, 3.0),
        (HomingSettings(budget_s=0.1, approach_s=0.25), 0.0, 0.35),
    ],
)
def test_with_homing_the_move_starts_after_budget_approach_and_hold(
    settings: HomingSettings, hold_s: float, start_s: float
) -> None:
    # start = budget + approach + hold on the 5 ms grid; the run is longer by as many steps.
    options = RunOptions(homing=True, homing_settings=settings, hold_s=hold_s)
    plan = plan_run(options)
    steps = round(start_s / 0.005)
    assert options.move_start_s == pytest.approx(start_s, abs=1e-12)
    assert plan.start_ns == round(start_s * 1e9)
    assert plan.start_step == steps
    assert plan.last_step == steps + 1200


def test_a_homing_run_is_longer_by_the_homing_schedule() -> None:
    # Defaults: the move starts at 5 s = step 1000; 1000 + 1201 = 2201 samples, t to 11 s.
    record = run_offline(RunOptions(homing=True))
    assert record.q.shape == (2201, 3)
    assert record.t[-1] == pytest.approx(11.0, abs=1e-12)
    assert record.plan.start_step == 1000
    assert record.faults == ()
    # The metrics cover only the move (k ≥ 1000): after homing the arm is already held at
    # q0, so PID still tracks to the thesis's magnitude.
    assert max(m.peak_error_rad for m in record.metrics()) < PID_PEAK_LIMIT


def test_a_move_start_off_the_grid_is_refused() -> None:
    # 1.0001 + 2 + 1 = 4.0001 s is not a multiple of 5 ms.
    options = RunOptions(homing=True, homing_settings=HomingSettings(budget_s=1.0001))
    with pytest.raises(RunOptionsError, match=r"the move would start at 4\.000\d* s, not on "
                                              r"the 0\.005 s grid"):
        plan_run(options)


def commanded(trace: StepTrace) -> CommandWords:
    """DSP 2's reply of a step (every sample is delivered: no faults injected)."""
    command = trace.commands[1]
    assert command is not None
    return command


def test_an_observer_sees_every_step_of_the_hardware_loop_in_order() -> None:
    traces: list[tuple[int, int, int]] = []
    record = run_offline(
        RunOptions(law="pd"),
        lambda t: traces.append((t.k, t.now_ns, commanded(t).stamp_ns)),
    )
    # Steps 0 … 1200 of the 6 s run, each at k·5 ms, each DSP reply stamped with its step.
    assert traces == [(k, k * 5_000_000, k * 5_000_000) for k in range(len(record.t))]


def test_the_mismatch_scenario_halves_gravity_in_every_dsps_internal_model() -> None:
    # The scenario specification: mismatch = standard with the law's model built with
    # gravity × 0.5; the offline loop and the graph's DSP parameters carry the same factor.
    plan = plan_run(RunOptions(scenario="mismatch", law="optimal"))
    for controller in build_controllers(plan):
        gains = controller.law.gains  # type: ignore[attr-defined]
        assert isinstance(gains, ModelGains)
        assert gains.variant.gravity == 0.5
    dsps = [spec for spec in describe_graph(plan, None) if spec.name.startswith("dsp")]
    assert [spec.parameters["model_gravity_scale"] for spec in dsps] == [0.5, 0.5, 0.5]


def test_the_run_s_clock_rate_reaches_the_plant() -> None:
    # --clock-hz 100: the plant publishes /clock every 1/(100 · 0.005) = 2 steps.
    plan = plan_run(RunOptions(clock_hz=100.0))
    plant = next(spec for spec in describe_graph(plan, None) if spec.name == "plant")
    assert plant.parameters["clock_hz"] == 100.0


@pytest.mark.parametrize(("asked", "recorder"), [(50, 49), (1, 1), (0, 0)])
def test_the_lockstep_priority_reaches_the_loop_and_one_below_it_the_recorder(
    asked: int, recorder: int,
) -> None:
    # The loop's chain is plant → board → DSPs → board; the recorder, beside it, runs one
    # below (at least 1: still ahead of the host's ordinary processes; 0 stays off); the
    # upper level keeps ordinary scheduling (no such parameter).
    plan = plan_run(RunOptions(lockstep_priority=asked))
    specs = describe_graph(plan, Path("run.mcap"))
    given = {s.name: s.parameters.get("lockstep_priority") for s in specs}
    loop = dict.fromkeys(("plant", "board", "dsp1", "dsp2", "dsp3"), asked)
    assert given == {**loop, "upper": None, "recorder": recorder}


def test_an_offline_fault_is_reported_in_the_json_with_exit_code_5(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # nan:law2@1.0: one `law` fault of dsp2 at t = 1 s; the arm brakes; exit code 5.
    code = main(["run", "--offline", "--json", "--inject", "nan:law2@1.0"])
    summary = json.loads(capsys.readouterr().out)
    assert code == summary["exit_code"] == 5
    assert summary["faults"] == [{
        "time": 1.0, "node": "dsp2", "kind": "law",
        "detail": summary["faults"][0]["detail"],
    }]
    assert summary["faults"][0]["detail"].startswith(
        "law pid gave nan V 1.000 s after the move's start")
    assert summary["outcome"].startswith("dsp2: law: law pid gave nan V")


def test_injected_and_reported_times_count_from_the_move_start_after_homing(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # With homing the move starts once the search, the approach and the hold are done: the
    # injection's 0.5 s, the fault's time and its sentence count from there.
    start_s = plan_run(RunOptions(homing=True)).start_ns / 1e9
    code = main(["run", "--offline", "--json", "--homing", "--inject", "nan:law2@0.5"])
    summary = json.loads(capsys.readouterr().out)
    assert code == 5
    assert start_s > 1.0
    assert summary["move_start_s"] == start_s
    assert [(f["time"], f["kind"]) for f in summary["faults"]] == [(0.5, "law")]
    assert summary["faults"][0]["detail"].startswith(
        "law pid gave nan V 0.500 s after the move's start")
