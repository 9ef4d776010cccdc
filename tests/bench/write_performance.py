"""Writes ``docs/performance.md`` from the benchmarks' figures (``make bench``, ``make soak``).

Input: pytest-benchmark's JSON of ``make bench`` (``.bench/results.json``) and, when it exists,
of ``make soak`` (``.bench/soak.json``). Each benchmark's ``extra_info`` holds what it declared
with :func:`bench_figures.describe` (what it measures, per what, its goals) and the figures it
recorded (loop figures, peak RSS, late messages); the timings are pytest-benchmark's own
statistics. The page: the machine, which benchmarks it holds, one table per benchmark file,
the soak, and what bounds the figures. The page depends on the JSON alone (and on which
benchmark files ``tests/bench`` holds), so the same results always give the same page.

    python tests/bench/write_performance.py [--results R] [--soak S] [--out PAGE]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from bench_figures import FIGURES

BENCH_DIR = Path(__file__).resolve().parent
SOAK_FILE = "test_bench_soak.py"

#: Table titles of the benchmark files, in the page's order; other files follow by name.
GROUPS: dict[str, str] = {
    "test_bench_plant.py": "Plant model",
    "test_bench_kinematics.py": "Kinematics",
    "test_bench_trajectory.py": "Trajectory planning",
    "test_bench_laws.py": "Control laws (one `step`, joint 2, closed loop)",
    "test_bench_codecs.py": "Codecs on the 200 Hz path",
    "test_bench_setpoints.py": "Setpoint download (a 60-s table)",
    "test_bench_bag.py": "MCAP recordings",
    "test_bench_report.py": "`puma report` and `puma info` of a 60-s run",
    "test_bench_replay.py": "Replay",
    "test_bench_offline.py": "Offline loop",
    "test_bench_evaluate.py": "Evaluation campaign",
    "test_bench_evaluate_cluster.py": "Evaluation engine (dask)",
    "test_bench_graph.py": "Node graph",
    "test_bench_startup.py": "Start-up: time to the first step",
    "test_bench_host.py": "Host",
}

INTRO = (
    "Measured speed and timing of the emulation on one machine: the plant, kinematics, "
    "trajectories, control laws, codecs, recordings, the offline loop and the node graph. This "
    "page is generated: `make bench` runs the benchmarks in `tests/bench/` (pytest-benchmark, "
    "figures kept in `.bench/results.json`) and then `tests/bench/write_performance.py`, which "
    "writes this page from them; `make soak` adds the 10-minute soak. Edit the benchmarks or "
    "the script, not this page. A figure is the median over the benchmark's rounds and "
    "min–max their range, unless the row names another spread; a goal is judged on the median."
)

BOUNDS = (
    "The machine is a shared virtual machine: other guests and other people's test runs take "
    "CPU time unseen, and the same Python loop can take twice as long from one minute to the "
    "next (the host-speed probe and the CPU steal time above say how fast the host was during "
    "this run). Compare figures within one run — composed against one process per node, a law "
    "against PID, typed against CDR — rather than with another run's page. Min–max is the "
    "spread over one run's rounds, not a confidence interval; the node-graph figures come from "
    "five lockstep runs or a single 60-s wall-clock run and are noisier than the "
    "microbenchmarks, which pytest-benchmark repeats many times. Times of whole runs (the node "
    "graph, replay, the campaign) include their start-up — spawning processes, DDS discovery, "
    "planning — which the real-time factors leave out. Wall-clock jitter and missed periods "
    "are bounded by the host's scheduler stalls, not by the nodes' work: a stall of 10-12 ms "
    "that holds two DSPs at once, with no download or callback of theirs near it, is what "
    "trips the card's 15-ms watchdog in the soak (a fault there ends it). The start-up figures "
    "are bounded by CPU on two cores: importing numpy, rclpy and the project (about 0.5 s per "
    "interpreter, paid once by the fork server and once by `puma run` itself), building each "
    "node (0.05-0.15 s), DDS discovery among the processes (about 0.3 s), and at a run's end "
    "the DSPs' final figures, the nodes' stop and reading the metrics back from the recording "
    "(together about 0.5 s); `puma run --composed` pays every import and node in one process "
    "(docs/running.md, where the start-up and the end of a run go). No benchmark asserts a "
    "time: a goal not met is reported here, not failed."
)


class PageError(ValueError):
    """A results file that cannot be read, named with the reason."""


@dataclass(frozen=True)
class Row:
    """One line of a table: a figure of one benchmark, in its display unit."""

    what: str
    benchmark: str
    value: float
    low: float | None  #: the spread, None for a single figure
    high: float | None
    runs: int
    unit: str
    goal: str  #: "" where the figure has none


def load(path: Path) -> dict[str, Any] | None:
    """pytest-benchmark's JSON at ``path``; None if there is no such file."""
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise PageError(f"{path}: not a pytest-benchmark JSON file ({error})") from error
    if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
        raise PageError(f"{path}: not a pytest-benchmark JSON file (no 'benchmarks' list)")
    return data


def number(x: float) -> str:
    """``x`` to three significant figures, thousands separated from 1000 up."""
    if x == 0:
        return "0"
    rounded = float(f"{x:.3g}")
    if abs(rounded) >= 1000:
        return f"{x:,.0f}"
    if abs(rounded) >= 1e-3:
        return f"{rounded:g}"
    return f"{x:.1e}"


def time_unit(seconds: float) -> tuple[float, str]:
    """The scale and name of the unit that shows ``seconds`` best (ns, µs, ms or s)."""
    for scale, unit in ((1.0, "s"), (1e-3, "ms"), (1e-6, "µs")):
        if abs(seconds) >= scale:
            return scale, unit
    return 1e-9, "ns"


def goal_text(goal: Any, value: float, scale: float) -> str:
    """``≤ 100 (met)`` for the goal ``["<=", 100e-6]`` shown in µs (``scale`` 1e-6)."""
    if not (isinstance(goal, list) and len(goal) == 2 and goal[0] in ("<=", ">=")):
        return ""
    op, limit = goal[0], float(goal[1])
    met = value <= limit if op == "<=" else value >= limit
    verdict = "met" if met else "**not met**"
    return f"{'≤' if op == '<=' else '≥'} {number(limit / scale)} ({verdict})"


def words(name: str) -> str:
    """A benchmark's name as words, for a benchmark that declared no ``what``."""
    base, _, param = name.partition("[")
    text = base.removeprefix("test_bench_").replace("_", " ")
    return f"{text} [{param}" if param else text


def _spread(values: Sequence[float]) -> tuple[float | None, float | None]:
    return (min(values), max(values)) if len(values) > 1 else (None, None)


def cases_per_s(bench: dict[str, Any]) -> float | None:
    """Cases per second of a ``per="case"`` benchmark (its median), else None."""
    info: dict[str, Any] = bench.get("extra_info") or {}
    median = float((bench.get("stats") or {}).get("median") or 0.0)
    if info.get("per") != "case" or median <= 0.0:
        return None
    return int(info.get("per_count") or 1) / median


def rows_of(bench: dict[str, Any], reference: float | None = None) -> list[Row]:
    """The table rows of one benchmark: its time, then whichever recorded figures it has;
    ``reference``: one process's cases per second, for a benchmark of several workers."""
    info: dict[str, Any] = bench.get("extra_info") or {}
    stats: dict[str, Any] = bench.get("stats") or {}
    name = str(bench.get("name", "?"))
    what = str(info.get("what") or words(name))
    goals: dict[str, Any] = info.get("goals") or {}
    graph_rounds = info["rounds"] if isinstance(info.get("rounds"), list) else []
    runs = len(graph_rounds) or 1
    out: list[Row] = []

    def add(key: str, value: float, spread: tuple[float | None, float | None], n: int,
            note: str = "", scale: float = 1.0, unit: str | None = None) -> None:
        label = FIGURES[key].label.format(per=info.get("per") or "call")
        shown = what if key == "time_s" and label == "time per call" else f"{what}: {label}"
        low, high = spread
        out.append(Row(
            shown + note, name, value / scale, None if low is None else low / scale,
            None if high is None else high / scale, n, unit or FIGURES[key].unit,
            goal_text(goals.get(key), value, scale),
        ))

    per_count = int(info.get("per_count") or 1)
    if "per" not in info or info["per"] is not None:
        median = float(stats["median"]) / per_count
        scale, unit = time_unit(median)
        add("time_s", median, _spread([float(stats["min"]) / per_count,
                                       float(stats["max"]) / per_count])
            if int(stats.get("rounds", 1)) > 1 else (None, None),
            int(stats.get("rounds", 1)), scale=scale, unit=unit)
    speed = cases_per_s(bench)
    if speed is not None:
        rounds = int(stats.get("rounds", 1))
        count = int(info.get("per_count") or 1)
        add("cases_per_s", speed, _spread([count / float(stats["max"]),
                                           count / float(stats["min"])])
            if rounds > 1 else (None, None), rounds)
        workers = info.get("workers")
        if reference and isinstance(workers, int) and workers > 1:
            add("efficiency", speed / (workers * reference), (None, None), rounds,
                f" ({workers} workers)")
    if isinstance(info.get("messages"), int | float) and stats.get("median"):
        m = float(info["messages"])
        add("msgs_per_s", m / float(stats["median"]),
            _spread([m / float(stats["max"]), m / float(stats["min"])])
            if int(stats.get("rounds", 1)) > 1 else (None, None), int(stats.get("rounds", 1)))
    wall = info.get("jitter_p99_ms") is not None
    if not wall and isinstance(info.get("real_time_factor"), int | float):
        factors = [float(r["real_time_factor"]) for r in graph_rounds
                   if isinstance(r.get("real_time_factor"), int | float)]
        add("real_time_factor", float(info["real_time_factor"]), _spread(factors), runs)
    if wall:
        for key in ("jitter_p99_ms", "jitter_max_ms"):
            if isinstance(info.get(key), int | float):
                add(key, float(info[key]), (None, None), runs)
        if info.get("ticks"):
            add("missed_pct", 100.0 * float(info.get("missed") or 0) / float(info["ticks"]),
                (None, None), runs, f" ({info.get('missed') or 0} of {info['ticks']})")
    for key in ("peak_rss_mb", "rss_growth_pct"):
        # per process; a peak of 0 is a process whose memory was not read (composed runs)
        by_process = {k: float(v) for k, v in (info.get(key) or {}).items()
                      if isinstance(v, int | float) and not (key == "peak_rss_mb" and v == 0)}
        if by_process:
            largest = max(by_process, key=lambda k: by_process[k])
            add(key, by_process[largest], _spread(list(by_process.values())), runs,
                f" (`{largest}`; min–max over the {len(by_process)} processes)")
    faults = info.get("faults")
    if isinstance(faults, list):
        first = faults[0] if faults and isinstance(faults[0], dict) else None
        said = (f" (the first: `{first.get('kind')}` of `{first.get('node')}`, "
                f"{float(first.get('time', 0.0)):.0f} s after the first move's start)"
                if first else "")
        add("fault_count", float(len(faults)), (None, None), runs, said)
    if isinstance(info.get("finished_runs"), int):
        add("finished_runs", float(info["finished_runs"]), (None, None), runs,
            f" (of {runs})")
    callbacks = {k: v for k, v in (info.get("longest_callback_ms") or {}).items()
                 if isinstance(v, dict) and isinstance(v.get("ms"), int | float)}
    if callbacks:
        slowest = max(callbacks, key=lambda k: float(callbacks[k]["ms"]))
        add("longest_callback_ms", float(callbacks[slowest]["ms"]),
            _spread([float(v["ms"]) for v in callbacks.values()]), runs,
            f" (`{slowest}`, `{callbacks[slowest].get('callback')}`; min–max over the "
            f"{len(callbacks)} nodes)")
    for key in ("ready_s", "overhead_s"):  # a start-up figure per round, and their median
        if isinstance(info.get(key), int | float):
            per_round = [float(v) for v in info.get(f"{key}_per_round") or []]
            add(key, float(info[key]), _spread(per_round), len(per_round) or 1)
    if isinstance(info.get("late_pct"), int | float):
        per_round = [float(v) for v in info.get("late_pct_per_round") or []]
        add("late_pct", float(info["late_pct"]), _spread(per_round), len(per_round) or 1)
        if isinstance(info.get("worst_late_ms"), int | float):
            add("worst_late_ms", float(info["worst_late_ms"]), (None, None),
                len(per_round) or 1)
    return out


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def table(rows: Sequence[Row]) -> list[str]:
    """A Markdown table of ``rows``."""
    lines = ["| What | Benchmark | Median | Min–max | Rounds | Unit | Goal |",
             "|---|---|--:|--:|--:|---|---|"]
    for r in rows:
        spread = "—" if r.low is None or r.high is None else f"{number(r.low)}–{number(r.high)}"
        lines.append(f"| {_cell(r.what)} | `{r.benchmark}` | {number(r.value)} | {spread} "
                     f"| {r.runs} | {r.unit} | {r.goal or '—'} |")
    return lines


def file_of(bench: dict[str, Any]) -> str:
    """The benchmark's file name (``test_bench_plant.py``) from its pytest node id."""
    return Path(str(bench.get("fullname", "?")).split("::")[0]).name


def _is_host(bench: dict[str, Any]) -> bool:
    return isinstance((bench.get("extra_info") or {}).get("host"), dict)


def _walk(info: Any, key: str) -> Iterator[float]:
    """Every number under ``key`` anywhere in ``info`` (nested dicts and lists)."""
    if isinstance(info, dict):
        for k, v in info.items():
            if k == key and isinstance(v, int | float):
                yield float(v)
            elif k == key and isinstance(v, list):
                yield from (float(x) for x in v if isinstance(x, int | float))
            else:
                yield from _walk(v, key)
    elif isinstance(info, list):
        for v in info:
            yield from _walk(v, key)


def when(results: dict[str, Any]) -> str:
    """The run's date (UTC) and commit, from pytest-benchmark's JSON."""
    try:
        stamp = datetime.fromisoformat(str(results["datetime"])).astimezone(UTC)
        date = stamp.strftime("%Y-%m-%d %H:%M UTC")
    except (KeyError, ValueError):
        date = "an unrecorded date"
    commit = results.get("commit_info") or {}
    if not commit.get("id"):
        return date
    dirty = " with uncommitted changes" if commit.get("dirty") else ""
    return f"{date}, commit `{str(commit['id'])[:12]}`{dirty}"


def machine(results: dict[str, Any]) -> list[str]:
    """The machine section: what the host is, when it ran, how fast the host was."""
    benches: list[dict[str, Any]] = results["benchmarks"]
    probe = next((b for b in benches if _is_host(b)), None)
    host: dict[str, Any] = probe["extra_info"]["host"] if probe else {}
    info: dict[str, Any] = results.get("machine_info") or {}
    cpu = host.get("cpu") or (info.get("cpu") or {}).get("brand_raw") or "not recorded"
    cores = host.get("cores") or (info.get("cpu") or {}).get("count") or "?"
    memory = host.get("memory_gib")
    os_name = host.get("os") or info.get("system") or "not recorded"
    kernel = host.get("kernel") or info.get("release") or "?"
    python = host.get("python") or " ".join(
        str(info[k]) for k in ("python_implementation", "python_version") if k in info
    ) or "not recorded"
    lines = [
        f"- CPU: {cpu}, {cores} logical cores",
        f"- Memory: {'not recorded' if memory is None else f'{float(memory):.1f} GiB'}",
        f"- OS: {os_name}, kernel {kernel}",
        f"- Python: {python}",
        f"- Run: {when(results)}",
    ]
    if probe is not None:
        stats = probe["stats"]
        lines.append(
            f"- Host-speed probe (`bench_host.python_speed_ms`: 10⁶ integer additions in a "
            f"Python loop, lower is faster): {number(1e3 * float(stats['median']))} ms median, "
            f"{number(1e3 * float(stats['min']))}–{number(1e3 * float(stats['max']))} ms over "
            f"{stats['rounds']} rounds (`{probe['name']}`)"
        )
        if isinstance(host.get("load_1min"), int | float):
            lines.append(f"- Load average (1 min) at the probe: {float(host['load_1min']):.2f} "
                         f"on {cores} cores (above the cores, processes wait for a CPU)")
    else:
        lines.append("- Host-speed probe: not in this run (`test_bench_host.py`)")
    others = [b for b in benches if not _is_host(b)]
    probes = [x for b in others for x in _walk(b.get("extra_info"), "python_speed_ms")]
    if probes:
        lines.append(f"- The same probe beside the graph and offline benchmarks: "
                     f"{number(min(probes))}–{number(max(probes))} ms ({len(probes)} probes)")
    steal = [x for b in others for x in _walk(b.get("extra_info"), "host_steal_pct")]
    if steal:
        lines.append(f"- CPU steal time during the graph runs: {number(min(steal))}–"
                     f"{number(max(steal))} % ({len(steal)} runs)")
    return lines


def contents(results: dict[str, Any], bench_dir: Path) -> list[str]:
    """Which benchmarks the page holds, by file, and which files of ``bench_dir`` it lacks."""
    counts: dict[str, int] = {}
    for b in results["benchmarks"]:
        counts[file_of(b)] = counts.get(file_of(b), 0) + 1
    files = sorted(p.name for p in bench_dir.glob("test_bench_*.py") if p.name != SOAK_FILE)
    missing = [f for f in files if f not in counts]
    held = ", ".join(f"`{f}` ({n})" for f, n in sorted(counts.items()))
    total = sum(counts.values())
    benchmarks = f"{total} benchmark{'' if total == 1 else 's'}"
    if not missing:
        return [f"This page holds {benchmarks} from all {len(files)} benchmark files of "
                f"`tests/bench/` (all but the soak): {held}."]
    return [
        f"This page holds {benchmarks} from {len(counts)} of the {len(files)} benchmark "
        f"files of `tests/bench/`: {held}. Not in this run: "
        f"{', '.join(f'`{f}`' for f in missing)}; the full `make bench` runs them."
    ]


def _order(name: str) -> tuple[int, str]:
    keys = list(GROUPS)
    return (keys.index(name), name) if name in keys else (len(keys), name)


def figures(results: dict[str, Any]) -> list[str]:
    """One table per benchmark file (the host probe is in the machine section)."""
    by_file: dict[str, list[dict[str, Any]]] = {}
    for b in results["benchmarks"]:
        if not _is_host(b):
            by_file.setdefault(file_of(b), []).append(b)
    lines: list[str] = []
    for name in sorted(by_file, key=_order):
        title = GROUPS.get(name) or words(Path(name).stem).capitalize()
        single = [cases_per_s(b) for b in by_file[name]
                  if (b.get("extra_info") or {}).get("workers") == 1]
        reference = single[0] if single else None
        lines += ["", f"### {title} (`{name}`)", "",
                  *table([r for b in by_file[name] for r in rows_of(b, reference)])]
    return lines


def soak_section(soak: dict[str, Any] | None, soak_path: Path) -> list[str]:
    """The soak's table, or why there is none."""
    lines = ["", "## Soak (`make soak`)", ""]
    if soak is None:
        return [*lines, f"Not in this page: `{soak_path}` is missing. `make soak` runs the "
                f"10-minute wall-clock soak (`tests/bench/{SOAK_FILE}`) and rewrites this page "
                "with its figures."]
    if not soak["benchmarks"]:
        return [*lines, f"`{soak_path}` holds no soak figures: the soak was skipped or failed "
                "before its figures were recorded."]
    rows = [r for b in soak["benchmarks"] for r in rows_of(b)]
    return [*lines, f"From `make soak` on {when(soak)}.", "", *table(rows)]


def render(results: dict[str, Any] | None, soak: dict[str, Any] | None,
           results_path: Path, soak_path: Path, bench_dir: Path = BENCH_DIR) -> str:
    """The whole page as Markdown."""
    source = results or soak
    if source is None:
        raise PageError(f"No figures: neither {results_path} nor {soak_path} exists; "
                        "run make bench first")
    lines = ["# Performance", "", INTRO, "", "## Machine", "", *machine(source), "",
             "## Figures", ""]
    if results is None:
        lines.append(f"No `make bench` figures: `{results_path}` is missing.")
    else:
        lines += [*contents(results, bench_dir), *figures(results)]
    lines += [*soak_section(soak, soak_path), "", "## What bounds these figures", "", BOUNDS]
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Write the page; exit 2 with one line on stderr when there is nothing to write it from."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path(".bench/results.json"),
                        help="pytest-benchmark JSON of make bench")
    parser.add_argument("--soak", type=Path, default=Path(".bench/soak.json"),
                        help="pytest-benchmark JSON of make soak (optional)")
    parser.add_argument("--out", type=Path, default=Path("docs/performance.md"),
                        help="the page to write")
    args = parser.parse_args(argv)
    try:
        page = render(load(args.results), load(args.soak), args.results, args.soak)
    except PageError as error:
        print(f"write_performance: {error}", file=sys.stderr)
        return 2
    args.out.write_text(page)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
