"""``puma evaluate``: the evaluation campaign of thesis chapter 7 over the registered laws.

For every law (or ``--laws a,b``): the standard run (peak error), the setpoint run (static
error), the payload run minus the standard run (total error the payload adds), the mismatch run
(laws with an internal model), a robustness sweep of its tuning parameters and its step cost
(reported beside the operation count its computation is graded on); graded by Table 7.1, ranked,
and set beside the thesis's Table 7.2 with every disagreement.
Runs offline (``--graph``: every run through the node graph in simulated time, one at a time by
default) on dask.distributed: a local cluster of ``--jobs`` worker processes, or the running
scheduler ``--scheduler tcp://HOST:PORT`` and its workers. Resumable on any cluster: cases
already computed for the same code and inputs are read from ``--cache``. Writes ``report.md``
and ``figures/*.png`` into ``--out``.

``--monte-carlo N`` then runs every law's graded tests on N arms sampled from the plant's
parameter spreads (``--uncertainty FILE.yaml``, default the shipped file; ``--seed S``) and
reports each criterion's median, 5 %/95 % points and failure rate beside its nominal grade.

Exit codes: 0 every law evaluated; 1 some law's tests failed (listed in the report); 2 bad
arguments.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path

from puma_bringup.options import SENSORS
from puma_tools.cli.parser import check_output_directory, positive_int, print_json
from puma_tools.evaluation.arms import Spread, load_uncertainty
from puma_tools.evaluation.campaign import Campaign, check_laws, run_campaign
from puma_tools.evaluation.cases import MODELS, Settings
from puma_tools.evaluation.engine import Engine, EngineError, check_scheduler
from puma_tools.evaluation.mc_report import monte_carlo_lines
from puma_tools.evaluation.montecarlo import CRITERIA as MC_CRITERIA
from puma_tools.evaluation.montecarlo import (
    MonteCarlo,
    MonteCarloError,
    check_criteria,
    check_seed,
    run_monte_carlo,
)
from puma_tools.evaluation.report import campaign_json, write_report
from puma_tools.evaluation.robustness import DEFAULT_FACTORS

DEFAULT_ROOT = Path("runs") / "evaluate"
DEFAULT_SEED = 0



def _names(text: str) -> list[str]:
    names = [name.strip() for name in text.split(",") if name.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"no law named in {text!r}")
    return names


def _factors(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a list of numbers: {text!r}") from None
    if not values or any(not (v > 1.0 and v < float("inf")) for v in values):
        raise argparse.ArgumentTypeError(f"factors must be finite numbers > 1, got {text!r}")
    return values


def _scheduler(text: str) -> str:
    try:
        return check_scheduler(text)
    except EngineError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _seed(text: str) -> int:
    try:
        return check_seed(int(text))
    except (ValueError, MonteCarloError):
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}") from None


def _criteria(text: str) -> tuple[str, ...]:
    try:
        return check_criteria([c.strip() for c in text.split(",") if c.strip()])
    except MonteCarloError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``evaluate`` to the ``puma`` parser."""
    parser = subparsers.add_parser(
        "evaluate", help="grade and rank the control laws as thesis chapter 7 (Table 7.2)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--laws", type=_names, metavar="A,B",
                        help="laws to evaluate (default: every registered law)")
    parser.add_argument("--sensors", choices=SENSORS,
                        help="ideal (the thesis's simulation; default offline) or hardware "
                             "(the card's words; default with --graph)")
    parser.add_argument("--graph", action="store_true",
                        help="run every case through the node graph in simulated time")
    parser.add_argument("--model", choices=MODELS, default="nominal",
                        help="the plant under the laws (default: nominal)")
    parser.add_argument("--jobs", type=positive_int, metavar="N",
                        help="local worker processes (default: the machine's cores; 1 with "
                             "--graph)")
    parser.add_argument("--scheduler", type=_scheduler, metavar="tcp://HOST:PORT",
                        help="run the cases on this dask scheduler's workers instead "
                             "(`dask scheduler`, `dask worker tcp://HOST:PORT`)")
    parser.add_argument("--factors", type=_factors, default=DEFAULT_FACTORS, metavar="S,S",
                        help="robustness sweep factors, each > 1 (default: "
                             f"{','.join(f'{f:g}' for f in DEFAULT_FACTORS)})")
    parser.add_argument("--per-parameter", action="store_true",
                        help="also sweep each tuning parameter alone, the others at their "
                             "presets, × and ÷ 2 and 5 (the grade edges; offline; about 2.5× "
                             "the campaign's time)")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help=f"report directory (default: {DEFAULT_ROOT}/SENSORS-MODE-MODEL)")
    cache = parser.add_mutually_exclusive_group()
    cache.add_argument("--cache", type=Path, metavar="DIR",
                       help=f"results of computed cases (default: {DEFAULT_ROOT}/cache)")
    cache.add_argument("--no-cache", action="store_true", help="compute every case")
    parser.add_argument("--compare", action=argparse.BooleanOptionalAction, default=True,
                        help="hardware or graph: add what changes against ideal sensors "
                             "(hardware, offline) or the offline loop (graph)")
    parser.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                        help="write the figures (default: on)")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                        help="progress bar with an ETA on stderr (default: on)")
    parser.add_argument("--monte-carlo", type=positive_int, metavar="N",
                        help="also run the laws' graded tests on N arms sampled from the "
                             "plant's parameter spreads")
    parser.add_argument("--uncertainty", type=Path, metavar="FILE.yaml",
                        help="the spreads to sample (default: the shipped uncertainty.yaml)")
    parser.add_argument("--seed", type=_seed, metavar="S",
                        help=f"the Monte-Carlo seed, a whole number >= 0 (default: "
                             f"{DEFAULT_SEED})")
    parser.add_argument("--criteria", type=_criteria, metavar="A,B",
                        help="the sampled criteria (default: "
                             f"{','.join(MC_CRITERIA)})")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON")
    parser.set_defaults(func=evaluate)


def _baseline_settings(settings: Settings) -> Settings | None:
    if settings.graph:
        return Settings(settings.sensors, False, settings.model, settings.factors)
    if settings.sensors == "hardware":
        return Settings("ideal", False, settings.model, settings.factors,
                        settings.per_parameter)
    return None


def _print_summary(campaign: Campaign, report: Path) -> None:
    print(f"{'rank':>4}  {'law':<26} {'grades':<12} {'points':>6}  {'thesis':>6}  "
          f"{'th.rank':>7}")
    for r in sorted(campaign.laws, key=lambda r: (r.rank is None, r.rank or 0, r.law)):
        grades = " ".join(map(str, r.grades.as_dict().values())) if r.grades else "failed"
        thesis = str(r.thesis.points) if r.thesis else "—"
        print(f"{r.rank or '—':>4}  {r.law:<26} {grades:<12} {r.points or '—':>6}  {thesis:>6}  "
              f"{r.thesis_rank or '—':>7}")
    print(f"{campaign.cases} cases ({campaign.computed} computed, {campaign.cached} cached) in "
          f"{campaign.wall_s:.1f} s; report: {report}")


def _monte_carlo_options(args: argparse.Namespace, settings: Settings) -> tuple[Spread, ...] | None:
    """The spreads to sample (None: no Monte-Carlo); its flags refused before any work."""
    if args.monte_carlo is None:
        for flag, value in (("--uncertainty", args.uncertainty), ("--seed", args.seed),
                            ("--criteria", args.criteria)):
            if value is not None:
                raise MonteCarloError(f"{flag} needs --monte-carlo N")
        return None
    if settings.graph or settings.model != "nominal":
        raise MonteCarloError("--monte-carlo samples arms around the nominal model, offline: "
                              "not with --graph or --model")
    return load_uncertainty(args.uncertainty)


def _print_monte_carlo(monte_carlo: MonteCarlo) -> None:
    print()
    for line in monte_carlo_lines(monte_carlo):
        print(line)


def evaluate(args: argparse.Namespace) -> int:
    """Handler of ``puma evaluate``."""
    check_output_directory("--out", args.out)
    sensors = args.sensors or ("hardware" if args.graph else "ideal")
    settings = Settings(sensors, args.graph, args.model, args.factors, args.per_parameter)
    jobs = args.jobs or (1 if args.graph else os.cpu_count() or 1)
    out = args.out or DEFAULT_ROOT / f"{settings.sensors}-{settings.mode}-{settings.model}"
    cache = None if args.no_cache else (args.cache or DEFAULT_ROOT / "cache")
    progress = args.progress and sys.stderr is not None
    check_laws(args.laws)
    spreads = _monte_carlo_options(args, settings)
    base_settings = _baseline_settings(settings) if args.compare else None
    base_jobs = args.jobs or os.cpu_count() or 1
    with contextlib.ExitStack() as stack:
        engine = stack.enter_context(Engine(jobs, args.scheduler))
        same = args.scheduler is not None or base_jobs == jobs
        base = engine if same else stack.enter_context(Engine(base_jobs))
        campaign = run_campaign(args.laws, settings, jobs, cache, progress, engine)
        baseline = None
        if base_settings is not None:
            baseline = run_campaign(args.laws, base_settings, base_jobs, cache, progress, base)
        monte_carlo = None
        if spreads is not None:
            monte_carlo = run_monte_carlo(
                campaign.laws, settings, spreads, args.monte_carlo,
                DEFAULT_SEED if args.seed is None else args.seed, engine, args.criteria,
                None if cache is None else str(cache), progress,
            )
    report = write_report(campaign, out, baseline, figures=args.figures,
                          monte_carlo=monte_carlo)
    if args.json:
        document = campaign_json(campaign)
        if monte_carlo is not None:
            document["monte_carlo"] = monte_carlo.as_dict()
        document["report"] = str(report)
        print_json(document)
    else:
        _print_summary(campaign, report)
        if monte_carlo is not None:
            _print_monte_carlo(monte_carlo)
    return 1 if any(r.errors for r in campaign.laws) else 0


__all__ = ["evaluate", "positive_int", "register"]
