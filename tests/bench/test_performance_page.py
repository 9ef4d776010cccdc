"""``write_performance.py`` on made-up pytest-benchmark JSON: the page's tables, machine, the
benchmarks it holds and lacks, the soak or its absence; and :func:`bench_figures.describe`."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any, cast

import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from bench_figures import at_least, at_most, describe
from write_performance import PageError, figures, number, render, rows_of, time_unit

SCRIPT = Path(__file__).with_name("write_performance.py")
RESULTS, SOAK = Path(".bench/results.json"), Path(".bench/soak.json")


class _Declared:
    """What :func:`describe` writes to: a benchmark's ``extra_info``."""

    def __init__(self) -> None:
        self.extra_info: dict[str, Any] = {}


def _declare(what: str, goals: dict[str, Any] | None = None, per: str | None = "call",
             per_count: int = 1, workers: int | None = None) -> dict[str, Any]:
    fake = _Declared()
    describe(cast(BenchmarkFixture, fake), what, goals, per, per_count, workers)
    return fake.extra_info


def _bench(file: str, name: str, info: dict[str, Any], median: float, low: float, high: float,
           rounds: int) -> dict[str, Any]:
    return {"name": name, "fullname": f"tests/bench/{file}::{name}", "extra_info": info,
            "stats": {"median": median, "min": low, "max": high, "rounds": rounds}}


def made_up_results() -> dict[str, Any]:
    host = {"host": {"cpu": "AMD EPYC 7B13", "cores": 2, "memory_gib": 7.75, "os": "Debian 12",
                     "kernel": "6.1.0", "python": "CPython 3.11.7", "load_1min": 2.5},
            **_declare("host-speed probe", per="loop")}
    step = _declare("one RK4 step of one arm", {"time_s": at_most(100e-6)})
    law = _declare("`mrac`, one `step`", {"time_s": at_most(30e-6)}, "step", 100)
    read = {**_declare("read back 100k messages", {"msgs_per_s": at_least(120_000)}),
            "messages": 100_000}
    lockstep = {
        **_declare("lockstep, one process per node", {"real_time_factor": at_least(4.0),
                                                      "peak_rss_mb": at_most(150.0)}, "run"),
        "ticks": 3600, "missed": 0, "jitter_p99_ms": None, "jitter_max_ms": None,
        "real_time_factor": 4.5, "peak_rss_mb": {"plant": 90.0, "upper": 120.0},
        "rounds": [{"real_time_factor": f, "host_steal_pct": s, "python_speed_ms": p}
                   for f, s, p in ((4.5, 0.5, 80.0), (3.9, 2.0, 150.0), (4.8, None, 75.0))],
    }
    wall = {
        **_declare("wall clock, 60 s", {"jitter_p99_ms": at_most(0.5),
                                        "missed_pct": at_most(0.2)}, "run"),
        "ticks": 36000, "missed": 36, "jitter_p99_ms": 0.125, "jitter_max_ms": 31.0,
        "real_time_factor": 1.0, "peak_rss_mb": {"plant": 0.0},
        "rounds": [{"real_time_factor": 1.0, "host_steal_pct": 0.1, "python_speed_ms": 90.0}],
    }
    replay = {**_declare("`puma replay --rate 20`", {"late_pct": at_most(1.0)}, "replay"),
              "late_pct": 0.25, "late_pct_per_round": [0.1, 0.25, 0.5], "worst_late_ms": 7.5,
              "published": 29000, "rounds": 3}
    return {
        "datetime": "2030-01-02T03:04:05.6+00:00",
        "commit_info": {"id": "0123456789abcdef0123", "dirty": False},
        "machine_info": {"cpu": {"brand_raw": "AMD EPYC", "count": 2}},
        "benchmarks": [
            _bench("test_bench_host.py", "test_bench_host_speed_probe", host, 0.1, 0.09, 0.2, 5),
            _bench("test_bench_plant.py", "test_bench_one_rk4_step_of_one_arm", step,
                   42e-6, 40e-6, 55e-6, 1000),
            _bench("test_bench_laws.py", "test_bench_100_closed_loop_steps_of_each_law[mrac]",
                   law, 4.2e-3, 4.0e-3, 5.0e-3, 200),
            _bench("test_bench_bag.py", "test_bench_read_100k_messages", read, 0.5, 0.4, 1.0, 5),
            _bench("test_bench_graph.py", "test_bench_lockstep_one_process_per_node", lockstep,
                   6.0, 5.5, 7.0, 3),
            _bench("test_bench_graph.py", "test_bench_wall_clock_60_s_recorded", wall,
                   65.0, 65.0, 65.0, 1),
            _bench("test_bench_replay.py", "test_bench_replay_rate_20", replay, 0.4, 0.3, 0.5, 3),
            _bench("test_bench_codecs.py", "test_bench_dac_word_to_volts", {}, 2e-7, 1e-7, 1e-6,
                   10_000),
        ],
    }


def made_up_soak() -> dict[str, Any]:
    info = {**_declare("10 min wall clock, 98 moves", {"rss_growth_pct": at_most(10.0)}, None),
            "ticks": 360000, "missed": 30, "jitter_p99_ms": 0.3, "jitter_max_ms": 40.0,
            "peak_rss_mb": {"recorder": 113.9, "dsp1": 60.0},
            "rss_growth_pct": {"recorder": 2.5, "dsp1": -0.5}}
    return {"datetime": "2030-01-01T00:00:00+00:00", "benchmarks": [
        _bench("test_bench_soak.py", "test_bench_soak_ten_minutes_of_moves", info,
               700.0, 700.0, 700.0, 1)]}


def _rows(page: str) -> list[str]:
    return [line for line in page.splitlines() if line.startswith("| ")]


def test_each_figure_is_one_row_with_median_spread_rounds_unit_and_goal() -> None:
    page = render(made_up_results(), None, RESULTS, SOAK)
    rows = _rows(page)
    # 42 µs against a goal of 100 µs; min–max over the 1000 rounds
    assert ("| one RK4 step of one arm | `test_bench_one_rk4_step_of_one_arm` | 42 | 40–55 "
            "| 1000 | µs | ≤ 100 (met) |") in rows
    # 4.2 ms per call of 100 steps = 42 µs per step, over the chapter-4 goal of 30 µs
    assert ("| `mrac`, one `step`: time per step | "
            "`test_bench_100_closed_loop_steps_of_each_law[mrac]` | 42 | 40–50 | 200 | µs "
            "| ≤ 30 (**not met**) |") in rows
    # 100 000 messages / 0.5 s median = 200 000/s; 100 000 / 1.0 s to 100 000 / 0.4 s
    assert ("| read back 100k messages: messages per second | `test_bench_read_100k_messages` "
            "| 200,000 | 100,000–250,000 | 5 | msg/s | ≥ 120,000 (met) |") in rows
    # the median round's factor, the range over the three rounds
    assert ("| lockstep, one process per node: real-time factor (simulated s per wall s) | "
            "`test_bench_lockstep_one_process_per_node` | 4.5 | 3.9–4.8 | 3 | × | ≥ 4 (met) |"
            ) in rows
    assert ("| lockstep, one process per node: peak RSS of the largest process (`upper`; "
            "min–max over the 2 processes) | `test_bench_lockstep_one_process_per_node` | 120 "
            "| 90–120 | 3 | MB | ≤ 150 (met) |") in rows
    # 36 of 36 000 periods = 0.1 %
    assert ("| wall clock, 60 s: missed periods, the DSPs together (36 of 36000) | "
            "`test_bench_wall_clock_60_s_recorded` | 0.1 | — | 1 | % | ≤ 0.2 (met) |") in rows
    assert ("| wall clock, 60 s: DSP period jitter, p99 of the worst DSP | "
            "`test_bench_wall_clock_60_s_recorded` | 0.125 | — | 1 | ms | ≤ 0.5 (met) |") in rows
    assert ("| `puma replay --rate 20`: messages published more than 5 ms late | "
            "`test_bench_replay_rate_20` | 0.25 | 0.1–0.5 | 3 | % | ≤ 1 (met) |") in rows
    # a benchmark that declared nothing: its name as words, no goal
    assert ("| dac word to volts | `test_bench_dac_word_to_volts` | 200 | 100–1,000 | 10000 "
            "| ns | — |") in rows


def test_cases_have_their_rate_and_several_workers_their_efficiency_against_one_process(
) -> None:
    file = "test_bench_evaluate_cluster.py"
    one = _bench(file, "test_bench_one", _declare("one process", per="case", per_count=32,
                                                  workers=1), 1.6, 1.5, 2.0, 3)
    two = _bench(file, "test_bench_two", _declare("two workers", per="case", per_count=32,
                                                  workers=2), 1.0, 0.8, 1.0, 3)
    rows = _rows("\n".join(figures({"benchmarks": [one, two]})))
    assert "| one process: cases per second | `test_bench_one` | 20 | 16–21.3 | 3 | cases/s" \
        in "\n".join(rows)
    efficiency = [r for r in rows if "efficiency" in r]
    # 32 / 1.0 = 32 cases/s on 2 workers against 20 on one: 32 / (2 × 20) = 0.8
    assert len(efficiency) == 1 and efficiency[0].startswith(
        "| two workers: efficiency: cases per second / (workers × one process's) (2 workers) | "
        "`test_bench_two` | 0.8 |")


def test_a_wall_clock_run_has_no_real_time_factor_and_a_zero_peak_is_no_figure() -> None:
    page = render(made_up_results(), None, RESULTS, SOAK)
    wall = [r for r in _rows(page) if "`test_bench_wall_clock_60_s_recorded`" in r]
    assert [r.split(" | ")[0] for r in wall] == [
        "| wall clock, 60 s: time per run",
        "| wall clock, 60 s: DSP period jitter, p99 of the worst DSP",
        "| wall clock, 60 s: DSP period jitter, max of the worst DSP",
        "| wall clock, 60 s: missed periods, the DSPs together (36 of 36000)",
    ]


def test_one_table_per_file_in_the_pages_order_and_the_machine_above() -> None:
    page = render(made_up_results(), None, RESULTS, SOAK)
    headings = [line for line in page.splitlines() if line.startswith("#")]
    assert headings == [
        "# Performance", "## Machine", "## Figures",
        "### Plant model (`test_bench_plant.py`)",
        "### Control laws (one `step`, joint 2, closed loop) (`test_bench_laws.py`)",
        "### Codecs on the 200 Hz path (`test_bench_codecs.py`)",
        "### MCAP recordings (`test_bench_bag.py`)",
        "### Replay (`test_bench_replay.py`)",
        "### Node graph (`test_bench_graph.py`)",
        "## Soak (`make soak`)", "## What bounds these figures",
    ]
    assert page.count("| What | Benchmark | Median | Min–max | Rounds | Unit | Goal |") == 6
    assert "make bench" in page.split("## Machine")[0]  # the paragraph says what makes it
    assert "- CPU: AMD EPYC 7B13, 2 logical cores" in page
    assert "- Memory: 7.8 GiB" in page
    assert "- Run: 2030-01-02 03:04 UTC, commit `0123456789ab`" in page
    # the probe benchmark: 0.1 s median of 5 rounds; beside it, the graph rounds' probes
    assert "100 ms median, 90–200 ms over 5 rounds" in page
    assert "- Load average (1 min) at the probe: 2.50 on 2 cores" in page
    assert "- The same probe beside the graph and offline benchmarks: 75–150 ms (4 probes)" in page
    assert "- CPU steal time during the graph runs: 0.1–2 % (3 runs)" in page


def test_the_page_names_the_benchmark_files_it_holds_and_those_it_lacks() -> None:
    page = render(made_up_results(), None, RESULTS, SOAK)
    held = next(line for line in page.splitlines() if line.startswith("This page holds"))
    assert "`test_bench_plant.py` (1)" in held and "`test_bench_graph.py` (2)" in held
    # tests/bench holds these files and the made-up run has none of their benchmarks
    assert "Not in this run: " in held and "`test_bench_kinematics.py`" in held
    assert "`test_bench_soak.py`" not in held  # the soak has its own section


def test_the_soak_has_its_table_or_a_sentence_saying_it_is_missing() -> None:
    without = render(made_up_results(), None, RESULTS, SOAK)
    assert "Not in this page: `.bench/soak.json` is missing. `make soak` runs" in without
    page = render(made_up_results(), made_up_soak(), RESULTS, SOAK)
    soak = page.split("## Soak (`make soak`)")[1].split("## What bounds")[0]
    assert "From `make soak` on 2030-01-01 00:00 UTC." in soak
    assert ("| 10 min wall clock, 98 moves: RSS growth after minute 1, the largest (`recorder`; "
            "min–max over the 2 processes) | `test_bench_soak_ten_minutes_of_moves` | 2.5 "
            "| -0.5–2.5 | 1 | % | ≤ 10 (met) |") in _rows(soak)
    assert not any("time per" in r for r in _rows(soak))  # per=None: its length is no figure


def test_there_is_no_page_without_figures() -> None:
    with pytest.raises(PageError, match=r"neither .*results\.json nor .*soak\.json exists"):
        render(None, None, RESULTS, SOAK)


def test_the_script_writes_the_page_from_the_files(tmp_path: Path) -> None:
    results, soak, out = tmp_path / "results.json", tmp_path / "soak.json", tmp_path / "p.md"
    results.write_text(json.dumps(made_up_results()))
    args = [sys.executable, str(SCRIPT), "--results", str(results), "--soak", str(soak),
            "--out", str(out)]
    done = subprocess.run(args, capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    assert out.read_text() == render(made_up_results(), None, results, soak)
    results.unlink()
    done = subprocess.run(args, capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 2 and "neither" in done.stderr


def test_a_file_that_is_no_benchmark_json_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "results.json"
    bad.write_text("{}")
    done = subprocess.run([sys.executable, str(SCRIPT), "--results", str(bad), "--out",
                           str(tmp_path / "p.md")], capture_output=True, text=True, timeout=60,
                          check=False)
    assert done.returncode == 2 and f"{bad}: not a pytest-benchmark JSON file" in done.stderr


@pytest.mark.parametrize(("seconds", "scale", "unit"), [
    (2.0, 1.0, "s"), (0.0042, 1e-3, "ms"), (42e-6, 1e-6, "µs"), (2e-7, 1e-9, "ns"),
])
def test_a_time_is_shown_in_the_unit_that_suits_it(seconds: float, scale: float,
                                                   unit: str) -> None:
    assert time_unit(seconds) == (scale, unit)


def test_numbers_have_three_significant_figures() -> None:
    assert [number(x) for x in (0.0, 42.04, 0.125, 1234.4, 0.0004)] == [
        "0", "42", "0.125", "1,234", "4.0e-04"]


def test_describe_rejects_an_unknown_figure_and_a_count_below_one() -> None:
    with pytest.raises(ValueError, match="Unknown figure 'latency'; expected one of time_s"):
        _declare("x", {"latency": at_most(1.0)})
    with pytest.raises(ValueError, match="per_count must be at least 1, not 0"):
        _declare("x", per_count=0)


def test_a_benchmark_without_a_time_row_has_only_its_figures() -> None:
    bench = made_up_soak()["benchmarks"][0]
    assert [r.unit for r in rows_of(bench)] == ["ms", "ms", "%", "MB", "%"]


def test_a_start_up_figure_is_the_median_of_its_rounds_against_its_goal() -> None:
    info = {**_declare("`puma bringup`: ready", {"ready_s": at_most(2.0)}, "command"),
            "ready_s": 6.0, "ready_s_per_round": [6.0, 5.5, 6.5]}
    rows = rows_of(_bench("test_bench_startup.py", "test_bench_bringup_ready_processes", info,
                          7.0, 6.5, 7.5, 3))
    ready = next(r for r in rows if r.what.endswith("to the arm ready (median)"))
    assert (ready.value, ready.low, ready.high, ready.runs, ready.unit) == (6.0, 5.5, 6.5, 3, "s")
    assert ready.goal == "≤ 2 (**not met**)"
