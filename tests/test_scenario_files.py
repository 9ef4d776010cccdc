"""Scenario files: the built-in ones, the checks of every key, and a user's own move.

The built-in scenarios are YAML files shipped with puma_upper; a user's file in the same schema
runs through ``puma run --scenario FILE.yaml`` and the upper node's ``scenario`` parameter, and
``puma run --from/--to`` builds the same kind of scenario from its flags.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from puma_analysis.recording import read_run
from puma_bringup.graph import describe_graph
from puma_bringup.launcher import Outcome, run_composed
from puma_bringup.options import RunOptions, RunOptionsError, plan_run
from puma_tools.cli import main
from puma_upper.trajectory import (
    SCENARIO_NAMES,
    ScenarioFileError,
    TrajectoryError,
    builtin_scenario_text,
    is_scenario_path,
    load_scenario_file,
    point_to_point,
    resolve_scenario,
    scenario,
    scenario_text,
    write_scenario,
)
from puma_upper.trajectory.scenario_files import KEYS

PUMA = str(Path(sys.executable).with_name("puma"))


def standard_document() -> dict[str, Any]:
    document: dict[str, Any] = yaml.safe_load(builtin_scenario_text("standard"))
    return document


# --- the built-in files ------------------------------------------------------------------


def test_the_shipped_scenario_files_are_the_built_in_names() -> None:
    folder = resources.files("puma_upper").joinpath("data", "scenarios")
    shipped = sorted(p.name for p in folder.iterdir() if p.name.endswith(".yaml"))
    assert shipped == sorted(f"{name}.yaml" for name in SCENARIO_NAMES)


def test_the_built_in_files_hold_the_scenario_specification_s_numbers() -> None:
    # Scenario specification: standard = 5-cubic (0,0,0) -> (1,-1,1) rad in 4 s, lift-off 10 %
    # at 1 s, set-down 90 % at 3 s, run 6 s at h = 5 ms; payload 2.5 kg from 3 s; mismatch
    # gravity x 0.5; setpoint a step to (0.5,-0.5,0.5) rad for 3 s.
    standard = scenario("standard")
    assert (standard.planner, standard.duration, standard.run_length, standard.h) == (
        "5cubic", 4.0, 6.0, 0.005)
    np.testing.assert_array_equal(standard.q0, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(standard.qf, [1.0, -1.0, 1.0])
    rule = standard.knot_rule
    assert rule is not None
    assert (rule.lift_off, rule.set_down) == (0.1, 0.9)
    assert rule.durations(4.0) == (1.0, 2.0, 1.0)  # lift-off at 1 s, set-down at 3 s
    assert standard.voltage_limit == 40.0
    assert [scenario(n).planner for n in ("standard-434", "standard-353")] == ["434", "353"]
    payload = scenario("payload").payload
    assert payload is not None and (payload.mass, payload.time) == (2.5, 3.0)
    # the payload is told to the laws' internal models; payload-unknown keeps it from them
    assert scenario("payload").model_payload
    assert not scenario("payload-unknown").model_payload
    assert scenario("payload-unknown").payload == payload
    assert scenario("mismatch").model_gravity_scale == 0.5
    step = scenario("setpoint")
    assert (step.planner, step.duration, step.run_length) == ("step", None, 3.0)
    np.testing.assert_array_equal(step.qf, [0.5, -0.5, 0.5])


@pytest.mark.parametrize("name", SCENARIO_NAMES)
def test_a_written_scenario_reads_back_to_the_same_table(name: str, tmp_path: Path) -> None:
    built_in = scenario(name)
    again = write_scenario(built_in, tmp_path / f"{name}.yaml")
    assert again.origin == str((tmp_path / f"{name}.yaml").resolve())
    assert scenario_text(again) == scenario_text(built_in)
    a, b = built_in.setpoints(), again.setpoints()
    for x, y in ((a.t, b.t), (a.q, b.q), (a.qd, b.qd), (a.qdd, b.qdd)):
        assert x.tobytes() == y.tobytes()  # floats written exactly


def test_a_user_file_is_named_by_its_path_and_a_built_in_by_its_name(tmp_path: Path) -> None:
    (tmp_path / "standard").write_text(builtin_scenario_text("setpoint"))
    assert resolve_scenario("standard") is scenario("standard")  # never shadowed by a file
    assert is_scenario_path("move.yaml") and is_scenario_path("moves/standard")
    assert not is_scenario_path("standrad")  # an unknown name, refused as such
    path = tmp_path / "mine.yml"
    path.write_text(builtin_scenario_text("payload"))
    assert resolve_scenario(str(path)).origin == str(path)


def test_the_example_file_of_the_running_docs_is_a_scenario(tmp_path: Path) -> None:
    # docs/running.md, "Your own move": its YAML example, every key given.
    page = (Path(__file__).parents[1] / "docs/running.md").read_text()
    section = page.split("## Your own move", 1)[1]
    example = section.split("```yaml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "my-move.yaml"
    path.write_text(example)
    move = load_scenario_file(path)
    assert (move.name, move.planner, move.duration, move.run_length) == ("my-move", "434", 3.0, 5.0)
    assert set(yaml.safe_load(example)) == set(KEYS)


def test_an_unquoted_planner_number_is_read_as_the_planner(tmp_path: Path) -> None:
    path = tmp_path / "move.yaml"
    path.write_text(builtin_scenario_text("standard-434").replace('planner: "434"', "planner: 434"))
    assert load_scenario_file(path).planner == "434"


# --- every key checked --------------------------------------------------------------------

RANGES = "joint 2 inside its range -3.9270 … 0.7854 rad (it is at 1 rad)"
REFUSALS: list[tuple[str, dict[str, Any], str]] = [
    # (key, changes to the standard document (None: remove the key), sentence after the key)
    ("speed", {"speed": 1.0}, "is not a scenario key; the keys are name, summary, planner"),
    ("qf", {"qf": None}, "is missing (rad, joints 1-3 at the end of the move)"),
    ("name", {"name": None}, "is missing"),
    ("duration", {"duration": None}, "is missing (s, q0 -> qf)"),
    ("name", {"name": "my move"}, "is 'my move'; it must be a name of letters, digits"),
    ("planner", {"planner": "quintic"}, "is 'quintic'; it must be one of 434, 353, 5cubic, step"),
    ("q0", {"q0": [0.0, 0.0]}, "is [0.0, 0.0]; it must be a list of 3 joint angles, rad"),
    ("qf", {"qf": [0.0, 1.0, 0.0]}, f"is [0.0, 1.0, 0.0]; it must put {RANGES}"),
    ("q0", {"q0": [0.0, "up", 0.0]}, "is [0.0, 'up', 0.0]; it must be a finite number"),
    ("duration", {"duration": "four"}, "is 'four'; it must be a finite number"),
    ("duration", {"duration": True}, "is True; it must be a finite number"),
    ("duration", {"duration": "4e0"}, "it must be a number, not text (write '4e0' with a dot"),
    ("duration", {"duration": 0.0}, "is 0.0; it must be > 0 s"),
    ("duration", {"duration": 0.01}, "is 0.01; it must be at least 10 sampling steps, 0.05 s"),
    ("lift_off", {"lift_off": {"displacement": 0.1}},
     "it must be a mapping of exactly displacement, time"),
    ("lift_off", {"lift_off": {"displacement": 1.5, "time": 0.25}},
     "it must have a displacement and a time strictly between 0 and 1"),
    ("set_down", {"set_down": {"displacement": 0.05, "time": 0.75}},
     "it must lie after lift_off, in displacement and in time"),
    ("run_length", {"run_length": 3.0}, "is 3.0; it must be at least the duration, 4 s"),
    ("run_length", {"run_length": 4000.0}, "is 4000.0; it must lie in h … 3600 s"),
    ("h", {"h": 1e-6}, "is 1e-06; it must lie in 0.0001 … 0.1 s and be a whole number of ns"),
    ("h", {"h": 0.0050000001}, "it must lie in 0.0001 … 0.1 s and be a whole number of ns"),
    ("voltage_limit", {"voltage_limit": 0.0}, "is 0.0; it must be > 0 V"),
    ("model_gravity_scale", {"model_gravity_scale": -0.5}, "is -0.5; it must be >= 0"),
    ("payload", {"payload": {"mass": -1.0, "time": 3.0}},
     "it must have a mass > 0 kg and a time in 0 … 6 s (the run)"),
    ("payload", {"payload": {"mass": 2.5, "time": 7.0}}, "it must have a mass > 0 kg"),
    ("payload", {"payload": {"mass": 2.5, "time": 3.0, "where": "hand"}},
     "it must be a mapping of exactly mass, time"),
    ("model_payload", {"model_payload": True}, "it must be false without a payload"),
    ("model_payload", {"model_payload": "yes"}, "is 'yes'; it must be true or false"),
    ("metrics", {"metrics": ["peak", "speed"]}, "it must be a non-empty list of peak, static"),
    ("metrics", {"metrics": []}, "it must be a non-empty list of"),
    ("summary", {"summary": 3}, "is 3; it must be text"),
    ("duration", {"planner": "step"}, "is not a key of a step scenario (it holds qf from t = 0)"),
    # The 4-3-4's exact extremum, not its knots, leaves joint 2's range (0.949 > 0.785 rad).
    ("planner", {"planner": "434", "qf": [0.0, 0.78, 0.0],
                 "lift_off": {"displacement": 0.5, "time": 0.1},
                 "set_down": {"displacement": 0.99, "time": 0.2}},
     "is '434'; its move leaves the joint ranges (the 4-3-4 trajectory takes joint 2 to "
     "0.948838 rad"),
]


@pytest.mark.parametrize(("key", "changes", "sentence"), REFUSALS,
                         ids=[f"{c[0]}-{i}" for i, c in enumerate(REFUSALS)])
def test_a_bad_key_is_refused_in_one_sentence_naming_it_and_the_file(
    key: str, changes: dict[str, Any], sentence: str, tmp_path: Path
) -> None:
    document = standard_document()
    for name, value in changes.items():
        if value is None:
            del document[name]
        else:
            document[name] = value
    path = tmp_path / "move.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    with pytest.raises(ScenarioFileError) as raised:
        load_scenario_file(path)
    message = str(raised.value)
    assert message.startswith(f"{key} in {path.resolve()} ")
    assert sentence in message
    assert "\n" not in message
    assert isinstance(raised.value, TrajectoryError | ValueError)


@pytest.mark.parametrize(("text", "sentence"), [
    ("- 1\n- 2\n", "The scenario in {path} is [1, 2]; it must be a mapping of name, summary"),
    ("qf: [1, 2\n", "The scenario in {path} is not valid YAML at line 2"),
    ("", "The scenario in {path} is None; it must be a mapping"),
])
def test_a_file_that_is_no_mapping_is_refused(text: str, sentence: str, tmp_path: Path) -> None:
    path = tmp_path / "move.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioFileError, match=f"^{re.escape(sentence.format(path=path))}"):
        load_scenario_file(path)


def test_a_missing_file_is_refused_naming_it(tmp_path: Path) -> None:
    with pytest.raises(ScenarioFileError, match=r"^The scenario file .*nope\.yaml cannot be read: "
                                                r"No such file or directory$"):
        resolve_scenario(str(tmp_path / "nope.yaml"))


def test_a_scenario_built_in_code_is_refused_by_the_graph_until_written() -> None:
    plan = plan_run(RunOptions(scenario=point_to_point([0, 0, 0], [0.5, 0, 0], 1.0, "434")))
    with pytest.raises(RunOptionsError, match="scenario point-to-point was built in code"):
        describe_graph(plan, None)


# --- puma run: a user's file and --from/--to, offline ---------------------------------------


def offline_json(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, Any]:
    assert main(["run", "--offline", "--json", *argv]) == 0
    summary: dict[str, Any] = json.loads(capsys.readouterr().out)
    return summary


def test_a_user_file_like_standard_gives_the_standard_metrics(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text(builtin_scenario_text("standard").replace("name: standard", "name: mine"))
    standard = offline_json(["--scenario", "standard"], capsys)
    mine = offline_json(["--scenario", str(path)], capsys)
    assert mine["scenario"] == "mine"
    assert mine["joints"] == standard["joints"]  # every figure, to the last bit
    moved = offline_json(["--scenario", str(path), "--law", "pd"], capsys)
    assert moved["joints"] != standard["joints"]  # the figures do depend on the run


def test_from_to_is_the_standard_move_offline(capsys: pytest.CaptureFixture[str]) -> None:
    standard = offline_json([], capsys)
    move = offline_json(["--from", "0", "0", "0", "--to", "1", "-1", "1", "--duration", "4",
                         "--planner", "5cubic"], capsys)
    assert move["scenario"] == "point-to-point"
    assert move["joints"] == standard["joints"]
    assert move["loop"]["ticks"] == 3 * 1201  # 4 s move, held 2 s: the standard 6 s run


def test_from_to_holds_2_s_or_to_the_run_length() -> None:
    move = point_to_point([0.0, 0.0, 0.0], [0.5, -0.5, 0.5], 1.5, "353")
    assert (move.duration, move.run_length, move.h) == (1.5, 3.5, 0.005)
    longer = point_to_point([0.0, 0.0, 0.0], [0.5, -0.5, 0.5], 1.5, "353", 10.0)
    assert longer.run_length == 10.0


# --- graph runs ---------------------------------------------------------------------------

SHORT: dict[str, Any] = {"qf": [0.3, -0.3, 0.3], "duration": 1.0, "run_length": 1.5,
                         "name": "short"}
"""A 1 s move, held 0.5 s: a short graph run."""


@pytest.mark.ros
def test_a_lockstep_graph_run_of_a_user_file_reaches_its_goal(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    document = {**standard_document(), **SHORT}
    (tmp_path / "short.yaml").write_text(yaml.safe_dump(document, sort_keys=False))
    monkeypatch.chdir(tmp_path)
    plan = plan_run(RunOptions(scenario="short.yaml"))  # relative: the node gets it absolute
    record = tmp_path / "run.mcap"
    specs = describe_graph(plan, record)
    upper = next(spec for spec in specs if spec.name == "upper")
    assert upper.parameters["scenario"] == str(tmp_path / "short.yaml")
    result = run_composed(specs, timeout_s=60.0, sim=True)
    assert result.outcome is Outcome.OK, result.reason
    recorded = read_run(record)
    assert len(recorded.q) == 301  # 1.5 s at 5 ms, both ends
    # PID: within a few encoder counts (≈ 1e-4 rad each) of qf, 0.5 s after the move.
    np.testing.assert_allclose(recorded.q[-1], SHORT["qf"], atol=1e-3)


@pytest.mark.ros
def test_a_graph_run_of_from_to_writes_the_move_for_the_upper_node(tmp_path: Path) -> None:
    out = subprocess.run(
        [PUMA, "run", "--composed", "--json", "--record", str(tmp_path / "run.mcap"),
         "--from", "0", "0", "0", "--to", "0.3", "-0.3", "0.3", "--duration", "1",
         "--run-length", "1.5"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path, env=os.environ.copy(),
        check=False,
    )
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert (summary["scenario"], summary["outcome"]) == ("point-to-point", "finished")
    assert summary["loop"]["ticks"] == 3 * 301
    for joint in summary["joints"]:
        assert joint["static_error_rad"] < 1e-3
