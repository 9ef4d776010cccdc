"""``puma identify``: the JSON document, the files it writes, and bad inputs refused (exit 2)
with one line naming the value."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from puma_tools.cli import main
from run_recordings import record_offline

JOINT_KEYS = {"joint", "samples", "final", "poles", "zero", "gain", "reference", "position",
              "variation"}


def _run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, Any, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, json.loads(out) if code == 0 and "--json" in args else out, err


def test_json_of_the_plant_experiment(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, doc, _ = _run(["identify", "--joints", "1,3", "--out", str(tmp_path), "--json"], capsys)
    assert code == 0
    assert {"source", "motion", "sensors", "h", "settings", "joints", "figures", "summary",
            "elapsed_s"} <= doc.keys()
    assert (doc["source"], doc["motion"], doc["sensors"], doc["h"]) == (
        "plant", "small", "hardware", 0.005)
    assert doc["settings"] == {"p0": 1000.0, "mu_initial": 0.8, "mu_final": 0.995,
                               "forcing": True, "settled_mu": 0.96}
    assert [j["joint"] for j in doc["joints"]] == [1, 3]
    for joint in doc["joints"]:
        assert joint.keys() == JOINT_KEYS
        assert set(joint["final"]) == {"a1", "a2", "b1", "b2", "c"}
        assert len(joint["poles"]) == 2 and all(len(p) == 2 for p in joint["poles"])
        assert abs(joint["poles"][0][0] - 1.0) < 0.003  # the integrator
        assert set(joint["reference"]) == {"linear_poles", "local_poles", "local_at", "inertia",
                                           "stiffness"}
        assert len(joint["position"]) == 1 and joint["variation"] is None  # one position
        assert {"low", "high", "position", "samples", "poles", "zero", "gain",
                "local_poles"} <= joint["position"][0].keys()
    names = sorted(Path(p).name for p in doc["figures"])
    assert names == sorted([
        "fig8.6-inputs.png", "fig8.7-positions.png", "fig8.8-joint1-denominator.png",
        "fig8.9-joint1-numerator.png", "fig8.12-joint3-denominator.png",
        "fig8.13-joint3-numerator.png",
    ])
    assert all(Path(p).stat().st_size > 0 for p in doc["figures"])
    assert "## Final estimates" in Path(doc["summary"]).read_text(encoding="utf-8")


def test_json_of_a_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    made = record_offline(tmp_path / "run.mcap")
    code, doc, _ = _run(["identify", str(made.path), "--joints", "2", "--out",
                         str(tmp_path / "out"), "--json"], capsys)
    assert code == 0
    assert doc["source"] == str(made.path) and doc["motion"] is None
    assert [j["joint"] for j in doc["joints"]] == [2]
    assert doc["joints"][0]["samples"] == 1201


def test_text_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["identify", "--joints", "2", "--sensors", "ideal", "--out",
                         str(tmp_path)], capsys)
    assert code == 0
    assert out.splitlines()[0].split()[:3] == ["joint", "a1", "a2"]
    assert f"summary: {tmp_path / 'summary.md'}" in out


@pytest.mark.parametrize(("args", "message"), [
    (["--joints", "1,4"], "joint '4' in '1,4' is not one of 1, 2, 3"),
    (["--joints", "2,2"], "joint 2 is given twice in '2,2'"),
    (["--joints", ""], "joint '' in '' is not one of 1, 2, 3"),
    (["--motion", "huge"], "invalid choice: 'huge'"),
    (["nowhere.mcap"], "nowhere.mcap does not exist"),
    (["nowhere.mcap", "--motion", "large"], "--motion large applies to the plant experiment"),
])
def test_bad_inputs_are_refused_naming_the_value(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["identify", *args, "--out", str(tmp_path)])
    _, err = capsys.readouterr()
    assert code == 2
    assert message in err and err.count("\n") == 1
