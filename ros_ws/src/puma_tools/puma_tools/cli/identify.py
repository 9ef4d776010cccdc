"""``puma identify [BAG]``: identify each joint's 2nd-order model (thesis §5.1.5, §8.4).

Without a file, the excitation experiment on the plant: each joint in turn gets a PRBS added to
a soft stabilising PID's volts while the arm holds one configuration (``--motion small``, 10 s)
or moves through five and back (``--motion large``, 26 s), read through the card's words
(``--sensors hardware``, the default) or exactly (``ideal``). With a recording (an
``.mcap`` file or a bag directory), its counter and DAC words of every step.

RLS with the forgetting factor rising from 0.8 towards 0.995 over the test, P0 = 1000, a
forcing term (``--no-forcing``: the thesis's plain 4-parameter model). Writes the thesis-style
figures (Figs 8.6-8.13: inputs, positions, denominator and numerator parameters against time;
the position dependence) and ``summary.md`` into ``--out`` (default ``runs/identify/<name>``);
prints the final estimates, or with ``--json`` one object with the estimates, poles, zeros,
the reference poles and the position bins.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from puma_tools.cli.parser import CliError, check_output_directory, print_json
from puma_tools.identify.errors import IdentifyError
from puma_tools.identify.estimate import EstimateSettings, JointEstimate, estimate
from puma_tools.identify.experiment import (
    MOTIONS,
    SENSORS,
    JointSamples,
    experiment,
    parse_joints,
    run_experiment,
)
from puma_tools.identify.from_recording import read_words, samples_of
from puma_tools.identify.report import as_dict, markdown, write_figures

DEFAULT_ROOT = Path("runs") / "identify"


def _joints(text: str) -> tuple[int, ...]:
    try:
        return parse_joints(text)
    except IdentifyError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``identify`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "identify", help="identify the joints' 2nd-order models (RLS, §8.4)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("file", type=Path, nargs="?", metavar="BAG",
                        help="a recording to identify from (default: the plant experiment)")
    parser.add_argument("--joints", type=_joints, default=(1, 2, 3), metavar="J[,J…]",
                        help="joints to identify, e.g. 1,3 (default: 1,2,3)")
    parser.add_argument("--motion", choices=MOTIONS, default=None,
                        help="plant experiment: small (one configuration, default) or large")
    parser.add_argument("--sensors", choices=SENSORS, default=None,
                        help="plant experiment: hardware words (default) or ideal")
    parser.add_argument("--no-forcing", action="store_true",
                        help="the thesis's plain RLS: no forcing term c")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="where the figures and summary.md go (default: runs/identify/NAME)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=identify)


def _data(args: argparse.Namespace) -> tuple[dict[int, JointSamples], dict[str, Any], str,
                                              dict[int, tuple[float, ...]]]:
    if args.file is not None:
        for flag, value in (("--motion", args.motion), ("--sensors", args.sensors)):
            if value is not None:
                raise CliError(
                    f"{flag} {value} applies to the plant experiment, not to a recording "
                    f"({args.file})"
                )
        words = read_words(args.file)
        if words.truncation:
            print(f"warning: {words.truncation}", file=sys.stderr)
        samples = samples_of(words, args.joints)
        context = {"source": str(args.file), "motion": None, "sensors": "hardware",
                   "truncated": words.truncation or None}
        return samples, context, args.file.stem, {}
    plan = experiment(args.motion or "small", args.sensors or "hardware")
    samples = run_experiment(plan, args.joints)
    context = {"source": "plant", "motion": plan.motion, "sensors": plan.sensors}
    return samples, context, f"{plan.motion}-{plan.sensors}", {
        j: plan.bin_edges(j) for j in args.joints
    }


def identify(args: argparse.Namespace) -> int:
    """Handler of ``puma identify``."""
    check_output_directory("--out", args.out)
    started = time.perf_counter()
    samples, context, name, bins = _data(args)
    estimates = estimate(samples, EstimateSettings(forcing=not args.no_forcing), bins)
    out = args.out if args.out is not None else DEFAULT_ROOT / name
    figures = write_figures(estimates, out)
    summary = out / "summary.md"
    summary.write_text(markdown(estimates, context, figures), encoding="utf-8")
    elapsed = time.perf_counter() - started
    if args.json:
        print_json({**as_dict(estimates, context), "figures": [str(p) for p in figures],
                    "summary": str(summary), "elapsed_s": round(elapsed, 3)})
    else:
        print(_table(estimates))
        print(f"summary: {summary}; {len(figures)} figures in {out} ({elapsed:.1f} s)")
    return 0


def _table(estimates: dict[int, JointEstimate]) -> str:
    rows = ["joint  a1         a2         b1          b2          poles              zero"]
    for j, e in sorted(estimates.items()):
        f, m = e.final, e.model
        poles = f"{m.p1.real:.4f}, {m.p2.real:.4f}" + (
            f" ±{abs(m.p1.imag):.4f}j" if m.p1.imag else "")
        rows.append(f"{j:<6} {f['a1']:<10.5f} {f['a2']:<10.5f} {f['b1']:<11.4e} "
                    f"{f['b2']:<11.4e} {poles:<18} {m.zero:.3f}")
    return "\n".join(rows)


__all__ = ["identify", "register"]
