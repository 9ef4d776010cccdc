"""``puma evaluate``: the --json document's shape, the report, and refused options."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from puma_tools.cli import main
from puma_tools.evaluation.cases import Case, Settings, run_case
from puma_tools.evaluation.grading import CRITERIA


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, dict[str, object]]:
    out = tmp_path_factory.mktemp("evaluate")
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["evaluate", "--laws", "pd,pid", "--factors", "2", "--jobs", "1",
                     "--out", str(out / "report"), "--cache", str(out / "cache"), "--json",
                     "--no-progress", "--no-figures"])
    return code, json.loads(buffer.getvalue())


def test_json_has_every_law_with_grades_points_rank_and_tests(
    evaluated: tuple[int, dict[str, object]],
) -> None:
    code, document = evaluated
    assert code == 0
    laws = document["laws"]
    assert isinstance(laws, list)
    assert [entry["law"] for entry in laws] == ["pid", "pd"]  # in our order of merit
    for entry in laws:
        assert set(entry) >= {"law", "grades", "points", "rank", "tests", "thesis"}
        assert list(entry["grades"]) == list(CRITERIA)
        assert set(entry["tests"]) == {"standard", "setpoint", "payload", "robustness", "cost"}
        payload = entry["tests"]["payload"]
        assert len(payload["after_load_sum_rad"]) == len(payload["added_sum_rad"]) == 3
        assert payload["graded"] == "after_load"
        assert "error_trace_rad" not in entry["tests"]["standard"]
        assert entry["thesis"]["points"] in (15, 31)
    assert laws[0]["rank"] == 1 and laws[0]["points"] > laws[1]["points"]
    agreement = document["agreement"]
    assert isinstance(agreement, dict)
    readings = agreement["payload_readings"]
    assert set(readings) == {"after_load", "added"}
    assert all({"spearman", "pairs", "grades_agreeing", "spearman_points"} <= set(v)
               for v in readings.values())
    assert document["settings"] == {"sensors": "ideal", "mode": "offline", "model": "nominal",
                                    "factors": [2.0], "per_parameter": False}
    assert Path(str(document["report"])).read_text("utf-8").startswith("# Evaluation")


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        (["--laws", "pd,nope"], "'nope'"),
        (["--jobs", "0"], "'0'"),
        (["--jobs", "two"], "'two'"),
        (["--factors", "0.5"], "'0.5'"),
        (["--sensors", "exact"], "'exact'"),
        (["--model", "wobbly"], "'wobbly'"),
        (["--graph", "--sensors", "ideal"], "offline only"),
        (["--graph", "--per-parameter"], "--per-parameter sweeps offline only"),
    ],
)
def test_bad_options_are_refused_naming_the_value(
    argv: list[str], named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["evaluate", *argv, "--out", str(tmp_path), "--no-cache", "--no-progress"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and named in err


@pytest.mark.ros
def test_a_graph_case_equals_the_offline_case_with_hardware_words() -> None:
    # The lockstep graph reproduces the offline loop (tests/test_graph_lockstep.py); so does a
    # campaign case run through it.
    graph = run_case(Case("pd", "standard", Settings(sensors="hardware", graph=True)))
    offline = run_case(Case("pd", "standard", Settings(sensors="hardware")))
    assert "error" not in graph, graph.get("error")
    assert graph["faults"] == []
    assert graph["peak_error_rad"] == pytest.approx(offline["peak_error_rad"], abs=1e-9)


def test_the_graph_tells_computed_torque_of_the_known_payload_as_offline_does() -> None:
    # payload.yaml's model_payload: the DSP nodes tell the law at the sample the plant node
    # adds the mass (the first k·h ≥ 3 s), as the offline loop does
    graph = run_case(Case("computed_torque", "payload", Settings(sensors="hardware", graph=True)))
    offline = run_case(Case("computed_torque", "payload", Settings(sensors="hardware")))
    assert "error" not in graph, graph.get("error")
    assert graph["static_error_rad"] == pytest.approx(offline["static_error_rad"], abs=1e-9)
