"""``puma evaluate`` on dask.distributed: a Monte-Carlo campaign on the local cluster equals the
same campaign on a scheduler and worker started here as processes, a worker killed mid-campaign
costs only the cases it held (rerun elsewhere), Ctrl-C ends a campaign with its workers and
keeps what finished, and the new flags are refused before any work.

The campaign is small: 2 laws × 4 arms, the transient and static criteria (the standard run,
~0.1 s each), sweep factor 2 for the nominal grades.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from dask_cluster import WAIT_S, dask_cluster

from puma_tools.cli import main
from puma_tools.evaluation.arms import load_uncertainty, sample_arms
from puma_tools.evaluation.cases import Case, Settings, run_case
from puma_tools.evaluation.engine import Engine, run_checked

LAWS = ("pd", "pid")
SEED = 3
PUMA = str(Path(sys.executable).with_name("puma"))
ARMS = 4


def _argv(out: Path) -> list[str]:
    return ["evaluate", "--laws", ",".join(LAWS), "--factors", "2", "--monte-carlo", str(ARMS),
            "--criteria", "transient,static", "--seed", str(SEED), "--no-cache", "--json",
            "--no-progress", "--no-figures", "--out", str(out)]


def _evaluate(argv: list[str]) -> dict[str, Any]:
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(argv)
    assert code == 0
    document: dict[str, Any] = json.loads(buffer.getvalue())
    return document


@pytest.fixture(scope="module")
def local(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    argv = [*_argv(tmp_path_factory.mktemp("local")), "--jobs", "2"]
    return _evaluate([a for a in argv if a != "--no-figures"])  # this one draws the figures


def test_the_report_has_the_spreads_table_and_the_box_figure(local: dict[str, Any]) -> None:
    report = Path(local["report"])
    text = report.read_text("utf-8")
    assert "## Monte-Carlo: the grades on sampled arms" in text
    assert "| `pid` | transient | worst peak error (rad) |" in text
    assert (report.parent / "figures" / "monte-carlo.png").stat().st_size > 0
    points = local["monte_carlo"]["points"]
    assert set(points) == set(LAWS) and all(len(p["ranks"]) == ARMS for p in points.values())


def test_a_scheduler_and_a_worker_give_the_local_clusters_results(
    local: dict[str, Any], tmp_path: Path
) -> None:
    with dask_cluster(tmp_path, 1) as (address, _, _):
        remote = _evaluate([*_argv(tmp_path / "report"), "--scheduler", address])
    # transient and static both read the standard run: one case per law and arm
    assert local["monte_carlo"]["campaign"]["computed"] == ARMS * len(LAWS)
    assert remote["monte_carlo"]["laws"] == local["monte_carlo"]["laws"]
    assert remote["monte_carlo"]["uncertainty"] == local["monte_carlo"]["uncertainty"]
    grades = {law["law"]: {k: v for k, v in law["grades"].items() if k != "computation"}
              for law in local["laws"]}
    assert {law["law"]: {k: v for k, v in law["grades"].items() if k != "computation"}
            for law in remote["laws"]} == grades


def _cases() -> list[Case]:
    arms = sample_arms(load_uncertainty(), ARMS, SEED)
    return [Case(law, test, Settings(factors=(2.0,)), arm)
            for arm in arms for law in LAWS for test in ("standard", "setpoint")]


def _timeless(result: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in result.items() if k not in ("case_s", "wall_s", "plant_s")}


def test_a_worker_killed_mid_campaign_costs_only_its_cases_which_are_rerun(
    tmp_path: Path,
) -> None:
    cases = _cases()
    undisturbed = {case: _timeless(run_case(case)) for case in cases}
    got: dict[Case, dict[str, Any]] = {}
    held: list[int] = []
    with dask_cluster(tmp_path, 2) as (address, client, workers):
        def done(case: Case, result: dict[str, Any]) -> None:
            got[case] = _timeless(result)
            if not held:  # the first result: kill worker w1 with the cases it holds
                processing = client.processing()
                victim = next(a for a, info in client.scheduler_info()["workers"].items()
                              if info["name"] == "w1")
                held.append(len(processing[victim]))
                os.killpg(workers[1].pid, signal.SIGKILL)
                workers[1].wait(timeout=WAIT_S)

        with Engine(scheduler=address) as engine:
            engine.run(cases, done)
    assert held[0] >= 1  # the killed worker held cases when it died
    assert got == undisturbed  # every case arrived once, as computed undisturbed


def _entries(cache: Path) -> int:
    """The cache's complete entries (not the hidden files they are written to first)."""
    return len(list(cache.glob("[0-9a-f]*.json")))


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def test_ctrl_c_stops_a_campaign_with_130_keeping_its_cases_and_leaves_no_worker(
    tmp_path: Path,
) -> None:
    cache = tmp_path / "cache"
    command = [PUMA, "evaluate", "--laws", ",".join(LAWS), "--jobs", "2", "--cache", str(cache),
               "--out", str(tmp_path / "report"), "--no-progress", "--no-figures"]
    run = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                           start_new_session=True)  # Ctrl-C reaches the terminal's whole group
    try:
        deadline = time.monotonic() + WAIT_S
        while not _entries(cache) and run.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        cached = _entries(cache)
        os.killpg(run.pid, signal.SIGINT)
        stderr = run.communicate(timeout=WAIT_S)[1]
        deadline = time.monotonic() + WAIT_S
        while _group_alive(run.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _group_alive(run.pid)  # the local cluster's workers ended with the command
    finally:
        if _group_alive(run.pid):
            os.killpg(run.pid, signal.SIGKILL)
        run.wait()
    assert cached >= 1 and run.returncode == 130, stderr
    assert stderr.splitlines()[-1] == "interrupted" and "Traceback" not in stderr, stderr
    assert _entries(cache) >= cached  # what finished stays for the next run


@pytest.fixture
def unreachable() -> str:
    with socket.socket() as probe:  # a port nothing listens on once the probe is closed
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"


_BAD_YAML = "links.mass: {distribution: normal, spread: [0.1\n"


@pytest.mark.parametrize(
    ("argv", "file_text", "named"),
    [
        (["--monte-carlo", "0"], None, "'0'"),
        (["--monte-carlo", "-2"], None, "'-2'"),
        (["--monte-carlo", "many"], None, "'many'"),
        (["--monte-carlo", "2", "--seed", "-1"], None, "'-1'"),
        (["--monte-carlo", "2", "--seed", "1.5"], None, "'1.5'"),
        (["--monte-carlo", "2", "--uncertainty", "{missing}"], None, "cannot read"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"], _BAD_YAML, "not YAML"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"],
         "links.colour: {distribution: normal, spread: 0.1}\n", "'links.colour'"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"],
         "links.mass: {distribution: normal, spread: 0.5}\n", "0.5"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"],
         "links.mass: {distribution: cauchy, spread: 0.1}\n", "'cauchy'"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"], "[]\n", "expected a mapping"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"],
         "motors.emf_constant: {same_as: motors.torque_constant}\n", "drawn earlier"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"],
         "gravity: {distribution: normal, spread: 0.01}\n"
         "motors.emf_constant: {same_as: gravity}\n", "their shapes differ"),
        (["--monte-carlo", "2", "--uncertainty", "{file}"],
         "motors.emf_constant: {same_as: motors.torque_constant, spread: 0.1}\n", "{same_as}"),
        (["--monte-carlo", "2", "--criteria", "beauty"], None, "'beauty'"),
        (["--seed", "4"], None, "--seed needs --monte-carlo"),
        (["--uncertainty", "{file}"], "{}\n", "--uncertainty needs --monte-carlo"),
        (["--monte-carlo", "2", "--model", "heavy"], None, "nominal model"),
        (["--scheduler", "localhost:8786"], None, "'localhost:8786'"),
        (["--scheduler", "tcp://localhost:99999"], None, "1-65535"),
        (["--scheduler", "{unreachable}"], None, "cannot reach the scheduler"),
    ],
)
def test_bad_cluster_and_monte_carlo_options_are_refused_before_any_work(
    argv: list[str], file_text: str | None, named: str, tmp_path: Path, unreachable: str,
    capsys: pytest.CaptureFixture[str],
) -> None:
    file = tmp_path / "spreads.yaml"
    if file_text is not None:
        file.write_text(file_text, "utf-8")
    places = {"file": str(file), "missing": str(tmp_path / "none.yaml"),
              "unreachable": unreachable}
    argv = [a.format(**places) for a in argv]
    out = tmp_path / "report"
    code = main(["evaluate", "--laws", "pd", *argv, "--out", str(out), "--no-cache",
                 "--no-progress"])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and named in err
    assert err.count("\n") == 1  # one line
    assert not out.exists()  # refused before any case ran (the report is written last)


def test_an_arm_depends_only_on_the_seed_and_its_index() -> None:
    spreads = load_uncertainty()  # the shipped file
    four, two = sample_arms(spreads, 4, SEED), sample_arms(spreads, 2, SEED)
    assert four[:2] == two
    assert sample_arms(spreads, 4, SEED + 1) != four
    assert four[0] != four[1]
    # links.mass normal 5 %, |z| <= 3: every factor within 1 ± 0.15.
    assert all(0.85 <= f <= 1.15 for arm in four for f in arm.factor("links.mass"))
    assert four[0].parameters().links.mass != sample_arms([], 1, SEED)[0].parameters().links.mass


def test_one_magnet_gives_a_motors_torque_and_back_emf_constants_one_factor() -> None:
    arm = sample_arms(load_uncertainty(), 1, SEED)[0]  # the shipped file ties them
    assert arm.factor("motors.emf_constant") == arm.factor("motors.torque_constant")
    assert len(set(arm.factor("motors.torque_constant"))) == 3  # each joint its own
    nominal = sample_arms([], 1, SEED)[0].parameters().motors
    motors = arm.parameters().motors
    ratios = [(kt / kt0) / (ke / ke0) for kt, kt0, ke, ke0 in zip(
        motors.torque_constant, nominal.torque_constant, motors.emf_constant,
        nominal.emf_constant, strict=True)]
    assert ratios == pytest.approx([1.0, 1.0, 1.0])


def test_a_worker_with_other_code_refuses_the_case_naming_it() -> None:
    result = run_checked(Case("pd", "setpoint", Settings()), "0" * 64)
    assert "other code" in result["error"] and "000000000000" in result["error"]


@pytest.mark.ros
def test_graph_cases_on_the_local_cluster_equal_the_same_cases_run_here() -> None:
    # A dask task thread is no main thread: a graph case runs in a process of its own there.
    settings = Settings(sensors="hardware", graph=True, factors=(2.0,))
    cases = [Case("pd", test, settings) for test in ("standard", "setpoint")]
    got: dict[Case, dict[str, Any]] = {}
    with Engine(jobs=2) as engine:
        engine.run(cases, lambda case, result: got.__setitem__(case, _timeless(result)))
    for case in cases:
        assert "error" not in got[case], got[case].get("error")
        assert got[case] == _timeless(run_case(case))
