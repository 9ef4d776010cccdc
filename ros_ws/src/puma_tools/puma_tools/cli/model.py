"""``puma model linear|hold`` and ``puma openloop``: the plant model from the command line."""

from __future__ import annotations

import argparse
import sys

from puma_analysis.plotting import plot_joint_series
from puma_description.linear import holding_voltages, linear_models
from puma_description.parameters import load_parameters
from puma_msgs_py.limits import H_RANGE, check_range
from puma_sim.openloop import open_loop
from puma_tools.cli.parser import check_joint_angles, finite_float, positive_float, print_json


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``model`` (with ``linear`` and ``hold``) and ``openloop`` to the ``puma`` parser."""
    model = subparsers.add_parser("model", help="the plant model's linear part and hold volts")
    model_commands = model.add_subparsers(dest="model_command", required=True)

    linear = model_commands.add_parser(
        "linear", help="decoupled joint models b/(s³ + a1 s² + a2 s) and their ZOH (eq. 2.33)"
    )
    linear.add_argument("--h", type=positive_float, default=0.005, help="sampling interval, s")
    linear.add_argument("--json", action="store_true", help="print JSON")
    linear.set_defaults(func=_linear)

    hold = model_commands.add_parser("hold", help="motor volts that hold the arm still at q")
    hold.add_argument("--q", type=finite_float, nargs=3, required=True, metavar=("Q1", "Q2", "Q3"),
                      help="joint angles, rad")
    hold.add_argument("--json", action="store_true", help="print JSON")
    hold.set_defaults(func=_hold)

    openloop = subparsers.add_parser(
        "openloop", help="constant-voltage open-loop tests 1a-1c, 2a, 2b (thesis §2.5)"
    )
    volts = openloop.add_mutually_exclusive_group(required=True)
    volts.add_argument("--volts", type=finite_float, nargs=3, metavar=("V1", "V2", "V3"),
                       help="motor volts per joint, V")
    volts.add_argument("--hold", action="store_true",
                       help="apply the holding voltages of the start configuration (test 2b)")
    openloop.add_argument("--duration", type=positive_float, required=True, help="seconds")
    openloop.add_argument("--h", type=positive_float, default=0.005, help="RK4 step, s")
    openloop.add_argument("--payload", type=finite_float, default=0.0, metavar="KG",
                          help="point mass at the wrist centre, kg")
    openloop.add_argument("--json", action="store_true", help="print JSON with the series")
    openloop.add_argument("--plot", metavar="FILE.png", help="write positions and velocities")
    openloop.set_defaults(func=_openloop)


def _linear(args: argparse.Namespace) -> int:
    check_range("--h", args.h, *H_RANGE, "s")
    models = [(model, model.zoh(args.h)) for model in linear_models(load_parameters())]
    if args.json:
        print_json({"h": args.h, "joints": [
            {"joint": m.joint, "b": m.b, "a1": m.a1, "a2": m.a2,
             "zoh": {"gain": z.gain, "zeros": list(z.zeros), "poles": list(z.poles),
                     "num": list(z.num), "den": list(z.den)}}
            for m, z in models
        ]})
        return 0
    print(f"decoupled joint models Q/V = b/(s^3 + a1 s^2 + a2 s); ZOH at h = {args.h} s")
    for m, z in models:
        print(f"joint {m.joint}: b = {m.b:.4f}  a1 = {m.a1:.4f}  a2 = {m.a2:.4f}")
        print(f"  G(z) = {z.gain:.6g} * (z - {_roots(z.zeros)}) / (z - {_roots(z.poles)})")
    return 0


def _roots(values: tuple[float, ...]) -> str:
    return ")(z - ".join(f"{v:.5f}" for v in values)


def _hold(args: argparse.Namespace) -> int:
    params = load_parameters()
    check_joint_angles("--q", args.q, params.joint_limits)
    volts = holding_voltages(params, args.q).tolist()
    if args.json:
        print_json({"q": args.q, "volts": volts})
    else:
        print("holding voltages (V): " + "  ".join(f"{v:+.4f}" for v in volts))
    return 0


def _openloop(args: argparse.Namespace) -> int:
    params = load_parameters()
    run = open_loop(params, None if args.hold else args.volts, args.duration, args.h, args.payload)
    if not args.hold and run.volts.tolist() != list(args.volts):
        print(f"warning: --volts beyond the amplifier's ±{params.voltage_limit:g} V rail: the "
              "motors get " + ", ".join(f"{v:+g}" for v in run.volts) + " V", file=sys.stderr)
    if args.plot:
        label = "holding volts" if args.hold else f"{args.volts} V"
        plot_joint_series(
            args.plot, run.t, [("position (rad)", run.q), ("velocity (rad/s)", run.qd)],
            f"open loop, {label}, payload {args.payload} kg",
        )
    if args.json:
        print_json({
            "volts": run.volts.tolist(), "duration": args.duration, "h": args.h,
            "payload_kg": args.payload, "final_q": run.q[-1].tolist(),
            "final_qd": run.qd[-1].tolist(), "t": run.t.tolist(), "q": run.q.tolist(),
            "qd": run.qd.tolist(),
        })
    else:
        print("volts (V):      " + "  ".join(f"{v:+.4f}" for v in run.volts))
        print(f"after {args.duration} s:")
        print("  q  (rad):     " + "  ".join(f"{v:+.4f}" for v in run.q[-1]))
        print("  qd (rad/s):   " + "  ".join(f"{v:+.4f}" for v in run.qd[-1]))
        if args.plot:
            print(f"plot: {args.plot}")
    return 0
