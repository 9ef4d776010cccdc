"""``puma report BAG``: a recorded run's metrics and loop figures (no ROS needed).

Per joint, the tracking metrics of ``puma run`` (same definitions, same JSON keys: peak, static,
RMS and total error), then what the recording tells of the loop: ticks (the DSPs' answers),
steps the DSPs missed or answered twice, answers received a period late, latency and interval
jitter on the recording's clock, the control volts of the DAC words, the DSPs' own last
reports. Every time is s from the first move's start (t = 0 s; the first /joint_states stamp
in a recording without it), in simulated and wall time alike. ``--plot DIR`` writes
thesis-style figures (positions against setpoints, errors, each joint's commanded and
amplified volts, and on the wall clock the loop timing) as PNG files.

BAG is an ``.mcap`` file or a bag directory. A file a killed run left behind is reported as far
as it was recovered, with notes saying so (exit 0); a file that is not MCAP, is cut short inside
its header, or is complete but holds no run (no setpoints or no joint states) is refused with
one sentence (exit 2).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from puma_analysis.arm_view import arm_view
from puma_analysis.baginfo import open_recording
from puma_analysis.figures import write_figures
from puma_analysis.report import build_report, format_report
from puma_description.board import load_board_spec
from puma_tools.cli.parser import check_output_directory, print_json


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``report`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "report", help="metrics and loop figures of a recorded run",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", type=Path, metavar="BAG",
                        help="the recording: an .mcap file or a bag directory")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--plot", type=Path, metavar="DIR",
                        help="write positions, errors, volts and (wall clock) timing figures "
                        "(PNG) into DIR")
    parser.set_defaults(func=report)


def report(args: argparse.Namespace) -> int:
    """Handler of ``puma report``."""
    check_output_directory("--plot", args.plot)
    dac = load_board_spec().dac
    with open_recording(args.file) as bag:  # a namespaced arm's under the root's names
        result = build_report(arm_view(bag), dac, motor_volts=args.plot is not None)
    figures = write_figures(result, args.plot, dac) if args.plot is not None else None
    paths = [] if figures is None else [str(path) for path in figures.paths]
    left_out = [] if figures is None else list(figures.left_out)
    if args.json:
        print_json({**result.as_dict(), "figures": paths, "figures_left_out": left_out})
    else:
        print(format_report(result))
        if paths:
            print(f"figures: {', '.join(paths)}")
        for sentence in left_out:
            print(sentence)
    return 0


__all__ = ["register", "report"]
