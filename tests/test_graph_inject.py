"""Injected faults (``puma run --inject``, ``--path-tolerance``) in the node graph: what the
safety chain does, what the run reports, what the recording keeps.

Composed runs (one process, lockstep) for the faults that act inside the nodes; ``puma run``
as a subprocess for the ones that act on processes (kill, stall). Times are on the run's clock
(simulated seconds from step 0); h = 5 ms.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from puma_analysis.recording import read_run
from puma_bag import BagReader
from puma_bag import deserialize as decode
from puma_bag.background import MODULE as WRITER
from puma_bringup.graph import describe_graph
from puma_bringup.inject import parse_injections
from puma_bringup.launcher import GraphResult, Outcome, run_composed
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions, plan_run
from puma_msgs_py import topics
from puma_msgs_py.faults import FaultKind
from puma_runtime.shm import zombie_segments

pytestmark = pytest.mark.ros

PUMA = str(Path(sys.executable).with_name("puma"))
H = 0.005


def composed(options: RunOptions, path: Path) -> GraphResult:
    return run_composed(describe_graph(plan_run(options), path), timeout_s=90.0, sim=True)


def brake_line(path: Path) -> list[tuple[float, bool]]:
    """(log time s, released) of every /plant/brake_release message recorded."""
    with BagReader(path) as bag:
        return [(m.log_time / 1e9, bool(decode(m.data, m.type).data))
                for m in bag.messages([topics.PLANT_BRAKE_RELEASE])]


def last_motion_s(path: Path) -> float:
    """Stamp (s) of the last /joint_states with a joint still moving."""
    with BagReader(path) as bag:
        moving = [0.0]
        for m in bag.messages([topics.JOINT_STATES]):
            msg = decode(m.data, m.type)
            if np.any(np.abs(msg.velocity) > 1e-9):
                moving.append(msg.header.stamp.sec + msg.header.stamp.nanosec / 1e9)
    return moving[-1]


def puma_run(*args: str, cwd: Path) -> tuple[int, dict[str, Any]]:
    """``puma run --json`` as a user runs it; its own 60-s timeout comes before pytest's
    (120 s), so a run that cannot start fails with its outcome naming what waits."""
    out = subprocess.run(
        [PUMA, "run", "--json", "--timeout", "60", *args], capture_output=True, text=True,
        timeout=100, cwd=cwd, env=os.environ.copy(), check=False,
    )
    return out.returncode, json.loads(out.stdout)


def no_orphans() -> bool:
    """No node process of a run is left (they run the fork server's command line), nor a
    recorder's writer process (it finishes the file when its recorder ends, killed or not: a
    moment later)."""
    found = subprocess.run(
        ["pgrep", "-f", f"-m puma_bringup.forkserver|-m {WRITER}"],
        capture_output=True, text=True, check=False,
    )
    return found.stdout.strip() == ""


def test_a_non_finite_law_output_brakes_the_arm_within_a_period(tmp_path: Path) -> None:
    # nan:law2@1.0: DSP 2 holds its last word and reports one `law` fault; that fault leaves
    # joint 2 unable to hold, so the upper level applies the brakes (whatever abort_action).
    path = tmp_path / "nan.mcap"
    result = composed(RunOptions(injections=parse_injections(["nan:law2@1.0"])), path)
    assert result.outcome is Outcome.FAULT
    assert [(f.node, f.kind, f.t_ns) for f in result.faults] == [
        ("dsp2", FaultKind.LAW, 1_000_000_000)
    ]
    applied = [t for t, released in brake_line(path) if not released and t > 0.0]
    assert applied and applied[0] <= 1.0 + 3 * H  # braked within 3 periods of the fault
    assert last_motion_s(path) <= 1.0 + 3 * H  # and the arm stopped
    assert read_run(path).stamp_ns[-1] > 2_000_000_000  # recorded on after the fault


def test_leaving_the_path_tolerance_aborts_the_move_and_every_joint_holds(
    tmp_path: Path,
) -> None:
    # PID's joint-2 start-up sag (0.0108 rad peak) leaves a 5 mrad tolerance at t = 0.055 s,
    # as offline; the upper level sends the empty trajectory and the three DSPs hold.
    path = tmp_path / "tolerance.mcap"
    options = RunOptions(path_tolerance_rad=0.005)
    result = composed(options, path)
    assert result.outcome is Outcome.FAULT
    first = result.faults[0]
    assert (first.node, first.kind) == ("dsp2", FaultKind.TOLERANCE)
    offline = run_offline(options)
    assert offline.faults[0].t_ns == first.t_ns == 55_000_000
    with BagReader(path) as bag:
        stops = [m for m in bag.messages([topics.SETPOINTS])
                 if not decode(m.data, m.type).points]
    assert len(stops) == 1  # the upper level's "stop and hold"
    q = read_run(path).q
    assert np.abs(q[-1] - q[-41]).max() < 1e-3  # holding: < 1 mrad over the last 0.2 s


def test_the_lockstep_graph_with_link_faults_equals_the_offline_loop(tmp_path: Path) -> None:
    # The board draws lost samples and lost replies from seeded generators per link, so the
    # graph (DSP 1 not answering a lost sample; the board waiting only for the delivered)
    # repeats the offline loop exactly. p = 0.02 on joint 1's samples, 0.02 on DSP 3's words,
    # seed 1: no three losses in a row (checked below), so no watchdog trip.
    options = RunOptions(injections=parse_injections(
        ["drop:encoder1=0.02", "drop:dac3=0.02"], seed=1
    ))
    offline = run_offline(options)
    assert offline.faults == ()
    path = tmp_path / "lossy.mcap"
    result = composed(options, path)
    assert result.outcome is Outcome.OK, result.reason
    np.testing.assert_allclose(read_run(path).q, offline.q, rtol=0.0, atol=1e-9)
    assert not np.array_equal(offline.q, run_offline(RunOptions()).q)  # the losses tell


def test_a_killed_dsp_trips_the_watchdog_within_three_periods(tmp_path: Path) -> None:
    record = tmp_path / "kill.mcap"
    started_s = time.time()
    code, summary = puma_run("--inject", "kill:dsp2@1.0", "--record", str(record), cwd=tmp_path)
    # The killed DSP could not remove its Fast DDS segment from /dev/shm; puma run did.
    assert zombie_segments(since_s=started_s) == []
    assert code == 5, summary["outcome"]
    kinds = [(f["node"], f["kind"]) for f in summary["faults"]]
    assert kinds[:2] == [("launcher", "killed"), ("board", "watchdog")]
    killed, tripped = summary["faults"][0]["time"], summary["faults"][1]["time"]
    # The launcher stamps the kill with the step it has seen on /joint_states, which under load can
    # lag the plant by a step or more; the card counts from DSP 2's last word (lockstep: logged at
    # its step's stamp), so it trips 3 periods after it. One publish reaches the card and the
    # recorder one after the other, and the kill can land between the two, either way round, so
    # the card's last word may be one step after or before the recorded one.
    with BagReader(record) as bag:
        last_word = max(m.log_time for m in bag.messages([topics.command_topic(2)])) / 1e9
    assert killed >= 1.0
    assert summary["move_start_s"] == 0.0  # fault times count from the move's start
    assert 2 * H - 1e-9 <= tripped - last_word <= 4 * H + 1e-9, (last_word, tripped)
    # The lockstep loop no longer waits for the silent DSP once its watchdog tripped: the
    # recording goes on to the run's end (6 s), and the arm is braked still long before it.
    with BagReader(record) as bag:
        stamps = [m.log_time for m in bag.messages([topics.JOINT_STATES])]
    assert stamps[-1] == round(plan_run(RunOptions()).last_step * H * 1e9)
    assert last_motion_s(record) < tripped + 1.0
    assert "joint 2 missed 3 consecutive command periods" in summary["faults"][1]["detail"]
    # The card drops the brake-release line at the trip. The recorder logs that message (not a
    # step topic) at the latest /clock it has heard, and the plant sends /clock on its own topic
    # every 1/CLOCK_HZ = 20 ms of simulated time: the log time can be up to one /clock period
    # before the trip, and so before the launcher's kill stamp, which lags the plant.
    line = brake_line(record)
    assert [released for _, released in line][-2:] == [True, False], line
    assert line[-1][0] >= tripped - 1.0 / topics.CLOCK_HZ - 1e-9, (line, tripped)
    assert no_orphans()


def test_in_wall_time_a_kill_lands_after_the_move_start_and_the_reaction_is_recorded(
    tmp_path: Path,
) -> None:
    record = tmp_path / "kill.mcap"
    code, summary = puma_run("--clock", "wall", "--inject", "kill:dsp2@1.0", "--record",
                             str(record), cwd=tmp_path)
    assert code == 5, summary["outcome"]
    faults = {f["kind"]: f["time"] for f in summary["faults"]}
    # Both in s from the move's start (not the one relative, the other Unix time)
    assert 1.0 <= faults["killed"] < faults["watchdog"] < faults["killed"] + 0.5, faults
    with BagReader(record) as bag:
        end_s = max(m.log_time for m in bag.messages([topics.JOINT_STATES])) / 1e9
    # recorded on for the 3 s after the trip
    assert end_s - summary["move_start_s"] > faults["watchdog"] + 2.5
    assert no_orphans()


def test_a_recorder_killed_mid_run_leaves_a_finished_file_up_to_its_last_hand_over(
    tmp_path: Path,
) -> None:
    record = tmp_path / "cut.mcap"
    code, summary = puma_run("--inject", "kill:recorder@2.0", "--record", str(record),
                             cwd=tmp_path)
    assert code == 5, summary["outcome"]
    assert summary["faults"][0]["kind"] == "killed", summary["faults"]
    killed = summary["faults"][0]["time"]
    report = subprocess.run([PUMA, "report", str(record), "--json"], capture_output=True,
                            text=True, timeout=60, check=False)
    assert report.returncode == 0, report.stderr
    document = json.loads(report.stdout)
    # The recorder's writer process saw its input end and finished the file: summary and all
    # it had been handed (the queue, at most 0.1 s wall or 256 messages, is lost; the bag
    # tests pin that). On a loaded machine the recorder may also lag the loop by a little:
    # up to 2 s in all is allowed here.
    assert document["truncated"] is False
    assert killed - 2.0 <= document["duration_s"] <= killed, (killed, document["duration_s"])
    assert no_orphans()


def test_a_stalled_board_is_one_fault_and_the_run_goes_on_after_it(tmp_path: Path) -> None:
    # SIGSTOP for 0.2 wall s: in lockstep the whole loop waits for the board, and resumes.
    code, summary = puma_run("--inject", "stall:board@1.0+0.2", "--record",
                             str(tmp_path / "stall.mcap"), cwd=tmp_path)
    assert code == 5, summary["outcome"]
    (stall, *rest) = summary["faults"]
    assert (stall["node"], stall["kind"]) == ("launcher", "stalled")
    assert "board stopped (SIGSTOP) for 0.2 s" in stall["detail"]
    assert rest == []  # the lockstep loop waited: no watchdog, no lost sample
    assert no_orphans()


def test_late_samples_slow_the_lockstep_graph_but_change_nothing(tmp_path: Path) -> None:
    # delay:encoder1=2ms: joint 1's samples go out 2 ms (wall) late; lockstep waits for them,
    # so every step still uses its own sample: the run equals the undelayed offline loop.
    path = tmp_path / "late.mcap"
    result = composed(RunOptions(injections=parse_injections(["delay:encoder1=2ms"])), path)
    assert result.outcome is Outcome.OK, result.reason
    np.testing.assert_allclose(read_run(path).q, run_offline(RunOptions()).q, rtol=0.0, atol=1e-9)


def test_pot_noise_during_homing_is_the_same_in_the_graph_as_offline(tmp_path: Path) -> None:
    # noise:adc=3lsb with homing (the only reader of the pots): the seeded noise gives the
    # graph and the offline loop the same pot words, hence the same homing and the same run.
    options = RunOptions(homing=True, injections=parse_injections(["noise:adc=3lsb"], seed=2))
    path = tmp_path / "noisy.mcap"
    result = composed(options, path)
    assert result.outcome is Outcome.OK, result.reason
    offline = run_offline(options)
    assert offline.faults == ()  # homing still finds every joint's index
    np.testing.assert_allclose(read_run(path).q, offline.q, rtol=0.0, atol=1e-9)
