"""``puma plan`` as a user runs it: text, JSON, plot, limits, and one-line errors (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from puma_tools.cli import main
from puma_upper.trajectory import Knots, Waypoints, plan, plan_ncubic, sample

H = 0.005  # s: puma plan's default step, the thesis's 5 ms

PUMA = Path(sys.executable).with_name("puma")


def run_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, Any]:
    assert main(["plan", *argv, "--json"]) == 0
    document: dict[str, Any] = json.loads(capsys.readouterr().out)
    return document


def test_the_default_is_the_standard_5_cubic_move(capsys: pytest.CaptureFixture[str]) -> None:
    document = run_json(capsys, [])
    assert document["method"] == "5cubic"
    # 4 s at h = 5 ms, both ends: 801 samples of 3 joints.
    assert len(document["t"]) == 801
    assert document["t"][-1] == pytest.approx(4.0)
    for key in ("q", "qd", "qdd"):
        assert len(document[key]) == 801
        assert all(len(row) == 3 for row in document[key])
    assert document["q"][-1] == pytest.approx([1.0, -1.0, 1.0], abs=1e-12)
    knots = document["knots"]
    assert [k["name"] for k in knots] == ["initial", "lift-off", "extra-1", "extra-2",
                                          "set-down", "final"]
    assert [k["t"] for k in knots] == pytest.approx([0.0, 1.0, 5 / 3, 7 / 3, 3.0, 4.0])
    assert knots[1]["q"] == pytest.approx([0.1, -0.1, 0.1])  # 10 % of the displacement


def test_method_from_to_duration_and_h_are_honoured(capsys: pytest.CaptureFixture[str]) -> None:
    # 2 s move: lift-off at 1/4 → 0.5 s, set-down at 3/4 → 1.5 s; h = 0.1 → 21 samples.
    document = run_json(capsys, ["--method", "434", "--from", "0.5", "0", "0", "--to", "0", "-1",
                                 "1.5", "--duration", "2", "--h", "0.1"])
    assert document["method"] == "434"
    assert len(document["t"]) == 21
    knots = document["knots"]
    assert [k["t"] for k in knots] == pytest.approx([0.0, 0.5, 1.5, 2.0])
    # Set-down at 90 %: 0.5 + 0.9·(0 − 0.5) = 0.05, 0.9·(−1) = −0.9, 0.9·1.5 = 1.35.
    assert knots[2]["q"] == pytest.approx([0.05, -0.9, 1.35])
    assert document["q"][0] == pytest.approx([0.5, 0.0, 0.0])


def test_limits_derive_the_duration_with_the_slowest_joint_at_its_limit(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Joint 3 moves 2 rad against 1 rad for the others, all at 0.5 rad/s and 10 rad/s²: it is
    # the slowest, so its peak |q̇| is the limit and the others' are half of it.
    document = run_json(capsys, ["--method", "353", "--to", "1", "-1", "2", "--v-max", "0.5",
                                 "0.5", "0.5", "--a-max", "10", "10", "10", "--h", "0.001"])
    peaks = [max(abs(row[i]) for row in document["qd"]) for i in range(3)]
    assert peaks[2] == pytest.approx(0.5, rel=1e-4)  # sampled at 1 ms: within 1e-4 of the peak
    assert peaks[0] == pytest.approx(0.25, rel=1e-4)


def test_via_points_are_met_at_their_times_by_the_spline(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # from (0,0,0) at 0 s through three points at 1, 2, 3 s to (1,-1,1) at 4 s: 5 points,
    # the 6-cubic spline; exactly the library's plan_ncubic + sample, every point met
    via = [[0.3, -0.2, 0.1], [0.6, -0.6, 0.5], [0.8, -0.9, 0.8]]
    argv = [arg for q, t in zip(via, ("1", "2", "3"), strict=True)
            for arg in ("--via", *map(str, q), "--at", t)]
    document = run_json(capsys, argv)
    positions = [[0.0, 0.0, 0.0], *via, [1.0, -1.0, 1.0]]
    table = sample(plan_ncubic(Waypoints.of([0.0, 1.0, 2.0, 3.0, 4.0], positions)), H)
    assert document["method"] == "ncubic"
    assert document["q"] == table.q.tolist()
    knots = document["knots"]
    assert [k["name"] for k in knots] == ["point 0", "extra-1", "point 1", "point 2", "point 3",
                                          "extra-2", "point 4"]
    assert [k["t"] for k in knots] == pytest.approx([0.0, 0.5, 1.0, 2.0, 3.0, 3.5, 4.0])
    for k in (200, 400, 600):  # 1, 2, 3 s at h = 5 ms
        assert document["q"][k] == pytest.approx(via[k // 200 - 1], abs=1e-12)


def test_two_via_points_without_times_are_the_methods_knots(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # 4 points evenly over 3 s (0, 1, 2, 3 s) are initial, lift-off, set-down and final knots,
    # planned by --method as a 4-point goal is
    document = run_json(capsys, ["--method", "434", "--via", "0.1", "0", "0", "--via", "0.9",
                                 "0", "0", "--to", "1", "0", "0", "--duration", "3"])
    knots = Knots.of([0.0] * 3, [0.1, 0.0, 0.0], [0.9, 0.0, 0.0], [1.0, 0.0, 0.0])
    assert document["method"] == "434"
    assert document["q"] == sample(plan("434", knots, (1.0, 1.0, 1.0)), H).q.tolist()


def test_text_output_lists_the_knots_and_peaks(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--method", "353"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("3-5-3 trajectory, 4.000 s, 801 setpoints at h = 0.005 s")
    assert "set-down      3.000    0.900000   -0.900000    0.900000" in out
    assert "peak |qd|  (rad/s):" in out


def test_plot_writes_a_png(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    target = tmp_path / "plan.png"
    assert main(["plan", "--plot", str(target)]) == 0
    assert f"wrote {target}" in capsys.readouterr().out
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("argv", "message"), [
    (["--to", "3", "0", "0"],
     "error: The final knot puts joint 1 at 3.000000 rad, outside its range"),
    (["--v-max", "1", "1", "1"], "error: plan: --v-max and --a-max go together"),
    (["--duration", "2", "--v-max", "1", "1", "1", "--a-max", "1", "1", "1"],
     "error: plan: give either --duration or --v-max/--a-max, not both"),
    (["--method", "7"], "error: puma plan: argument --method: invalid choice"),
    (["--duration", "0"], "error: puma plan: argument --duration: must be > 0"),
    (["--from", "0", "nan", "0"], "error: puma plan: argument --from: not a finite number"),
    (["--via", "0.5", "0", "0", "--via", "0.7", "0", "0", "--at", "1"],
     "error: plan: 2 --via points need as many --at times, got 1"),
    (["--via", "0.5", "0", "0", "--at", "5"],
     "error: Time between points 1 and 2 is not strictly increasing, it is 5.000000 s and "
     "4.000000 s respectively"),
    (["--via", "0", "1", "0"], "error: Point 1 puts joint 2 at 1.000000 rad, outside its range"),
    (["--via", "0.5", "0", "0", "--v-max", "1", "1", "1", "--a-max", "1", "1", "1"],
     "error: plan: --v-max/--a-max time a move of two points; with --via give the times"),
])
def test_bad_input_prints_one_line_and_exits_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main(["plan", *argv]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(message)
    assert captured.err.count("\n") == 1


def test_an_unwritable_plot_path_is_a_one_line_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert main(["plan", "--plot", str(tmp_path / "missing" / "plan.png")]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("error: plan: cannot write ")


def test_the_installed_command_prints_json() -> None:
    result = subprocess.run(
        [str(PUMA), "plan", "--method", "434", "--h", "0.1", "--json"],
        capture_output=True, text=True, timeout=60, check=True,
    )
    document = json.loads(result.stdout)
    assert document["t"] == pytest.approx([0.1 * k for k in range(41)])
    assert document["q"][-1] == pytest.approx([1.0, -1.0, 1.0])
