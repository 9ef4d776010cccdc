"""``puma plan``: plan one joint-interpolated move (thesis §3.2) and print or plot its setpoints.

The knots follow the standard scenario's rule: lift-off at 10 % and set-down at 90 % of each
joint's displacement, reached at 1/4 and 3/4 of the duration; rest at both ends. The duration is
given (``--duration``, default 4 s) or derived from per-joint limits (``--v-max`` with
``--a-max``: the slowest joint sets it).

With ``--via`` (repeatable) the move goes through those points between ``--from`` and ``--to``,
each reached at its ``--at`` time (s; without ``--at`` the points are evenly spaced in time
over the duration), rest at both ends, planned as a joint goal of those points is: 4 points with
``--method`` through them as initial, lift-off, set-down and final knots, 3 or ≥ 5 points with the
(N+1)-cubic spline through every point.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from puma_msgs_py.limits import MIN_MOVE_STEPS, check_samples
from puma_tools.cli.parser import CliError, finite_float, positive_float, print_json
from puma_upper.goals import plan_points
from puma_upper.trajectory import (
    METHODS,
    PUMA560_JOINT_RANGES,
    SetpointTable,
    Trajectory,
    Waypoints,
    durations_for_limits,
    pick_and_place_durations,
    pick_and_place_knots,
    plan,
    sample,
    scenario,
    validate_joint_ranges,
    validate_knots,
    validate_trajectory,
)

_JOINTS = ("Q1", "Q2", "Q3")


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``plan`` to the ``puma`` parser."""
    standard = scenario("standard")  # the defaults: the standard move
    parser = subparsers.add_parser(
        "plan",
        help="plan a 4-3-4, 3-5-3 or 5-cubic joint move and print its setpoints",
        description=__doc__,
    )
    parser.add_argument("--method", choices=METHODS, default="5cubic",
                        help="trajectory planner (default: 5cubic)")
    parser.add_argument("--from", dest="q_from", nargs=3, type=finite_float, metavar=_JOINTS,
                        default=standard.q0.tolist(),
                        help="initial joint angles, rad (default 0 0 0)")
    parser.add_argument("--to", dest="q_to", nargs=3, type=finite_float, metavar=_JOINTS,
                        default=standard.qf.tolist(),
                        help="final joint angles, rad (default 1 -1 1)")
    parser.add_argument("--via", action="append", nargs=3, type=finite_float, metavar=_JOINTS,
                        help="a point to pass through, rad (repeat for more, in order)")
    parser.add_argument("--at", action="append", type=positive_float, metavar="T",
                        help="time of the matching --via point, s (default: evenly spaced)")
    parser.add_argument("--duration", type=positive_float,
                        help=f"move time, s (default {standard.duration:g})")
    parser.add_argument("--v-max", nargs=3, type=positive_float, metavar=("V1", "V2", "V3"),
                        help="per-joint velocity limits, rad/s: derive the duration (with --a-max)")
    parser.add_argument("--a-max", nargs=3, type=positive_float, metavar=("A1", "A2", "A3"),
                        help="per-joint acceleration limits, rad/s² (with --v-max)")
    parser.add_argument("--h", type=positive_float, default=standard.h,
                        help=f"sampling step, s (default {standard.h:g})")
    parser.add_argument("--json", action="store_true",
                        help="print t, q, qd, qdd and the knots as one JSON object")
    parser.add_argument("--plot", type=Path, metavar="FILE.png",
                        help="write a PNG of q, qd, qdd against t")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan, sample, then print (text or JSON) and optionally plot; returns the exit code."""
    if (args.v_max is None) != (args.a_max is None):
        raise CliError("plan: --v-max and --a-max go together")
    if args.v_max is not None and args.duration is not None:
        raise CliError("plan: give either --duration or --v-max/--a-max, not both")
    trajectory = through_points(args) if args.via or args.at else pick_and_place(args)
    validate_trajectory(trajectory, joint_ranges=PUMA560_JOINT_RANGES)
    table = sample(trajectory, args.h)
    if args.plot is not None:
        plot(trajectory, table, args.plot)  # first: a failed plot leaves stdout empty
    if args.json:
        print_json(document(trajectory, table))
    else:
        print(summary(trajectory, table))
        if args.plot is not None:
            print(f"wrote {args.plot}")
    return 0


def pick_and_place(args: argparse.Namespace) -> Trajectory:
    """The standard scenario's knots from ``--from`` to ``--to``, timed by the duration or the
    limits."""
    knots = pick_and_place_knots(args.q_from, args.q_to)
    validate_knots(knots, PUMA560_JOINT_RANGES)
    if args.v_max is not None:
        durations = durations_for_limits(
            args.method, knots, args.v_max, args.a_max, proportions=pick_and_place_durations(1.0)
        )
    else:
        durations = pick_and_place_durations(_duration(args))
    _check_move(float(np.sum(durations)), args.h)
    return plan(args.method, knots, durations)


def _check_move(duration: float, h: float) -> None:
    """Refuse, before planning, a move the table cannot hold (limits: puma_msgs_py.limits)."""
    check_samples("the move", duration, h, MIN_MOVE_STEPS)


def _duration(args: argparse.Namespace) -> float:
    """``--duration``, or the standard scenario's move time (s)."""
    duration = scenario("standard").duration if args.duration is None else args.duration
    assert duration is not None  # the standard scenario is a move
    return float(duration)


def through_points(args: argparse.Namespace) -> Trajectory:
    """``--from``, the ``--via`` points, ``--to`` at 0, the ``--at`` times and the duration (s),
    planned as a joint goal of those points."""
    via = args.via or []
    if args.v_max is not None:
        raise CliError("plan: --v-max/--a-max time a move of two points; with --via give the "
                       "times (--at, --duration)")
    if args.at is not None and len(args.at) != len(via):
        raise CliError(f"plan: {len(via)} --via points need as many --at times, got "
                       f"{len(args.at)}")
    duration = _duration(args)
    _check_move(duration, args.h)
    positions = [args.q_from, *via, args.q_to]
    if args.at is None:
        times = np.linspace(0.0, duration, len(positions))
    else:
        times = np.array([0.0, *args.at, duration])
    points = Waypoints.of(times, positions)
    validate_joint_ranges(points.positions, PUMA560_JOINT_RANGES)
    return plan_points(points, args.method)


def document(trajectory: Trajectory, table: SetpointTable) -> dict[str, Any]:
    """The ``--json`` output: setpoints (s, rad, rad/s, rad/s²) and the knots."""
    return {
        "method": trajectory.method,
        "h": table.h,
        "t": table.t.tolist(),
        "q": table.q.tolist(),
        "qd": table.qd.tolist(),
        "qdd": table.qdd.tolist(),
        "knots": [
            {"name": name, "t": float(t), "q": q.tolist()}
            for name, t, q in zip(
                trajectory.knot_names, trajectory.knot_times, trajectory.knot_positions,
                strict=True,
            )
        ],
    }


def summary(trajectory: Trajectory, table: SetpointTable) -> str:
    """Human-readable knots and peaks."""
    n = trajectory.n_joints
    lines = [
        f"{trajectory.label} trajectory, {trajectory.duration:.3f} s, "
        f"{len(table)} setpoints at h = {table.h:g} s",
        f"{'knot':<10} {'t (s)':>8} " + " ".join(f"{f'q{i + 1} (rad)':>11}" for i in range(n)),
    ]
    for name, t, q in zip(trajectory.knot_names, trajectory.knot_times,
                          trajectory.knot_positions, strict=True):
        lines.append(f"{name:<10} {t:8.3f} " + " ".join(f"{v:11.6f}" for v in q))
    v_peak, _ = trajectory.path.peak_abs(1)
    a_peak, _ = trajectory.path.peak_abs(2)
    lines.append("peak |qd|  (rad/s):  " + " ".join(f"{v:.6f}" for v in v_peak))
    lines.append("peak |qdd| (rad/s²): " + " ".join(f"{v:.6f}" for v in a_peak))
    return "\n".join(lines)


def plot(trajectory: Trajectory, table: SetpointTable, path: Path) -> None:
    """Write a PNG of q, qd, qdd against t, one line per joint, knots marked."""
    from matplotlib.figure import Figure  # noqa: PLC0415 (lazy: matplotlib is slow to import)

    figure = Figure(figsize=(8.0, 7.5), layout="constrained")
    axes = figure.subplots(3, 1, sharex=True)
    for ax, values, label in zip(
        axes, (table.q, table.qd, table.qdd), ("q (rad)", "qd (rad/s)", "qdd (rad/s²)"),
        strict=True,
    ):
        for knot in trajectory.knot_times:
            ax.axvline(knot, color="0.85", linewidth=0.8, zorder=0)
        for i in range(table.n_joints):
            ax.plot(table.t, values[:, i], label=f"joint {i + 1}")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("t (s)")
    figure.suptitle(f"{trajectory.label} trajectory, h = {table.h:g} s")
    try:
        figure.savefig(path, dpi=100, format="png")
    except OSError as error:
        raise CliError(f"plan: cannot write {path}: {error.strerror or error}") from None
