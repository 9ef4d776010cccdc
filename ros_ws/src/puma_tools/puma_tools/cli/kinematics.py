"""``puma fk`` and ``puma ik``: the PUMA 560 kinematics (thesis §3.1) from the command line.

Metres and radians in and out. ``puma ik`` exits with 2 and one line starting "unreachable:"
on stderr when the pose is out of reach.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from puma_description.kinematics import load_model
from puma_tools.cli.parser import CliError, check_joint_angles, finite_float, print_json
from puma_upper.kinematics import (
    CONFIG_HELP,
    IkSolution,
    UnreachableError,
    forward,
    inverse,
    inverse_all,
    inverse_nearest,
    parse_configuration,
    pose_xyz_rpy,
)

_IK_EPILOG = (
    f"configuration words: {CONFIG_HELP}; e.g. lun = left arm, elbow up, wrist not flipped. "
    "'all' gives the eight solutions, 'nearest' the in-range one nearest --near. "
    "RPY: R = Rz(yaw) Ry(pitch) Rx(roll). Exit 2 with 'unreachable: ...' when out of reach."
)


def _config_word(text: str) -> str:
    """argparse type: a configuration word, 'all' or 'nearest'."""
    if text in ("all", "nearest"):
        return text
    try:
        return parse_configuration(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``fk`` and ``ik`` to the ``puma`` parser."""
    fk = subparsers.add_parser(
        "fk", help="forward kinematics: hand pose T for six joint angles (rad)",
        description="Arm matrix T = 0A6 (thesis eqs. 3.1-3.10) for joint angles q (rad); "
        "p is the hand position (m). q = 0: upper arm horizontal, forearm up.",
    )
    fk.add_argument("--q", nargs=6, type=finite_float, required=True,
                    metavar=("Q1", "Q2", "Q3", "Q4", "Q5", "Q6"), help="joint angles, rad")
    fk.add_argument("--json", action="store_true",
                    help='print {"T": 4x4 nested list, "p": [x, y, z]} (m)')
    fk.set_defaults(func=_run_fk)

    ik = subparsers.add_parser(
        "ik", help="inverse kinematics: joint angles (rad) for a hand pose",
        description="Geometric inverse kinematics of thesis §3.1.2 with the ARM, ELBOW and "
        "wrist indicators. The pose is --xyz (m) with --rpy (rad, default 0 0 0), or --T.",
        epilog=_IK_EPILOG,
    )
    where = ik.add_mutually_exclusive_group(required=True)
    where.add_argument("--xyz", nargs=3, type=finite_float, metavar=("X", "Y", "Z"),
                       help="hand position, m")
    where.add_argument("--T", nargs=16, type=finite_float, dest="matrix",
                       metavar=tuple(f"T{i}{j}" for i in range(1, 5) for j in range(1, 5)),
                       help="the 4x4 hand pose, 16 numbers row-major (m)")
    ik.add_argument("--rpy", nargs=3, type=finite_float, metavar=("R", "P", "Y"),
                    help="roll, pitch, yaw, rad (with --xyz)")
    ik.add_argument("--config", type=_config_word, default="all",
                    help="a configuration word (lun, luf, ldn, ldf, run, ruf, rdn, rdf), "
                    "'all' (default) or 'nearest'")
    ik.add_argument("--near", nargs=6, type=finite_float,
                    metavar=("Q1", "Q2", "Q3", "Q4", "Q5", "Q6"),
                    help="current joint angles (rad): kept q4 at a degenerate wrist, and the "
                    "reference of --config nearest")
    ik.add_argument("--in-range", action="store_true",
                    help="leave out solutions outside the joint ranges")
    ik.add_argument("--json", action="store_true",
                    help='print {"solutions": [{"config", "q" (rad), "in_range", '
                    '"degenerate"}, ...]}')
    ik.set_defaults(func=_run_ik)


def _matrix_lines(T: np.ndarray) -> list[str]:
    return ["  [" + " ".join(f"{v:10.6f}" for v in row) + " ]" for row in T]


def _run_fk(args: argparse.Namespace) -> int:
    model = load_model()
    check_joint_angles("--q", args.q, [(r.lower, r.upper) for r in model.ranges])
    T = forward(args.q, model)
    p = T[:3, 3].tolist()
    if args.json:
        print_json({"T": T.tolist(), "p": p})
    else:
        print("T (m):")
        print("\n".join(_matrix_lines(T)))
        print("p = [" + ", ".join(f"{v:.6f}" for v in p) + "] m")
    return 0


def _pose(args: argparse.Namespace) -> np.ndarray:
    if args.matrix is not None:
        if args.rpy is not None:
            raise CliError("puma ik: --rpy goes with --xyz, not with --T")
        return np.array(args.matrix, dtype=float).reshape(4, 4)
    return pose_xyz_rpy(args.xyz, args.rpy if args.rpy is not None else (0.0, 0.0, 0.0))


def _solutions(args: argparse.Namespace, T: np.ndarray) -> list[IkSolution]:
    if args.config == "nearest":
        if args.near is None:
            raise CliError("puma ik: --config nearest needs --near Q1 ... Q6")
        return [inverse_nearest(T, args.near, in_range_only=True)]
    if args.config == "all":
        return inverse_all(T, q_current=args.near, in_range_only=args.in_range)
    solution = inverse(T, args.config, q_current=args.near)
    return [solution] if solution.in_range or not args.in_range else []


def _run_ik(args: argparse.Namespace) -> int:
    T = _pose(args)
    try:
        solutions = _solutions(args, T)
    except UnreachableError as error:
        print(f"unreachable: {error}", file=sys.stderr)
        return 2
    if args.json:
        print_json({"solutions": [s.to_dict() for s in solutions]})
        return 0
    if not solutions:
        print("no solution within the joint ranges")
    for s in solutions:
        q = " ".join(f"{v:9.5f}" for v in s.q)
        notes = "in range" if s.in_range else "OUT OF RANGE"
        if s.degenerate:
            notes += ", degenerate wrist (q4 kept)"
        print(f"{s.config}  q = [{q} ] rad  {notes}")
    return 0
