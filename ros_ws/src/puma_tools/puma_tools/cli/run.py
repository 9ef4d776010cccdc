"""``puma run``: run a scenario through the whole node graph (or offline) and print the metrics.

The graph (plant, board, three DSPs, upper level, recorder) starts from the nodes' console
scripts, one process each (``--composed``: all in this process), on a DDS domain of its own.
In simulated time (``--clock sim``, the default) the run is lockstep and deterministic, and the
plant publishes ``/clock`` at ``--clock-hz`` (50 Hz: every 4th step); with ``--clock wall`` it
runs in real time. ``--offline`` runs the same loop with no ROS.

Safety and faults: ``--path-tolerance RAD`` aborts a move whose error leaves it (the arm then
holds, or brakes with ``--abort-action brake``); ``--inject SPEC`` (repeatable) injects a fault
(``kill:dsp2@2.0``, ``stall:board@1.5+0.1``, ``drop:dac3=0.2``, ``drop:encoder1=0.1``,
``delay:encoder1=2ms``, ``noise:adc=3lsb``, ``nan:law1@2.5``; see puma_bringup.inject); its
times are s after the first move's start, in either clock. Every fault is listed in the JSON's
"faults" with time (s from the move's start, ``"move_start_s"`` on the run's clock), node, kind
and detail.

Your own move: ``--scenario FILE.yaml`` runs a scenario file (docs/running.md, "Your own
move"); ``--from Q1 Q2 Q3 --to Q1 Q2 Q3 --duration T [--planner 434|353|5cubic]`` (rad, s) a
point-to-point move by the standard scenario's knot rule, qf held 2 s (or to --run-length).

Exit codes: 0 finished; 1 a node reported an error; 2 bad arguments; 3 a node process exited
early; 4 timed out; 5 a fault (tolerance, watchdog, sensor timeout, non-finite law output …);
6 another graph heard on the domain; 130 interrupted.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import sys
from pathlib import Path
from typing import Any, NamedTuple

from puma_analysis.metrics import JointMetrics
from puma_bringup.forkserver import ForkServer
from puma_bringup.inject import FORMS, parse_injections
from puma_bringup.options import ABORT_ACTIONS, CLOCKS, SENSORS, RunOptions, RunPlan, plan_run
from puma_dsp.laws import law_names
from puma_msgs_py.faults import Fault
from puma_msgs_py.topics import CLOCK_HZ
from puma_runtime import realtime
from puma_runtime.isolation import isolate
from puma_runtime.rundir import RunDir
from puma_tools.cli.parser import (
    CliError,
    add_safety_arguments,
    add_view_argument,
    finite_float,
    positive_float,
    print_json,
)
from puma_upper.trajectory import (
    METHODS,
    SCENARIO_NAMES,
    Scenario,
    is_scenario_path,
    point_to_point,
    write_scenario,
)

FLAG_LABELS = {"q0": "--from", "qf": "--to", "duration": "--duration", "planner": "--planner",
               "run_length": "--run-length"}
"""The flags of a --from/--to move, by the scenario-file key each one gives."""
_JOINTS = ("Q1", "Q2", "Q3")


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``run`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "run", help="run a scenario through the node graph and print the metrics",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--scenario", metavar="NAME|FILE.yaml",
                        help=f"a built-in scenario ({', '.join(SCENARIO_NAMES)}; default "
                             "standard) or a scenario file")
    move = parser.add_argument_group("a point-to-point move instead of --scenario")
    move.add_argument("--from", dest="q_from", nargs=3, type=finite_float, metavar=_JOINTS,
                      help="initial joint angles, rad (the arm starts there, at rest)")
    move.add_argument("--to", dest="q_to", nargs=3, type=finite_float, metavar=_JOINTS,
                      help="final joint angles, rad")
    move.add_argument("--duration", type=positive_float, metavar="S", help="move time, s")
    move.add_argument("--planner", choices=METHODS,
                      help="trajectory planner (default 5cubic)")
    parser.add_argument("--law", choices=law_names(), default="pid")
    parser.add_argument("--clock", choices=CLOCKS, default="sim",
                        help="sim: lockstep simulated time (default); wall: real time")
    parser.add_argument("--clock-hz", type=positive_float, default=CLOCK_HZ, metavar="HZ",
                        help=f"sim: /clock messages per simulated s, 200/n (default {CLOCK_HZ:g})")
    parser.add_argument("--lockstep-priority", type=int, default=0, metavar="N",
                        help="sim, one process per node: the loop processes (plant, board, "
                             "DSPs) under SCHED_FIFO at N, 1..99 (default 0: off; needs "
                             "CAP_SYS_NICE or an rtprio limit)")
    parser.add_argument("--sensors", choices=SENSORS, default="hardware",
                        help="hardware: the card's words (default); ideal: exact (offline only)")
    parser.add_argument("--homing", action=argparse.BooleanOptionalAction, default=False,
                        help="home at startup, approach the start, hold 1 s (default: preset)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--composed", action="store_true", help="all nodes in this process")
    mode.add_argument("--offline", action="store_true", help="the same loop with no ROS")
    parser.add_argument("--record", type=Path, metavar="BAG",
                        help="recording path: FILE.mcap, or a bag directory for any other path "
                             "(DIR/DIR_0.mcap and DIR/metadata.yaml; default: "
                             "runs/<time>-<scenario>-<law>.mcap)")
    parser.add_argument("--run-length", type=positive_float, metavar="S",
                        help="s of the measured run (default: the scenario's; longer holds qf)")
    parser.add_argument("--timeout", type=positive_float, metavar="S",
                        help="wall seconds before the run is abandoned (default: 60 + 10×run)")
    add_safety_arguments(parser, ABORT_ACTIONS)
    add_view_argument(parser)
    parser.add_argument("--inject", action="append", default=[], metavar="SPEC",
                        help=f"inject a fault ({', '.join(FORMS)}); repeatable")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the injected link faults (default 0)")
    parser.add_argument("--nodes", type=_node_list, metavar="NAME,NAME",
                        help="start only these nodes of the graph here (the others run on "
                             f"another host): {', '.join(GRAPH_NODES)}; processes only")
    parser.add_argument("--discovery", choices=("localhost", "subnet"), default="localhost",
                        help="DDS discovery range: this host only (default) or the local "
                             "network (a graph split across hosts; same ROS_DOMAIN_ID on each)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


GRAPH_NODES = ("plant", "board", "dsp1", "dsp2", "dsp3", "upper", "recorder")


def _node_list(text: str) -> tuple[str, ...]:
    names = tuple(n for n in text.split(",") if n)
    unknown = [n for n in names if n not in GRAPH_NODES]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"{text!r} names no node or unknown ones ({', '.join(unknown)}); the nodes are "
            f"{', '.join(GRAPH_NODES)}"
        )
    return names


def _scenario(args: argparse.Namespace) -> str | Scenario:
    """``--scenario`` (a name or a file, read by plan_run), or the ``--from``/``--to`` move."""
    given = [flag for flag, value in (("--from", args.q_from), ("--to", args.q_to),
                                      ("--duration", args.duration), ("--planner", args.planner))
             if value is not None]
    if not given:
        name: str = args.scenario or "standard"
        if not is_scenario_path(name) and name not in SCENARIO_NAMES:
            raise CliError(f"--scenario {name!r} is neither a built-in scenario "
                           f"({', '.join(SCENARIO_NAMES)}) nor a scenario file (FILE.yaml)")
        return name
    if args.scenario is not None:
        raise CliError(f"{given[0]} describes a point-to-point move: give it or --scenario, "
                       "not both")
    missing = [flag for flag in ("--from", "--to", "--duration") if flag not in given]
    if missing:
        raise CliError(f"a point-to-point move needs --from, --to and --duration; missing: "
                       f"{', '.join(missing)}")
    return point_to_point(args.q_from, args.q_to, args.duration, args.planner or "5cubic",
                          args.run_length, labels=FLAG_LABELS)


def _options(args: argparse.Namespace) -> RunOptions:
    if args.sensors == "ideal" and not args.offline:
        raise CliError("--sensors ideal is the thesis's simulation: offline only (add --offline)")
    if args.nodes is not None and (args.offline or args.composed):
        raise CliError("--nodes starts some node processes here: not with --offline or --composed")
    if args.view is not None and args.offline:
        raise CliError("--view watches the node graph: not with --offline")
    if args.lockstep_priority and (args.offline or args.composed):
        raise CliError(
            "--lockstep-priority sets each loop process's scheduling: not with --offline or "
            "--composed"
        )
    chosen = _scenario(args)
    injections = parse_injections(args.inject, args.seed)
    if injections.processes and (args.offline or args.composed):
        raise CliError(
            "--inject kill/stall acts on node processes: run without --offline and --composed"
        )
    return RunOptions(
        scenario=chosen, law=args.law, clock=args.clock, sensors=args.sensors,
        homing=args.homing, run_length=args.run_length, injections=injections,
        path_tolerance_rad=args.path_tolerance, abort_action=args.abort_action,
        watchdog_periods=args.watchdog_periods, clock_hz=args.clock_hz,
        lockstep_priority=args.lockstep_priority,
    )


def _record_path(args: argparse.Namespace, scenario: str) -> Path:
    """The recording's path, refused (exit 2) if it exists or cannot be written."""
    from puma_bag import BagError, check_output  # noqa: PLC0415

    path: Path = args.record
    if path is None:
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        path = Path("runs") / f"{stamp}-{scenario}-{args.law}.mcap"
    try:
        check_output(path)
    except BagError as error:
        raise CliError(f"--record {error}") from None
    return path


class RunOutcome(NamedTuple):
    """How a run went, for its summary."""

    code: int  #: the exit code
    reason: str
    loop: dict[str, Any]  #: loop figures
    metrics: list[JointMetrics] | None  #: per joint (None: none recorded)
    faults: list[Fault]
    #: the lockstep steps missing from its recording per every-step topic (None: not checked)
    missing: dict[str, list[int]] | None
    #: ns on the run's clock at which the first move started (None: none was downloaded)
    move_start_ns: int | None


def _warn_if_unprioritised(priority: int) -> None:
    """``--lockstep-priority``: say on stderr if this host will not grant it (the loop's
    nodes then run unprioritised, and say so only in their logs)."""
    refused = realtime.realtime_refusal(priority) if priority else ""
    if refused:
        print(f"warning: --lockstep-priority {priority}: {refused}", file=sys.stderr)


def _run_graph(
    args: argparse.Namespace, plan: RunPlan, path: Path, server: ForkServer | None
) -> RunOutcome:
    """Run the graph (its node processes forked by ``server``; None: composed); the loop
    figures include each node process's peak RSS (MB)."""
    from puma_analysis.recording import RecordingError, read_run  # noqa: PLC0415
    from puma_bag import BagDirectoryError  # noqa: PLC0415
    from puma_bringup.graph import describe_graph  # noqa: PLC0415 - imports rclpy
    from puma_bringup.launcher import Outcome, run_composed, run_processes  # noqa: PLC0415

    _warn_if_unprioritised(plan.options.lockstep_priority)
    rundir = RunDir("puma-run-")  # and the folders of earlier runs that were killed go
    workdir = rundir.path
    if not plan.scenario.origin:  # a --from/--to move: the upper node reads it from a file
        saved = write_scenario(plan.scenario, workdir / "scenario.yaml")
        plan = dataclasses.replace(plan, scenario=saved)
    specs = describe_graph(plan, path)
    if args.nodes is not None:
        specs = [s for s in specs if s.name in args.nodes]
    sim = plan.options.clock == "sim"
    timeout = args.timeout or 60.0 + 10.0 * plan.last_step * plan.scenario.h
    if args.composed:
        result = run_composed(specs, timeout, sim, args.view)
    else:
        result = run_processes(specs, timeout, sim, workdir, plan.options.injections.processes,
                               server, args.view)
    if result.outcome is Outcome.OK or args.composed:
        rundir.remove()
    else:
        print(f"puma run: the nodes' logs are kept in {rundir.keep()}", file=sys.stderr)
    loop = {**result.loop, "peak_rss_mb": result.peak_rss_mb or None}
    try:
        recorded = read_run(path) if path.exists() else None
        metrics = recorded.metrics() if recorded is not None else None
    except (RecordingError, BagDirectoryError) as error:  # (a bag directory left unclosed)
        code = int(result.outcome) if result.outcome is not Outcome.OK else 1
        reason = result.reason if result.outcome is not Outcome.OK else f"{result.reason}; {error}"
        # (a run cut short may lack what metrics need: its own outcome stands)
        return RunOutcome(code, reason, loop, None, result.faults, None, result.move_start_ns)
    # Checked in a finished lockstep run of the whole graph (a run cut short lacks its end).
    whole = sim and args.nodes is None and result.outcome is Outcome.OK
    missing = None
    if recorded is not None and whole:
        missing = recorded.missing_steps(plan.h_ns, plan.last_step)
    return RunOutcome(int(result.outcome), result.reason, loop, metrics, result.faults, missing,
                      result.move_start_ns)


def _run_offline(plan: RunPlan) -> RunOutcome:
    from puma_bringup.offline import run_offline  # noqa: PLC0415

    record = run_offline(plan.options)
    loop = {"ticks": 3 * (plan.last_step + 1), "missed": 0, "jitter_p99_ms": None}
    faults = list(record.faults)
    serious = record.serious_faults
    code, reason = (5, serious[0].summary) if serious else (0, "finished")
    return RunOutcome(code, reason, loop, record.metrics(), faults, None, plan.start_ns)


def _print_table(summary: dict[str, Any]) -> None:
    print(
        f"scenario {summary['scenario']} · law {summary['law']} · clock {summary['clock']} · "
        f"sensors {summary['sensors']} · homing {'on' if summary['homing'] else 'off'}"
    )
    print(f"{'joint':>5}  {'peak |e| rad':>13}  {'static |e| rad':>14}  {'RMS e rad':>10}  "
          f"{'e_total rad·s':>13}")
    for j in summary["joints"]:
        print(f"{j['joint']:>5}  {j['peak_error_rad']:>13.6f}  {j['static_error_rad']:>14.3e}  "
              f"{j['rms_error_rad']:>10.6f}  {j['total_error_rad_s']:>13.6f}")
    loop = summary["loop"]
    jitter = loop.get("jitter_p99_ms")
    rtf = loop.get("real_time_factor")
    print(f"loop: {loop['ticks']} ticks, {loop['missed']} missed, jitter p99 "
          f"{'—' if jitter is None else f'{jitter:.3f} ms'}"
          + ("" if rtf is None else f", {rtf:.1f}× real time"))
    callbacks = loop.get("longest_callback_ms") or {}
    if callbacks:
        node = max(callbacks, key=lambda name: callbacks[name]["ms"])
        print(f"longest callback: {callbacks[node]['ms']:.2f} ms ({node}, "
              f"{callbacks[node]['callback']})")
    print(f"recording: {summary['recording'] or '—'}")
    if summary["outcome"] != "finished":
        print(f"outcome: {summary['outcome']}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Handler of ``puma run``."""
    server = None
    if not args.offline:
        isolate(keep_domain=True, discovery=args.discovery.upper())  # before rclpy loads
        # The node processes' modules load in the server while this process plans the run.
        server = None if args.composed else ForkServer()
    try:
        return _run(args, server)
    finally:
        if server is not None:
            server.close()


def _run(args: argparse.Namespace, server: ForkServer | None) -> int:
    plan = plan_run(_options(args))
    path = None if args.offline else _record_path(args, plan.scenario.name)
    outcome = _run_offline(plan) if path is None else _run_graph(args, plan, path, server)
    code, reason, loop, metrics, faults, missing, move_start_ns = outcome
    summary = {
        "scenario": plan.scenario.name, "law": args.law, "clock": args.clock,
        "sensors": args.sensors, "homing": args.homing,
        "mode": "offline" if args.offline else "composed" if args.composed else "processes",
        "joints": [m.as_dict() for m in metrics or []],
        "loop": loop, "recording": str(path) if path is not None and path.exists() else None,
        "recording_missing_steps": None if missing is None else sum(map(len, missing.values())),
        # fault times in s from the first move's start (on the run's clock when none started)
        "move_start_s": None if move_start_ns is None else move_start_ns / 1e9,
        "faults": [f.as_dict(move_start_ns or 0) for f in faults],
        "outcome": reason, "exit_code": code,
    }
    for topic, steps in (missing or {}).items():
        if steps:
            print(f"warning: the recording lacks {len(steps)} of the {plan.last_step + 1} "
                  f"steps of {topic} (the first k = {steps[0]}): the recorder matched late or "
                  "fell behind", file=sys.stderr)
    if args.json:
        print_json(summary)
    else:
        _print_table(summary)
    return code


__all__ = ["register", "run"]
